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
  libqhull-dev libceres-dev libeigen3-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  clang libclang-rt-14-dev \
  python3 python3-matplotlib python3-numpy \
  python3-dev pybind11-dev python3-pybind11 python3-pytest \
  python3-ase lammps paraview python3-paraview xvfb xauth \
  libvtk9.1 libvtk9.1-qt python3-mpi4py libtbb12
# VTK's own Python modules (python3-vtk9, VTK 9.1) conflict with ParaView's (python3-paraview, its
# VTK 9.2) over the same files, and the tests read celldry's files with both: python3-vtk9's
# files are unpacked beside, into /usr/local/lib/celldry/python3-vtk9 (its libraries, libvtk9.1,
# installed above), for the tests to put on PYTHONPATH.
vtk9=/usr/local/lib/celldry/python3-vtk9
if [ ! -f "$vtk9/usr/lib/python3/dist-packages/vtk.py" ]; then
  download="$(mktemp -d)"
  chmod a+rwx "$download"  # apt-get download fetches as the user _apt
  (cd "$download" && apt-get download -q python3-vtk9)
  $SUDO mkdir -p "$vtk9.new"
  $SUDO dpkg -x "$download"/python3-vtk9_*.deb "$vtk9.new"
  $SUDO rm -rf "$vtk9" && $SUDO mv "$vtk9.new" "$vtk9"
  rm -rf "$download"
fi
