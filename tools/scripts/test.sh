#!/usr/bin/env bash
# Every test: install what is missing, build everything, run ctest, then the Python package's pytest
# suite (pip install . into a virtual environment). With --sanitize, ctest only, in a
# separate build with AddressSanitizer and UndefinedBehaviorSanitizer.
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
bash "$root/tools/scripts/deps.sh"
if [ "${1:-}" = "--sanitize" ]; then
  build=${UVC_BUILD:-$root/build-sanitize}
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DUVC_SANITIZE=ON >/dev/null
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
else
  build=${UVC_BUILD:-$root/build}
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$build"
ctest --test-dir "$build" --output-on-failure -j2
# The Python package (not under the sanitizers: the interpreter is not instrumented): pip install . into
# a virtual environment kept in the build folder, then its pytest suite against the CLI just built.
if [ "${1:-}" != "--sanitize" ]; then
  venv=$build/python-venv
  [ -x "$venv/bin/python" ] || /usr/bin/python3 -m venv "$venv"
  "$venv/bin/pip" install -q numpy pytest OpenEXR
  "$venv/bin/pip" install -q "$root" --config-settings=build-dir="$build/python-wheel"
  UVC_CLI=$build/tools/uvc/uvc "$venv/bin/python" -m pytest -q -rs "$root/tests/python"
fi
