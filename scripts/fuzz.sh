#!/usr/bin/env bash
# Fuzzes the configuration reader with libFuzzer (clang, ASan, UBSan) for SECONDS (default 60),
# starting from the presets. A crash leaves its input in build-fuzz/crash-* and exits non-zero.
# A longer run: bash scripts/fuzz.sh 3600
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
CXX=clang++ cmake -S fuzz -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo > /dev/null
cmake --build build-fuzz -j"$(env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)"
mkdir -p build-fuzz/corpus
cp presets/*.toml build-fuzz/corpus/
cd build-fuzz
./fuzz_config -max_total_time="$seconds" -dict=../fuzz/config.dict -max_len=4096 -timeout=10 \
  -print_final_stats=1 corpus
