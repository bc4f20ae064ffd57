"""Round trips of normal maps through uvcodec.encode_image / decode_image (format 1.1, layout 1): every pixel
type, the bound checked on the returned arrays, the mask and the pixels without a normal restored exactly,
the description in info(), bad arguments and damaged bytes."""
import numpy as np
import pytest

import uvcodec
from uvcodec import Code, Error
from conftest import angles_deg, assert_damaged_bytes_raise


def normal_map(h=96, w=128, seed=0):
    """A smooth tangent-space normal map with some noise, float32 unit vectors, and a disc mask."""
    g = np.random.default_rng(seed)
    y, x = np.mgrid[0:h, 0:w] / 50.0
    n = np.stack([0.3 * np.sin(7 * x), 0.3 * np.cos(5 * y), np.ones_like(x)], -1) + 0.02 * g.standard_normal((h, w, 3))
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    mask = (x - 1.2) ** 2 + (y - 0.9) ** 2 < 0.7
    return n.astype(np.float32), mask


def codes(n, dtype):
    m = np.iinfo(dtype).max
    return np.round((n.astype(np.float64) + 1) / 2 * m).astype(dtype)


def as_normal(values):
    """What a pixel's components mean: floats as they are, codes v as 2 v / M - 1."""
    if values.dtype.kind == "u":
        return values.astype(np.float64) * (2.0 / np.iinfo(values.dtype).max) - 1
    return values.astype(np.float64)


def angles(reference, decoded):
    """The library's measure: float pixels compared as their float32 values (conftest.angles_deg),
    codes as 2 v / M - 1 in double."""
    if reference.dtype.kind != "u":
        return angles_deg(reference, as_normal(decoded))
    a, b = as_normal(reference), as_normal(decoded)
    a /= np.linalg.norm(a, axis=-1, keepdims=True)
    return np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.einsum("ij,ij->i", a, b)))


def check(n, mask, data, dtype):
    back, m = uvcodec.decode_image(data)
    inf = uvcodec.info(data)
    assert back.shape == n.shape and back.dtype == dtype and m.shape == n.shape[:2] and m.dtype == np.bool_
    assert np.array_equal(m, mask)
    e = angles(n[mask], back[mask])
    assert 0 <= e.max() <= inf["declared_max_error_deg"]
    assert np.array_equal(back[~mask], n[~mask])  # pixels without a normal: as they were, bit for bit
    for a in (back, m):
        assert a.flags.owndata and a.flags.c_contiguous and a.flags.writeable
    return back, inf


@pytest.mark.parametrize("max_error", [1.0, 0.2, 0.06, 0.01])
def test_float32_round_trip_within_the_bound(max_error):
    n, mask = normal_map()
    n[~mask] = 0
    data = uvcodec.encode_image(n, mask=mask, max_error=max_error)
    _, inf = check(n, mask, data, np.float32)
    assert inf["layout"] == "image" and inf["codec"] == "predictive-image" and inf["format_version"] == "1.1"
    assert 0 < inf["declared_max_error_deg"] <= max_error
    assert (inf["width"], inf["height"], inf["count"]) == (128, 96, 128 * 96)
    assert inf["invalid_count"] == (~mask).sum() and inf["image"]["valid_count"] == mask.sum()
    assert inf["pixel_type"] == "float" and not inf["lossless"]


def test_floats_gives_float32_normals_and_zero_where_the_mask_is_false():
    n, mask = normal_map(seed=1)
    u8 = codes(n, np.uint8)
    data = uvcodec.encode_image(u8, mask=mask, max_error=0.5)
    xyz, m = uvcodec.decode_image(data, floats=True)
    values, _ = uvcodec.decode_image(data)
    assert xyz.dtype == np.float32 and xyz.shape == n.shape and np.array_equal(m, mask)
    assert np.array_equal(xyz[~mask], np.zeros(((~mask).sum(), 3), np.float32))
    assert np.allclose(xyz[mask], as_normal(values[mask]), atol=1e-6)


def test_float16_round_trip():
    n, mask = normal_map(seed=2)
    h = n.astype(np.float16)
    h[~mask] = np.float16(0.5)
    data = uvcodec.encode_image(h, mask=mask, max_error=0.2)
    check(h, mask, data, np.float16)
    assert uvcodec.info(data)["pixel_type"] == "half"


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16])
def test_codes_lossless_and_lossy(dtype):
    n, mask = normal_map(seed=3)
    c = codes(n, dtype)
    c[~mask] = 7
    lossless = uvcodec.encode_image(c, mask=mask, lossless=True)
    back, inf = check(c, mask, lossless, dtype)
    assert np.array_equal(back, c) and inf["lossless"]
    lossy = uvcodec.encode_image(c, mask=mask, max_error=0.5)
    check(c, mask, lossy, dtype)
    assert len(lossy) < len(lossless)


