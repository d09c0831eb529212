#!/usr/bin/env bash
# Installs the Debian packages dupin needs, if any are missing (one apt-get update, then install).
# Does nothing when everything is present. Run as root or with sudo available.
set -euo pipefail
packages=(
  cmake g++ make git pkg-config ccache
  libeigen3-dev libvtk9-dev libtet1.5-dev libopenvdb-dev libceres-dev libcgal-dev libsuitesparse-dev
  libtbb-dev libgtest-dev libbenchmark-dev nlohmann-json3-dev libcli11-dev libspectra-dev liblapack-dev
  libocct-data-exchange-dev libocct-modeling-algorithms-dev libocct-modeling-data-dev libocct-foundation-dev
  snakemake python3-gmsh python3-matplotlib
  xvfb xauth python3 python3-vtk9 python3-openvdb python3-numpy python3-scipy paraview
)
# ParaView's Python modules (paraview.simple, for pvbatch in the pvpython_render test): Debian's
# python3-paraview conflicts with python3-vtk9, which libvtk9-dev needs, so installing it would
# remove the VTK headers. It is unpacked instead into a private folder (CMake looks there).
paraview_python() {
  local dir=/opt/dupin/python3-paraview sudo=""
  if [ -f /usr/lib/python3/dist-packages/paraview/simple.py ] || [ -f $dir/usr/lib/python3/dist-packages/paraview/simple.py ]; then return 0; fi
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  echo "dupin: unpacking python3-paraview into $dir"
  local tmp; tmp=$(mktemp -d)
  # apt-get download needs the package lists: update them once if it fails without.
  (cd "$tmp" && { apt-get download python3-paraview >/dev/null 2>&1 || { $sudo apt-get update -qq && apt-get download python3-paraview >/dev/null; }; } &&
     $sudo mkdir -p $dir && $sudo dpkg-deb -x python3-paraview_*.deb $dir)
  rm -rf "$tmp"
}
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then missing+=("$p"); fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "dupin: all Debian packages present"
  paraview_python
  exit 0
fi
echo "dupin: installing missing Debian packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
paraview_python
