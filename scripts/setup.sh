#!/usr/bin/env bash
# Installs the Debian 12 packages celldry needs to build, test and plot.
# Run as root (or with sudo). Safe to run again.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends \
  build-essential cmake pkg-config \
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libfmt-dev \
  libqhull-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  clang libclang-rt-14-dev \
  python3 python3-matplotlib python3-numpy
