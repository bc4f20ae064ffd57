"""What uvcodec.encode takes: any array-like of a float-convertible dtype, any order; float32 with packed
rows is read in place, never copied."""
import tracemalloc

import numpy as np
import pytest

import uvcodec
from uvcodec import _as_vectors
from conftest import angles_deg, unit_vectors


@pytest.fixture(scope="module")
def v64():
    return unit_vectors(20000, seed=21, dtype=np.float64)


def test_dtypes_and_orders_encode_as_their_float32_values(v64):
    v32 = v64.astype(np.float32)
    ref = uvcodec.encode(v32)
    for a in (v64, np.asfortranarray(v32), np.asfortranarray(v64), v32.astype(">f4"), v32.astype(np.longdouble), v32.tolist(),
              np.ascontiguousarray(v32[::-1])[::-1]):
        assert uvcodec.encode(a) == ref


def test_integer_and_half_inputs():
    axes = np.array([[1, 0, 0], [0, -1, 0], [0, 0, 5], [3, 4, 0]], dtype=np.int16)
    data, perm = uvcodec.encode(axes, return_permutation=True)
    assert data == uvcodec.encode(axes.astype(np.float32))
    assert angles_deg(axes[perm], uvcodec.decode(data)).max() <= uvcodec.info(data)["declared_max_error_deg"]
    h = unit_vectors(1000, dtype=np.float16)
    assert uvcodec.encode(h) == uvcodec.encode(h.astype(np.float32))


def test_float32_with_packed_rows_is_not_copied(v64):
    v32 = v64.astype(np.float32)
    assert _as_vectors(v32) is v32
    wide = np.zeros((len(v32), 4), np.float32)
    wide[:, :3] = v32
    view = wide[:, :3]  # rows 16 bytes apart: read with that stride, in place
    every_other = v32[::2]  # rows 24 bytes apart
    for a in (view, every_other):
        assert _as_vectors(a) is a
        assert uvcodec.encode(a) == uvcodec.encode(np.ascontiguousarray(a))
    for copied in (v64, np.asfortranarray(v32), v32[::-1], v32[:, ::-1]):
        out = _as_vectors(copied)
        assert out.dtype == np.float32 and out.flags.c_contiguous and not np.shares_memory(out, copied)


def peak_bytes_of(call):
    """The most memory Python and numpy held at once during call(), beyond what was held before."""
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        before = tracemalloc.get_traced_memory()[0]
        call()
        return tracemalloc.get_traced_memory()[1] - before
    finally:
        tracemalloc.stop()


def test_encode_allocates_no_copy_of_float32_input():
    v32 = unit_vectors(1_000_000, seed=22)
    v64 = v32.astype(np.float64)
    # oct16: the file takes 2 bytes per vector, the input 12: a copy would show as 12 more.
    assert peak_bytes_of(lambda: uvcodec.encode(v32)) < v32.nbytes / 3
    assert peak_bytes_of(lambda: uvcodec.encode(v64)) >= v32.nbytes  # the measure sees a conversion


@pytest.mark.parametrize("wrap", [bytes, bytearray, memoryview, lambda d: np.frombuffer(d, np.uint8)],
                         ids=["bytes", "bytearray", "memoryview", "ndarray"])
def test_decode_takes_any_bytes_like(wrap):
    v = unit_vectors(3000, seed=23)
    data = uvcodec.encode(v)
    ref = uvcodec.decode(data)
    assert np.array_equal(uvcodec.decode(wrap(data)), ref)
    assert uvcodec.info(wrap(data)) == uvcodec.info(data)


def test_one_vector_with_reversed_components_is_read_as_its_values():
    v = np.array([[0.0, 0.6, 0.8]], np.float32)
    reversed_view = np.array([[0.8, 0.6, 0.0, 5.0]], np.float32)[:, 2::-1]  # one row, components 4 bytes backwards
    assert np.array_equal(reversed_view, v)
    assert uvcodec.encode(reversed_view) == uvcodec.encode(v)
