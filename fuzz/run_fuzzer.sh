#!/usr/bin/env bash
# run_fuzzer.sh FUZZER SOURCE_DIR BINARY_DIR SECONDS: fuzz the model reader for SECONDS from
# a corpus seeded with the bundled models and the regression inputs; exit non-zero on any
# crash, sanitizer report, leak, hang (-timeout) or memory blow-up (-rss_limit_mb).
set -euo pipefail
fuzzer=$1 source=$2 binary=$3 seconds=$4
corpus=$binary/fuzz-corpus
mkdir -p "$corpus" "$binary/findings"
cp "$source"/models/*.toml "$source"/fuzz/regressions/* "$corpus"/
"$fuzzer" "$corpus" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
  -artifact_prefix="$binary/findings/" -print_final_stats=1
