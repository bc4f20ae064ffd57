# Shared by the shell tests of the command line (sourced, not run): a scratch folder removed on
# exit, and a failure counter that finish() turns into the exit status.
set -u
UVC=${UVC:?set UVC to the uvc binary}
PY=/usr/bin/python3
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
finish() {  # name: print a verdict, exit non-zero on any failure
  if [ $fails -ne 0 ]; then echo "$1: $fails failures"; exit 1; fi
  echo "$1: all checks passed"
}
expect_fail() {  # name pattern command...: exit 1..127, stderr names the pattern, no $d/out*
  local name=$1 pattern=$2; shift 2
  rm -f "$d"/out*
  "$@" >"$d/o.txt" 2>"$d/e.txt"; local rc=$?
  if [ $rc -eq 0 ] || [ $rc -ge 128 ]; then fail "$name: exit $rc"; fi
  grep -qi -- "$pattern" "$d/e.txt" || fail "$name: stderr lacks '$pattern': $(cat "$d/e.txt")"
  ls "$d" | grep -q '^out' && fail "$name: left an output file"
  ls "$d" | grep -q 'tmp-' && fail "$name: left a temporary file"
  return 0
}
