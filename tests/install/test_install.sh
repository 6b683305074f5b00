#!/usr/bin/env bash
# test_install.sh BUILD_DIR [report]: `cmake --install` into a temporary prefix, move the
# installed tree elsewhere (a relocated install that cannot reach the source tree through
# its configured paths), and run it from another folder: the bundled models (and, with
# `report`, the report's plotting script) must come from <moved prefix>/share/whirl.
set -euo pipefail
build=$(cd "$1" && pwd)
mode=${2:-hopf}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/installed" >/dev/null
mv "$tmp/installed" "$tmp/moved"
mkdir "$tmp/elsewhere"
cd "$tmp/elsewhere"
unset WHIRL_MODEL_PATH WHIRL_REPORT_SCRIPT
whirl="$tmp/moved/bin/whirl"
"$whirl" models | grep -F "$tmp/moved/share/whirl/models/brake-sinou2004.toml" >/dev/null ||
  { echo "whirl models does not list the relocated share/whirl/models:"; "$whirl" models; exit 1; }
"$whirl" hopf --json -q >hopf.json
/usr/bin/python3 -c 'import json, sys; j = json.load(open("hopf.json")); sys.exit(j["status"] != "converged")'
if [ "$mode" = report ]; then
  "$whirl" report --fast --no-branch --out report -q >/dev/null
  test -s report/index.html
fi
echo "relocated install: $mode ok"
