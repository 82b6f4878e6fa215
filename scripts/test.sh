#!/usr/bin/env bash
# Installs what celldry needs (Debian 12), builds it and runs the whole test suite
# (unit tests, the membrane validation, the coarse whole-cell runs, the Python module's tests and
# the result files opened in VTK, ParaView, LAMMPS and ASE), then the unit tests under
# ASan+UBSan and a one-minute fuzz run of the configuration reader.
set -euo pipefail
cd "$(dirname "$0")/.."
# the CPUs this process may use, for the builds' and ctest's jobs: nproc counts OMP_NUM_THREADS
# instead where it is set (below: 1), which ran every later build and test phase on one core
jobs="$(env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)"
bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"
bash scripts/python-path.sh build  # python3 -c "import celldry" works from anywhere
# one OpenMP thread per test and one test per core: OpenMP's spinning threads make an
# oversubscribed machine several times slower (the thread-count tests set their own threads)
export OMP_NUM_THREADS=1
ctest --test-dir build -j"$jobs" --output-on-failure --timeout 1500
# the unit tests again under AddressSanitizer and UndefinedBehaviorSanitizer (only they are built)
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCELLDRY_SANITIZE=address,undefined -DCELLDRY_BUILD_BENCH=OFF \
  -DCELLDRY_BUILD_PYTHON=OFF -DCELLDRY_UNIT_TESTS_ONLY=ON
cmake --build build-asan -j"$jobs"
ASAN_OPTIONS=detect_leaks=1 ctest --test-dir build-asan -L unit -j"$jobs" --output-on-failure --timeout 1500
# a short, bounded fuzz run of the configuration reader (libFuzzer); longer: bash scripts/fuzz.sh 3600
bash scripts/fuzz.sh 60
