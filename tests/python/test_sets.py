"""Round trips of sets through uvcodec: every codec and option, the bound checked on the returned arrays."""
import numpy as np
import pytest

import uvcodec
from conftest import angles_deg, unit_vectors

FIXED = [
    dict(),
    dict(quantizer="sf"),
    dict(quantizer="oct", bits=8),
    dict(quantizer="sf", bits=22, window_bits=9),
    dict(quantizer="oct", bits=32, window_bits=0),
    dict(mapping=False),
    dict(precise=True),
    dict(margin=0.25),
]


def check_round_trip(v, data, perm):
    """decode(data) is v[perm] within the file's declared bound, perm a permutation of the input."""
    back = uvcodec.decode(data)
    inf = uvcodec.info(data)
    assert back.shape == v.shape and back.dtype == np.float32
    assert np.array_equal(np.sort(perm), np.arange(len(v), dtype=np.uint64))
    e = angles_deg(v[perm], back)
    assert inf["count"] == len(v)
    assert 0 < e.max() <= inf["declared_max_error_deg"]
    assert np.allclose(np.linalg.norm(back, axis=1), 1, atol=1e-6)
    return e, inf


@pytest.mark.parametrize("options", FIXED, ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()) or "default")
def test_fixed_rate_round_trip(options):
    v = unit_vectors(50000, seed=3)
    data, perm = uvcodec.encode(v, return_permutation=True, **options)
    _, inf = check_round_trip(v, data, perm)
    assert inf["codec"] == "fixed-rate"
    assert inf["quantizer"] == options.get("quantizer", "oct")
    assert inf["bits"] == options.get("bits", 16)
    assert inf["mapping"] == options.get("mapping", True)
    if "window_bits" in options:
        assert inf["window_bits"] == options["window_bits"]
    assert uvcodec.encode(v, **options) == data  # with or without the permutation, the same bytes


@pytest.mark.parametrize("max_error", [2.0, 0.1, 0.01, 0.001])
def test_order_free_round_trip_within_the_bound(max_error):
    v = unit_vectors(30000, seed=4, dtype=np.float64)
    data, perm = uvcodec.encode(v, max_error=max_error, return_permutation=True)
    e, inf = check_round_trip(v, data, perm)
    assert inf["codec"] == "order-free" and inf["quantizer"] == "rings"
    assert inf["declared_max_error_deg"] <= max_error
    assert e.max() <= max_error


def test_file_order_recomputes_the_permutation():
    v = unit_vectors(20000, seed=5)
    for options in (dict(), dict(max_error=0.5)):
        data, perm = uvcodec.encode(v, return_permutation=True, **options)
        assert np.array_equal(uvcodec.file_order(data, v), perm)


def test_returned_arrays_own_their_memory():
    v = unit_vectors(1000, seed=6)
    data, perm = uvcodec.encode(v, return_permutation=True)
    back = uvcodec.decode(data)
    order = uvcodec.file_order(data, v)
    assert isinstance(data, bytes)
    for a, dtype in ((back, np.float32), (perm, np.uint64), (order, np.uint64)):
        assert a.dtype == dtype and a.flags.owndata and a.flags.c_contiguous and a.flags.writeable


def test_invalid_vectors_kept_come_last_as_zero():
    v = unit_vectors(1000, seed=7)
    bad = [3, 500, 999]
    v[3] = np.nan
    v[500] = (np.inf, 0, 0)
    v[999] = 0
    for options in (dict(), dict(max_error=0.2)):
        data, perm = uvcodec.encode(v, keep_invalid=True, return_permutation=True, **options)
        back = uvcodec.decode(data)
        assert uvcodec.info(data)["invalid_count"] == 3
        assert sorted(perm[-3:].tolist()) == bad
        assert np.array_equal(back[-3:], np.zeros((3, 3), np.float32))
        good = perm[:-3]
        assert angles_deg(v[good], back[:-3]).max() <= uvcodec.info(data)["declared_max_error_deg"]


def test_same_bytes_for_any_thread_count():
    v = unit_vectors(200000, seed=8)
    for options in (dict(), dict(quantizer="sf", bits=20), dict(max_error=0.05)):
        ref = uvcodec.encode(v, threads=1, **options)
        back = uvcodec.decode(ref, threads=1)
        for t in (2, 8):
            assert uvcodec.encode(v, threads=t, **options) == ref
            assert np.array_equal(uvcodec.decode(ref, threads=t), back)


def test_ten_million_vectors():
    n = 10_000_000
    v = unit_vectors(n, seed=9)
    data, perm = uvcodec.encode(v, return_permutation=True)
    back = uvcodec.decode(data)
    assert back.shape == (n, 3)
    assert angles_deg(v[perm], back).max() <= uvcodec.info(data)["declared_max_error_deg"]
    small, perm = uvcodec.encode(v, max_error=0.1, return_permutation=True)
    back = uvcodec.decode(small)
    assert uvcodec.info(small)["count"] == n
    assert angles_deg(v[perm], back).max() <= 0.1


def test_versions():
    assert uvcodec.__version__.count(".") == 2
    # Sets stay 1.0 files and float predictive images 1.1; tiled images are 1.2, and 8 and 16-bit
    # images whose stripes use the linear predictor (payload version 2) what the newest version adds.
    assert uvcodec.info(uvcodec.encode(unit_vectors(10)))["format_version"] == "1.0"
    image = uvcodec.encode_image(unit_vectors(12).reshape(3, 4, 3), max_error=0.5)
    assert uvcodec.info(image)["format_version"] == "1.1" and uvcodec.FORMAT_VERSION == "1.4"


def test_empty_set():
    for options in (dict(), dict(max_error=0.1)):
        data, perm = uvcodec.encode(np.empty((0, 3), np.float32), return_permutation=True, **options)
        assert uvcodec.info(data)["count"] == 0 and perm.shape == (0,)
        assert uvcodec.decode(data).shape == (0, 3)
