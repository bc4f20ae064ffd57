#!/usr/bin/env bash
# uvc-datagen's command line: what each subcommand writes, determinism across runs and formats,
# and bad input (non-zero exit, a message on stderr, no file left behind).
# Run by ctest with UVC_DATAGEN=<the tool> (and UVC=<the uvc tool>, used for a round trip).
set -u

if [[ -z "${UVC_DATAGEN:-}" ]]; then
  echo "SKIP: UVC_DATAGEN is not set (configure with UVC_BUILD_DATAGEN=ON)"
  exit 0
fi
G="$UVC_DATAGEN"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
fails=0

fail() {
  echo "FAIL: $*" >&2
  fails=$((fails + 1))
}

# run NAME ARGS...: runs the tool, keeps stdout in $T/out and stderr in $T/err, sets $rc.
run() {
  "$G" "$@" >"$T/out" 2>"$T/err"
  rc=$?
}

# ok ARGS...: must succeed and print one line saying what it wrote.
ok() {
  run "$@"
  if [[ $rc -ne 0 ]]; then
    fail "exit $rc from: $* ($(cat "$T/err"))"
  elif [[ "$(wc -l <"$T/out")" -ne 1 ]] || ! grep -q '^wrote [0-9]* vectors to ' "$T/out"; then
    fail "no 'wrote N vectors' line from: $* (got: $(cat "$T/out"))"
  fi
}

# bad PATTERN ARGS...: must fail with a message on stderr matching PATTERN, print nothing on stdout.
bad() {
  local pattern="$1"
  shift
  run "$@"
  if [[ $rc -eq 0 ]]; then
    fail "exit 0 from bad input: $*"
  elif ! grep -qiE -- "$pattern" "$T/err"; then
    fail "stderr of '$*' does not match '$pattern': $(cat "$T/err")"
  elif [[ -s "$T/out" ]]; then
    fail "stdout not empty for bad input '$*': $(cat "$T/out")"
  fi
}

size_is() {
  local n
  n=$(wc -c <"$1")
  [[ "$n" -eq "$2" ]] || fail "$1 is $n bytes, expected $2"
}

# --- help documents the contract ---
run --help
[[ $rc -eq 0 ]] || fail "--help exit $rc"
for word in seed xoshiro256 SplitMix64 byte-identical uniform rays adversarial; do
  grep -q -- "$word" "$T/out" || fail "--help does not mention $word"
done
for sub in uniform rays adversarial; do
  run "$sub" --help
  [[ $rc -eq 0 ]] && grep -q -- "--seed" "$T/out" && grep -q -- "--output" "$T/out" || fail "$sub --help"
done
run adversarial --help
for kind in identical antipodal poles seams window-borders tiny-cap near-unit great-circle invalid; do
  grep -q -- "$kind" "$T/out" || fail "adversarial --help does not list $kind"
done

# --- uniform: sizes, the printed line, determinism, formats ---
ok uniform --count 1000 -o "$T/a.f32"
size_is "$T/a.f32" 12000
grep -q "wrote 1000 vectors to $T/a.f32" "$T/out" || fail "uniform line: $(cat "$T/out")"
grep -q "seed 1" "$T/out" || fail "uniform line does not name the seed: $(cat "$T/out")"
ok uniform --count 1000 --seed 1 -o "$T/b.f32"
cmp -s "$T/a.f32" "$T/b.f32" || fail "the default seed is not 1, or runs differ"
ok uniform --count 1000 --seed 2 -o "$T/c.f32"
cmp -s "$T/a.f32" "$T/c.f32" && fail "seeds 1 and 2 give the same bytes"
ok uniform --count 1000 -o "$T/a.npy"
head -c 6 "$T/a.npy" | od -An -c | grep -q 'N   U   M   P   Y' || fail ".npy magic missing"
grep -a -q "'descr': '<f4'" "$T/a.npy" && grep -a -q "'shape': (1000, 3)" "$T/a.npy" || fail ".npy header"
tail -c 12000 "$T/a.npy" | cmp -s - "$T/a.f32" || fail ".npy data differs from the .f32 file"
ok uniform --count 10 -o "$T/a.bin"
head -c 120 "$T/a.f32" | cmp -s - "$T/a.bin" || fail "10 vectors are not a prefix of 1000"
ok uniform --count 0 -o "$T/empty.f32"
size_is "$T/empty.f32" 0
ok uniform --count 5 --seed 18446744073709551615 -o "$T/max.f32"
# Golden bytes: the first vector of seed 1 (also fixed, as hex floats, in tests/test_datagen.cpp).
[[ "$(head -c 12 "$T/a.f32" | od -An -tx1 | tr -d ' \n')" == "050b68bfc1afefbdbecacf3e" ]] ||
  fail "first vector of seed 1 changed: $(head -c 12 "$T/a.f32" | od -An -tx1)"

