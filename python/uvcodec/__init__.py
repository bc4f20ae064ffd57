"""uvcodec: 3D unit vectors (normals, ray directions) compressed to a known angular error.

The Python face of uvc (Rousseau & Boubekeur, "Fast Lossy Compression of 3D Unit Vector Sets",
SIGGRAPH Asia 2017, extended with an error-bounded, order-free codec and predictive codecs for
normal maps and point clouds). Arrays in, bytes out, and back; the bytes are exactly what the
``uvc encode`` command writes, in the container of format/SPEC.md. Every angle is in degrees.

    import numpy as np, uvcodec
    data, perm = uvcodec.encode(rays, max_error=0.1, return_permutation=True)  # rays: (N, 3)
    back = uvcodec.decode(data)      # (N, 3) float32 in file order: back[i] is rays[perm[i]]
    uvcodec.info(data)               # what `uvc stat --json` prints, as a dict

    img = uvcodec.encode_image(normals, mask=valid, max_error=0.06)   # normals: (H, W, 3)
    normals2, valid2 = uvcodec.decode_image(img)                       # same shape and dtype
    c = uvcodec.decode_cloud(uvcodec.encode_cloud(positions, normals, attributes={"red": r}))
    c["positions"], c["normals"], c["red"]                             # in the file's point order

Sets have no order: the encoder groups the vectors (by window, or by cell), and ``perm`` gives,
for each vector of the file, its index in the input. ``file_order(data, rays)`` recomputes it from
the originals. Images keep their pixel grid; clouds are reordered for coding unless
``keep_order=True`` (``return_permutation=True`` gives the order). Failures raise :class:`Error`
(a ``ValueError``) with the library's code and message. The GIL is released while the library
works, so threads encode and decode in parallel; ``threads=`` sets the OpenMP threads of one call
(0: OpenMP's default), and the bytes do not depend on it.
"""
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from ._errors import Code, Error, argument_error

