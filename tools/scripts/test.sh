#!/usr/bin/env bash
# Every test: install what is missing, build everything, run ctest, then (default mode only) the
# Python package's pytest suite (tools/scripts/test_python.sh).
#   --sanitize      the same in a separate build with AddressSanitizer and UndefinedBehaviorSanitizer
#   --library-only  libuvc and its tests only (no command line, converters or data-gen), without
#                   OpenMP: what a project embedding the library builds
#   --clang         libuvc and its tests built with clang-14 (installed when missing)
#   --werror        warnings are errors (with any of the above)
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
mode=full
werror=OFF
for a in "$@"; do
  case "$a" in
    --sanitize | --library-only | --clang) mode=${a#--} ;;
    --werror) werror=ON ;;
    *) echo "usage: test.sh [--sanitize | --library-only | --clang] [--werror]" >&2; exit 2 ;;
  esac
done
lean=(-DUVC_BUILD_TOOLS=OFF -DUVC_BUILD_DATAGEN=OFF -DUVC_BUILD_TESTS=ON)
case $mode in
  full)
    bash "$root/tools/scripts/deps.sh"
    build=${UVC_BUILD:-$root/build}
    opts=(-DCMAKE_BUILD_TYPE=Release -DUVC_BUILD_PYTHON=ON -DPython_EXECUTABLE=/usr/bin/python3) ;;
  sanitize)
    bash "$root/tools/scripts/deps.sh"
    build=${UVC_BUILD:-$root/build-sanitize}
    opts=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DUVC_SANITIZE=ON)
    export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ;;
  library-only)
    bash "$root/tools/scripts/deps.sh"
    build=${UVC_BUILD:-$root/build-library}
    opts=(-DCMAKE_BUILD_TYPE=Release "${lean[@]}" -DUVC_OPENMP=OFF) ;;
  clang)
    bash "$root/tools/scripts/deps.sh" clang-14 libomp-14-dev
    build=${UVC_BUILD:-$root/build-clang}
    opts=(-DCMAKE_BUILD_TYPE=Release "${lean[@]}" -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14) ;;
esac
cmake -S "$root" -B "$build" -G Ninja "${opts[@]}" -DUVC_WERROR=$werror >/dev/null
cmake --build "$build"
ctest --test-dir "$build" --output-on-failure -j2
# The Python package, built above into $build/python (not under the sanitizers, whose runtime the
# interpreter does not load, nor in the lean builds).
[ "$mode" != full ] || bash "$root/tools/scripts/test_python.sh" "$build"
