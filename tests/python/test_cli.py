"""The same contract as the command line: uvcodec.encode writes the bytes `uvc encode` writes, info()
is `uvc stat --json`, and each reads the other's files."""
import json

import numpy as np
import pytest

import uvcodec
from conftest import angles_deg, run_cli, unit_vectors

CASES = [
    ([], dict()),
    (["-q", "sf", "-b", "20", "-w", "9"], dict(quantizer="sf", bits=20, window_bits=9)),
    (["-b", "12", "--no-mapping"], dict(bits=12, mapping=False)),
    (["--precise", "--margin", "0.3"], dict(precise=True, margin=0.3)),
    (["--max-error", "0.1"], dict(max_error=0.1)),
    (["--max-error", "0.003", "--keep-invalid"], dict(max_error=0.003, keep_invalid=True)),
    (["--keep-invalid", "-j", "1"], dict(keep_invalid=True, threads=1)),
]


@pytest.fixture(scope="module", params=[np.float32, np.float64], ids=["f32", "f64"])
def source(request, tmp_path_factory):
    v = unit_vectors(40000, seed=31, dtype=request.param)
    v[123] = np.nan  # for the --keep-invalid cases; the others get a copy without it
    path = tmp_path_factory.mktemp("cli") / "v.npy"
    np.save(path, v)
    return v, path


@pytest.mark.parametrize("args,options", CASES, ids=lambda c: " ".join(c) if isinstance(c, list) else None)
def test_same_bytes_as_uvc_encode(cli, tmp_path, source, args, options):
    v, path = source
    if not options.get("keep_invalid"):
        v = v.copy()
        v[123] = 1
        path = tmp_path / "valid.npy"
        np.save(path, v)
    run_cli(cli, "encode", path, "-o", tmp_path / "f.uvc", "-p", tmp_path / "p.npy", "--quiet", *args)
    data, perm = uvcodec.encode(v, return_permutation=True, **options)
    assert data == (tmp_path / "f.uvc").read_bytes()
    assert np.array_equal(np.load(tmp_path / "p.npy").astype(np.uint64), perm)


def test_info_is_uvc_stat_json(cli, tmp_path):
    v = unit_vectors(30000, seed=32)
    v[7] = 0
    for options in (dict(keep_invalid=True), dict(quantizer="sf", bits=22, mapping=False, keep_invalid=True),
                    dict(max_error=0.02, keep_invalid=True)):
        data = uvcodec.encode(v, **options)
        (tmp_path / "f.uvc").write_bytes(data)
        stat = json.loads(run_cli(cli, "stat", tmp_path / "f.uvc", "--json"))
        assert stat.pop("file") == str(tmp_path / "f.uvc")
        inf = uvcodec.info(data)
        assert list(inf) == list(stat) and inf == stat


def test_each_decodes_the_others_files(cli, tmp_path):
    v = unit_vectors(30000, seed=33)
    np.save(tmp_path / "v.npy", v)
    run_cli(cli, "encode", tmp_path / "v.npy", "-o", tmp_path / "cli.uvc", "--quiet", "--max-error", "0.05")
    (tmp_path / "py.uvc").write_bytes(uvcodec.encode(v, quantizer="sf"))
    for name in ("cli", "py"):
        run_cli(cli, "decode", tmp_path / f"{name}.uvc", "-o", tmp_path / f"{name}.npy")
        assert np.array_equal(np.load(tmp_path / f"{name}.npy"), uvcodec.decode((tmp_path / f"{name}.uvc").read_bytes()))


def write_ply(path, positions, normals, attributes, faces=None):
    """A binary little-endian PLY: vertex x y z nx ny nz and the attributes, faces as uchar/int lists."""
    cols = [(c, positions.dtype.str) for c in "xyz"] + [(c, "<f4") for c in ("nx", "ny", "nz")] + [(k, v.dtype.str) for k, v in attributes.items()]
    v = np.empty(len(positions), dtype=cols)
    for i, c in enumerate("xyz"):
        v[c] = positions[:, i]
    for i, c in enumerate(("nx", "ny", "nz")):
        v[c] = normals[:, i]
    for k, a in attributes.items():
        v[k] = a
    ply = {"f4": "float", "f8": "double", "u1": "uchar", "i2": "short", "u4": "uint"}
    head = ["ply", "format binary_little_endian 1.0", f"element vertex {len(v)}"]
    head += [f"property {ply[np.dtype(t).str[1:]]} {c}" for c, t in cols]
    if faces is not None:
        head += [f"element face {len(faces)}", "property list uchar int vertex_indices"]
    body = v.tobytes()
    if faces is not None:
        f = np.empty(len(faces), dtype=[("n", "u1"), ("i", "<i4", (faces.shape[1],))])
        f["n"] = faces.shape[1]
        f["i"] = faces
        body += f.tobytes()
    path.write_bytes(("\n".join(head + ["end_header"]) + "\n").encode() + body)


