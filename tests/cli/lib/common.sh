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
