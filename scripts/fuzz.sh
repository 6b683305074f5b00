#!/usr/bin/env bash
# scripts/fuzz.sh [SECONDS]: build the model reader's libFuzzer target with clang
# (-fsanitize=fuzzer,address,undefined) in build-fuzz/ and fuzz it for SECONDS (default 60)
# from the bundled models and fuzz/regressions/. Any crash, sanitizer report, hang (> 10 s
# per input) or memory blow-up fails the run; the input is kept in build-fuzz/findings/.
# A new finding, once fixed, belongs in fuzz/regressions/ (replayed by the normal test suite).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh clang libfuzzer-14-dev
seconds=${1:-60}
CXX=clang++ CC=clang cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWHIRL_FUZZ=ON \
  -DWHIRL_FUZZ_SECONDS="$seconds" -DWHIRL_BUILD_TESTS=OFF -DWHIRL_BUILD_BENCH=OFF -DWHIRL_BUILD_EXAMPLES=OFF \
  -DWHIRL_BUILD_PYTHON=OFF >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target fuzz_model_reader
ctest --test-dir build-fuzz -L fuzz --output-on-failure --no-tests=error
