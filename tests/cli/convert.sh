#!/usr/bin/env bash
# The converters through the uvc command line: normal maps (PNG in; PNG and EXR out) and point
# clouds (PLY ascii and binary) round trips with --permutation and --like, the error image, and bad
# input that must fail with a message naming the file, an exit status 1..127 and no output left.
# Inputs are written here with Python's standard library only (zlib PNG, PLY).
. "$(dirname "$0")/lib/common.sh"

$PY - "$d" <<'PY'
import math, struct, sys, zlib
d = sys.argv[1]

def png(path, w, h, channels, depth, pixels):  # pixels: rows of w * channels integers
    ct = {1: 0, 2: 4, 3: 2, 4: 6}[channels]
    raw = b''
    for row in pixels:
        raw += b'\0' + (bytes(row) if depth == 8 else b''.join(struct.pack('>H', v) for v in row))
    def chunk(t, data):
        return struct.pack('>I', len(data)) + t + data + struct.pack('>I', zlib.crc32(t + data) & 0xffffffff)
    open(path, 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, depth, ct, 0, 0, 0)) +
                          chunk(b'IDAT', zlib.compress(raw)) + chunk(b'IEND', b''))

def sphere(w, h, depth, alpha):
    top = (1 << depth) - 1
    rows = []
    for y in range(h):
        row = []
        for x in range(w):
            u = (x + 0.5 - w / 2) / (0.45 * h); v = -(y + 0.5 - h / 2) / (0.45 * h); r2 = u * u + v * v
            n = (u, v, math.sqrt(1 - r2)) if r2 < 1 else None
            c = [round((k + 1) / 2 * top) for k in n] if n else [0, 0, 0]
            row += c + ([top if n else 0] if alpha else [])
        rows.append(row)
    return rows

png(d + '/n8.png', 64, 48, 4, 8, sphere(64, 48, 8, True))      # RGBA: background alpha 0
png(d + '/small.png', 32, 24, 4, 8, sphere(32, 24, 8, True))

pts = [(i, 0.5 * i, -0.25 * i) for i in range(200)]
nrm = []
for i in range(200):
    z = 1 - 2 * (i + 0.5) / 200; r = math.sqrt(1 - z * z)
    nrm.append((r * math.cos(0.7 * i), r * math.sin(0.7 * i), z))
head = lambda fmt, normals: ('ply\nformat %s 1.0\nelement vertex 200\nproperty float x\nproperty float y\nproperty float z\n' % fmt +
                             ('property float nx\nproperty float ny\nproperty float nz\n' if normals else '') + 'end_header\n')
open(d + '/a.ply', 'w').write(head('ascii', True) + ''.join('%r %r %r %r %r %r\n' % (p + n) for p, n in zip(pts, nrm)))
open(d + '/b.ply', 'wb').write(head('binary_little_endian', True).encode() + b''.join(struct.pack('<6f', *(p + n)) for p, n in zip(pts, nrm)))
open(d + '/nonormals.ply', 'w').write(head('ascii', False) + ''.join('%r %r %r\n' % p for p in pts))
open(d + '/text.exr', 'w').write('not an image\n')
PY

# --- normal maps ---------------------------------------------------------------------------------
# (Each run that reads or writes an image loads OpenImageIO, about 0.3 s: the values are checked in
# test_convert; here the command line, kept to a few such runs.)
"$UVC" encode "$d/n8.png" -o "$d/n8.uvc" --permutation "$d/n8.perm" >"$d/o.txt" 2>&1 || fail "encode png: $(cat "$d/o.txt")"
grep -q "64x48 image, [0-9]* pixels without a normal" "$d/o.txt" || fail "encode png summary: $(cat "$d/o.txt")"
count=$(sed -n 's/.*: \([0-9]*\) vectors.*/\1/p' "$d/o.txt")
[ "$(stat -c %s "$d/n8.perm")" = $((count * 4)) ] || fail "permutation: not $count uint32"
"$UVC" decode "$d/n8.uvc" -o "$d/back.exr" --permutation "$d/n8.perm" --like "$d/n8.png" 2>"$d/e.txt" || fail "decode exr: $(cat "$d/e.txt")"
# back.exr holds the decoded vectors exactly, at their pixels, background 0: against it the file's
# error is nil (the same pixels have a normal, in the same places)
"$UVC" stat "$d/n8.uvc" --reference "$d/back.exr" --permutation "$d/n8.perm" --json >"$d/s.json" 2>"$d/e.txt" || fail "stat vs back.exr: $(cat "$d/e.txt")"
$PY -c "import json,sys; j=json.load(open('$d/s.json')); sys.exit(0 if j['max_error_deg'] < 1e-4 and j['reference_image'] == '64x48' else 1)" ||
  fail "back.exr is not the decoded vectors at their pixels: $(cat "$d/s.json")"
# the error image (order recomputed from the reference), and --check
"$UVC" stat "$d/n8.uvc" --reference "$d/n8.png" --error-image "$d/err.png" --error-scale 0.5 --check --json >"$d/s.json" 2>"$d/e.txt" ||
  fail "error image png: $(cat "$d/e.txt")"
grep -q '"error_image_scale_deg": 0.5' "$d/s.json" || fail "error image scale: $(cat "$d/s.json")"
head -c 8 "$d/err.png" | od -An -c | grep -q 'P   N   G' || fail "err.png: not a PNG"

