#!/usr/bin/env bash
# scripts/sanitize.sh [CTEST ARGS...]: the test suite built with g++ under AddressSanitizer
# and UndefinedBehaviorSanitizer (WHIRL_SANITIZE=ON) in build-asan/, run with CTest (the
# default suite: labels fuzz and long excluded). Any sanitizer report fails its test.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWHIRL_SANITIZE=ON -DWHIRL_BUILD_BENCH=OFF \
  -DWHIRL_BUILD_PYTHON=OFF >/dev/null
cmake --build build-asan -j"$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" --timeout 1800 -LE 'fuzz|long' "$@"
