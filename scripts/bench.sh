#!/usr/bin/env bash
# Builds celldry (Release) and runs the benchmark program with 5 repetitions; medians and standard
# deviations go to the terminal and all runs to results/bench.json. See docs/performance.md.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j"$(nproc)" --target celldry_bench
mkdir -p results
./build/bench/celldry_bench --benchmark_repetitions="${REPETITIONS:-5}" --benchmark_report_aggregates_only=true \
  --benchmark_counters_tabular=true --benchmark_out=results/bench.json --benchmark_out_format=json "$@"
