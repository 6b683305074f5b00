#!/usr/bin/env bash
# The README's first command: install what is missing, build, and run the main
# analysis on the bundled brake model (equilibrium, unstable mode, Hopf point).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
echo
build/bin/whirl hopf
echo
build/bin/whirl eigen --set mu=0.45 --modes 6
