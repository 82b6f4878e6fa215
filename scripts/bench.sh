#!/usr/bin/env bash
# Builds celldry (Release) and runs the benchmark program once per force-kernel instruction set
# the CPU has (CELLDRY_ISA = baseline, avx2, avx512; ISAS="avx2" picks some), with 5 repetitions:
# medians and standard deviations go to the terminal, all runs to results/bench-<isa>.json.
# Idle OpenMP threads sleep (OMP_WAIT_POLICY=passive unless set), as in the celldry program.
# Extra arguments go to the benchmark program, e.g. --benchmark_filter=BM_StepPreset/cell:0/.
# See docs/performance.md.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j"$(env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)" --target celldry_bench celldry
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"
mkdir -p results
for isa in ${ISAS:-baseline avx2 avx512}; do
  # an instruction set this CPU lacks is refused by name: skip it
  if ! CELLDRY_ISA=$isa ./build/celldry check apple --resolution coarse > /dev/null 2>&1; then
    echo "== CELLDRY_ISA=$isa: not available on this CPU, skipped"
    continue
  fi
  echo "== CELLDRY_ISA=$isa"
  CELLDRY_ISA=$isa ./build/bench/celldry_bench --benchmark_repetitions="${REPETITIONS:-5}" \
    --benchmark_report_aggregates_only=true --benchmark_counters_tabular=true \
    --benchmark_out="results/bench-$isa.json" --benchmark_out_format=json "$@"
done
