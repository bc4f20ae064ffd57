"""uvcodec: 3D unit vectors (normals, ray directions) compressed to a known angular error.

The Python face of uvc (Rousseau & Boubekeur, "Fast Lossy Compression of 3D Unit Vector Sets",
SIGGRAPH Asia 2017, extended with an error-bounded, order-free codec). Arrays in, bytes out, and
back; the bytes are exactly what the ``uvc encode`` command writes, in the container of
format/SPEC.md. Every angle is in degrees.

    import numpy as np, uvcodec
    data, perm = uvcodec.encode(rays, max_error=0.1, return_permutation=True)  # rays: (N, 3)
    back = uvcodec.decode(data)      # (N, 3) float32 in file order: back[i] is rays[perm[i]]
    uvcodec.info(data)               # what `uvc stat --json` prints, as a dict

Sets have no order: the encoder groups the vectors (by window, or by cell), and ``perm`` gives,
for each vector of the file, its index in the input. ``file_order(data, rays)`` recomputes it from
the originals. Failures raise :class:`Error` (a ``ValueError``) with the library's code and
message. The GIL is released while the library works, so threads encode and decode in parallel;
``threads=`` sets the OpenMP threads of one call (0: OpenMP's default), and the bytes do not
depend on it.
"""
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np

from . import _core
from ._errors import Code, Error, argument_error

__all__ = ["encode", "decode", "info", "file_order", "encode_image", "decode_image", "encode_cloud", "decode_cloud",
           "Error", "Code", "FORMAT_VERSION"]

#: The library's version (uvc.h's UVC_VERSION_*).
__version__: str = _core.__version__
#: The newest container version this library writes and reads (format/SPEC.md).
FORMAT_VERSION: str = _core.FORMAT_VERSION


def _as_vectors(vectors: Any, name: str = "vectors") -> np.ndarray:
    """The (N, 3) float32 array the library reads: ``vectors`` itself when it is float32 with packed
    rows (C order, or rows of a wider array such as ``a[:, :3]``), else a C-ordered float32 copy."""
    try:
        a = vectors if isinstance(vectors, np.ndarray) else np.asarray(vectors)
    except (TypeError, ValueError) as e:  # ragged lists
        raise argument_error(f"{name} is not an (N, 3) array: {e}") from None
    if a.ndim != 2 or a.shape[1] != 3:
        raise argument_error(f"{name} must have shape (N, 3), got {a.shape}")
    if a.dtype == np.float32 and a.flags.aligned and (a.shape[0] < 2 or (a.strides[1] == 4 and a.strides[0] >= 12)):
        return a
    if a.dtype.kind not in "biuf":  # complex, strings, objects, dates: not a coordinate
        if a.dtype.kind != "O":
            raise argument_error(f"{name} of dtype {a.dtype} cannot be read as float coordinates")
        try:
            return np.array(a, dtype=np.float32, order="C")
        except (TypeError, ValueError) as e:
            raise argument_error(f"{name} cannot be read as float coordinates: {e}") from None
    with np.errstate(over="ignore"):  # a float64 beyond float32's range becomes inf: refused as invalid
        return np.ascontiguousarray(a, dtype=np.float32)


def _as_bytes(data: Any) -> np.ndarray:
    """A uint8 view (no copy) of a bytes-like object: bytes, bytearray, memoryview, mmap, numpy."""
    try:
        return np.frombuffer(data, dtype=np.uint8)
    except (TypeError, ValueError) as e:
        raise argument_error(f"data must be a contiguous bytes-like object: {e}") from None


def _count(value: Any, name: str) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise argument_error(f"{name} must be an integer, got {value!r}")
    if not 0 <= int(value) <= 0xFFFFFFFF:
        raise argument_error(f"{name} {value} is out of range")
    return int(value)


def _encode_options(max_error: Optional[float], quantizer: str, bits: int, window_bits: Optional[int], mapping: bool, precise: bool,
                    margin: Optional[float], keep_invalid: bool, threads: int) -> Dict[str, Any]:
    """encode()'s options, checked, as the dict the extension turns into uvc_encode_params."""
    if quantizer not in _core.QUANTIZERS:
        raise argument_error(f"unknown quantizer {quantizer!r} (oct or sf)")
    options = {
        "quantizer": _core.QUANTIZERS[quantizer],
        "bits": _count(bits, "bits"),
        "window_bits": -1 if window_bits is None else _count(window_bits, "window_bits"),
        "mapping": bool(mapping),
        "precise": bool(precise),
        "margin": -1.0 if margin is None else float(margin),
        "keep_invalid": bool(keep_invalid),
        "threads": _count(threads, "threads"),
        "max_error": 0.0 if max_error is None else float(max_error),
    }
    if max_error is not None and not options["max_error"] > 0:
        raise argument_error(f"max_error must be a positive angle in degrees, got {max_error!r}")
    if margin is not None and not options["margin"] >= 0:
        raise argument_error(f"margin must be >= 0 (None for the default), got {margin!r}")
    return options


