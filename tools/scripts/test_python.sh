#!/usr/bin/env bash
# The Python package's pytest suite against the module of a CMake build made with
# -DUVC_BUILD_PYTHON=ON (test.sh's default build), with Debian's /usr/bin/python3, numpy and pytest:
# no package index needed. Usage: test_python.sh <build folder>. (.ci/run also tests pip install .)
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:?usage: test_python.sh <build folder>}
if [ ! -d "$build/python/uvcodec" ]; then
  echo "test_python.sh: no $build/python/uvcodec: configure with -DUVC_BUILD_PYTHON=ON" >&2
  exit 1
fi
PYTHONPATH=$build/python UVC_CLI=$build/tools/uvc/uvc /usr/bin/python3 -m pytest -q -rs -p no:cacheprovider "$root/tests/python"
