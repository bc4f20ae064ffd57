#!/usr/bin/env bash
# Installs the Debian bookworm packages uvc builds, tests and benchmarks with, where missing;
# extra package names on the command line are installed too (test.sh --clang: clang-14).
set -eu
pkgs=(
  build-essential cmake ninja-build pkg-config
  libglm-dev libcli11-dev libxxhash-dev nlohmann-json3-dev libgtest-dev
  libopenimageio-dev openimageio-tools libopencv-dev libopenexr-dev libopen3d-dev
  libmeshoptimizer-dev libdraco-dev libzfp-dev liblz4-dev libzstd-dev
  libjxl-dev libnvtt-dev  # the image peers of uvc bench: JPEG XL lossless, BC5 (optional at configure time)
  python3 python3-numpy python3-matplotlib
  python3-pytest python3-dev pybind11-dev  # the Python package uvcodec: built and tested with Debian's python3
  python3-venv  # .ci/run's pip install . of the package
  "$@"
)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# The tests run the reference decoder with Debian's /usr/bin/python3 and numpy. dpkg can say
# python3-numpy is installed while that interpreter cannot import it (a `pip uninstall numpy` run
# with it removes Debian's files and leaves dpkg's record): ask the interpreter, and reinstall.
reinstall=()
if ! /usr/bin/python3 -c 'import numpy' >/dev/null 2>&1; then
  reinstall=(python3 python3-numpy)
fi
[ ${#missing[@]} -eq 0 ] && [ ${#reinstall[@]} -eq 0 ] && exit 0
echo "installing: ${missing[*]} ${reinstall[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo=sudo
$sudo apt-get update -q
[ ${#missing[@]} -eq 0 ] || DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
[ ${#reinstall[@]} -eq 0 ] || DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends --reinstall "${reinstall[@]}"
/usr/bin/python3 -c 'import numpy' || { echo "deps.sh: /usr/bin/python3 still cannot import numpy" >&2; exit 1; }
