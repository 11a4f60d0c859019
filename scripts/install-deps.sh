#!/usr/bin/env bash
# Installs the Debian packages stallflutter builds and runs with (gnuplot draws every --plot; the
# Python module needs pybind11, Python's headers and numpy, its tests pytest); does nothing when
# they are present.
set -euo pipefail
packages=(g++ cmake make pkg-config libsundials-dev libeigen3-dev libfmt-dev libtomlplusplus-dev
          libcli11-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev libboost-dev gnuplot-nox
          libopenmpi-dev openmpi-bin
          pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "installing: ${missing[*]}" >&2
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
