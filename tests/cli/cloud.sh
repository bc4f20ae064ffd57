#!/usr/bin/env bash
# Whole clouds through the command line (layout 2): PLY binary (both endiannesses) and ascii with
# extra properties of several types and faces, both orders, --position-error, stat --reference
# --check / --json / --error-cloud, clouds without normals, NaN normals, PCD through Open3D,
# --as-set, and bad input failing with a message naming the file and no output left.
. "$(dirname "$0")/lib/common.sh"

$PY - "$d" <<'PY'
import sys, numpy as np
d = sys.argv[1]; n = 300
g = np.random.default_rng(7)
p = g.uniform(-1, 1, (n, 3)).astype('<f4'); p[:, 2] = 0.1 * np.sin(3 * p[:, 0])
nr = np.stack([-0.3 * np.cos(3 * p[:, 0]), np.zeros(n), np.ones(n)], 1); nr /= np.linalg.norm(nr, axis=1, keepdims=True)
cols = [('x', 'f4'), ('y', 'f4'), ('z', 'f4'), ('red', 'u1'), ('nx', 'f4'), ('ny', 'f4'), ('nz', 'f4'), ('quality', 'f8'), ('tag', 'i2'), ('blue', 'u1')]
names = {'f4': 'float', 'f8': 'double', 'u1': 'uchar', 'i2': 'short'}
red, quality, tags = g.integers(0, 256, n), g.standard_normal(n), g.integers(-32768, 32768, n)
quality[3] = -0.0; quality[4] = np.nan
def table(end):
    a = np.empty(n, dtype=[(k, (end + t) if t != 'u1' else t) for k, t in cols])
    a['x'], a['y'], a['z'] = p.T; a['nx'], a['ny'], a['nz'] = nr.astype('f4').T
    a['red'], a['quality'], a['tag'], a['blue'] = red, quality, tags, 7
    return a
faces = [(i, i + 1, i + 2) for i in range(0, n - 2, 3)]
def header(fmt, nf):
    h = f"ply\nformat {fmt} 1.0\ncomment made by cloud.sh\nobj_info test\nelement vertex {n}\n"
    h += "".join(f"property {names[t]} {k}\n" for k, t in cols)
    if nf: h += f"element face {nf}\nproperty list uchar int vertex_indices\n"
    return h + "end_header\n"
for end, fmt, tag in (('<', 'binary_little_endian', 'le'), ('>', 'binary_big_endian', 'be')):
    a = table(end)
    fb = b''.join(b'\x03' + np.array(f, dtype=end + 'i4').tobytes() for f in faces)
    open(f'{d}/mesh_{tag}.ply', 'wb').write(header(fmt, len(faces)).encode() + a.tobytes() + fb)
    np.save(f'{d}/mesh_{tag}.npy', a)
a = table('<')
with open(f'{d}/ascii.ply', 'w') as f:
    f.write(header('ascii', 0))
    for r in a: f.write(' '.join(repr(float(v)) if k[1][0] == 'f' else str(int(v)) for k, v in zip(cols, r)) + '\n')
b = np.empty(n, dtype=[('x', '<f4'), ('y', '<f4'), ('z', '<f4')]); b['x'], b['y'], b['z'] = p.T
open(f'{d}/bare.ply', 'wb').write(f"ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\nend_header\n".encode() + b.tobytes())
a = table('<'); a['nx'][10] = np.nan; a['nx'][11] = a['ny'][11] = a['nz'][11] = 0
open(f'{d}/nan.ply', 'wb').write(header('binary_little_endian', 0).encode() + a.tobytes())
with open(f'{d}/cloud.pcd', 'w') as f:
    f.write(f"# .PCD v0.7\nVERSION 0.7\nFIELDS x y z normal_x normal_y normal_z\nSIZE 4 4 4 4 4 4\nTYPE F F F F F F\nCOUNT 1 1 1 1 1 1\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA ascii\n")
    for i in range(n): f.write(' '.join(repr(float(v)) for v in (*p[i], *nr[i].astype('f4'))) + '\n')
with open(f'{d}/mesh.obj', 'w') as f:  # a 6 x 6 grid of vertices with normals, 50 triangles using all of them
    for r in range(6):
        for k in range(6): f.write(f"v {k / 6} {r / 6} {0.1 * (k / 6) ** 2}\nvn {-0.2 * k / 6} 0 1\n")
    for r in range(5):
        for k in range(5):
            a = r * 6 + k + 1
            f.write(f"f {a}//{a} {a + 1}//{a + 1} {a + 6}//{a + 6}\nf {a + 1}//{a + 1} {a + 7}//{a + 7} {a + 6}//{a + 6}\n")
