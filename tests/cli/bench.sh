#!/usr/bin/env bash
# uvc bench: the sweep, an input file, the stability sweep and --paper write their tables (and their
# charts when matplotlib is there), say so when it is not, and refuse bad arguments.
. "$(dirname "$0")/lib/common.sh"
has_mpl=0
$PY -c "import matplotlib" 2>/dev/null && has_mpl=1

# --- the sweep on generated vectors ----------------------------------------------------------------
"$UVC" bench --quick --count 3000 --runs 1 --time-count 0 --depths 16 --out "$d/sweep" >"$d/out.txt" 2>"$d/err.txt" || fail "bench --quick: $(cat "$d/out.txt" "$d/err.txt")"
for f in bench.csv bench.json; do [ -s "$d/sweep/$f" ] || fail "bench: no $f"; done
grep -q "^oct16," "$d/sweep/bench.csv" || fail "bench.csv has no oct16 row"
grep -q "^sf16-nomap," "$d/sweep/bench.csv" || fail "bench.csv has no sf16-nomap row"
grep -q "memcpy" "$d/out.txt" || fail "bench summary names no memcpy: $(cat "$d/out.txt")"
grep -q "oct16 " "$d/out.txt" || fail "bench summary has no oct16 row"
grep -q "\[.*%" "$d/err.txt" || fail "no progress on stderr: $(cat "$d/err.txt")"
if [ $has_mpl = 1 ]; then
  for f in decode_speed_vs_error encode_speed_vs_error rate_vs_max_error; do
    [ -s "$d/sweep/$f.png" ] || fail "bench: no $f.png ($(cat "$d/err.txt"))"
    head -c 8 "$d/sweep/$f.png" | grep -q PNG || fail "$f.png is not a PNG"
  done
fi

# --- an input file, uvc only, no charts --------------------------------------------------------------
$PY - "$d/in.f32" <<'PY'
import math, struct, sys
out = bytearray()
for i in range(2000):
    z = -1 + 2 * (i + 0.5) / 2000; phi = i * 2.399963229728653; r = math.sqrt(1 - z * z)
    out += struct.pack('<3f', r * math.cos(phi), r * math.sin(phi), z)
