#!/usr/bin/env bash
# Installs the Debian packages dupin needs, if any are missing (one apt-get update, then install).
# Does nothing when everything is present. Run as root or with sudo available.
set -euo pipefail
packages=(
  cmake g++ make git pkg-config ccache
  libeigen3-dev libvtk9-dev libtet1.5-dev libopenvdb-dev libceres-dev libcgal-dev libsuitesparse-dev
  libtbb-dev libgtest-dev libbenchmark-dev nlohmann-json3-dev libcli11-dev
  xvfb xauth python3 python3-vtk9 python3-numpy python3-scipy
)
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then missing+=("$p"); fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "dupin: all Debian packages present"
  exit 0
fi
echo "dupin: installing missing Debian packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
