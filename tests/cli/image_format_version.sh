#!/usr/bin/env bash
# --format-version: an 8-bit map written for readers of format 1.1, 1.3 and 1.4 (token stripes,
# SPEC.md section 23.4): each file says at most the version asked for, 1.3 and 1.4 decode to the
# same pixels (the same decisions, coded two ways), every file within the bound; and what it refuses.
. "$(dirname "$0")/lib/common.sh"
[ -n "${UVC_DATAGEN:-}" ] || { echo "image_format_version: needs uvc-datagen (UVC_DATAGEN)"; exit 1; }
"$UVC_DATAGEN" normal-map --kind tangent --width 512 --height 512 -o "$d/map.png" >/dev/null || fail "datagen tangent"
json() { $PY -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$@"; }

for v in 1.1 1.3 1.4 newest; do
  opt=(--format-version "$v"); [ "$v" = newest ] && opt=()
  "$UVC" encode "$d/map.png" -o "$d/m$v.uvc" --max-error 0.5 "${opt[@]}" --quiet 2>"$d/e.txt" || fail "$v: encode: $(cat "$d/e.txt")"
  "$UVC" stat "$d/m$v.uvc" --reference "$d/map.png" --check --json >"$d/s.json" 2>"$d/e.txt" || fail "$v: stat --check: $(cat "$d/e.txt")"
  got=$(json "$d/s.json" format_version)
  want=$v; [ "$v" = newest ] && want=1.4
  $PY -c "import sys; a, b = (tuple(map(int, x.split('.'))) for x in sys.argv[1:]); sys.exit(a > b)" "$got" "$want" || fail "$v: the file says format $got"
  "$UVC" decode "$d/m$v.uvc" -o "$d/back$v.png" 2>"$d/e.txt" || fail "$v: decode: $(cat "$d/e.txt")"
done
# A 512 x 512 map's stripes are large enough for token stripes: the newest file is a 1.4 file.
"$UVC" stat "$d/mnewest.uvc" --json >"$d/s.json" || fail "stat newest"
[ "$(json "$d/s.json" format_version)" = 1.4 ] || fail "the newest file is not 1.4: $(json "$d/s.json" format_version)"
cmp -s "$d/back1.3.png" "$d/back1.4.png" || fail "1.3 and 1.4 files decode to different pixels"
cmp -s "$d/m1.4.uvc" "$d/mnewest.uvc" || fail "--format-version 1.4 is not the default"

expect_fail v15    "not in"                 "$UVC" encode "$d/map.png" -o "$d/out.uvc" --max-error 0.5 --format-version 1.5
expect_fail tiles  "need format 1.2"        "$UVC" encode "$d/map.png" -o "$d/out.uvc" --tile 16 --format-version 1.1
expect_fail set    "is for an image input"  "$UVC" encode "$d/map.png" -o "$d/out.uvc" --as-set --max-error 0.5 --format-version 1.3
finish image_format_version
