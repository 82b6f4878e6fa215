#!/usr/bin/env bash
# Installs what celldry needs (Debian 12), builds it and runs the whole test suite
# (unit tests, the membrane validation and the coarse whole-cell runs).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
ctest --test-dir build -j"$(nproc)" --output-on-failure --timeout 1500
