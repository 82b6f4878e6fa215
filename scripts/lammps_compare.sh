#!/usr/bin/env bash
# Issue 5's comparison, side by side on this machine in one run: LAMMPS (Debian's own source
# package, built with its SPH package) and celldry on the same SPH-only workload, apple's fluid
# inside apple's fixed wall particles (bench/bench_step.cpp: write_lammps_case and
# BM_SphOnlyLammpsCase). Prints particle-steps/s of both and their ratio, for 1 and 2 cores, and
# the same for one full celldry step of the apple preset (BM_StepPreset), the performance target, in the
# default double precision and with the SPH pair forces in single (BM_StepPresetSingleSph).
#
#   bash scripts/lammps_compare.sh            # STEPS=2000 REPETITIONS=3 by default
#
# The workload starts at rest at rho0 with no fluid particle within the repulsion's range of the
# wall (the fluid lattice is clipped there), as celldry's initial state is: both codes still
# evaluate every pair in range each step, which is what is timed. The repetitions alternate
# between the two codes, so a busy host slows both.
#
# LAMMPS is built once into $CELLDRY_LAMMPS_DIR (default ~/.cache/celldry-lammps), outside the
# source tree; building needs a deb-src entry for bookworm in /etc/apt/sources.list.d and
# about 15 minutes on 2 cores. Two-core LAMMPS runs need MPI (Debian's openmpi-bin and
# libopenmpi-dev, installed before the build): LAMMPS's SPH styles have no OpenMP variants.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
# the CPUs this process may use (nproc counts OMP_NUM_THREADS instead where it is set)
cpus="$(env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)"
lammps_dir="${CELLDRY_LAMMPS_DIR:-$HOME/.cache/celldry-lammps}"
steps="${STEPS:-2000}"
reps="${REPETITIONS:-3}"
lmp="$lammps_dir/build/lmp"

if [ ! -x "$lmp" ]; then
  mkdir -p "$lammps_dir"
  cd "$lammps_dir"
  if ! ls lammps_*.orig.tar.* > /dev/null 2>&1; then
    if ! apt-get source --download-only lammps; then
      echo "lammps_compare: 'apt-get source lammps' failed; add a deb-src entry, e.g. the file" >&2
      echo "  /etc/apt/sources.list.d/debian-src.sources with 'Types: deb-src', 'URIs: http://deb.debian.org/debian'," >&2
      echo "  'Suites: bookworm', 'Components: main', then run 'apt-get update'" >&2
      exit 2
    fi
  fi
  rm -rf src && mkdir src && tar xf lammps_*.orig.tar.* -C src --strip-components=1
  mpi=no
  if command -v mpicxx > /dev/null; then mpi=yes; fi
  cmake -S src/cmake -B build -DCMAKE_BUILD_TYPE=Release -DBUILD_MPI="$mpi" -DBUILD_OMP=no -DPKG_SPH=yes \
    -DBUILD_TOOLS=no -DBUILD_LAMMPS_SHELL=no -DWITH_JPEG=no -DWITH_PNG=no -DWITH_GZIP=no -DWITH_FFMPEG=no > build.log
  cmake --build build -j"$cpus" >> build.log
fi

cd "$root"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j"$cpus" --target celldry_bench > /dev/null
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
./build/bench/celldry_bench --write-lammps-case="$work" --lammps-steps="$steps"

median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
lammps_rate() {  # cores -> particle-steps/s of the loop, from LAMMPS's "Loop time of T on P procs for N steps with M atoms"
  local cores="$1" launcher=()
  if [ "$cores" -gt 1 ]; then launcher=(mpirun --allow-run-as-root --oversubscribe -np "$cores"); fi
  (cd "$work" && "${launcher[@]}" "$lmp" -in in.apple -log log.lammps > /dev/null)
  awk '/^Loop time of/ {printf "%.6g\n", $9 * $12 / $4}' "$work/log.lammps"
}
celldry_rate() {  # benchmark name, threads -> particle-steps/s
  OMP_NUM_THREADS="$2" ./build/bench/celldry_bench --benchmark_filter="$1/threads:$2/" \
    --benchmark_format=json 2> /dev/null |
    python3 -c 'import json,sys; print(json.load(sys.stdin)["benchmarks"][0]["particle_steps_per_s"])'
}

ratios() {  # name of an array of celldry rates -> each repetition's ratio to LAMMPS's (array l)
  local -n rates="$1"
  for k in "${!l[@]}"; do python3 -c "print(round(${rates[$k]} / ${l[$k]}, 2))"; done | tr '\n' ' '
}

lammps_mpi=no
if ldd "$lmp" | grep -q libmpi; then lammps_mpi=yes; fi
echo "machine: $cpus cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "LAMMPS $("$lmp" -h | sed -n 's/^Large-scale[^-]*- //p' | head -1 | sed 's/^ *//') at $lmp (MPI: $lammps_mpi)"
# Two celldry figures: the same SPH-only workload, and one full celldry step of the apple preset
# (every force field, mass transfer, integration), which is what the performance target compares.
# The full step twice: the default (SPH pair forces in double) and numerics.sph_precision = single.
printf '%-6s %-12s %-14s %-8s %-16s %-8s %-18s %s\n' cores LAMMPS "celldry SPH" ratio "celldry full" ratio \
  "full, single SPH" ratio
for cores in 1 2; do
  if [ "$cores" -gt 1 ] && [ "$lammps_mpi" = no ]; then
    echo "$cores      (LAMMPS was built without MPI: no $cores-core LAMMPS run; see the header of this script)"
    continue
  fi
  l=(); c=(); f=(); g=()
  for _ in $(seq "$reps"); do
    l+=("$(lammps_rate "$cores")")
    c+=("$(celldry_rate BM_SphOnlyLammpsCase "$cores")")
    f+=("$(celldry_rate "BM_StepPreset/cell:0" "$cores")")
    g+=("$(celldry_rate "BM_StepPresetSingleSph/cell:0" "$cores")")
  done
  lm="$(printf '%s\n' "${l[@]}" | median)"
  cm="$(printf '%s\n' "${c[@]}" | median)"
  fm="$(printf '%s\n' "${f[@]}" | median)"
  gm="$(printf '%s\n' "${g[@]}" | median)"
  printf '%-6s %-12s %-14s %-8.2f %-16s %-8.2f %-18s %.2f\n' "$cores" "$(printf '%.3g' "$lm")" "$(printf '%.3g' "$cm")" \
    "$(python3 -c "print($cm / $lm)")" "$(printf '%.3g' "$fm")" "$(python3 -c "print($fm / $lm)")" \
    "$(printf '%.3g' "$gm")" "$(python3 -c "print($gm / $lm)")"
  echo "       each repetition: LAMMPS ${l[*]}"
  echo "         celldry SPH-only ${c[*]}; ratio $(ratios c)"
  echo "         celldry full step ${f[*]}; ratio $(ratios f)"
  echo "         celldry full step, single-precision SPH ${g[*]}; ratio $(ratios g)"
done
echo "(particle-steps/s, medians of $reps repetitions; LAMMPS and celldry SPH-only: $steps steps each;"
echo " celldry full step: the apple preset at the paper's resolution, BM_StepPreset, and with"
echo " numerics.sph_precision = single, BM_StepPresetSingleSph; each repetition runs LAMMPS, then"
echo " celldry's three cases)"
