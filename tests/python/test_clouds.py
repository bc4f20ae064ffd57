"""Round trips of point clouds through uvcodec.encode_cloud / decode_cloud (format 1.1, layout 2): positions
exact (or within position_error), normals within the bound, attributes bit for bit, the order, faces,
comments, bad arguments and damaged bytes."""
import numpy as np
import pytest

import uvcodec
from uvcodec import Code, Error
from conftest import angles_deg, assert_damaged_bytes_raise, unit_vectors


def cloud(n=20000, seed=0, dtype=np.float32):
    """Points on a bumpy sphere with their normals (so that neighbours predict each other)."""
    d = unit_vectors(n, seed=seed, dtype=np.float64)
    p = d * (1 + 0.05 * np.sin(8 * d[:, :1]))
    return p.astype(dtype), d.astype(np.float32)  # roughly the surface normal


ATTRIBUTE_DTYPES = [np.int8, np.uint8, np.int16, np.uint16, np.int32, np.uint32, np.float32, np.float64]


def attributes(n, seed=1):
    g = np.random.default_rng(seed)
    out = {}
    for t in ATTRIBUTE_DTYPES:
        if np.dtype(t).kind == "f":
            a = g.standard_normal(n).astype(t)
            a[:3] = (np.nan, -0.0, np.inf)
        else:
            info = np.iinfo(t)
            a = g.integers(info.min, info.max, n, dtype=t, endpoint=True)
        out[f"a_{np.dtype(t).name}"] = a
    return out


def same_bits(a, b):
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("keep_order", [True, False])
def test_round_trip(dtype, keep_order):
    p, nrm = cloud(dtype=dtype)
    attrs = attributes(len(p))
    data, perm = uvcodec.encode_cloud(p, nrm, attributes=attrs, max_error=0.3, keep_order=keep_order, return_permutation=True)
    c = uvcodec.decode_cloud(data)
    inf = uvcodec.info(data)
    assert list(c) == ["positions", "normals", *attrs]
    assert perm.dtype == np.uint64 and np.array_equal(np.sort(perm), np.arange(len(p), dtype=np.uint64))
    if keep_order:
        assert np.array_equal(perm, np.arange(len(p), dtype=np.uint64))
    assert same_bits(c["positions"], p[perm])
    assert c["normals"].dtype == np.float32 and c["normals"].shape == nrm.shape
    e = angles_deg(nrm[perm], c["normals"])
    assert e.max() <= inf["declared_max_error_deg"] <= 0.3
    for k, v in attrs.items():
        assert same_bits(c[k], v[perm]), k
    for a in c.values():
        assert a.flags.owndata and a.flags.c_contiguous and a.flags.writeable
    assert inf["layout"] == "cloud" and inf["count"] == len(p) and inf["order"] == ("input" if keep_order else "coding")
    assert inf["position_type"] == ("float" if dtype == np.float32 else "double") and inf["properties"] == len(attrs)
    assert [a["dtype"] for a in inf["cloud"]["attributes"]] == [np.dtype(t).name for t in ATTRIBUTE_DTYPES]
    assert inf["cloud"]["columns"] == ["x", "y", "z", "nx", "ny", "nz", *attrs]


def test_default_bound_and_reorder():
    p, nrm = cloud(5000, seed=2)
    data = uvcodec.encode_cloud(p, nrm)
    inf = uvcodec.info(data)
    assert inf["requested_max_error_deg"] == 0.5 and inf["order"] == "coding" and inf["declared_max_error_deg"] <= 0.5


@pytest.mark.parametrize("position_error", [1e-3, 1e-5])
def test_position_error(position_error):
    p, nrm = cloud(10000, seed=3, dtype=np.float64)
    data, perm = uvcodec.encode_cloud(p, nrm, position_error=position_error, return_permutation=True)
    c = uvcodec.decode_cloud(data)
    inf = uvcodec.info(data)
    d = np.abs(c["positions"] - p[perm]).max()
    assert d <= inf["max_position_error"] <= position_error and inf["position_error"] == position_error
    assert len(data) < len(uvcodec.encode_cloud(p, nrm))


def test_position_dtypes_stored_as_the_float_that_holds_them():
    p, nrm = cloud(500, seed=4)
    ints = np.round(p * 1000).astype(np.int32)
    for a, want in ((ints.astype(np.int16), np.float32), (ints, np.float64), (p.astype(np.float16), np.float32), (p.tolist(), np.float64),
                    (np.asfortranarray(p), np.float32)):
        c = uvcodec.decode_cloud(uvcodec.encode_cloud(a, nrm, keep_order=True))
        assert c["positions"].dtype == want and np.array_equal(c["positions"], np.asarray(a, dtype=want))


def test_invalid_normals_come_back_bit_for_bit():
    p, nrm = cloud(2000, seed=5)
    nrm[10] = np.nan
    nrm[11] = 0
    nrm[12] = (np.inf, 1, 0)
    data = uvcodec.encode_cloud(p, nrm, keep_order=True)
    c = uvcodec.decode_cloud(data)
    assert uvcodec.info(data)["invalid_count"] == 3
    assert same_bits(c["normals"][10:13], nrm[10:13])