# --- point clouds --------------------------------------------------------------------------------
"$UVC" encode "$d/a.ply" -o "$d/a.uvc" -p "$d/a.perm" --as-set >"$d/o.txt" 2>&1 || fail "encode a.ply: $(cat "$d/o.txt")"
grep -q "200 vectors" "$d/o.txt" || fail "encode a.ply summary: $(cat "$d/o.txt")"
"$UVC" encode "$d/b.ply" -o "$d/b.uvc" --as-set --quiet 2>"$d/e.txt" || fail "encode b.ply: $(cat "$d/e.txt")"
cmp -s "$d/a.uvc" "$d/b.uvc" || fail "ascii and binary PLY give different files"
"$UVC" decode "$d/a.uvc" -o "$d/a.back.ply" -p "$d/a.perm" --like "$d/a.ply" 2>"$d/e.txt" || fail "decode a.ply: $(cat "$d/e.txt")"
grep -aq "property double x" "$d/a.back.ply" || fail "decode a.ply: no positions"
# the decoded cloud as reference: the same normals at the same points
"$UVC" stat "$d/a.uvc" --reference "$d/a.back.ply" -p "$d/a.perm" --json >"$d/s.json" 2>"$d/e.txt" || fail "stat a.back.ply: $(cat "$d/e.txt")"
$PY -c "import json,sys; sys.exit(0 if json.load(open('$d/s.json'))['max_error_deg'] < 1e-4 else 1)" || fail "a.back.ply: normals not at their points"
"$UVC" decode "$d/a.uvc" -o "$d/a.plain.ply" 2>"$d/e.txt" || fail "decode a.ply without --like: $(cat "$d/e.txt")"
grep -aq "property float x" "$d/a.plain.ply" || fail "decode without --like: positions"

# --- vector files are not slowed down: the modules are loaded only when needed --------------------
# (unless the build links them in: -DUVC_CONVERT_MODULE=OFF)
modules=1
if [ -n "${UVC_BUILD_DIR:-}" ] && grep -q '^UVC_CONVERT_MODULE:BOOL=OFF' "$UVC_BUILD_DIR/CMakeCache.txt" 2>/dev/null; then modules=0; fi
if [ $modules = 1 ]; then
  UVC_MODULE_DIR=/nonexistent "$UVC" decode "$d/a.uvc" -o "$d/v.f32" 2>"$d/e.txt" || fail "vector decode needs the modules: $(cat "$d/e.txt")"
fi

# --- bad input -----------------------------------------------------------------------------------
expect_fail missing     "nope.png: cannot open"         "$UVC" encode "$d/nope.png" -o "$d/out.uvc"
expect_fail unreadable  "text.exr: cannot read"         "$UVC" encode "$d/text.exr" -o "$d/out.uvc"
expect_fail nonormals   "nonormals.ply: .*no normals"   "$UVC" encode "$d/nonormals.ply" -o "$d/out.uvc"
# A fake PNG (the signature, then damage): the project's message is the only line (libpng's own
# "libpng error" line is silenced).
printf '\211PNG\r\n\032\n' >"$d/fake.png"; head -c 64 /dev/zero | tr '\0' 'x' >>"$d/fake.png"
# Under ASan, LeakSanitizer would add its report: OpenImageIO's PNG reader leaks a string when
# libpng longjmps out of a failed read (its code, not ours), so leak checking is off for this one run.
ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0 \
  expect_fail fakepng "fake.png: cannot read the image" "$UVC" encode "$d/fake.png" -o "$d/out.uvc"
[ "$(wc -l <"$d/e.txt")" = 1 ] || fail "fake png: more than the project's one line: $(cat "$d/e.txt")"
grep -q "^libpng" "$d/e.txt" && fail "fake png: a stray libpng line: $(cat "$d/e.txt")"
expect_fail likesize    "small.png: a 32x24 image"      "$UVC" decode "$d/n8.uvc" -o "$d/out.png" -p "$d/n8.perm" --like "$d/small.png"
expect_fail nolike      "out.exr: .*needs --like"       "$UVC" decode "$d/n8.uvc" -o "$d/out.exr" -p "$d/n8.perm"
expect_fail permnolike  "n8.perm: not a permutation"    "$UVC" decode "$d/n8.uvc" -o "$d/out.f32" -p "$d/n8.perm"
expect_fail pngtype     "out.png: PNG pixels"           "$UVC" decode "$d/n8.uvc" -o "$d/out.png" -p "$d/n8.perm" --like "$d/n8.png" --pixel-type half
expect_fail pixeltype   "pixel-type"                    "$UVC" decode "$d/n8.uvc" -o "$d/out.png" --like "$d/n8.png" --pixel-type uint12
expect_fail errnoref    "--error-image needs"           "$UVC" stat "$d/n8.uvc" --error-image "$d/out.exr"
expect_fail errkind     "needs an image --reference"    "$UVC" stat "$d/a.uvc" --reference "$d/a.ply" --error-image "$d/out.exr"
expect_fail errext      "out.tif: the error image"      "$UVC" stat "$d/n8.uvc" --reference "$d/n8.png" --error-image "$d/out.tif"
if [ $modules = 1 ]; then
  expect_fail nomodule  "n8.png: image support (OpenImageIO) could not be loaded" env UVC_MODULE_DIR=/nonexistent "$UVC" encode "$d/n8.png" -o "$d/out.uvc"
fi
# an output onto its --like is refused, the source kept
cp "$d/n8.png" "$d/keep.png"
"$UVC" decode "$d/n8.uvc" -o "$d/n8.png" -p "$d/n8.perm" --like "$d/n8.png" >/dev/null 2>"$d/e.txt" && fail "decode onto its --like succeeded"
grep -q "refusing to overwrite" "$d/e.txt" || fail "decode onto --like: $(cat "$d/e.txt")"
cmp -s "$d/n8.png" "$d/keep.png" || fail "decode onto its --like damaged it"

if [ $fails -ne 0 ]; then echo "$fails failures"; exit 1; fi
echo "cli convert: all checks passed"
