#!/usr/bin/env bash
# Every test: install what is missing, build everything, run ctest. With --sanitize, the same in a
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
