#!/usr/bin/python3
"""Writes the seed inputs of every fuzz target, from tests/golden, into OUT/<target>/.

fuzz.sh --corpus merges them (libFuzzer -merge=1 keeps the inputs that add coverage) into the
committed corpus/<target>/. Needs numpy (Debian's python3-numpy)."""
import io
import os
import struct
import sys

import numpy as np

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
golden = os.path.join(root, "golden", "v1")
reject = os.path.join(root, "golden", "reject")
out = sys.argv[1]


def put(target, name, data):
    d = os.path.join(out, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def read(path):
    with open(path, "rb") as f:
        return f.read()


goldens = sorted(n[:-4] for n in os.listdir(golden) if n.endswith(".uvc"))
rejects = sorted(os.path.join(reject, n) for n in os.listdir(reject) if n.endswith(".uvc"))
hostile = os.path.join(root, "golden", "hostile")  # crafted counts with valid checksums
if os.path.isdir(hostile):
    rejects += sorted(os.path.join(hostile, n) for n in os.listdir(hostile) if n.endswith(".uvc"))
kind = {0: "reseal_oct", 1: "reseal_sf", 2: "reseal_set"}  # by quantizer (2: codec 1's grid)
for g in goldens:
    data = read(os.path.join(golden, g + ".uvc"))
    source = read(os.path.join(golden, g + ".source.f32"))
    for t in ("inspect", "decode", kind[data[14]]):
        put(t, g + ".uvc", data)
    put("file_order", g, struct.pack("<I", len(data)) + data + source)
    put("f32", g + ".f32", source[: 12 * 64])
    v = np.frombuffer(source, dtype="<f4").reshape(-1, 3)[:64]
    for name, arr, fortran in (("f4", v, False), ("f8", v.astype("<f8"), False), ("f4_fortran", v, True)):
        b = io.BytesIO()
        np.lib.format.write_array(b, np.asfortranarray(arr) if fortran else arr, version=(1, 0))
        put("npy", f"{g}.{name}.npy", b.getvalue())
    for i, mode in enumerate((0, 2, 1, 4, 6, 8, 16, 17, 30)):
        params = bytes([mode, 8 + i, 3 + i, 24]) + struct.pack("<H", 4000 * i)
        put("roundtrip", f"{g}.mode{mode}", params + source[: 12 * 200])
for r in rejects:
    data = read(r)
    for t in ("inspect", "decode", "reseal_oct", "reseal_sf", "reseal_set"):
        put(t, os.path.basename(os.path.dirname(r)) + "_" + os.path.basename(r), data)

# Index files and .npy variants the golden vectors do not give.
for version in ((1, 0), (2, 0), (3, 0)):
    for dtype in ("<u4", "<u8", "<f4"):
        b = io.BytesIO()
        np.lib.format.write_array(b, np.arange(10, dtype=dtype), version=version)
        put("npy", f"index_{dtype[1:]}_v{version[0]}.npy", b.getvalue())
for shape in ((0, 3), (4, 4), (12,), (2, 3, 1)):
    b = io.BytesIO()
    np.lib.format.write_array(b, np.zeros(shape, dtype="<f4"))
    put("npy", "shape_" + "x".join(map(str, shape)) + ".npy", b.getvalue())
put("f32", "index_u32", struct.pack("<10I", *range(10)))
put("f32", "index_u64", struct.pack("<10Q", *range(10)))
put("f32", "empty", b"")

# The image layout (formats 1.1 to 1.4: predictive, tiled, linear-predictor, token-stripe images): their golden
# files seed its own target.
for minor in ("1.1", "1.2", "1.3", "1.4"):
    images = os.path.join(root, "golden", minor)
    for name in sorted(os.listdir(images)):
        if name.endswith(".uvc"):
            put("image", minor + "-" + name, read(os.path.join(images, name)))
