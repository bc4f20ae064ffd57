#!/usr/bin/env bash
# Generates the container v1 golden files, once:
#   tests/golden/v1/NAME.uvc           made by the uvc CLI (or derived from one, see README.md)
#   tests/golden/v1/NAME.source.f32    the vectors it was encoded from (raw little-endian float32 xyz)
#   tests/golden/v1/NAME.decoded.f32   what libuvc decodes it to, in file order
#   tests/golden/reject/*.uvc          files every reader must refuse, with MANIFEST.tsv (expected codes)
#
# Usage: tests/golden/make_golden.sh [--rewrite] [--uvc PATH/TO/uvc] [--python PATH/TO/python3]
#   The goldens are a compatibility promise: once written they must not change. The script refuses
#   to touch existing ones unless --rewrite is given (only for a deliberate, reviewed regeneration,
#   e.g. a new format version in a new folder).
#   --uvc defaults to $UVC, else build*/tools/uvc/uvc; --python defaults to /usr/bin/python3 (needs numpy).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
v1="$here/v1"
rej="$here/reject"
rewrite=0
uvc="${UVC:-}"
py=/usr/bin/python3

while [ $# -gt 0 ]; do
  case "$1" in
    --rewrite) rewrite=1 ;;
    --uvc) uvc="$2"; shift ;;
    --python) py="$2"; shift ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "make_golden.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done

if [ -z "$uvc" ]; then
  for c in "$root"/build*/tools/uvc/uvc; do
    if [ -x "$c" ]; then uvc="$c"; break; fi
  done
fi
[ -n "$uvc" ] && [ -x "$uvc" ] || { echo "make_golden.sh: no uvc CLI found (build it, or pass --uvc)" >&2; exit 2; }
uvc="$(cd "$(dirname "$uvc")" && pwd)/$(basename "$uvc")"
"$py" -c 'import numpy' 2>/dev/null || { echo "make_golden.sh: $py cannot import numpy (pass --python)" >&2; exit 2; }

existing=$( (find "$v1" "$rej" -maxdepth 1 \( -name '*.uvc' -o -name '*.f32' -o -name 'MANIFEST.tsv' \) 2>/dev/null || true) | wc -l)
if [ "$existing" -gt 0 ]; then
  if [ "$rewrite" -eq 0 ]; then
    echo "make_golden.sh: $existing golden files exist already; refusing to overwrite them (use --rewrite deliberately)" >&2
    exit 1
  fi
  find "$v1" "$rej" -maxdepth 1 \( -name '*.uvc' -o -name '*.f32' -o -name 'MANIFEST.tsv' \) -delete
fi
mkdir -p "$v1" "$rej"

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$py" "$here/golden_tool.py" sources "$tmp"

# name  source  encode options
encode() {
  local name="$1" src="$2"
  shift 2
  "$uvc" encode "$tmp/$src.f32" -o "$v1/$name.uvc" --threads 1 --quiet "$@"
  cp "$tmp/$src.f32" "$v1/$name.source.f32"
}
encode oct8_w3             uniform300   --quantizer oct --bits 8  --window-bits 3
encode oct11_w13           uniform300   --quantizer oct --bits 11 --window-bits 13
encode oct16_w0            uniform300   --quantizer oct --bits 16 --window-bits 0
encode oct16_w3_nomap      clustered400 --quantizer oct --bits 16 --window-bits 3 --no-mapping
encode oct22_w3_margin0p1  clustered400 --quantizer oct --bits 22 --window-bits 3 --margin 0.1
encode oct32_w13           uniform300   --quantizer oct --bits 32 --window-bits 13
encode sf8_w0_nomap        uniform300   --quantizer sf  --bits 8  --window-bits 0 --no-mapping
encode sf16_w3             clustered400 --quantizer sf  --bits 16 --window-bits 3
encode sf20_w13_precise    uniform300   --quantizer sf  --bits 20 --window-bits 13 --precise
encode sf32_w3             clustered400 --quantizer sf  --bits 32 --window-bits 3
encode sf32_w0_nomap       uniform300   --quantizer sf  --bits 32 --window-bits 0 --no-mapping
encode oct16_w3_invalid    invalid256   --quantizer oct --bits 16 --window-bits 3 --keep-invalid
encode sf12_w13_invalid    invalid256   --quantizer sf  --bits 12 --window-bits 13 --keep-invalid
encode allinvalid5         allinvalid5  --quantizer oct --bits 16 --window-bits 3 --keep-invalid
encode empty0              empty0       --quantizer sf  --bits 24 --window-bits 0
encode example5            example5     --quantizer oct --bits 8  --window-bits 3
# codec 1, the order-free error-bounded set codec (--max-error)
encode set_u1000_10deg       uniform1000  --max-error 10
encode set_u1000_1deg        uniform1000  --max-error 1
encode set_u1000_0p1deg      uniform1000  --max-error 0.1
encode set_u1000_0p01deg     uniform1000  --max-error 0.01
encode set_u300_0p0001deg    uniform300   --max-error 0.0001
encode set_c400_1deg         clustered400 --max-error 1
encode set_c400_0p01deg      clustered400 --max-error 0.01
encode set_dups2000_3deg     dups2000     --max-error 3
encode set_invalid256_0p1deg invalid256   --max-error 0.1 --keep-invalid
encode set_empty0_1deg       empty0       --max-error 1
encode set_example5_1deg     example5     --max-error 1

# Derived by byte surgery from the files above (format/SPEC.md rules a 1.0 reader must follow).
"$py" "$here/golden_tool.py" derive "$v1"
cp "$v1/oct8_w3.source.f32" "$v1/oct8_w3_minor1_ancillary.source.f32"
cp "$v1/sf32_w3.source.f32" "$v1/sf32_w3_blocks1k.source.f32"
cp "$v1/oct8_w3.source.f32" "$v1/oct8_w3_blocked_ancillary.source.f32"
cp "$v1/set_u1000_1deg.source.f32" "$v1/set_blocks_mixed.source.f32"
cp "$v1/set_example5_1deg.source.f32" "$v1/set_example5_rans_k56.source.f32"
cp "$v1/set_example5_1deg.source.f32" "$v1/set_example5_golomb_m2pow62.source.f32"

for f in "$v1"/*.uvc; do
  "$uvc" decode "$f" -o "${f%.uvc}.decoded.f32"
done

"$py" "$here/golden_tool.py" reject "$v1" "$rej"
for f in "$rej"/*.uvc; do  # decode, not stat: some defects of codec 1 are found only by decoding
  if "$uvc" decode "$f" -o "$tmp/rejected.f32" >/dev/null 2>&1; then echo "make_golden.sh: $f was accepted, it must be rejected" >&2; exit 1; fi
done

echo "wrote $(ls "$v1"/*.uvc | wc -l) goldens in $v1 and $(ls "$rej"/*.uvc | wc -l) rejected files in $rej"
