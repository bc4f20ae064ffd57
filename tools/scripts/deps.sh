#!/usr/bin/env bash
# Installs the Debian bookworm packages uvc builds, tests and benchmarks with, where missing.
set -eu
pkgs=(
  build-essential cmake ninja-build pkg-config
  libglm-dev libcli11-dev libxxhash-dev nlohmann-json3-dev libgtest-dev
  libopenimageio-dev openimageio-tools libopencv-dev libopenexr-dev libopen3d-dev
  libmeshoptimizer-dev libdraco-dev libzfp-dev liblz4-dev libzstd-dev
  python3 python3-numpy python3-matplotlib
  python3-venv python3-dev  # the Python package: pip install . builds its extension in a virtual environment
)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "installing: ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo=sudo
$sudo apt-get update -q
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