out += struct.pack('<3f', float('nan'), 0, 0)  # an invalid vector: dropped, and said so
open(sys.argv[1], 'wb').write(out)
PY
"$UVC" bench "$d/in.f32" --no-peers --depths 8,12 --quantizers oct --runs 1 --no-charts --no-progress --out "$d/file" >"$d/out.txt" 2>&1 || fail "bench file: $(cat "$d/out.txt")"
grep -q "2000 input vectors" "$d/out.txt" || fail "bench file: count: $(cat "$d/out.txt")"
grep -q "1 invalid dropped" "$d/out.txt" || fail "bench file: invalid vector not reported"
[ "$(grep -c '^oct' "$d/file/bench.csv")" = 4 ] || fail "bench file: expected oct8, oct8-nomap, oct12, oct12-nomap: $(cut -d, -f1 "$d/file/bench.csv")"
ls "$d/file"/*.png >/dev/null 2>&1 && fail "bench --no-charts wrote charts"

# --- no matplotlib: the tables, and a message --------------------------------------------------------
"$UVC" bench --count 500 --runs 1 --depths 8 --no-peers --quantizers oct --no-progress --python /nonexistent/python3 --out "$d/nompl" >"$d/out.txt" 2>"$d/err.txt" || fail "bench without python: exit $?"
[ -s "$d/nompl/bench.csv" ] || fail "bench without python: no table"
grep -q "no charts" "$d/err.txt" || fail "bench without python: no message: $(cat "$d/err.txt")"

# --- the stability sweep -----------------------------------------------------------------------------
"$UVC" bench --stability --quick --stability-count 300 --depths 16 --out "$d/stab" >"$d/out.txt" 2>"$d/err.txt" || fail "bench --stability: $(cat "$d/out.txt" "$d/err.txt")"
for f in stability.csv stability.json; do [ -s "$d/stab/$f" ] || fail "stability: no $f"; done
grep -q "declared bound" "$d/out.txt" || fail "stability summary: no bound line"
grep -q "closed form" "$d/out.txt" || fail "stability summary: no closed-form table"
grep -q ",bound-violated$" "$d/stab/stability.csv" && fail "stability: a declared bound was violated: $(grep bound-violated "$d/stab/stability.csv" | head -3)"
if [ $has_mpl = 1 ]; then
  for f in stability_max_error stability_sf_closed_form stability_float_mapping stability_window_bits; do
    [ -s "$d/stab/$f.png" ] || fail "stability: no $f.png ($(cat "$d/err.txt"))"
  done
fi

# with an input file, the stability sweep measures it as one more set
"$UVC" bench "$d/in.f32" --stability --quick --stability-count 200 --depths 16 --no-peers --no-charts --no-progress --out "$d/stab2" >"$d/out.txt" 2>&1 || fail "bench file --stability: $(cat "$d/out.txt")"
grep -q ",input," "$d/stab2/stability.csv" || fail "bench file --stability: no input rows"

# --- --paper ------------------------------------------------------------------------------------------
"$UVC" bench --paper --count 2000 --runs 1 --out "$d/paper" >"$d/out.txt" 2>&1 || fail "bench --paper: $(cat "$d/out.txt")"
grep -q "Table 1" "$d/out.txt" || fail "bench --paper: no table"
[ -s "$d/paper/paper.csv" ] || fail "bench --paper: no paper.csv"

# --- --images --clouds: the generated inputs and the files given, in one run -------------------------
extra=""
if [ -n "${UVC_DATAGEN:-}" ]; then
  "$UVC_DATAGEN" normal-map --kind tangent --width 20 --height 12 -o "$d/map.png" >/dev/null 2>&1 || fail "datagen normal-map"
  "$UVC_DATAGEN" cloud -n 300 -o "$d/scan.ply" >/dev/null 2>&1 || fail "datagen cloud"
  extra="--file $d/map.png --file $d/scan.ply"
fi
# shellcheck disable=SC2086
"$UVC" bench --images --clouds --image-size 16 --count 300 --runs 1 --no-progress $extra --out "$d/layouts" >"$d/out.txt" 2>"$d/err.txt" || fail "bench --images --clouds: $(cat "$d/out.txt" "$d/err.txt")"
for f in images.csv images.md images.json clouds.csv clouds.md clouds.json; do [ -s "$d/layouts/$f" ] || fail "bench --images --clouds: no $f"; done
inputs=$(tail -n +2 "$d/layouts/images.csv" | cut -d, -f1 | sort -u | wc -l)
[ "$inputs" = "$([ -n "$extra" ] && echo 3 || echo 2)" ] || fail "bench --images: $inputs inputs: $(cut -d, -f1 "$d/layouts/images.csv")"
[ -n "$extra" ] && { grep -q "^scan.ply," "$d/layouts/clouds.csv" || fail "bench --clouds: no row of the file given"; }
grep -q "| uvc |" "$d/out.txt" || fail "bench --images: the markdown table is not printed"
if [ $has_mpl = 1 ]; then
  for f in images_rate_vs_max_error clouds_rate_vs_max_error; do [ -s "$d/layouts/$f.png" ] || fail "bench --images --clouds: no $f.png ($(cat "$d/err.txt"))"; done
fi
"$UVC" bench --images --bounds 0.5,x --no-progress --out "$d/badlayouts" >"$d/out.txt" 2>&1 && fail "bench --images --bounds 0.5,x: exit 0"
grep -q "bounds" "$d/out.txt" || fail "bench --bounds x: message: $(cat "$d/out.txt")"
[ -e "$d/badlayouts" ] && fail "bench --images with a bad bound wrote $d/badlayouts"

# --- bad arguments -------------------------------------------------------------------------------------
"$UVC" bench --depths 7 --no-progress --out "$d/bad" >"$d/out.txt" 2>&1
rc=$?
{ [ $rc -ne 0 ] && [ $rc -lt 128 ]; } || fail "bench --depths 7: exit $rc"
grep -q "depths" "$d/out.txt" || fail "bench --depths 7: message: $(cat "$d/out.txt")"
"$UVC" bench "$d/missing.f32" --no-progress --out "$d/bad" >"$d/out.txt" 2>&1
rc=$?
{ [ $rc -ne 0 ] && [ $rc -lt 128 ]; } || fail "bench on a missing file: exit $rc"
grep -q "missing.f32" "$d/out.txt" || fail "bench on a missing file: message does not name it: $(cat "$d/out.txt")"

[ $fails = 0 ] && echo "bench.sh: all passed"
exit $((fails > 0))