PY
[ -f "$d/cloud.pcd" ] || { echo "FAIL: could not write the test clouds"; exit 1; }

# compare SRC BACK KEPT: every column but the normals bit for bit (through the positions when
# reordered), normals within the file's bound, faces the same triangles, comments kept.
compare() {
  $PY - "$@" <<'PY'
import sys, numpy as np, re
src, back, kept, bound = sys.argv[1], sys.argv[2], sys.argv[3] == 1 or sys.argv[3] == '1', float(sys.argv[4])
def read(path):
    raw = open(path, 'rb').read(); h, body = raw.split(b'end_header\n', 1); lines = h.decode().splitlines()
    fmt = lines[1].split()[1]; end = '>' if fmt == 'binary_big_endian' else '<'
    t = {'float': 'f4', 'double': 'f8', 'uchar': 'u1', 'short': 'i2', 'int': 'i4'}
    props, nv, nf = [], 0, 0; cur = None
    for l in lines:
        w = l.split()
        if w[0] == 'element': cur = w[1]; nv = int(w[2]) if cur == 'vertex' else nv; nf = int(w[2]) if cur == 'face' else nf
        if w[0] == 'property' and cur == 'vertex': props.append((w[2], (end + t[w[1]]) if t[w[1]] != 'u1' else 'u1'))
    comments = [l for l in lines if l.startswith(('comment', 'obj_info'))]
    if fmt == 'ascii':
        rows = body.decode().split('\n')[:nv]; a = np.empty(nv, dtype=[(k, v.replace('>', '<')) for k, v in props])
        for i, r in enumerate(rows): a[i] = tuple(float(x) if props[j][1][-2] == 'f' else int(x) for j, x in enumerate(r.split()))
        return a, [], comments, [p[0] for p in props]
    a = np.frombuffer(body[:nv * np.dtype(props).itemsize], dtype=props); rest = body[nv * np.dtype(props).itemsize:]
    f = [tuple(np.frombuffer(rest[13 * k + 1:13 * k + 13], dtype=end + 'i4')) for k in range(nf)]
    return a, f, comments, [p[0] for p in props]
A, FA, CA, NA = read(src); B, FB, CB, NB = read(back)
bad = []
if NA != NB: bad.append(f"columns {NB}, source {NA}")
if CA != CB: bad.append(f"comments {CB}, source {CA}")
if len(A) != len(B): bad.append("point count"); print("FAIL", bad); sys.exit(1)
key = lambda a: np.ascontiguousarray(np.stack([a[c].astype('<f4') for c in 'xyz'], 1)).view('V12').ravel()
if kept: idx = np.arange(len(A))
else:
    ka, kb = key(A), key(B); oa, ob = np.argsort(ka), np.argsort(kb); idx = np.empty(len(A), int); idx[oa] = ob
for c in NA:
    if c in ('nx', 'ny', 'nz'): continue
    if not np.array_equal(np.ascontiguousarray(A[c]).view('u1'), np.ascontiguousarray(B[c][idx].astype(A[c].dtype)).view('u1')): bad.append(f"column {c} differs")
na = np.stack([A[c].astype('f8') for c in ('nx', 'ny', 'nz')], 1); nb = np.stack([B[c].astype('f8') for c in ('nx', 'ny', 'nz')], 1)[idx]
na /= np.linalg.norm(na, axis=1, keepdims=True)
e = np.degrees(np.arctan2(np.linalg.norm(np.cross(na, nb), axis=1), np.einsum('ij,ij->i', na, nb)))
if not np.nanmax(e) <= bound + 1e-9: bad.append(f"normal error {np.nanmax(e)} > {bound}")
if FA:
    if [tuple(idx[list(f)]) for f in FA] != [tuple(f) for f in FB]: bad.append("faces differ")  # idx: source point -> back point
if bad: print("FAIL: " + "; ".join(bad)); sys.exit(1)
PY
}

for f in mesh_le mesh_be ascii; do
  for mode in r k; do
    extra=""; [ $mode = k ] && extra=--keep-order
    "$UVC" encode "$d/$f.ply" -o "$d/$f-$mode.uvc" --max-error 0.3 $extra --quiet || fail "encode $f $mode"
    "$UVC" decode "$d/$f-$mode.uvc" -o "$d/$f-$mode.ply" || fail "decode $f $mode"
    "$UVC" stat "$d/$f-$mode.uvc" --reference "$d/$f.ply" --check >/dev/null || fail "stat --check $f $mode"
    compare "$d/$f.ply" "$d/$f-$mode.ply" $([ $mode = k ] && echo 1 || echo 0) 0.3 || fail "round trip $f $mode"
  done
