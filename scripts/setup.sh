#!/usr/bin/env bash
# Installs the Debian 12 packages celldry needs to build, test and plot, its Python module's
# (pybind11, pytest) and the readers its result files are tested in (VTK, ParaView's pvbatch with
# a virtual X server, LAMMPS, ASE).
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
  python3 python3-matplotlib python3-numpy \
  python3-dev pybind11-dev python3-pybind11 python3-pytest \
  python3-vtk9 python3-ase lammps paraview python3-paraview xvfb xauth
