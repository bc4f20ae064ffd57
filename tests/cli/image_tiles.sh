#!/usr/bin/env bash
# Fixed-rate tiles (--bits B --tile T, format 1.2, SPEC.md section 25) through the command line:
# encode a generated normal map, stat (codec, tile size, bits, --check against the source),
# decode back to the source's format, and the flags it refuses, each with a message and no output.
. "$(dirname "$0")/lib/common.sh"
[ -n "${UVC_DATAGEN:-}" ] || { echo "image_tiles: needs uvc-datagen (UVC_DATAGEN)"; exit 1; }
"$UVC_DATAGEN" normal-map --kind tangent --width 70 --height 45 -o "$d/map.png" >/dev/null || fail "datagen tangent"
"$UVC_DATAGEN" normal-map --kind render --width 80 --height 50 -o "$d/pass.exr" >/dev/null || fail "datagen render"
json() { $PY -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$@"; }

for src in map.png pass.exr; do
  ext=${src##*.}
  "$UVC" encode "$d/$src" -o "$d/t.uvc" --bits 16 --tile 32 >"$d/o.txt" 2>"$d/e.txt" || fail "$src: encode: $(cat "$d/e.txt")"
  grep -q "fixed-rate tiles 32x32, oct16" "$d/o.txt" || fail "$src: encode summary: $(cat "$d/o.txt")"
  "$UVC" stat "$d/t.uvc" --reference "$d/$src" --check --json >"$d/s.json" 2>"$d/e.txt" || fail "$src: stat --check: $(cat "$d/e.txt")"
  [ "$(json "$d/s.json" codec)" = fixed-rate-tiles ] || fail "$src: stat codec"
  [ "$(json "$d/s.json" tile_size)" = 32 ] || fail "$src: stat tile_size"
  [ "$(json "$d/s.json" bits)" = 16 ] || fail "$src: stat bits"
  [ "$(json "$d/s.json" format_version)" = 1.2 ] || fail "$src: format 1.2"
  "$UVC" decode "$d/t.uvc" -o "$d/back.$ext" 2>"$d/e.txt" || fail "$src: decode: $(cat "$d/e.txt")"
  "$UVC" stat "$d/t.uvc" --reference "$d/back.$ext" --json >"$d/b.json" || fail "$src: stat of the decoded image"
  $PY -c "import sys; sys.exit(float(sys.argv[1]) > 1e-9)" "$(json "$d/b.json" max_error_deg)" ||
    fail "$src: the decoded image is not what the file holds: $(json "$d/b.json" max_error_deg) degrees off"
done
"$UVC" encode "$d/map.png" -o "$d/a.uvc" --bits 12 --tile 8 --quantizer sf -j 1 --quiet || fail "sf, 1 thread"
"$UVC" encode "$d/map.png" -o "$d/b.uvc" --bits 12 --tile 8 --quantizer sf -j 2 --quiet || fail "sf, 2 threads"
cmp -s "$d/a.uvc" "$d/b.uvc" || fail "the bytes depend on the thread count"

expect_fail tile12    "tile size must be a power of two, 8..256"  "$UVC" encode "$d/map.png" -o "$d/out.uvc" --tile 12
expect_fail tile4     "tile size must be a power of two, 8..256"  "$UVC" encode "$d/map.png" -o "$d/out.uvc" --tile 4
expect_fail tile512   "tile size must be a power of two, 8..256"  "$UVC" encode "$d/map.png" -o "$d/out.uvc" --tile 512
expect_fail maxerror  "do not take --max-error"                   "$UVC" encode "$d/map.png" -o "$d/out.uvc" --tile 16 --max-error 0.1
expect_fail lossless  "do not take --lossless"                    "$UVC" encode "$d/map.png" -o "$d/out.uvc" --tile 16 --lossless
expect_fail asset     "do not take --as-set"                      "$UVC" encode "$d/map.png" -o "$d/out.uvc" --tile 16 --as-set
expect_fail window    "do not take --window-bits"                 "$UVC" encode "$d/map.png" -o "$d/out.uvc" --tile 16 --window-bits 4
expect_fail notimage  "is for normal-map inputs"                  "$UVC" encode "$d/a.uvc" -o "$d/out.uvc" --tile 16
expect_fail predbits  "--bits is an option of the fixed-rate"    "$UVC" encode "$d/map.png" -o "$d/out.uvc" --max-error 0.5 --bits 12
finish image_tiles