@pytest.mark.parametrize("pos_dtype", [np.float32, np.float64])
def test_cloud_same_bytes_as_uvc_encode(cli, tmp_path, pos_dtype):
    g = np.random.default_rng(34)
    p = g.uniform(-1, 1, (5000, 3)).astype(pos_dtype)
    n = unit_vectors(5000, seed=34)
    attrs = {"red": g.integers(0, 256, 5000).astype(np.uint8), "radius": g.uniform(0, 1, 5000).astype(np.float32),
             "id": np.arange(5000, dtype=np.uint32), "t": g.integers(-300, 300, 5000).astype(np.int16)}
    faces = g.integers(0, 5000, (2000, 3))
    write_ply(tmp_path / "c.ply", p, n, attrs, faces)
    for args, options in (([], dict()), (["--max-error", "0.2", "--keep-order"], dict(max_error=0.2, keep_order=True)),
                          (["--position-error", "0.001"], dict(position_error=0.001))):
        run_cli(cli, "encode", tmp_path / "c.ply", "-o", tmp_path / "c.uvc", "--quiet", *args)
        cli_bytes = (tmp_path / "c.uvc").read_bytes()
        assert uvcodec.encode_cloud(p, n, attributes=attrs, faces=faces, **options) == cli_bytes, args
        (tmp_path / "c.uvc").unlink()


def assert_info_is_stat(cli, tmp_path, data, layout):
    """info(data) is `uvc stat --json` of the file ("file" aside), then one more key named after the layout."""
    (tmp_path / "f.uvc").write_bytes(data)
    stat = json.loads(run_cli(cli, "stat", tmp_path / "f.uvc", "--json"))
    assert stat.pop("file") == str(tmp_path / "f.uvc")
    inf = uvcodec.info(data)
    assert list(inf) == [*stat, layout] and isinstance(inf.pop(layout), dict)
    assert inf == stat


def test_cloud_info_is_uvc_stat_json(cli, tmp_path):
    p = unit_vectors(3000, seed=35)
    assert_info_is_stat(cli, tmp_path, uvcodec.encode_cloud(p, p, attributes={"red": np.arange(3000, dtype=np.uint16)}), "cloud")
    assert_info_is_stat(cli, tmp_path, uvcodec.encode_cloud(p.astype(np.float64), p, faces=[[0, 1, 2], [2, 3, 4, 5]], position_error=1e-4,
                                                            keep_order=True), "cloud")


def test_image_info_is_uvc_stat_json(cli, tmp_path):
    y, x = np.mgrid[0:50, 0:70] / 30.0
    n = np.stack([0.3 * np.sin(5 * x), 0.3 * np.cos(4 * y), np.ones_like(x)], -1)
    for data in (uvcodec.encode_image(n.astype(np.float32), mask=x + y < 3, max_error=0.05),
                 uvcodec.encode_image(np.round((n + 1) * 127.5).astype(np.uint8), lossless=True, channels=["X", "Y", "Z"], origin=(3, 4)),
                 uvcodec.encode_image(n.astype(np.float16), max_error=0.3, display_window=(0, 0, 100, 100))):
        assert_info_is_stat(cli, tmp_path, data, "image")


def test_each_decodes_the_others_cloud_files(cli, tmp_path):
    g = np.random.default_rng(36)
    p = g.uniform(-1, 1, (2000, 3)).astype(np.float32)
    n = unit_vectors(2000, seed=36)
    red = g.integers(0, 256, 2000).astype(np.uint8)
    write_ply(tmp_path / "c.ply", p, n, {"red": red})
    run_cli(cli, "encode", tmp_path / "c.ply", "-o", tmp_path / "cli.uvc", "--quiet", "--keep-order", "--max-error", "0.1")
    c = uvcodec.decode_cloud((tmp_path / "cli.uvc").read_bytes())
    assert np.array_equal(c["positions"], p) and np.array_equal(c["red"], red)
    assert angles_deg(n, c["normals"]).max() <= 0.1
    (tmp_path / "py.uvc").write_bytes(uvcodec.encode_cloud(p, n, attributes={"red": red}, keep_order=True, max_error=0.1))
    run_cli(cli, "decode", tmp_path / "py.uvc", "-o", tmp_path / "py.ply")
    run_cli(cli, "decode", tmp_path / "cli.uvc", "-o", tmp_path / "cli.ply")
    assert (tmp_path / "py.ply").read_bytes() == (tmp_path / "cli.ply").read_bytes()
