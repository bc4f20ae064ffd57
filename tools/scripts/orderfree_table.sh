#!/usr/bin/env bash
# The order-free codec's size against the error bound (issue: error-bounded coding of sets), as a
# Markdown table: uniform sets of 10^3..10^7 vectors and data-gen's ray waves at 1, 0.1, 0.01 and
# 0.001 degrees, every file checked (uvc stat --check); then the paper's bounds at 10^7 vectors
# beside the smallest fixed-rate file that meets them. Usage: orderfree_table.sh [build folder]
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
uvc=$build/tools/uvc/uvc
gen=$build/data-gen/uvc-datagen
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
json() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$@"; }

measure() {  # file bound -> "bpv max"
  "$uvc" encode "$1" -o "$d/f.uvc" --max-error "$2" --permutation "$d/f.perm" --quiet
  "$uvc" stat "$d/f.uvc" --reference "$1" --permutation "$d/f.perm" --check --json >"$d/s.json"
  printf '%.3f (max %.3g)' "$(json "$d/s.json" bits_per_vector)" "$(json "$d/s.json" max_error_deg)"
}

echo "| set | vectors | 1 deg | 0.1 deg | 0.01 deg | 0.001 deg |"
echo "|---|---|---|---|---|---|"
for n in 1000 10000 100000 1000000 10000000; do
  "$gen" uniform --count $n --seed 1 -o "$d/in.f32" >/dev/null
  row="| uniform | $n"
  for b in 1 0.1 0.01 0.001; do row+=" | $(measure "$d/in.f32" $b)"; done
  echo "$row |"
done
"$gen" rays --kind camera --width 1920 --height 1080 --jitter --seed 1 -o "$d/in.f32" >/dev/null
row="| camera rays 1920x1080 | 2073600"
for b in 1 0.1 0.01 0.001; do row+=" | $(measure "$d/in.f32" $b)"; done
echo "$row |"
"$gen" rays --kind bounce --count 1000000 --seed 1 -o "$d/in.f32" >/dev/null
row="| bounce rays | 1000000"
for b in 1 0.1 0.01 0.001; do row+=" | $(measure "$d/in.f32" $b)"; done
echo "$row |"

echo
echo "| bound (10^7 uniform) | order-free bits/vector | smallest fixed-rate file within it (13 window bits) | the paper's row at that max error |"
echo "|---|---|---|---|"
"$gen" uniform --count 10000000 --seed 1 -o "$d/in.f32" >/dev/null
for row in "0.1066 oct16 16.03" "0.0696 sf16 16.03" "0.0112 oct22 22.03" "0.0074 sf22 22.03"; do
  set -- $row
  best=""
  for q in sf oct; do
    for bits in $(seq 8 32); do
      "$uvc" encode "$d/in.f32" -o "$d/x.uvc" --quantizer $q --bits $bits --window-bits 13 --quiet
      "$uvc" stat "$d/x.uvc" --json >"$d/x.json"
      if /usr/bin/python3 -c "import sys; sys.exit(0 if $(json "$d/x.json" declared_max_error_deg) <= $1 else 1)"; then
        best+="$q$bits $(printf '%.3f' "$(json "$d/x.json" bits_per_vector)"); "
        break
      fi
    done
  done
  echo "| $1 deg | $(measure "$d/in.f32" $1) | ${best%; } | $2: $3 bits/vector |"
done
