#!/usr/bin/env bash
# scripts/install-deps.sh [EXTRA PACKAGES...]: install the Debian packages whirl builds and
# tests with, and the extra ones named (clang libfuzzer-14-dev for the fuzz and sanitizer
# builds), if any is missing.
set -euo pipefail
packages=(build-essential cmake pkg-config libeigen3-dev libfftw3-dev libsundials-dev libcli11-dev
          libtomlplusplus-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev pybind11-dev
          python3-dev python3-numpy python3-scipy python3-matplotlib python3-pytest jupyter-nbconvert
          python3-ipykernel python3-nbformat
          libspectra-dev libsuitesparse-dev liblapack-dev calculix-ccx python3-gmsh libopenblas0-pthread "$@")
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
fi