def test_no_mask_means_every_pixel():
    n, _ = normal_map(40, 30, seed=4)
    data = uvcodec.encode_image(n, max_error=0.1)
    back, m = uvcodec.decode_image(data)
    assert m.all() and angles_deg(n.reshape(-1, 3), back.reshape(-1, 3)).max() <= 0.1


def test_alpha_is_carried():
    n, mask = normal_map(50, 60, seed=5)
    rgba = np.concatenate([n, np.ones(n.shape[:2] + (1,), np.float32)], -1)
    rgba[~mask] = (0, 0, 0, 0)
    data = uvcodec.encode_image(rgba, mask=mask, max_error=0.1)
    back, m = uvcodec.decode_image(data)
    assert back.shape == (50, 60, 4) and np.array_equal(m, mask)
    assert np.array_equal(back[..., 3][mask], np.ones(mask.sum(), np.float32)) and np.array_equal(back[~mask], rgba[~mask])
    assert angles_deg(rgba[..., :3][mask], back[..., :3][mask]).max() <= 0.1
    inf = uvcodec.info(data)
    assert inf["image"]["alpha"] and inf["image"]["alpha_value"] == 1.0 and inf["channels"] == "R,G,B,A"
    rgba[0, 0, 3] = 0.5  # a valid pixel with another alpha
    mask[0, 0] = True
    with pytest.raises(Error) as e:
        uvcodec.encode_image(rgba, mask=mask, max_error=0.1)
    assert e.value.code == Code.INPUT


def test_views_are_read_in_place_and_other_layouts_copied():
    n, mask = normal_map(64, 48, seed=6)
    ref = uvcodec.encode_image(n, mask=mask, max_error=0.1)
    wide = np.zeros((64, 48, 4), np.float32)
    wide[..., :3] = n
    big = np.zeros((128, 96, 3), np.float32)
    big[::2, ::2] = n
    for a in (wide[..., :3], big[::2, ::2], np.asfortranarray(n), n[::-1][::-1], n.astype(np.float64), n.tolist()):
        assert uvcodec.encode_image(a, mask=mask, max_error=0.1) == ref
    for view in (wide[..., :3], big[::2, ::2]):
        assert np.shares_memory(uvcodec._as_pixels(view)[0], view)
    assert not np.shares_memory(uvcodec._as_pixels(n[:, ::-1])[0], n)
    for m in (mask.astype(np.uint8), mask.astype(np.float32), mask.tolist(), np.asfortranarray(mask)):
        assert uvcodec.encode_image(n, mask=m, max_error=0.1) == ref


def test_same_bytes_for_any_thread_count():
    n, mask = normal_map(512, 600, seed=7)
    ref = uvcodec.encode_image(n, mask=mask, max_error=0.05, threads=1)
    back = uvcodec.decode_image(ref, threads=1)
    for t in (2, 8):
        assert uvcodec.encode_image(n, mask=mask, max_error=0.05, threads=t) == ref
        got = uvcodec.decode_image(ref, threads=t)
        assert np.array_equal(got[0], back[0]) and np.array_equal(got[1], back[1])


def test_description_and_metadata_in_info():
    n, mask = normal_map(20, 30, seed=8)
    desc = dict(space="tangent", flip_y=True, color_encoded=False, channels=["N.x", "N.y", "N.z"], layer="normals", part=2,
                origin=(5, -3), display_window=(0, -10, 64, 40), metadata=b"\x00attributes\xff")
    data = uvcodec.encode_image(n, mask=mask, max_error=0.1, **desc)
    inf = uvcodec.info(data)
    image = inf["image"]
    for k, v in desc.items():
        assert image[k] == (tuple(v) if isinstance(v, tuple) else v), k
    assert inf["data_window"] == [5, -3, 30, 20] and inf["display_window"] == [0, -10, 64, 40]
    assert inf["channels"] == "N.x,N.y,N.z"
    assert image["dtype"] == "float32" and image["background"] in ("constant", "per-pixel")
    # The description passed back re-encodes alike.
    again = {k: image[k] for k in desc}
    assert uvcodec.encode_image(n, mask=mask, max_error=0.1, **again) == data
    plain = uvcodec.info(uvcodec.encode_image(n, mask=mask, max_error=0.1))["image"]
    assert plain["space"] == "unknown" and plain["channels"] == ["R", "G", "B"] and plain["metadata"] == b""
    assert plain["origin"] == (0, 0) and plain["display_window"] == (0, 0, 30, 20)


