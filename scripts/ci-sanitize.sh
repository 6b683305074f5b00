#!/usr/bin/env bash
# scripts/ci-sanitize.sh [FUZZ_SECONDS]: CI's sanitizer and fuzz stage. One clang build in
# build-ci-sanitize/ with AddressSanitizer, UndefinedBehaviorSanitizer and libFuzzer's
# coverage (WHIRL_FUZZ=ON); the unit tests (CTest label unit) run under the sanitizers, then
# the model reader is fuzzed for FUZZ_SECONDS (default 60). Any sanitizer report, crash,
# hang or leak fails. The whole suite under g++'s sanitizers: scripts/sanitize.sh; a long
# fuzz run: scripts/fuzz.sh SECONDS.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh clang libfuzzer-14-dev
seconds=${1:-60}
CXX=clang++ CC=clang cmake -S . -B build-ci-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DWHIRL_FUZZ=ON -DWHIRL_FUZZ_SECONDS="$seconds" \
  -DWHIRL_BUILD_BENCH=OFF -DWHIRL_BUILD_EXAMPLES=OFF -DWHIRL_BUILD_PYTHON=OFF >/dev/null
cmake --build build-ci-sanitize -j"$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build-ci-sanitize --output-on-failure -j"$(nproc)" --timeout 1800 -L 'unit|fuzz' --no-tests=error