def test_faces_move_with_the_points():
    p, nrm = cloud(3000, seed=6)
    g = np.random.default_rng(6)
    tris = g.integers(0, len(p), (4000, 3))
    data, perm = uvcodec.encode_cloud(p, nrm, faces=tris, return_permutation=True)
    c = uvcodec.decode_cloud(data)
    assert c["faces"].dtype == np.uint32 and c["faces"].shape == tris.shape and c["faces"].flags.owndata
    # stored point i is input point perm[i]: a face's stored indices name the same input points
    assert np.array_equal(perm[c["faces"]], tris)
    assert uvcodec.info(data)["faces"] == 4000
    polys = [[0, 1, 2], [3, 4, 5, 6], list(range(300))]
    c = uvcodec.decode_cloud(uvcodec.encode_cloud(p, nrm, faces=polys, keep_order=True))
    assert isinstance(c["faces"], list) and [f.tolist() for f in c["faces"]] == polys
    assert "faces" not in uvcodec.decode_cloud(uvcodec.encode_cloud(p, nrm))


def test_comments_in_info():
    p, nrm = cloud(100, seed=7)
    text = "made by a test\nscanner: \udcff raw byte"
    inf = uvcodec.info(uvcodec.encode_cloud(p, nrm, comments=text))
    assert inf["cloud"]["comments"] == text
    assert uvcodec.info(uvcodec.encode_cloud(p, nrm))["cloud"]["comments"] == ""


def test_same_bytes_for_any_thread_count():
    p, nrm = cloud(30000, seed=8)
    attrs = {"red": np.arange(len(p), dtype=np.uint8)}
    ref = uvcodec.encode_cloud(p, nrm, attributes=attrs, threads=1)
    back = uvcodec.decode_cloud(ref, threads=1)
    for t in (2, 8):
        assert uvcodec.encode_cloud(p, nrm, attributes=attrs, threads=t) == ref
        got = uvcodec.decode_cloud(ref, threads=t)
        assert all(same_bits(got[k], back[k]) for k in back)


def test_empty_cloud():
    c = uvcodec.decode_cloud(uvcodec.encode_cloud(np.zeros((0, 3)), np.zeros((0, 3)), attributes={"r": np.zeros(0, np.uint8)}))
    assert c["positions"].shape == (0, 3) and c["normals"].shape == (0, 3) and c["r"].shape == (0,)


def test_set_functions_read_cloud_files():
    p, nrm = cloud(1000, seed=9)
    data = uvcodec.encode_cloud(p, nrm)
    assert np.array_equal(uvcodec.decode(data), uvcodec.decode_cloud(data)["normals"])


def raises_argument(call, *args, **kwargs):
    with pytest.raises(Error) as e:
        call(*args, **kwargs)
    assert e.value.code == Code.ARGUMENT, e.value.message
    return e.value


@pytest.mark.parametrize("shape", [(10, 2), (10, 4), (30,), (10, 3, 1)])
def test_bad_shapes(shape):
    p, nrm = cloud(10)
    raises_argument(uvcodec.encode_cloud, np.ones(shape), nrm)
    raises_argument(uvcodec.encode_cloud, p, np.ones(shape))


@pytest.mark.parametrize("values", [np.zeros(10, np.int64), np.zeros(10, np.uint64), np.zeros(10, np.float16), np.zeros(10, bool),
                                    np.zeros(10, np.complex64), np.zeros(9, np.uint8), np.zeros((10, 3), np.uint8), list(range(10))],
                         ids=["int64", "uint64", "float16", "bool", "complex", "short", "2d", "list-of-int"])
def test_attribute_dtypes_and_shapes_refused(values):
    p, nrm = cloud(10)
    raises_argument(uvcodec.encode_cloud, p, nrm, attributes={"a": values})


@pytest.mark.parametrize("name", ["positions", "normals", "faces", "x", "nz", "", 5, "a\0b", "n" * 300])
def test_attribute_names_refused(name):
    p, nrm = cloud(10)
    raises_argument(uvcodec.encode_cloud, p, nrm, attributes={name: np.zeros(10, np.uint8)})


def test_byte_order_of_attributes_is_values_not_bits():
    p, nrm = cloud(10)
    big = np.arange(10, dtype=">u2")
    c = uvcodec.decode_cloud(uvcodec.encode_cloud(p, nrm, attributes={"a": big}, keep_order=True))
    assert c["a"].dtype == np.uint16 and np.array_equal(c["a"], big)


@pytest.mark.parametrize("options", [dict(max_error=0.0), dict(max_error=181.0), dict(max_error=float("nan")), dict(position_error=-1.0),
                                     dict(position_error=float("inf")), dict(threads=-1), dict(faces=[[0, 1, 10]]), dict(faces=[[0, -1, 2]]),
                                     dict(faces=np.zeros((3, 3), np.float32)), dict(faces=5), dict(comments=b"bytes"), dict(comments="a\0b"),
                                     dict(attributes=[("a", np.zeros(10))])])
def test_options_refused(options):
    p, nrm = cloud(10)
    raises_argument(uvcodec.encode_cloud, p, nrm, **options)


def test_counts_must_match():
    p, nrm = cloud(10)
    raises_argument(uvcodec.encode_cloud, p, nrm[:9])


def test_damaged_bytes_raise_error():
    p, nrm = cloud(3000, seed=10)
    data = uvcodec.encode_cloud(p, nrm, attributes={"red": np.zeros(len(p), np.uint8)}, faces=[[0, 1, 2]])
    assert_damaged_bytes_raise(data, uvcodec.decode_cloud)


def test_other_layouts_are_not_clouds():
    with pytest.raises(Error) as e:
        uvcodec.decode_cloud(uvcodec.encode(unit_vectors(100)))
    assert e.value.code == Code.UNSUPPORTED
