#!/usr/bin/env bash
# The uvc command line: round trips, and bad input that must fail with a message naming the file,
# a non-zero exit below 128 (no crash), and no output file left behind.
. "$(dirname "$0")/lib/common.sh"

# A small uniform set, written without numpy: 1000 vectors from a fixed LCG.
$PY - "$d/good.f32" <<'PY'
import math, struct, sys
s = 12345
out = bytearray()
for i in range(1000):
    vals = []
    for _ in range(2):
        s = (s * 6364136223846793005 + 1442695040888963407) % (1 << 64)
        vals.append((s >> 11) / float(1 << 53))
    z = 2 * vals[0] - 1; phi = 2 * math.pi * vals[1]; r = math.sqrt(max(0.0, 1 - z * z))
    out += struct.pack('<3f', r * math.cos(phi), r * math.sin(phi), z)
open(sys.argv[1], 'wb').write(out)
PY

# --- round trips ---------------------------------------------------------------------------------
for q in oct sf; do
  "$UVC" encode "$d/good.f32" -o "$d/$q.uvc" --quantizer $q --bits 16 --permutation "$d/$q.perm" >"$d/out.txt" 2>&1 || fail "encode $q: $(cat "$d/out.txt")"
  grep -q "1000 vectors" "$d/out.txt" || fail "encode $q summary: $(cat "$d/out.txt")"
  "$UVC" decode "$d/$q.uvc" -o "$d/$q.back.f32" 2>"$d/err.txt" || fail "decode $q: $(cat "$d/err.txt")"
  [ "$(stat -c %s "$d/$q.back.f32")" = 12000 ] || fail "decode $q: wrong size"
  [ "$(stat -c %s "$d/$q.perm")" = 4000 ] || fail "permutation $q: not 1000 uint32"
  "$UVC" stat "$d/$q.uvc" --reference "$d/good.f32" --json >"$d/stat.json" 2>"$d/err.txt" || fail "stat $q: $(cat "$d/err.txt")"
  for k in count bits_per_vector mean_error_deg rms_error_deg p99_error_deg max_error_deg declared_max_error_deg; do
    grep -q "\"$k\"" "$d/stat.json" || fail "stat --json has no key $k"
  done
  # the declared bound is the measured max, to the last digit (stat measures as the encoder does)
  measured=$(sed -n 's/.*"max_error_deg": *\([^,]*\),*/\1/p' "$d/stat.json")
  declared=$(sed -n 's/.*"declared_max_error_deg": *\([^,]*\),*/\1/p' "$d/stat.json")
  [ -n "$measured" ] && [ "$measured" = "$declared" ] || fail "stat $q: measured max '$measured' is not the declared '$declared'"
  # with the permutation file, and with --check: the declared bound holds
  "$UVC" stat "$d/$q.uvc" --reference "$d/good.f32" --permutation "$d/$q.perm" --check >/dev/null 2>"$d/err.txt" || fail "stat --check $q: $(cat "$d/err.txt")"
  # the same errors whichever way the order is found
  a=$("$UVC" stat "$d/$q.uvc" --reference "$d/good.f32" --json | grep max_error_deg)
  b=$("$UVC" stat "$d/$q.uvc" --reference "$d/good.f32" --permutation "$d/$q.perm" --json | grep max_error_deg)
  [ "$a" = "$b" ] || fail "stat $q: permutation file and recomputed order disagree"
done
"$UVC" stat "$d/oct.uvc" >"$d/info.txt" 2>&1 || fail "stat without reference"
grep -q "declared_max_error_deg" "$d/info.txt" || fail "stat prints the declared bound"
# .npy in and out
$PY -c "
import struct,sys
raw=open('$d/good.f32','rb').read()
hdr=\"{'descr': '<f4', 'fortran_order': False, 'shape': (1000, 3), }\"
hdr=hdr+' '*(64-(10+len(hdr)+1)%64)+'\n'
open('$d/good.npy','wb').write(b'\x93NUMPY\x01\x00'+struct.pack('<H',len(hdr))+hdr.encode()+raw)"
"$UVC" encode "$d/good.npy" -o "$d/npy.uvc" --quiet || fail "encode .npy"
cmp -s "$d/npy.uvc" <("$UVC" encode "$d/good.f32" -o "$d/f32.uvc" --quiet && cat "$d/f32.uvc") || fail ".npy and .f32 inputs give different files"
"$UVC" decode "$d/npy.uvc" -o "$d/back.npy" || fail "decode to .npy"
head -c 6 "$d/back.npy" | grep -q NUMPY || fail "decode .npy output has no npy magic"