done
cmp -s "$d/mesh_le-r.ply" "$d/mesh_be-r.ply" || fail "little- and big-endian sources decode differently"
# --json: the keys, one stream per property, faces
"$UVC" stat "$d/mesh_le-r.uvc" --reference "$d/mesh_le.ply" --json --check --error-cloud "$d/err.ply" >"$d/s.json" || fail "stat --json"
$PY - "$d/s.json" "$d/err.ply" <<'PY' || fail "stat --json keys or the error cloud"
import json, sys
j = json.load(open(sys.argv[1])); s = j["streams"]
assert j["layout"] == "cloud" and j["count"] == 300 and j["bits_per_vector"] > 0 and 0 < j["max_error_deg"] <= 0.3, j
assert set(s) == {"positions", "normals", "red", "quality", "tag", "blue", "faces"}, s
assert j["check"] == "pass" and j["property_values_changed"] == 0
h = open(sys.argv[2], 'rb').read().split(b'end_header')[0].decode()
for p in ("property float error_deg", "property uchar red", "property uchar green", "property uchar blue", "element vertex 300"): assert p in h, p
PY
# positions within --position-error
"$UVC" encode "$d/mesh_le.ply" -o "$d/q.uvc" --max-error 0.5 --position-error 0.001 --quiet || fail "encode --position-error"
"$UVC" stat "$d/q.uvc" --reference "$d/mesh_le.ply" --check >/dev/null || fail "stat --check of --position-error"
# NaN and zero normals come back as they were
"$UVC" encode "$d/nan.ply" -o "$d/nan.uvc" --keep-order --quiet || fail "encode NaN normals"
"$UVC" decode "$d/nan.uvc" -o "$d/nan-k.ply" || fail "decode NaN normals"
$PY - "$d/nan.ply" "$d/nan-k.ply" <<'PY' || fail "NaN and zero normals kept bit for bit"
import sys
a, b = (open(f, 'rb').read() for f in sys.argv[1:])
ha, ba = a.split(b'end_header\n', 1); hb, bb = b.split(b'end_header\n', 1)
row = 4 * 3 + 1 + 12 + 8 + 2 + 1
for i in (10, 11): assert ba[row * i + 13:row * i + 25] == bb[row * i + 13:row * i + 25], i
PY
"$UVC" stat "$d/nan.uvc" --json | grep -q '"invalid_count": 2' || fail "invalid count of NaN and zero normals"
# no normals: a clear error, no output; --estimate-normals says so
out=$("$UVC" encode "$d/bare.ply" -o "$d/bare.uvc" 2>&1); rc=$?
{ [ $rc -ge 1 ] && [ $rc -le 127 ] && [[ $out == *bare.ply*normals*--estimate-normals* ]] && [ ! -e "$d/bare.uvc" ]; } || fail "no normals: rc $rc, '$out'"
out=$("$UVC" encode "$d/bare.ply" -o "$d/bare.uvc" --estimate-normals 10 --quiet 2>&1) || fail "--estimate-normals"
[[ $out == *estimated* ]] || fail "--estimate-normals does not say so: '$out'"
# PCD through Open3D
"$UVC" encode "$d/cloud.pcd" -o "$d/pcd.uvc" --quiet || fail "encode PCD"
"$UVC" stat "$d/pcd.uvc" --reference "$d/cloud.pcd" --check >/dev/null || fail "stat --check PCD"
# A PCD's other fields (Open3D's tensor reader): every one back bit for bit, after x y z nx ny nz,
# in the file's order, rgb as red green blue; a field of COUNT > 1 is refused with the file named
$PY - "$d" <<'PY' || fail "could not write the PCD with fields"
import sys, numpy as np
d = sys.argv[1]; n = 40; g = np.random.default_rng(3)
t = np.dtype([('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('intensity', '<f4'), ('normal_x', '<f4'), ('normal_y', '<f4'), ('normal_z', '<f4'),
              ('label', '<u4'), ('rgb', '<u4'), ('curvature', '<f8'), ('tag', '<i2')])
a = np.zeros(n, t)
for c in 'xyz': a[c] = g.uniform(-1, 1, n)
nr = g.standard_normal((n, 3)); nr /= np.linalg.norm(nr, axis=1, keepdims=True)
a['normal_x'], a['normal_y'], a['normal_z'] = nr.astype('f4').T
a['intensity'] = g.standard_normal(n); a['label'] = g.integers(0, 2**32, n); a['curvature'] = g.standard_normal(n) * 1e-7; a['tag'] = g.integers(-32768, 32768, n)
a['rgb'] = g.integers(0, 2**24, n)  # packed 0x00RRGGBB
head = lambda count: (f"# .PCD v0.7\nVERSION 0.7\nFIELDS {' '.join(t.names)}\nSIZE 4 4 4 4 4 4 4 4 4 8 2\nTYPE F F F F F F F U U F I\n"
                      f"COUNT {count}\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA binary\n").encode()
open(f'{d}/fields.pcd', 'wb').write(head('1 ' * 10 + '1') + a.tobytes())
np.save(f'{d}/fields.npy', a)
open(f'{d}/count3.pcd', 'wb').write(head('1 1 1 3 1 1 1 1 1 1 1') + a.tobytes())
PY
"$UVC" encode "$d/fields.pcd" -o "$d/fields.uvc" --keep-order --max-error 0.3 --quiet || fail "encode a PCD with fields"
"$UVC" decode "$d/fields.uvc" -o "$d/fields.ply" || fail "decode a PCD with fields"
$PY - "$d/fields.npy" "$d/fields.ply" <<'PY' || fail "a PCD's fields back bit for bit"
import sys, numpy as np
a = np.load(sys.argv[1]); raw = open(sys.argv[2], 'rb').read(); h, body = raw.split(b'end_header\n', 1)
t = {'float': '<f4', 'double': '<f8', 'uchar': 'u1', 'short': '<i2', 'uint': '<u4'}
props = [(l.split()[2], t[l.split()[1]]) for l in h.decode().splitlines() if l.startswith('property')]
names = [p[0] for p in props]
assert names == ['x', 'y', 'z', 'nx', 'ny', 'nz', 'intensity', 'label', 'red', 'green', 'blue', 'curvature', 'tag'], names
b = np.frombuffer(body, dtype=props)
for c in ('x', 'y', 'z', 'intensity', 'label', 'curvature', 'tag'): assert a[c].tobytes() == b[c].tobytes(), c
for k, c in enumerate(('red', 'green', 'blue')): assert np.array_equal((a['rgb'] >> (16 - 8 * k)) & 255, b[c]), c
PY
# written back as PCD (Open3D's tensor writer) and read again: every field, bit for bit, by name
"$UVC" decode "$d/fields.uvc" -o "$d/fields-back.pcd" || fail "decode to .pcd"
"$UVC" encode "$d/fields-back.pcd" -o "$d/fields-again.uvc" --keep-order --max-error 0.3 --quiet || fail "encode the PCD written back"
"$UVC" decode "$d/fields-again.uvc" -o "$d/fields-again.ply" || fail "decode the PCD written back"
$PY - "$d/fields.ply" "$d/fields-again.ply" <<'PY' || fail "PCD written back: fields not bit for bit"
import sys, numpy as np
t = {'float': '<f4', 'double': '<f8', 'uchar': 'u1', 'short': '<i2', 'uint': '<u4'}
def read(f):
    h, body = open(f, 'rb').read().split(b'end_header\n', 1)
    props = [(l.split()[2], t[l.split()[1]]) for l in h.decode().splitlines() if l.startswith('property')]
    return np.frombuffer(body, dtype=props)
a, b = read(sys.argv[1]), read(sys.argv[2])
assert sorted(a.dtype.names) == sorted(b.dtype.names), (a.dtype.names, b.dtype.names)
for c in a.dtype.names:
    if c not in ('nx', 'ny', 'nz'): assert a[c].tobytes() == b[c].tobytes(), c
PY
out=$("$UVC" decode "$d/mesh_le-k.uvc" -o "$d/mesh.pcd" 2>&1); rc=$?
{ [ $rc -ge 1 ] && [ $rc -le 127 ] && [[ $out == *mesh.pcd*faces* ]] && [ ! -e "$d/mesh.pcd" ]; } || fail "a mesh written as PCD: rc $rc, '$out'"
out=$("$UVC" encode "$d/count3.pcd" -o "$d/count3.uvc" 2>&1); rc=$?
{ [ $rc -ge 1 ] && [ $rc -le 127 ] && [[ $out == *count3.pcd*intensity*COUNT\ 3* ]] && [ ! -e "$d/count3.uvc" ]; } || fail "PCD field of COUNT 3: rc $rc, '$out'"
# decode --ply-ascii: an ascii PLY whose every value reads back the same (compare reads ascii)
"$UVC" decode "$d/ascii-k.uvc" -o "$d/ascii-back.ply" --ply-ascii || fail "decode --ply-ascii"
sed -n 2p "$d/ascii-back.ply" | grep -q "^format ascii 1.0" || fail "--ply-ascii did not write ascii"
compare "$d/ascii.ply" "$d/ascii-back.ply" 1 0.3 || fail "round trip through --ply-ascii"
"$UVC" encode "$d/ascii-back.ply" -o "$d/ascii-again.uvc" --max-error 0.3 --keep-order --quiet || fail "encode the ascii written back"
"$UVC" decode "$d/ascii-again.uvc" -o "$d/ascii-again.ply" || fail "decode the ascii written back"
"$UVC" decode "$d/ascii-k.uvc" -o "$d/ascii-bin.ply" || fail "decode ascii-k binary"
$PY - "$d/ascii-bin.ply" "$d/ascii-again.ply" <<'PY' || fail "ascii written back: values not bit for bit (other than the normals)"
import sys
a, b = (open(f, 'rb').read().split(b'end_header\n', 1) for f in sys.argv[1:])
assert a[0] == b[0]
row = 4 * 3 + 1 + 12 + 8 + 2 + 1
for i in range(len(a[1]) // row):
    ra, rb = a[1][row * i:row * (i + 1)], b[1][row * i:row * (i + 1)]
    assert ra[:13] == rb[:13] and ra[25:] == rb[25:], i
PY
# OBJ meshes through Open3D: the vertices with their normals, the triangles as faces
"$UVC" encode "$d/mesh.obj" -o "$d/obj.uvc" --quiet || fail "encode OBJ"
"$UVC" stat "$d/obj.uvc" --reference "$d/mesh.obj" --check --json >"$d/o.json" || fail "stat --check OBJ"
$PY -c "import json,sys; j=json.load(open('$d/o.json')); sys.exit(0 if j['count'] == 36 and j['faces'] == 50 else 1)" || fail "OBJ: not 36 vertices and 50 faces"
# --as-set: today's set of normals
"$UVC" encode "$d/mesh_le.ply" -o "$d/set.uvc" --max-error 0.5 --as-set --quiet || fail "--as-set"
"$UVC" stat "$d/set.uvc" --json | grep -q '"layout": "set"' || fail "--as-set did not write a set"
out=$("$UVC" decode "$d/set.uvc" -o "$d/set-ascii.ply" --ply-ascii 2>&1); rc=$?
{ [ $rc -ge 1 ] && [ $rc -le 127 ] && [[ $out == *set.uvc*--ply-ascii* ]] && [ ! -e "$d/set-ascii.ply" ]; } || fail "--ply-ascii of a set: rc $rc, '$out'"
# the input is never overwritten; damage is refused with the file named, nothing written
cp "$d/mesh_le.ply" "$d/keep.ply"
"$UVC" encode "$d/keep.ply" -o "$d/keep.ply" --quiet 2>/dev/null && fail "encode onto its input"
cmp -s "$d/keep.ply" "$d/mesh_le.ply" || fail "the input was changed"
head -c 500 "$d/mesh_le-r.uvc" >"$d/cut.uvc"
out=$("$UVC" decode "$d/cut.uvc" -o "$d/cut.ply" 2>&1); rc=$?
{ [ $rc -ge 1 ] && [ $rc -le 127 ] && [[ $out == *cut.uvc* ]] && [ ! -e "$d/cut.ply" ]; } || fail "truncated cloud: rc $rc, '$out'"
printf 'ply\nformat binary_little_endian 1.0\nelement vertex 1000000\nproperty float x\nend_header\n' >"$d/short.ply"
out=$("$UVC" encode "$d/short.ply" -o "$d/short.uvc" 2>&1); rc=$?
{ [ $rc -ge 1 ] && [ $rc -le 127 ] && [[ $out == *short.ply* ]] && [ ! -e "$d/short.uvc" ]; } || fail "PLY declaring more than it holds: rc $rc, '$out'"
# Options of other codecs are refused on a cloud, never silently ignored (--as-set takes them).
expect_fail cloudtile "fixed-rate tiles are for image inputs"  "$UVC" encode "$d/mesh_le.ply" -o "$d/out.uvc" --tile 16 --bits 16
expect_fail cloudbits "--bits is an option of the fixed-rate"  "$UVC" encode "$d/mesh_le.ply" -o "$d/out.uvc" --bits 16
expect_fail cloudquant "--quantizer is an option"              "$UVC" encode "$d/mesh_le.ply" -o "$d/out.uvc" --max-error 0.3 --quantizer sf
expect_fail cloudlossless "--lossless is for 8- and 16-bit"    "$UVC" encode "$d/mesh_le.ply" -o "$d/out.uvc" --lossless
"$UVC" encode "$d/mesh_le.ply" -o "$d/set.uvc" --bits 12 --as-set --quiet || fail "--bits with --as-set"
finish "cli cloud"