# --- rays ---
ok rays --kind camera --width 8 --height 4 -o "$T/cam.f32"
size_is "$T/cam.f32" $((8 * 4 * 12))
grep -q "8x4" "$T/out" || fail "camera line does not give the size: $(cat "$T/out")"
ok rays --kind camera --width 8 --height 4 --seed 99 -o "$T/cam2.f32"
cmp -s "$T/cam.f32" "$T/cam2.f32" || fail "camera rays without jitter depend on the seed"
ok rays --kind camera --width 8 --height 4 --fov 90 --jitter -o "$T/camj.f32"
ok rays --kind camera --width 8 --height 4 --fov 90 --jitter -o "$T/camj2.f32"
cmp -s "$T/camj.f32" "$T/camj2.f32" || fail "jittered camera rays are not reproducible"
cmp -s "$T/cam.f32" "$T/camj.f32" && fail "--jitter/--fov change nothing"
ok rays --kind bounce --count 100 -o "$T/bounce.npy"
ok rays --kind bounce --count 100 -o "$T/bounce.f32"
size_is "$T/bounce.f32" 1200
tail -c 1200 "$T/bounce.npy" | cmp -s - "$T/bounce.f32" || fail "bounce .npy and .f32 differ"

# --- adversarial: every kind, default and explicit counts ---
for kind in identical antipodal poles seams window-borders tiny-cap near-unit great-circle invalid; do
  ok adversarial --kind "$kind" --count 50 -o "$T/adv-$kind.f32"
  size_is "$T/adv-$kind.f32" 600
  ok adversarial --kind "$kind" --count 50 -o "$T/adv2-$kind.f32"
  cmp -s "$T/adv-$kind.f32" "$T/adv2-$kind.f32" || fail "adversarial $kind is not reproducible"
done
ok adversarial --kind poles -o "$T/poles-default.f32"
size_is "$T/poles-default.f32" 120000

# --- bad input: non-zero exit, a message, no output file ---
bad "output.*required" uniform --count 10
bad "count.*required" uniform -o "$T/x.f32"
bad "negative" uniform --count -5 -o "$T/x.f32"
bad "whole decimal" uniform --count 12abc -o "$T/x.f32"
bad "whole decimal" uniform --count 1e6 -o "$T/x.f32"
bad "more than" uniform --count 99999999999 -o "$T/x.f32"
bad "negative" uniform --count 3 --seed -1 -o "$T/x.f32"
bad "more than" uniform --count 3 --seed 18446744073709551616 -o "$T/x.f32"
bad "unknown adversarial kind 'no-such-kind'" adversarial --kind no-such-kind -o "$T/x.f32"
bad "kind.*required" adversarial -o "$T/x.f32"
bad "negative" adversarial --kind poles --count -1 -o "$T/x.f32"
bad "unknown rays kind 'laser'" rays --kind laser -o "$T/x.f32"
bad "needs --width and --height" rays --kind camera --width 4 -o "$T/x.f32"
bad "not --count" rays --kind camera --width 4 --height 4 --count 3 -o "$T/x.f32"
bad "needs --count" rays --kind bounce -o "$T/x.f32"
bad "takes --count only" rays --kind bounce --count 3 --jitter -o "$T/x.f32"
bad "at least 1" rays --kind camera --width 0 --height 4 -o "$T/x.f32"
bad "less than 180" rays --kind camera --width 4 --height 4 --fov 180 -o "$T/x.f32"
bad "more than 0" rays --kind camera --width 4 --height 4 --fov -10 -o "$T/x.f32"
bad "less than 180" rays --kind camera --width 4 --height 4 --fov abc -o "$T/x.f32"
bad "limit" rays --kind camera --width 1000000 --height 1000000 -o "$T/x.f32"
bad "extension" uniform --count 3 -o "$T/x.txt"
bad "cannot create" uniform --count 3 -o "$T/no/such/dir/x.f32"
bad "unknown subcommand 'normals'" normals --count 3 -o "$T/x.f32"
bad "subcommand is required"
bad "not expected" uniform --count 3 -o "$T/x.f32" stray
[[ -e "$T/x.f32" || -e "$T/x.txt" ]] && fail "a failed run left an output file"
ls "$T" | grep -q '\.tmp-' && fail "a temporary file was left behind"

# --- round trip through the codec, when the uvc tool is there ---
if [[ -n "${UVC:-}" && -x "${UVC:-}" ]]; then
  ok uniform --count 20000 -o "$T/u.f32"
  for kind in identical antipodal poles seams window-borders tiny-cap near-unit great-circle; do
    ok adversarial --kind "$kind" --count 3000 -o "$T/rt-$kind.f32"
  done
  for f in "$T/u.f32" "$T/cam.f32" "$T/bounce.f32" "$T"/rt-*.f32; do
    if ! "$UVC" encode "$f" -o "$T/rt.uvc" --quiet 2>"$T/err"; then
      fail "uvc encode $(basename "$f"): $(cat "$T/err")"
    elif ! "$UVC" stat "$T/rt.uvc" --reference "$f" --check >/dev/null 2>"$T/err"; then
      fail "uvc stat --check $(basename "$f"): $(cat "$T/err")"
    fi
  done
  # The invalid kind is refused as it is, and kept as "no vector" when asked.
  ok adversarial --kind invalid --count 400 -o "$T/inv.f32"
  "$UVC" encode "$T/inv.f32" -o "$T/inv.uvc" --quiet 2>/dev/null && fail "uvc encode accepted NaN/Inf/zero vectors"
  "$UVC" encode "$T/inv.f32" -o "$T/inv.uvc" --quiet --keep-invalid 2>"$T/err" || fail "uvc encode --keep-invalid: $(cat "$T/err")"
fi

if [[ $fails -ne 0 ]]; then
  echo "$fails check(s) failed" >&2
  exit 1
fi
echo "datagen CLI: all checks passed"