# --- bad input -----------------------------------------------------------------------------------
head -c 1000 "$d/good.f32" >"$d/odd.f32"
$PY -c "
import struct
b=bytearray(open('$d/good.f32','rb').read())
b[17*12:17*12+4]=struct.pack('<f',float('nan')); open('$d/nan.f32','wb').write(b)
b=bytearray(open('$d/good.f32','rb').read()); b[5*12:6*12]=bytes(12); open('$d/zero.f32','wb').write(b)
b=bytearray(open('$d/oct.uvc','rb').read()); b[len(b)*3//4]^=0x10; open('$d/flip.uvc','wb').write(b)
b=bytearray(open('$d/oct.uvc','rb').read()); b[20]^=1; open('$d/fliphdr.uvc','wb').write(b)
b=bytearray(open('$d/oct.uvc','rb').read()); open('$d/trunc.uvc','wb').write(b[:len(b)//2])
b=bytearray(open('$d/oct.uvc','rb').read()); open('$d/long.uvc','wb').write(b+b'\0')
b=bytearray(open('$d/oct.uvc','rb').read()); b[4:6]=b'\n'; open('$d/textmode.uvc','wb').write(b)
hdr=\"{'descr': '<i4', 'fortran_order': False, 'shape': (10, 3), }\"; hdr=hdr+' '*(64-(10+len(hdr)+1)%64)+'\n'
open('$d/int.npy','wb').write(b'\x93NUMPY\x01\x00'+struct.pack('<H',len(hdr))+hdr.encode()+bytes(120))
hdr=\"{'descr': '<f4', 'fortran_order': False, 'shape': (10, 4), }\"; hdr=hdr+' '*(64-(10+len(hdr)+1)%64)+'\n'
open('$d/shape.npy','wb').write(b'\x93NUMPY\x01\x00'+struct.pack('<H',len(hdr))+hdr.encode()+bytes(160))
"
printf 'hello, not a uvc file\n' >"$d/text.uvc"
: >"$d/empty.uvc"
mkdir "$d/dir.f32"

expect_fail() {  # name pattern command...: exit 1..127, stderr names the pattern, no $d/out
  local name=$1 pattern=$2; shift 2
  rm -f "$d/out"
  "$@" >"$d/o.txt" 2>"$d/e.txt"; local rc=$?
  if [ $rc -eq 0 ] || [ $rc -ge 128 ]; then fail "$name: exit $rc"; fi
  grep -qi -- "$pattern" "$d/e.txt" || fail "$name: stderr lacks '$pattern': $(cat "$d/e.txt")"
  [ -e "$d/out" ] && fail "$name: left an output file"
  ls "$d" | grep -q 'tmp-' && fail "$name: left a temporary file"
  return 0
}
expect_fail missing   "nope.f32"          "$UVC" encode "$d/nope.f32" -o "$d/out"
expect_fail odd       "whole number"      "$UVC" encode "$d/odd.f32" -o "$d/out"
expect_fail nan       "index 17"          "$UVC" encode "$d/nan.f32" -o "$d/out"
expect_fail zero      "index 5"           "$UVC" encode "$d/zero.f32" -o "$d/out"
expect_fail directory "directory"         "$UVC" encode "$d/dir.f32" -o "$d/out"
expect_fail npydtype  "dtype"             "$UVC" encode "$d/int.npy" -o "$d/out"
expect_fail npyshape  "(10, 4)"           "$UVC" encode "$d/shape.npy" -o "$d/out"
expect_fail trunc     "truncated"         "$UVC" decode "$d/trunc.uvc" -o "$d/out"
expect_fail flip      "checksum"          "$UVC" decode "$d/flip.uvc" -o "$d/out"
expect_fail fliphdr   "header"            "$UVC" decode "$d/fliphdr.uvc" -o "$d/out"
expect_fail long      "after"             "$UVC" decode "$d/long.uvc" -o "$d/out"
expect_fail textmode  "magic"             "$UVC" decode "$d/textmode.uvc" -o "$d/out"
expect_fail text      "not a uvc file"    "$UVC" decode "$d/text.uvc" -o "$d/out"
expect_fail empty     "empty"             "$UVC" decode "$d/empty.uvc" -o "$d/out"
expect_fail statflip  "checksum"          "$UVC" stat "$d/flip.uvc"
expect_fail bits      "bits"              "$UVC" encode "$d/good.f32" -o "$d/out" --bits 99
expect_fail quant     "quantizer"         "$UVC" encode "$d/good.f32" -o "$d/out" --quantizer nosuch
expect_fail wbits     "window-bits"       "$UVC" encode "$d/good.f32" -o "$d/out" --window-bits 21
head -c 11988 "$d/good.f32" >"$d/short.f32"
expect_fail refcount  "holds"             "$UVC" stat "$d/oct.uvc" --reference "$d/short.f32"
expect_fail refother  "not the file"      "$UVC" stat "$d/oct.uvc" --reference "$d/nan.f32"
expect_fail badperm   "indices"           "$UVC" stat "$d/oct.uvc" --reference "$d/good.f32" --permutation "$d/odd.f32"
head -c 4000 "$d/good.f32" >"$d/notperm.u32"
expect_fail notperm   "not a permutation" "$UVC" stat "$d/oct.uvc" --reference "$d/good.f32" --permutation "$d/notperm.u32"
expect_fail checkref  "reference"         "$UVC" stat "$d/oct.uvc" --check
# the input survives an encode onto itself
cp "$d/good.f32" "$d/self.f32"
"$UVC" encode "$d/self.f32" -o "$d/self.f32" >/dev/null 2>"$d/e.txt" && fail "encode onto its own input succeeded"
cmp -s "$d/good.f32" "$d/self.f32" || fail "encode onto its own input damaged it"
grep -q "refusing to overwrite" "$d/e.txt" || fail "self-overwrite message: $(cat "$d/e.txt")"
ln -s "$d/good.f32" "$d/alias.f32"
"$UVC" encode "$d/good.f32" -o "$d/alias.f32" >/dev/null 2>&1 && fail "encode onto a link to its input succeeded"
cmp -s "$d/good.f32" "$d/self.f32" || fail "encode onto a link damaged the input"
# keep-invalid
"$UVC" encode "$d/nan.f32" -o "$d/kept.uvc" --keep-invalid --quiet || fail "--keep-invalid"
"$UVC" stat "$d/kept.uvc" --json | grep -q '"invalid_count": 1' || fail "--keep-invalid count"

finish "cli core"