def test_set_functions_read_image_files():
    n, mask = normal_map(16, 24, seed=9)
    data = uvcodec.encode_image(n, mask=mask, max_error=0.1)
    xyz = uvcodec.decode(data)  # one vector per pixel, row-major, as decode_image(floats=True)
    assert np.array_equal(xyz, uvcodec.decode_image(data, floats=True)[0].reshape(-1, 3))


@pytest.mark.parametrize("shape", [(10, 3), (4, 4, 2), (4, 4, 5), (2, 2, 2, 3), (0, 4, 3)])
def test_bad_shapes(shape):
    with pytest.raises(Error) as e:
        uvcodec.encode_image(np.ones(shape, np.float32), max_error=0.1)
    assert e.value.code == Code.ARGUMENT


@pytest.mark.parametrize("bad", [dict(dtype=np.int16), dict(dtype=np.int32), dict(dtype=np.complex64), dict(dtype=bool), dict(dtype=object)],
                         ids=["int16", "int32", "complex", "bool", "object"])
def test_pixel_dtypes_refused(bad):
    with pytest.raises(Error) as e:
        uvcodec.encode_image(np.ones((4, 4, 3), **bad), max_error=0.1)
    assert e.value.code == Code.ARGUMENT


@pytest.mark.parametrize("options", [dict(), dict(max_error=0.0), dict(max_error=90.0), dict(max_error=-1.0), dict(max_error=float("nan")),
                                     dict(max_error=0.1, space="object"), dict(max_error=0.1, channels=["x", "y"]),
                                     dict(max_error=0.1, channels="xyz"), dict(max_error=0.1, layer="x" * 300),
                                     dict(max_error=0.1, channels=["a" * 64, "b", "c"]), dict(max_error=0.1, origin=(1,)),
                                     dict(max_error=0.1, display_window=(0, 0, -1, 5)), dict(max_error=0.1, threads=-1),
                                     dict(lossless=True), dict(max_error=0.1, color_encoded=True, part=-1)])
def test_options_refused(options):
    n, _ = normal_map(8, 8)
    with pytest.raises(Error) as e:
        uvcodec.encode_image(n, **options)
    assert e.value.code == Code.ARGUMENT, e.value.message


def test_mask_of_another_shape():
    n, mask = normal_map(8, 10)
    with pytest.raises(Error) as e:
        uvcodec.encode_image(n, mask=mask.T, max_error=0.1)
    assert e.value.code == Code.ARGUMENT and "shape" in e.value.message


def test_invalid_pixels_need_the_mask():
    n, mask = normal_map(8, 10)
    n[3, 4] = np.nan
    with pytest.raises(Error) as e:
        uvcodec.encode_image(n, max_error=0.1)
    assert e.value.code == Code.INPUT
    mask[3, 4] = False
    uvcodec.encode_image(n, mask=mask, max_error=0.1)


def test_damaged_bytes_raise_error():
    n, mask = normal_map(40, 50, seed=10)
    data = uvcodec.encode_image(n, mask=mask, max_error=0.1)
    assert_damaged_bytes_raise(data, uvcodec.decode_image)


def test_other_layouts_are_not_images():
    v = np.random.default_rng(11).standard_normal((100, 3)).astype(np.float32)
    with pytest.raises(Error) as e:
        uvcodec.decode_image(uvcodec.encode(v))
    assert e.value.code == Code.UNSUPPORTED


# ---- fixed-rate tiles (format 1.2) ----------------------------------------------------------------

