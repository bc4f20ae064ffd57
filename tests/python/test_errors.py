"""uvcodec.Error: bad shapes and arguments, invalid vectors, damaged bytes, unknown versions."""
import numpy as np
import pytest

import uvcodec
from uvcodec import Code, Error
from conftest import unit_vectors


def raises(code, call, *args, **kwargs):
    with pytest.raises(Error) as info:
        call(*args, **kwargs)
    e = info.value
    assert isinstance(e, ValueError) and e.code == code, f"{e!r}"
    assert e.message and str(e).startswith(e.message)
    return e


@pytest.mark.parametrize("shape", [(10, 2), (10, 4), (10, 3, 1), (30,), (), (3, 10)])
def test_bad_shapes(shape):
    e = raises(Code.ARGUMENT, uvcodec.encode, np.ones(shape, np.float32))
    assert "(N, 3)" in e.message and str(shape) in e.message
    raises(Code.ARGUMENT, uvcodec.file_order, uvcodec.encode(unit_vectors(10)), np.ones(shape))


@pytest.mark.parametrize("bad", [np.ones((4, 3), np.complex64), np.array([["a", "b", "c"]]), [[1, 2], [3]], [[1, "x", 2]]],
                         ids=["complex", "strings", "ragged", "object"])
def test_not_float_coordinates(bad):
    with pytest.raises(Error):
        uvcodec.encode(bad)


@pytest.mark.parametrize("value", [np.nan, np.inf, 0.0])
def test_invalid_vectors_need_keep_invalid(value):
    v = unit_vectors(100, seed=2)
    v[17] = value
    v[60] = value
    for options in (dict(), dict(max_error=0.5)):
        e = raises(Code.INPUT, uvcodec.encode, v, **options)
        assert "2" in e.message and "17" in e.message  # how many, and the first index
        uvcodec.encode(v, keep_invalid=True, **options)


def test_float64_beyond_float32_is_invalid():
    v = unit_vectors(10, dtype=np.float64)
    v[4] = (1e300, 0, 0)  # inf once in float32, as the CLI reads a float64 .npy
    raises(Code.INPUT, uvcodec.encode, v)


@pytest.mark.parametrize("options", [dict(bits=7), dict(bits=33), dict(quantizer="sf", bits=40), dict(window_bits=21),
                                     dict(max_error=200.0)])
def test_options_the_library_refuses(options):
    e = raises(Code.ARGUMENT, uvcodec.encode, unit_vectors(100), **options)
    assert "range" in e.message


@pytest.mark.parametrize("options", [dict(quantizer="rings"), dict(bits=-1), dict(bits=16.5), dict(window_bits=-2), dict(threads=-1),
                                     dict(max_error=0.0), dict(max_error=-1.0), dict(max_error=float("nan")), dict(margin=-0.5)])
def test_options_refused_before_the_call(options):
    raises(Code.ARGUMENT, uvcodec.encode, unit_vectors(100), **options)


def test_bound_below_what_the_codec_meets():
    raises(Code.BOUND, uvcodec.encode, unit_vectors(100), max_error=1e-6)


@pytest.fixture(scope="module")
def files():
    v = unit_vectors(5000, seed=11)
    return [uvcodec.encode(v), uvcodec.encode(v, max_error=0.1)]


def test_truncated_files(files):
    for data in files:
        for size in (len(data) - 1, len(data) // 2, 70, 9):
            raises(Code.TRUNCATED, uvcodec.decode, data[:size])
            raises(Code.TRUNCATED, uvcodec.info, data[:size])


def test_flipped_bits(files):
    for data in files:
        for offset in (len(data) // 2, len(data) - 3, 30):  # payload, last chunk, header field
            bad = bytearray(data)
            bad[offset] ^= 0x10
            e = raises(Code.CORRUPT, uvcodec.decode, bytes(bad))
            assert "checksum" in e.message


def test_not_uvc_bytes():
    for data in (b"", b"hello, world" * 10, np.zeros(100, np.uint8)):
        e = pytest.raises(Error, uvcodec.decode, data).value
        assert e.code in (Code.NOT_UVC, Code.TRUNCATED)
    raises(Code.NOT_UVC, uvcodec.info, b"PK\x03\x04" + bytes(100))


def test_unknown_major_version(files):
    for data in files:
        bad = bytearray(data)
        bad[8] = 2  # format/SPEC.md: byte 8 is the major version, checked before anything after it
        e = raises(Code.VERSION, uvcodec.decode, bytes(bad))
        assert "2" in e.message
        raises(Code.VERSION, uvcodec.info, bytes(bad))


def test_data_that_is_not_bytes():
    for data in (5, "a string", [1, 2, 3], np.zeros((10, 10), np.uint8)[:, ::2]):
        raises(Code.ARGUMENT, uvcodec.decode, data)


def test_file_order_of_other_vectors(files):
    raises(Code.ARGUMENT, uvcodec.file_order, files[0], unit_vectors(4999))
    raises(Code.ARGUMENT, uvcodec.file_order, files[0], unit_vectors(5000, seed=12))


def test_error_text_names_the_code(files):
    e = raises(Code.TRUNCATED, uvcodec.decode, files[0][:100])
    assert str(e) == e.message + " (truncated)"
    assert repr(e).startswith("Error(")
