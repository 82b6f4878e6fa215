#!/usr/bin/env bash
# Installs what celldry needs (Debian 12), builds it and runs the main job: the replication of
# Rathnayaka et al. (Soft Matter 2018) at the paper's resolution, into ./results/paper.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)"
bash scripts/python-path.sh build  # python3 -c "import celldry" works from anywhere
./build/celldry paper --out results/paper "$@"