def encode(vectors: Any, *, max_error: Optional[float] = None, quantizer: str = "oct", bits: int = 16,
           window_bits: Optional[int] = None, mapping: bool = True, precise: bool = False, margin: Optional[float] = None,
           keep_invalid: bool = False, threads: int = 0,
           return_permutation: bool = False) -> Union[bytes, Tuple[bytes, np.ndarray]]:
    """Compresses unit vectors into the bytes of a .uvc file (what ``uvc encode`` writes).

    vectors: an (N, 3) array-like of any dtype convertible to float, C or Fortran order. They need
        not be unit length: each is normalized in double. Contiguous float32 is read in place.
    max_error: the largest angle accepted, in degrees (at least 2.5e-5, at most 180). Selects the
        error-bounded, order-free codec: the coarsest cell grid within the bound; the ``quantizer``,
        ``bits``, ``window_bits``, ``mapping``, ``precise`` and ``margin`` options are then ignored.
        None (default): the paper's fixed-rate codec with those options.
    quantizer: "oct" (octahedral, fastest) or "sf" (spherical Fibonacci, about half the error).
    bits: bits per vector of the fixed-rate codec, 8..32.
    window_bits: window key bits, 0..20; None picks 13, fewer for small sets.
    mapping: the uniform mapping of each window onto the sphere (the paper's Eq. 19).
    precise: try the neighbouring cells and keep the one that decodes nearest the input (slower).
    margin: relative safety margin on each window's ratio; None: 0.75, measured best.
    keep_invalid: keep NaN, infinite and zero vectors as "no vector" (stored last, decoded as
        (0, 0, 0)) instead of raising :class:`Error` with ``Code.INPUT``.
    threads: OpenMP threads for this call, 0 for OpenMP's default; the bytes do not depend on it.
    return_permutation: also return, for each vector in file order, its input index (uint64, (N,)).

    The file declares the largest error of its vectors, in degrees, measured while encoding:
    ``info(data)["declared_max_error_deg"]``. Raises :class:`Error` on bad arguments, invalid
    vectors, or a ``max_error`` the codec cannot meet (``Code.BOUND``).
    """
    xyz = _as_vectors(vectors)
    options = _encode_options(max_error, quantizer, bits, window_bits, mapping, precise, margin, keep_invalid, threads)
    perm = np.empty(xyz.shape[0], dtype=np.uint64) if return_permutation else None
    data = _core.encode(xyz, options, perm)
    return (data, perm) if return_permutation else data


def info(data: Any) -> Dict[str, Any]:
    """What a .uvc file holds, checked: the keys and values ``uvc stat --json`` prints (but "file").

    format_version ("1.0"), layout ("set"), codec ("fixed-rate" or "order-free"), count (vectors,
    invalid ones included), invalid_count, quantizer ("oct", "sf" or "rings"), bits, mapping,
    margin, window_bits, windows (fixed rate: windows; order-free: 0), nonempty_windows, blocks
    (order-free only: the payload's blocks), file_bytes, bits_per_vector (everything in the file included), compression_ratio (against 96
    bits), declared_max_error_deg (the bound every valid vector is within, degrees).

    data: bytes-like. Checks every checksum; raises :class:`Error` on damaged or foreign bytes.
    """
    return _core.info(_as_bytes(data))


def decode(data: Any, *, threads: int = 0) -> np.ndarray:
    """Restores the vectors of a .uvc file: an (N, 3) float32 array of unit vectors in file order.

    Row i is input vector ``perm[i]`` (the permutation :func:`encode` returned), within the file's
    declared error in degrees; vectors kept as invalid come last, as (0, 0, 0). The array owns its
    memory. data: bytes-like; the file is checked before anything is written. Raises
    :class:`Error` (``Code.TRUNCATED``, ``CORRUPT``, ``VERSION``, ``NOT_UVC``...) on bad bytes.
    """
    return _core.decode(_as_bytes(data), _count(threads, "threads"))


def file_order(data: Any, vectors: Any, *, threads: int = 0) -> np.ndarray:
    """Recomputes the permutation :func:`encode` returned, from the very vectors it encoded.

    Returns, for each vector in file order, its index in ``vectors`` (uint64, (N,)). Raises
    :class:`Error` with ``Code.ARGUMENT`` when the vectors are not the file's source.
    """
    buf = _as_bytes(data)
    xyz = _as_vectors(vectors)
    perm = np.empty(xyz.shape[0], dtype=np.uint64)
    _core.file_order(buf, xyz, perm, _count(threads, "threads"))
    return perm


def _missing_layout(function: str, layout: str) -> NotImplementedError:
    return NotImplementedError(
        f"uvcodec.{function} needs the container's {layout} layout, which format {FORMAT_VERSION} does not have yet "
        f"(only sets: encode, decode, info, file_order)")


def encode_image(normals: Any, *, mask: Any = None, max_error: Optional[float] = None, threads: int = 0) -> bytes:
    """Compresses an (H, W, 3) normal map, pixels where ``mask`` is False left out, within
    ``max_error`` degrees. Not available yet: raises NotImplementedError (no image layout)."""
    raise _missing_layout("encode_image", "image")


def decode_image(data: Any, *, threads: int = 0) -> Tuple[np.ndarray, np.ndarray]:
    """Restores (normals (H, W, 3) float32, mask (H, W) bool) from :func:`encode_image`'s bytes.
    Not available yet: raises NotImplementedError (no image layout)."""
    raise _missing_layout("decode_image", "image")


def encode_cloud(positions: Any, normals: Any, *, attributes: Optional[Dict[str, Any]] = None, max_error: Optional[float] = None,
                 keep_order: bool = False, threads: int = 0) -> bytes:
    """Compresses a point cloud: positions and named attributes losslessly, normals within
    ``max_error`` degrees. Not available yet: raises NotImplementedError (no cloud layout)."""
    raise _missing_layout("encode_cloud", "cloud")


def decode_cloud(data: Any, *, threads: int = 0) -> Dict[str, np.ndarray]:
    """Restores {"positions", "normals", and each attribute} from :func:`encode_cloud`'s bytes.
    Not available yet: raises NotImplementedError (no cloud layout)."""
    raise _missing_layout("decode_cloud", "cloud")