__all__ = ["encode", "decode", "info", "file_order", "encode_image", "decode_image", "decode_image_tile", "encode_cloud", "decode_cloud",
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
    if a.dtype == np.float32 and a.flags.aligned and (a.shape[0] == 0 or a.strides[1] == 4 and (a.shape[0] < 2 or a.strides[0] >= 12)):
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


def _max_count(value: Any, data: Any) -> int:
    """The output limit of a decode, as ``uvc decode --max-count``: None, the command line's
    default, max(2^24, 64 x the file's bytes); 0, no limit; else at most that many vectors,
    pixels or points (a file declaring more raises :class:`Error` with ``Code.LIMIT`` before
    anything is allocated)."""
    if value is None:
        return max(1 << 24, 64 * len(data))
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or not 0 <= int(value) < 1 << 64:
        raise argument_error(f"max_count must be None or an integer in 0 .. 2^64 - 1, got {value!r}")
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

    Sets: format_version ("1.0"), layout ("set"), codec ("fixed-rate" or "order-free"), count
    (vectors, invalid ones included), invalid_count, quantizer ("oct", "sf" or "rings"), bits,
    mapping, margin, window_bits, windows (fixed rate: windows; order-free: 0), nonempty_windows,
    blocks (order-free only: the payload's blocks), file_bytes, bits_per_vector (everything in the
    file included), compression_ratio (against 96 bits), declared_max_error_deg (the bound every
    valid vector is within, degrees).

    Images (layout "image"): format_version ("1.1"), layout, codec, quantizer, count (pixels),
    invalid_count (pixels without a normal), width, height, data_window and display_window
    ([x, y, width, height]), pixel_type ("float", "half", "uint8", "uint16"), channels ("R,G,B"),
    lossless, file_bytes, bits_per_vector and bits_per_pixel, declared_max_error_deg and
    max_error_deg (the bound). Then "image": a dict of the description under the names of
    :func:`encode_image`'s keywords (space, flip_y, color_encoded, channels, layer, part, origin,
    display_window, metadata: pass them back to re-encode alike) and dtype, valid_count, alpha,
    alpha_value, background ("constant" or "per-pixel": how the pixels without a normal are
    stored) and background_value.

    Clouds (layout "cloud"): format_version, layout, codec, count, invalid_count (points without
    a normal), order ("input" or "coding"), position_type ("float" or "double"), properties,
    faces, file_bytes, bits_per_vector, bits_per_normal, bits_per_position,
    declared_max_error_deg and max_error_deg (measured on the decoded normals),
    requested_max_error_deg, position_error (requested), max_position_error (measured), streams
    (bytes of each stream). Then "cloud": position_dtype, normal_dtype, columns (the source's
    column names in order), attributes ([{"name", "dtype", "column"}]), face_index_count,
    face_property, face_size_dtype, face_index_dtype, comments.

    data: bytes-like. Checks every checksum; raises :class:`Error` on damaged or foreign bytes.
    """
    return _core.info(_as_bytes(data))


def decode(data: Any, *, threads: int = 0, max_count: Optional[int] = None) -> np.ndarray:
    """Restores the vectors of a .uvc file: an (N, 3) float32 array of unit vectors in file order.

    Row i is input vector ``perm[i]`` (the permutation :func:`encode` returned), within the file's
    declared error in degrees; vectors kept as invalid come last, as (0, 0, 0). The array owns its
    memory. data: bytes-like; the file is checked before anything is written. Raises
    :class:`Error` (``Code.TRUNCATED``, ``CORRUPT``, ``VERSION``, ``NOT_UVC``...) on bad bytes.
    max_count: a file declaring more than this many vectors raises :class:`Error` (``Code.LIMIT``)
    before anything is allocated; None (default): max(2^24, 64 x the file's bytes), the command
    line's default; 0: no limit. Set it when the bytes are untrusted and the default is too large.
    """
    b = _as_bytes(data)
    return _core.decode(b, _count(threads, "threads"), _max_count(max_count, b))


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


# ---- images (layout 1) -------------------------------------------------------------------------

def _as_pixels(normals: Any) -> Tuple[np.ndarray, int]:
    """The (H, W, 3 or 4) array the library reads and its pixel type: float32 and float16 as they
    are, uint8 and uint16 as codes (n = 2 v / M - 1); other floats as float32. Read in place when
    its components are packed (C order, or ``a[..., :3]`` of a wider array), else copied."""
    try:
        a = normals if isinstance(normals, np.ndarray) else np.asarray(normals)
    except (TypeError, ValueError) as e:
        raise argument_error(f"normals is not an (H, W, 3) array: {e}") from None
    if a.ndim != 3 or a.shape[2] not in (3, 4):
        raise argument_error(f"normals must have shape (H, W, 3) (or (H, W, 4): alpha), got {a.shape}")
    if a.dtype.kind == "u" and a.dtype.itemsize in (1, 2) or a.dtype.kind == "f" and a.dtype.itemsize in (2, 4):
        a = a.astype(a.dtype.newbyteorder("="), copy=False)
    elif a.dtype.kind == "f":
        with np.errstate(over="ignore"):  # beyond float32's range: inf, refused as invalid
            a = a.astype(np.float32)
    elif a.dtype.kind in "biu":
        raise argument_error(f"pixels of dtype {a.dtype}: integer pixels are codes, uint8 or uint16 (convert normals with astype(np.float32))")
    else:
        raise argument_error(f"normals of dtype {a.dtype} cannot be read as pixels")
    h, w, c = a.shape
    size = a.itemsize
    packed = a.flags.aligned and a.strides[2] == size and (w < 2 or a.strides[1] >= c * size) and \
        (h < 2 or a.strides[0] >= (w - 1) * (a.strides[1] if w > 1 else c * size) + c * size)
    return (a if packed else np.ascontiguousarray(a)), _core.PIXEL_TYPES[a.dtype.name]


def _as_mask(mask: Any, shape: Tuple[int, ...]) -> Optional[np.ndarray]:
    """None, or an (H, W) array of one byte per pixel, nonzero where the pixel holds a normal."""
    if mask is None:
        return None
    m = np.asarray(mask)
    if m.shape != shape:
        raise argument_error(f"mask must have the image's shape {shape}, got {m.shape}")
    if m.dtype == np.bool_ and m.flags.c_contiguous:
        return m
    return np.ascontiguousarray(m != 0)


def _ints(value: Any, name: str, n: int, signed: Tuple[bool, ...]) -> Tuple[int, ...]:
    try:
        values = tuple(value)
    except TypeError:
        values = ()
    if len(values) != n or any(isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) for v in values):
        raise argument_error(f"{name} must be {n} integers, got {value!r}")
    for v, s in zip(values, signed):
        if not (-(1 << 31) <= int(v) < (1 << 31) if s else 0 <= int(v) <= 0xFFFFFFFF):
            raise argument_error(f"{name}: {v} is out of range")
    return tuple(int(v) for v in values)


def encode_image(normals: Any, *, mask: Any = None, max_error: Optional[float] = None, lossless: bool = False, threads: int = 0,
                 space: str = "unknown", flip_y: bool = False, color_encoded: bool = False, channels: Optional[Sequence[str]] = None,
                 layer: str = "", part: int = 0, origin: Tuple[int, int] = (0, 0),
                 display_window: Optional[Tuple[int, int, int, int]] = None, metadata: Any = None,
                 tile: Optional[int] = None, bits: int = 16, quantizer: str = "oct",
                 format_version: Optional[str] = None) -> bytes:
    """Compresses a normal map into the bytes of a .uvc image file (format 1.1, layout 1).

    normals: an (H, W, 3) array-like, row y column x; (H, W, 4) carries a 4th component, alpha,
        exactly (it must be one constant over the pixels with a normal). Its dtype is the file's
        pixel type, which :func:`decode_image` restores: float32 and float16 hold the normal
        itself (need not be unit length: normalized in double), uint8 and uint16 hold codes v with
        n = 2 v / M - 1 (M = 255 or 65535); other floats are read as float32, other integer dtypes
        are refused. Packed components (C order, or ``a[..., :3]`` of a wider array) are read in
        place, without a copy.
    mask: (H, W), true (nonzero) where a pixel holds a normal; None: every pixel does. Pixels
        without one keep whatever values they hold (0, NaN, a background colour), restored exactly.
    max_error: the bound, in degrees, in (0, 90): every valid pixel, as restored in the file's
        pixel type, is within it of its source. Needed unless ``lossless``.
    lossless: uint8 and uint16 codes restored bit for bit (``max_error`` ignored).
    threads: OpenMP threads for this call, 0 for OpenMP's default; the bytes do not depend on it.
    tile: fixed-rate tiles instead (format 1.2, ``uvc encode --tile``): each tile x tile block (a
        power of two, 8..256) its own cap and ``bits``-bit codes of ``quantizer`` ("oct" or "sf"),
        any tile decodable alone (:func:`decode_image_tile`); no ``max_error`` or ``lossless`` then
        (the file declares the max error it measured).
    format_version: "1.1" to "1.4": a file that readers of that format version decode (below 1.4 no
        token stripes, below 1.3 no linear predictor; tiles need 1.2); None: the newest.

    The description, stored and reported by ``info(data)["image"]`` under the same names:
    space ("tangent", "world" or "unknown"); flip_y (the source's y pointed down, DirectX style:
    these normals are y-up and ``uvc decode`` to an image file negates y on the way out; the
    arrays are never changed); color_encoded (a float source held (n + 1) / 2, for writers);
    channels (the names of the components, default R, G, B (A)); layer (the layer or part name);
    part (the source's subimage); origin (x, y of the data window); display_window (x, y, width,
    height; None: the data window); metadata (bytes stored as they are: the CLI keeps the source's
    attributes there).

    Raises :class:`Error`: ``Code.ARGUMENT`` (shape, dtype, bound, names, ``lossless`` on float
    pixels), ``Code.INPUT`` (a valid pixel with NaN, Inf or zero length, a non-constant alpha).
    """
    pixels, pixel_type = _as_pixels(normals)
    m = _as_mask(mask, pixels.shape[:2])
    if tile is not None:
        if max_error is not None or lossless:
            raise argument_error("tile: fixed-rate tiles take bits and quantizer, not max_error or lossless")
        if isinstance(tile, bool) or not isinstance(tile, (int, np.integer)) or not 8 <= int(tile) <= 256 or int(tile) & (int(tile) - 1):
            raise argument_error(f"tile must be a power of two in 8..256, got {tile!r}")
        if quantizer not in _core.QUANTIZERS:
            raise argument_error(f"unknown quantizer {quantizer!r} (oct or sf)")
    elif not lossless:
        if max_error is None:
            raise argument_error("encode_image needs max_error (degrees) or lossless=True")
        if not 0 < float(max_error) < 90:
            raise argument_error(f"max_error must be an angle in (0, 90) degrees, got {max_error!r}")
    elif pixel_type not in (_core.PIXEL_TYPES["uint8"], _core.PIXEL_TYPES["uint16"]):
        raise argument_error(f"lossless=True is for uint8 and uint16 codes; these pixels are {pixels.dtype} (use max_error)")
    if format_version is not None and format_version not in ("1.1", "1.2", "1.3", "1.4"):
        raise argument_error(f"format_version must be 1.1, 1.2, 1.3 or 1.4, got {format_version!r}")
    if space not in _core.SPACES:
        raise argument_error(f"unknown space {space!r} (tangent, world or unknown)")
    if channels is not None and (isinstance(channels, str) or not all(isinstance(c, str) for c in channels)):
        raise argument_error(f"channels must be a sequence of names, got {channels!r}")
    if not isinstance(layer, str):
        raise argument_error(f"layer must be a string, got {layer!r}")
    x, y = _ints(origin, "origin", 2, (True, True))
    full = (x, y, 0, 0) if display_window is None else _ints(display_window, "display_window", 4, (True, True, False, False))
    options = {
        "pixel_type": pixel_type,
        "lossless": bool(lossless),
        "max_error": 0.5 if lossless or tile is not None else float(max_error),
        "threads": _count(threads, "threads"),
        "space": _core.SPACES[space],
        "flags": (_core.IMAGE_FLIP_Y if flip_y else 0) | (_core.IMAGE_COLOR_ENCODED if color_encoded else 0),
        "part": _count(part, "part"),
        "layer": layer,
        "channels": None if channels is None else list(channels),
        "x": x, "y": y, "full_x": full[0], "full_y": full[1], "full_width": full[2], "full_height": full[3],
        "metadata": None if metadata is None else _as_bytes(metadata),
        "tile": 0 if tile is None else int(tile),
        "bits": _count(bits, "bits"),
        "quantizer": _core.QUANTIZERS.get(quantizer, 0),
        "format_minor": 0 if format_version is None else int(format_version[2]),
    }
    return _core.encode_image(pixels, None if m is None else m.view(np.uint8), options)


def decode_image(data: Any, *, floats: bool = False, threads: int = 0, max_count: Optional[int] = None) -> Tuple[np.ndarray, np.ndarray]:
    """Restores an image file: (normals, mask), arrays that own their memory.

    normals: (H, W, 3), or (H, W, 4) with alpha, in the file's pixel type (float32, float16, uint8
    or uint16 codes): what :func:`encode_image` was given, each valid pixel within the file's
    declared bound (``info(data)["declared_max_error_deg"]``, degrees; bit for bit when lossless),
    and the pixels without a normal exactly as they were. With ``floats=True``: (H, W, 3) float32
    whatever the pixel type (codes as 2 v / M - 1, not normalized), (0, 0, 0) where the mask is
    False. mask: (H, W) bool, True where a pixel holds a normal.
    Raises :class:`Error` on damaged bytes and on files of another layout (``Code.UNSUPPORTED``).
    max_count: a file declaring more than this many pixels raises :class:`Error` (``Code.LIMIT``)
    before anything is allocated; None (default): max(2^24, 64 x the file's bytes), the command
    line's default; 0: no limit. Set it when the bytes are untrusted and the default is too large.
    """
    b = _as_bytes(data)
    return tuple(_core.decode_image(b, bool(floats), _count(threads, "threads"), _max_count(max_count, b)))


def decode_image_tile(data: Any, tile_x: int, tile_y: int, *, floats: bool = False, max_count: Optional[int] = None) -> Tuple[np.ndarray, np.ndarray]:
    """One tile of a tiled image file (``encode_image(..., tile=T)``) decoded alone: (normals,
    mask) of the tile's pixels, bit for bit what :func:`decode_image` gives there; the tiles of
    the last row and column may be smaller than T x T. Tile (tx, ty) covers x in [tx T, (tx + 1) T)
    and y likewise; ``info(data)["tile_size"]`` is T. Only the bytes of that tile are read (and
    checked). Pixels without a normal get the background values when the file has one set for
    all, else 0 (their per-pixel values need the whole image). Raises :class:`Error`:
    ``Code.UNSUPPORTED`` for a file without tiles, ``Code.ARGUMENT`` for a tile outside the image.
    """
    b = _as_bytes(data)
    return tuple(_core.decode_image_tile(b, _count(tile_x, "tile_x"), _count(tile_y, "tile_y"), bool(floats), _max_count(max_count, b)))


# ---- clouds (layout 2) -------------------------------------------------------------------------

#: decode_cloud's keys besides the attributes (an attribute of the same name in a file is given
#: as "property:NAME", as ``uvc stat`` names its stream).
_CLOUD_KEYS = ("positions", "normals", "faces")


def _as_positions(positions: Any) -> np.ndarray:
    """(N, 3) C-ordered float32 or float64, kept as given; other dtypes as the float that holds them
    exactly (float16, 8- and 16-bit integers: float32; 32-bit and wider: float64)."""
    try:
        a = positions if isinstance(positions, np.ndarray) else np.asarray(positions)
    except (TypeError, ValueError) as e:
        raise argument_error(f"positions is not an (N, 3) array: {e}") from None
    if a.ndim != 2 or a.shape[1] != 3:
        raise argument_error(f"positions must have shape (N, 3), got {a.shape}")
    if a.dtype.kind not in "biuf":
        raise argument_error(f"positions of dtype {a.dtype} cannot be read as coordinates")
    t = np.result_type(a.dtype, np.float32)
    t = np.dtype(np.float32) if t == np.float32 else np.dtype(np.float64)
    return np.ascontiguousarray(a, dtype=t)


def _as_attribute(name: Any, values: Any, n: int) -> Tuple[str, np.ndarray]:
    if not isinstance(name, str) or not name:
        raise argument_error(f"attribute names are non-empty strings, got {name!r}")
    if name in _CLOUD_KEYS:
        raise argument_error(f"attribute name {name!r} is one of decode_cloud's own keys {_CLOUD_KEYS}")
    a = np.asarray(values)
    if a.shape != (n,):
        raise argument_error(f"attribute {name!r} must have shape ({n},), one value per point, got {a.shape}")
    if a.dtype.newbyteorder("=").name not in _core.SCALAR_TYPES or a.dtype.kind not in "iuf":
        raise argument_error(f"attribute {name!r} has dtype {a.dtype}; a cloud keeps {', '.join(_core.SCALAR_TYPES)} (use astype)")
    return name, np.ascontiguousarray(a, dtype=a.dtype.newbyteorder("<"))


def _as_faces(faces: Any, n: int) -> Tuple[np.ndarray, np.ndarray]:
    """(sizes, indices), uint32: from an (F, k) integer array, or from a sequence of index sequences."""
    if isinstance(faces, np.ndarray) and faces.ndim == 2:
        lists = None
        idx = faces
    else:
        try:
            lists = [np.asarray(f) for f in faces]
        except TypeError:
            raise argument_error("faces must be an (F, k) integer array or a sequence of index sequences") from None
        if any(f.ndim != 1 for f in lists):
            raise argument_error("each face must be a sequence of point indices")
        idx = np.concatenate(lists) if lists else np.zeros(0, np.int64)
    if idx.size and idx.dtype.kind not in "iu":
        raise argument_error(f"face indices must be integers, got dtype {idx.dtype}")
    if idx.size and (idx.min() < 0 or idx.max() >= n):
        raise argument_error(f"face indices must be points of the cloud, 0..{n - 1}")
    sizes = np.full(idx.shape[0], idx.shape[1], np.uint32) if lists is None else np.array([len(f) for f in lists], np.uint32)
    return sizes, np.ascontiguousarray(idx.reshape(-1), dtype=np.uint32)


def _smallest_unsigned(largest: int) -> int:
    for name, top in (("uint8", 0xFF), ("uint16", 0xFFFF)):
        if largest <= top:
            return _core.SCALAR_TYPES[name]
    return _core.SCALAR_TYPES["uint32"]


def encode_cloud(positions: Any, normals: Any, *, attributes: Optional[Mapping[str, Any]] = None, max_error: Optional[float] = None,
                 position_error: float = 0.0, keep_order: bool = False, faces: Any = None, comments: Optional[str] = None,
                 threads: int = 0, return_permutation: bool = False) -> Union[bytes, Tuple[bytes, np.ndarray]]:
    """Compresses a point cloud (or surfels, or a mesh's vertices) into a .uvc cloud file (format
    1.1, layout 2): positions exactly (or within ``position_error``), normals within ``max_error``
    degrees, every attribute bit for bit.

    positions: (N, 3); float32 and float64 are kept (and restored) as they are, other dtypes are
        stored as the float that holds them exactly (float16, 8- and 16-bit integers: float32;
        wider integers: float64).
    normals: (N, 3), read as float32 (need not be unit length). NaN, Inf or zero: "no normal",
        restored bit for bit.
    attributes: {name: (N,) array}: colour channels, radii, intensities... of dtype int8, uint8,
        int16, uint16, int32, uint32, float32 or float64 (as PLY's scalars), kept bit for bit,
        in this order. Names are unique, not x, y, z, nx, ny, nz nor positions, normals, faces.
    max_error: the bound on every normal, degrees, in (0, 180]; None: 0.5.
    position_error: 0 (default): positions lossless; > 0: each coordinate within this distance.
    keep_order: store the points in the input's order; False (default): the order that codes best,
        with attributes and faces moved along.
    faces: optional mesh faces over the points: an (F, k) integer array, or a sequence of index
        sequences (polygons of any sizes).
    comments: text stored with the cloud (the CLI keeps a PLY's comments there).
    threads: OpenMP threads for this call, 0 for OpenMP's default; the bytes do not depend on it.
    return_permutation: also return, for each point in file order, its input index (uint64, (N,)):
        ``decode_cloud(data)["positions"]`` is ``positions[perm]``.

    Raises :class:`Error` (``Code.ARGUMENT``: shapes, dtypes, names, faces, bounds).
    """
    p = _as_positions(positions)
    nrm = _as_vectors(normals, "normals")
    if len(nrm) != len(p):
        raise argument_error(f"normals hold {len(nrm)} vectors, positions {len(p)} points")
    if not nrm.flags.c_contiguous:  # the library reads packed rows
        nrm = np.ascontiguousarray(nrm)
    if attributes is not None and not isinstance(attributes, Mapping):
        raise argument_error(f"attributes must be a mapping of names to arrays, got {type(attributes).__name__}")
    attrs = [_as_attribute(k, v, len(p)) for k, v in (attributes or {}).items()]
    if max_error is not None and not 0 < float(max_error) <= 180:
        raise argument_error(f"max_error must be an angle in (0, 180] degrees, got {max_error!r}")
    if not (float(position_error) >= 0 and np.isfinite(position_error)):
        raise argument_error(f"position_error must be finite and >= 0, got {position_error!r}")
    if comments is not None and not isinstance(comments, str):
        raise argument_error(f"comments must be a string, got {comments!r}")
    options: Dict[str, Any] = {
        "max_error": 0.5 if max_error is None else float(max_error),
        "position_error": float(position_error),
        "keep_order": bool(keep_order),
        "threads": _count(threads, "threads"),
        "normal_type": _core.SCALAR_TYPES["float64" if getattr(normals, "dtype", None) == np.float64 else "float32"],  # for writers
        "comments": None if comments is None else comments.encode("utf-8", "surrogateescape"),
        "face_sizes": None,
    }
    if faces is not None:
        sizes, indices = _as_faces(faces, len(p))
        options.update(face_sizes=sizes, face_indices=indices, face_size_type=_smallest_unsigned(int(sizes.max(initial=0))),
                       face_index_type=_core.SCALAR_TYPES["int32" if len(p) <= 1 << 31 else "uint32"])
    order = np.empty(len(p), np.uint32) if return_permutation else None
    data = _core.encode_cloud(p, nrm, attrs, options, order)
    return (data, order.astype(np.uint64)) if return_permutation else data


def decode_cloud(data: Any, *, threads: int = 0, max_count: Optional[int] = None) -> Dict[str, Any]:
    """Restores a cloud file: a dict of arrays that own their memory, all in the file's order
    (the input's with ``keep_order=True``, else ``perm`` of :func:`encode_cloud`).

    "positions": (N, 3) float32 or float64, as given (within ``position_error`` if one was set);
    "normals": (N, 3) float32, unit vectors within the file's declared bound
    (``info(data)["declared_max_error_deg"]``, degrees), "no normal" entries bit for bit;
    then each attribute by its name, (N,) of its dtype, bit for bit (one named positions, normals
    or faces in a file written elsewhere comes as "property:NAME");
    "faces" (only when the file has faces): an (F, k) uint32 array when every face has k points,
    else a list of F uint32 arrays.
    Raises :class:`Error` on damaged bytes and on files of another layout (``Code.UNSUPPORTED``).
    max_count: a file declaring more than this many points, faces or face indices raises :class:`Error` (``Code.LIMIT``)
    before anything is allocated; None (default): max(2^24, 64 x the file's bytes), the command
    line's default; 0: no limit. Set it when the bytes are untrusted and the default is too large.
    """
    b = _as_bytes(data)
    positions, normals, attrs, sizes, indices = _core.decode_cloud(b, _count(threads, "threads"), _max_count(max_count, b))
    out: Dict[str, Any] = {"positions": positions, "normals": normals}
    for name, values in attrs:
        out[f"property:{name}" if name in _CLOUD_KEYS else name] = values
    if sizes is not None:
        if (sizes == sizes[0]).all():
            indices.shape = (len(sizes), int(sizes[0]))  # in place: the array keeps owning its memory
            out["faces"] = indices
        else:
            out["faces"] = [f.copy() for f in np.split(indices, np.cumsum(sizes[:-1], dtype=np.int64))]
    return out