@pytest.mark.parametrize("dtype,quantizer,tile", [(np.float32, "oct", 16), (np.float16, "sf", 8), (np.uint8, "oct", 32)])
def test_tiles_round_trip_and_each_tile_decodes_alone(dtype, quantizer, tile):
    n, mask = normal_map(h=45, w=70)  # tiles of the last row and column are partial
    n[~mask] = 0
    src = n.astype(dtype) if dtype != np.uint8 else codes(n, np.uint8)
    data = uvcodec.encode_image(src, mask=mask, tile=tile, bits=14, quantizer=quantizer)
    back, inf = check(src, mask, data, dtype)
    assert inf["codec"] == "fixed-rate-tiles" and inf["tile_size"] == tile and inf["bits"] == 14
    assert inf["quantizer"] == quantizer and inf["format_version"] == "1.2"
    for ty in range(-(-45 // tile)):
        for tx in range(-(-70 // tile)):
            v, m = uvcodec.decode_image_tile(data, tx, ty)
            region = (slice(ty * tile, (ty + 1) * tile), slice(tx * tile, (tx + 1) * tile))
            assert np.array_equal(m, mask[region])
            assert np.array_equal(v, back[region])  # bit for bit (the background is constant here)
    f, _ = uvcodec.decode_image_tile(data, 0, 0, floats=True)
    assert f.dtype == np.float32 and f.shape[2] == 3


def test_tiles_refusals():
    n, mask = normal_map(h=20, w=20)
    for kw in ({"tile": 12}, {"tile": 4}, {"tile": 512}, {"tile": True}, {"tile": 16, "max_error": 0.5},
               {"tile": 16, "lossless": True}, {"tile": 16, "quantizer": "hex"}, {"tile": 16, "bits": 40}):
        with pytest.raises(Error) as e:
            uvcodec.encode_image(n, **kw)
        assert e.value.code == Code.ARGUMENT, kw
    data = uvcodec.encode_image(n, tile=16)
    with pytest.raises(Error) as e:
        uvcodec.decode_image_tile(data, 2, 0)
    assert e.value.code == Code.ARGUMENT
    with pytest.raises(Error) as e:
        uvcodec.decode_image_tile(uvcodec.encode_image(n, max_error=0.5), 0, 0)
    assert e.value.code == Code.UNSUPPORTED
    with pytest.raises(Error):
        uvcodec.decode_image_tile(data[:-3], 0, 0)


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16])
def test_correlated_noise_takes_the_linear_predictor(dtype):
    """x noise that y follows (brushed metal): the 1.3 linear predictor codes it (payload version 2),
    bit for bit in lossless, within the bound otherwise, smaller than the same map with y's noise
    drawn independently."""
    g = np.random.default_rng(7)
    e = 0.08 * g.standard_normal((64, 96))
    follow = np.stack([e, 0.7 * e, np.ones_like(e)], -1)
    own = np.stack([e, 0.7 * g.permutation(e.ravel()).reshape(e.shape), np.ones_like(e)], -1)
    sizes = {}
    for name, n in (("follow", follow), ("own", own)):
        v = codes(n / np.linalg.norm(n, axis=-1, keepdims=True), dtype)
        data = uvcodec.encode_image(v, lossless=True)
        assert np.array_equal(uvcodec.decode_image(data)[0], v)
        sizes[name] = len(data)
        if name == "follow":
            # the linear predictor needs 1.3; the newest writer may also code it as token stripes (1.4)
            assert uvcodec.info(data)["format_version"] in ("1.3", "1.4")
            old = uvcodec.encode_image(v, lossless=True, format_version="1.3")
            assert uvcodec.info(old)["format_version"] == "1.3"
            assert np.array_equal(uvcodec.decode_image(old)[0], v)
            bounded = uvcodec.encode_image(v, max_error=0.2)
            check(v, np.ones(v.shape[:2], bool), bounded, dtype)
            assert uvcodec.info(bounded)["declared_max_error_deg"] <= 0.2
    assert sizes["follow"] < 0.8 * sizes["own"]


def test_format_version_writes_what_older_readers_decode():
    """format_version: the file says at most that version; 1.3 and 1.4 give the same pixels (the
    same decisions, coded with the adaptive coder or as token stripes); a bad version is refused."""
    v = codes(normal_map(384, 512, 31)[0], np.uint8)
    files = {ver: uvcodec.encode_image(v, max_error=0.5, format_version=ver) for ver in ("1.1", "1.3", "1.4")}
    for ver, data in files.items():
        assert tuple(map(int, uvcodec.info(data)["format_version"].split("."))) <= tuple(map(int, ver.split(".")))
        check(v, np.ones(v.shape[:2], bool), data, np.uint8)
    assert np.array_equal(uvcodec.decode_image(files["1.3"])[0], uvcodec.decode_image(files["1.4"])[0])
    assert uvcodec.encode_image(v, max_error=0.5) == files["1.4"]
    assert uvcodec.info(files["1.4"])["format_version"] == "1.4"  # stripes this large: token stripes
    with pytest.raises(uvcodec.Error) as e:
        uvcodec.encode_image(v, max_error=0.5, format_version="1.5")
    assert e.value.code == uvcodec.Code.ARGUMENT
