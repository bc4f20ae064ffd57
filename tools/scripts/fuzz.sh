#!/usr/bin/env bash
# Fuzzing, one entry point (tests/fuzz/README.md):
#   bash tools/scripts/fuzz.sh SECONDS     build every fuzz target with clang (libFuzzer, ASan,
#                                          UBSan) and run each for SECONDS on its corpus, one at a
#                                          time; exit 1 on any finding
#   bash tools/scripts/fuzz.sh --corpus    rebuild the committed corpus: seeds from tests/golden
#                                          (tests/fuzz/seed.py) and what earlier runs found, minimized
# New inputs a run finds go to the build folder (build-fuzz/work/TARGET), not into the repository;
# a finding is saved as build-fuzz/findings/TARGET/crash-... (or timeout-, oom-, leak-).
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
mode=${1:?usage: fuzz.sh SECONDS | --corpus}
build=${UVC_FUZZ_BUILD:-$root/build-fuzz}
fuzz=$root/tests/fuzz

# clang, its libFuzzer and sanitizer runtimes, and its OpenMP (libuvc needs one; gcc's libgomp
# does not work with clang).
need=()
for p in clang-14 libfuzzer-14-dev libclang-rt-14-dev libomp-14-dev cmake ninja-build libxxhash-dev libglm-dev libgtest-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  echo "installing: ${need[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${need[@]}"
fi

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
flags="-g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
mkdir -p "$build"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  "${launcher[@]}" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DUVC_FUZZ=ON -DUVC_BUILD_TOOLS=OFF -DUVC_BUILD_DATAGEN=OFF -DUVC_BUILD_TESTS=ON >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
mapfile -t targets <"$build/tests/fuzz/targets.txt"
[ -n "${FUZZ_TARGETS:-}" ] && read -r -a targets <<<"$FUZZ_TARGETS"  # a subset, e.g. FUZZ_TARGETS="npy f32"
cmake --build "$build" --target "${targets[@]/#/fuzz_}"

export ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# A timeout or a memory limit is a finding too. The timeout is wall-clock time on a shared machine,
# under ASan: the slowest legitimate inputs (2^23 rings, 114 bytes) take about 4 s of CPU there.
limits=(-timeout=30 -rss_limit_mb=2560 -malloc_limit_mb=2048)

if [ "$mode" = "--corpus" ]; then
  rm -rf "$build/seeds"
  /usr/bin/python3 "$fuzz/seed.py" "$build/seeds"
  for t in "${targets[@]}"; do
    fresh=$build/corpus-new/$t
    rm -rf "$fresh" && mkdir -p "$fresh" "$fuzz/corpus/$t"
    "$build/tests/fuzz/fuzz_$t" -merge=1 "${limits[@]}" "$fresh" "$build/seeds/$t" "$fuzz/corpus/$t" $( [ -d "$build/work/$t" ] && echo "$build/work/$t") \
      >"$build/merge-$t.log" 2>&1 || { tail -n 30 "$build/merge-$t.log"; exit 1; }
    rm -rf "$fuzz/corpus/$t" && mv "$fresh" "$fuzz/corpus/$t"
    echo "$t: $(ls "$fuzz/corpus/$t" | wc -l) inputs, $(du -sb "$fuzz/corpus/$t" | cut -f1) bytes"
  done
  exit 0
fi

case $mode in *[!0-9]* | "") echo "usage: fuzz.sh SECONDS | --corpus" >&2; exit 2 ;; esac
status=0
for t in "${targets[@]}"; do
  work=$build/work/$t
  mkdir -p "$work" "$build/findings/$t"
  log=$build/fuzz-$t.log
  seeds=("$fuzz/corpus/$t")
  [ -d "$fuzz/findings/$t" ] && seeds+=("$fuzz/findings/$t")
  rc=0
  "$build/tests/fuzz/fuzz_$t" -max_total_time="$mode" -print_final_stats=1 "${limits[@]}" \
    -artifact_prefix="$build/findings/$t/" "$work" "${seeds[@]}" >"$log" 2>&1 || rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)
  last=$(grep -E '#[0-9]+.*cov: [0-9]+' "$log" | tail -n 1 || true)
  cov=$(echo "$last" | grep -o 'cov: [0-9]*' | grep -o '[0-9]*' || true)
  ft=$(echo "$last" | grep -o 'ft: [0-9]*' | grep -o '[0-9]*' || true)
  result=clean
  if [ $rc -ne 0 ]; then
    result="FINDING (exit $rc): $(ls -t "$build/findings/$t" | head -n 1), log $log"
    status=1
  fi
  printf '%-11s stat::number_of_executed_units: %-9s cov: %-5s ft: %-6s %s\n' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$result"
  [ $rc -eq 0 ] || grep -E 'ERROR|SUMMARY|fuzz check failed|#[0-9] 0x' "$log" | head -n 12 | sed 's/^/    /'
done
exit $status
