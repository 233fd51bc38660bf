#!/usr/bin/env bash
# Installs the Debian 12 packages droplet needs, only those missing; silent when all are there.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  python3  # scripts/mutate.py (mutation testing, docs/testing.md)
  clang-format  # scripts/check-format.sh (CI checks the layout against .clang-format)
  libeigen3-dev libfcl-dev libbullet-dev libassimp-dev
  libyaml-cpp-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev  # JSON: `droplet bench --json` and its test
  libpng-dev
  zlib1g-dev  # binary frames: VTK XML's zlib-compressed appended data
  python3-vtk9 python3-numpy  # tests/test_vtk_frames.py: VTK itself reads the frames and exports
  pybind11-dev python3-dev python3-pytest  # the Python module (python/) and its pytest (tests/python)
  slurm-wlm munge  # scripts/test-slurm.sh: a droplet sweep through a one-node Slurm
  povray  # optional for the build: `droplet render --povray` renders with it (15 small packages)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "installing: ${missing[*]}"
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
