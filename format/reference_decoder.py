#!/usr/bin/env python3
"""Reference decoder for the uvc container, version 1.0: codec 0 (fixed rate) and codec 1 (the
order-free set codec).

Written from format/SPEC.md alone (no code shared with libuvc): it parses a .uvc file, checks
everything the specification asks a reader to check, in the order the specification gives (so it
reports the same error code as libuvc), and decodes the vectors to float32 xyz in file order. For
codec 1 the cell azimuths use the specification's polynomials (bit-identical to libuvc), or with
--libm-azimuth the C library's sin and cos (a conforming alternative, SPEC.md section 16.3).

Needs Python 3.8+ and numpy. The format's checksum, the low 32 bits of XXH64 (seed 0), is
implemented below in pure Python; when the optional `xxhash` package is installed it is used instead
for speed (both give the same values; --pure-xxh64 forces the pure one).

Usage:
    reference_decoder.py FILE.uvc [-o OUT.f32] [--info] [--max-count N] [--pure-xxh64] [--fast-trig] [--libm-azimuth]
    reference_decoder.py --many FILE.uvc... [--output-dir DIR] [--max-count N]
    reference_decoder.py --self-test

Exit status: 0 on success, 2 on a usage or I/O error, and 10 + the uvc error code when the file is
rejected (11 argument ... 14 not-uvc, 15 truncated, 16 corrupt, 17 version, 18 unsupported, 21 more
vectors than --max-count). The
error is printed on stderr as "error: <CODE_NAME> (<n>): <message>".
"""

import argparse
import json
import math
import os
import struct
import sys

import numpy as np

# ---- error codes (SPEC.md section 18) ---------------------------------------------------------

CODES = {
    "UVC_ERROR_ARGUMENT": 1,
    "UVC_ERROR_NOT_UVC": 4,
    "UVC_ERROR_TRUNCATED": 5,
    "UVC_ERROR_CORRUPT": 6,
    "UVC_ERROR_VERSION": 7,
    "UVC_ERROR_UNSUPPORTED": 8,
    "UVC_ERROR_LIMIT": 11,
}

# C11: the most vectors a file may declare (SPEC.md section 6): 2^32 - 1.
MAX_FILE_COUNT = (1 << 32) - 1


class UvcError(Exception):
    def __init__(self, name, message):
        super().__init__(message)
        self.name = name
        self.code = CODES[name]
        self.message = message


def not_uvc(m):
    return UvcError("UVC_ERROR_NOT_UVC", m)


def truncated(m):
    return UvcError("UVC_ERROR_TRUNCATED", m)


def corrupt(m):
    return UvcError("UVC_ERROR_CORRUPT", m)


def version(m):
    return UvcError("UVC_ERROR_VERSION", m)


def unsupported(m):
    return UvcError("UVC_ERROR_UNSUPPORTED", m)


# ---- the checksum (SPEC.md section 8): the low 32 bits of XXH64, seed 0 ----------------------

_Q1 = 0x9E3779B185EBCA87
_Q2 = 0xC2B2AE3D27D4EB4F
_Q3 = 0x165667B19E3779F9
_Q4 = 0x85EBCA77C2B2AE63
_Q5 = 0x27D4EB2F165667C5
_M64 = 0xFFFFFFFFFFFFFFFF


def _rotl64(x, r):
    return ((x << r) | (x >> (64 - r))) & _M64


def _round64(acc, lane):
    acc = (acc + lane * _Q2) & _M64
    return (_rotl64(acc, 31) * _Q1) & _M64


def xxh64_pure(data, seed=0):
    """XXH64 of a bytes-like object, as in Collet's xxHash specification (XXH64 section)."""
    data = bytes(data)
    n = len(data)
    p = 0
    if n >= 32:
        v1 = (seed + _Q1 + _Q2) & _M64
        v2 = (seed + _Q2) & _M64
        v3 = seed & _M64
        v4 = (seed - _Q1) & _M64
        unpack = struct.Struct("<4Q").unpack_from
        while p + 32 <= n:
            a, b, c, d = unpack(data, p)
            v1 = _round64(v1, a)
            v2 = _round64(v2, b)
            v3 = _round64(v3, c)
            v4 = _round64(v4, d)
            p += 32
        h = (_rotl64(v1, 1) + _rotl64(v2, 7) + _rotl64(v3, 12) + _rotl64(v4, 18)) & _M64
        for v in (v1, v2, v3, v4):
            h ^= _round64(0, v)
            h = (h * _Q1 + _Q4) & _M64
    else:
        h = (seed + _Q5) & _M64
    h = (h + n) & _M64
    while p + 8 <= n:
        (k,) = struct.unpack_from("<Q", data, p)
        h ^= _round64(0, k)
        h = (_rotl64(h, 27) * _Q1 + _Q4) & _M64
        p += 8
    if p + 4 <= n:
        (k,) = struct.unpack_from("<I", data, p)
        h ^= (k * _Q1) & _M64
        h = (_rotl64(h, 23) * _Q2 + _Q3) & _M64
        p += 4
    while p < n:
        h ^= (data[p] * _Q5) & _M64
        h = (_rotl64(h, 11) * _Q1) & _M64
        p += 1
    h ^= h >> 33
    h = (h * _Q2) & _M64
    h ^= h >> 29
    h = (h * _Q3) & _M64
    h ^= h >> 32
    return h


try:  # optional, faster; never required
    import xxhash as _xxhash  # type: ignore

    def _xxh64_fast(data):
        return _xxhash.xxh64_intdigest(bytes(data), 0)
except ImportError:  # pragma: no cover
    _xxh64_fast = None

_use_pure = _xxh64_fast is None


def check32(data):
    """The format's checksum: the low 32 bits of XXH64 (seed 0), as the u32 stored little-endian."""
    return (xxh64_pure(data) if _use_pure else _xxh64_fast(data)) & 0xFFFFFFFF


# ---- constants (SPEC.md sections 3-7) ----------------------------------------------------------

MAGIC = b"\x89UVC\r\n\x1a\n"
HEADER_SIZE = 68  # the header of version 1.0
MAX_HEADER_SIZE = 4096  # the largest header a later minor version may write
CHUNK_OVERHEAD = 16  # tag, size, checksum
TAG_WTAB = b"WTAB"
TAG_DATA = b"DATA"
BLOCKED_FLAG = 1 << 63  # bit 63 of a chunk's size field: the body is blocked (SPEC.md section 7)
BLOCKED_SIZE_MASK = BLOCKED_FLAG - 1
CODEC_FIXED, CODEC_SET = 0, 1
QUANTIZER_RINGS = 2  # the quantizer of codec 1
FLAG_MAPPING = 0x01  # the required flag bits this reader knows
MAX_WINDOW_BITS = 20
QUANTIZERS = {0: "oct", 1: "sf"}
BITS_RANGE = {0: (8, 32), 1: (8, 32)}
PI = math.pi  # the double nearest pi, 0x400921FB54442D18
TWO_PI = 2.0 * math.pi
GRID = 65536.0


def u(data, off, n):
    return int.from_bytes(data[off:off + n], "little")


def f64(data, off):
    return struct.unpack_from("<d", data, off)[0]


def tag_text(tag):
    return "".join(chr(c) if 0x20 <= c < 0x7F else "?" for c in tag)


def block_layout(size, block_log2):
    """The block count and payload size of a blocked chunk body of `size` bytes (SPEC.md section 7),
    or None when no block table fits: B = ceil((S - 4) / (2^L + 4)), P = S - 4 - 4B, and the layout is
    valid when 4 + 4B <= S and ceil(P / 2^L) = B."""
    bs = 1 << block_log2
    blocks = (size - 4 + bs + 3) // (bs + 4)
    if 4 + 4 * blocks > size:
        return None
    payload = size - 4 - 4 * blocks
    if (payload + bs - 1) // bs != blocks:
        return None
    return blocks, payload


def padding_bits_zero(buf, n, width):
    """True when the bits after the n fields of `width` bits in their last byte are zero."""
    used = n * width
    return used % 8 == 0 or (buf[used // 8] >> (used % 8)) == 0


# ---- parsing and validation (SPEC.md section 18, in its order) ---------------------------------


def parse(data):
    """Validates the header and the chunk framing (C1-C24); returns (header dict, critical chunks by
    tag, blocked ancillary chunks). The codec's checks follow (check_fixed, check_orderfree), then
    the payload blocks of the blocked ancillary chunks (check_ancillary, C41). Raises UvcError."""
    size = len(data)
    # C1-C2: magic
    if size == 0:
        raise not_uvc("empty file")
    m = min(size, 8)
    if data[:m] != MAGIC[:m]:
        if size >= 4 and data[1:4] == b"UVC":
            raise corrupt("damaged magic (text-mode transfer or stripped high bit?)")
        raise not_uvc("the magic bytes do not match")
    # C3
    if size < 12:
        raise truncated("%d bytes, shorter than a header" % size)
    h = {}
    h["major"], h["minor"] = data[8], data[9]
    # C4
    if h["major"] != 1:
        raise version("container version %d.%d (this reader knows major 1)" % (h["major"], h["minor"]))
    # C5-C6
    hs = u(data, 10, 2)
    if not (HEADER_SIZE <= hs <= MAX_HEADER_SIZE) or (h["minor"] == 0 and hs != HEADER_SIZE):
        raise corrupt("header size field is %d (68 at minor version 0, 68..4096 from minor 1)" % hs)
    if size < hs:
        raise truncated("%d bytes, shorter than the %d-byte header" % (size, hs))
    h["header_size"] = hs
    # C7
    if u(data, hs - 4, 4) != check32(data[0:hs - 4]):
        raise corrupt("header checksum mismatch")
    h["layout"], h["codec"], h["quantizer"] = data[12], data[13], data[14]
    h["bits"], h["window_bits"] = data[15], data[16]
    h["required_flags"], h["optional_flags"] = data[17], data[18]  # optional flags: ignored
    # C8
    if data[19] != 0:
        raise corrupt("reserved header byte 19 is not zero")
    # C9
    if h["required_flags"] & ~FLAG_MAPPING:
        raise unsupported("required header flags 0x%02x include bits this reader does not know" % h["required_flags"])
    h["chunk_count"] = u(data, 20, 4)
    h["file_size"] = u(data, 24, 8)
    h["count"] = u(data, 32, 8)
    h["invalid_count"] = u(data, 40, 8)
    h["margin"] = f64(data, 48)
    h["max_error_deg"] = f64(data, 56)
    # C10
    if h["file_size"] != size:
        if size < h["file_size"]:
            raise truncated("the file has %d bytes, its header declares %d" % (size, h["file_size"]))
        raise corrupt("%d bytes after the %d the header declares" % (size - h["file_size"], h["file_size"]))
    # C11-C13
    if h["count"] > MAX_FILE_COUNT:
        raise corrupt("the file declares %d vectors, more than the 2^32 - 1 a file may hold" % h["count"])
    if h["invalid_count"] > h["count"]:
        raise corrupt("invalid count exceeds the vector count")
    if not (0.0 <= h["margin"] <= 1e6):  # NaN fails both comparisons
        raise corrupt("margin out of range")
    if not (0.0 <= h["max_error_deg"] <= 180.0):
        raise corrupt("declared max error out of range")
    # C14
    if h["chunk_count"] > (size - hs) // CHUNK_OVERHEAD:
        raise corrupt("chunk count exceeds what the file can hold")
    # C15-C22: chunks, one after the other
    pos = hs
    chunks = {}  # critical chunks by tag
    ancillary = []
    blocked_ancillary = []  # verified after the codec's checks (C41)
    for i in range(h["chunk_count"]):
        # C15-C16: the frame; bit 63 of the size field is the blocked flag, the size its low 63 bits
        tag = bytes(data[pos:pos + 4])
        size_field = u(data, pos + 4, 8)
        blocked = bool(size_field >> 63)
        csize = size_field & BLOCKED_SIZE_MASK
        where = "chunk '%s' at byte %d" % (tag_text(tag), pos)
        if csize > size - pos - CHUNK_OVERHEAD:
            raise corrupt("%s declares %d bytes, more than the file holds" % (where, csize))
        body = data[pos + 12:pos + 12 + csize]
        # C17
        critical = 0x41 <= tag[0] <= 0x5A
        if not critical and not 0x61 <= tag[0] <= 0x7A:
            raise corrupt("%s: a tag must start with an ASCII letter" % where)
        # C18: the block layout of a blocked chunk (any tag: the flag says so)
        checked = csize
        entry = {"body": body, "blocked": blocked}
        if blocked:
            if csize < 4:
                raise corrupt("%s: shorter than its 4-byte block preamble" % where)
            blog = body[0]
            if not (10 <= blog <= 30) or body[1] or body[2] or body[3]:
                raise corrupt("%s: bad block size or reserved bytes in its preamble" % where)
            lay = block_layout(csize, blog)
            if lay is None:
                raise corrupt("%s: its size fits no block table" % where)
            blocks, psize = lay
            checked = 4 + 4 * blocks  # the payload is left to the block checksums
            entry.update(block_log2=blog, blocks=blocks, sums=body[4:4 + 4 * blocks], payload=body[4 + 4 * blocks:])
        # C19: DATA must be blocked, WTAB must not
        if (tag == TAG_DATA and not blocked) or (tag == TAG_WTAB and blocked):
            raise corrupt("%s %s" % (where, "must not be blocked" if blocked else "must be blocked"))
        # C20: the chunk checksum covers the 12 frame bytes as stored (the flag included) and the
        # body, or for a blocked chunk its preamble and block table only
        if u(data, pos + 12 + csize, 4) != check32(data[pos:pos + 12 + checked]):
            raise corrupt("checksum mismatch in %s" % where)
        # C21-C22
        if critical:
            if tag not in (TAG_WTAB, TAG_DATA):
                raise unsupported("critical %s is unknown to this reader" % where)
            if tag in chunks:
                raise corrupt("critical chunk '%s' appears twice" % tag_text(tag))
            chunks[tag] = entry
        else:
            # an ancillary chunk is skipped (it may repeat), but a blocked one's payload blocks are
            # verified too, after the codec's checks (C41): every byte of the file is checked
            if blocked:
                entry["tag"] = tag
                blocked_ancillary.append(entry)
            ancillary.append(tag)
        pos += CHUNK_OVERHEAD + csize
    # C23
    if pos != size:
        raise corrupt("the chunks end at byte %d but the file has %d" % (pos, size))
    h["ancillary_chunks"] = [t.decode("latin-1") for t in ancillary]
    # C24: the codec decides how the rest is read
    if h["codec"] not in (CODEC_FIXED, CODEC_SET):
        raise unsupported("codec %d is unknown" % h["codec"])
    return h, chunks, blocked_ancillary


def check_ancillary(blocked_ancillary):
    """C41, the last check: the payload blocks of every blocked chunk the reader skips, in file order."""
    for entry in blocked_ancillary:
        check_blocks(entry, "chunk '%s'" % tag_text(entry["tag"]))


def check_fixed(h, chunks):
    """Codec 0 (SPEC.md sections 10, 11, 18: C25-C40). Returns (window counts, payload)."""
    # C25-C28: header fields codec 0 interprets
    if h["layout"] != 0:
        raise unsupported("layout %d is unknown" % h["layout"])
    if h["quantizer"] not in QUANTIZERS:
        raise unsupported("quantizer %d is unknown" % h["quantizer"])
    lo, hi = BITS_RANGE[h["quantizer"]]
    if not (lo <= h["bits"] <= hi):
        raise corrupt("%d bits is out of range for %s" % (h["bits"], QUANTIZERS[h["quantizer"]]))
    if h["window_bits"] > MAX_WINDOW_BITS:
        raise corrupt("window bits %d out of range" % h["window_bits"])
    # C29-C30
    if TAG_WTAB not in chunks:
        raise corrupt("the window table chunk 'WTAB' is missing")
    if TAG_DATA not in chunks:
        raise corrupt("the data chunk 'DATA' is missing")
    wtab, dat = chunks[TAG_WTAB]["body"], chunks[TAG_DATA]
    windows = 1 << h["window_bits"]
    # C31-C35: WTAB
    if len(wtab) < 4:
        raise corrupt("WTAB shorter than its 4-byte preamble")
    if wtab[0] != 0:
        raise unsupported("WTAB entry format %d is unknown" % wtab[0])
    cbits = wtab[1]
    if cbits > 64 or wtab[2] != 0 or wtab[3] != 0:
        raise corrupt("WTAB: bad count width or reserved bytes")
    if len(wtab) != 4 + (windows * cbits + 7) // 8:
        raise corrupt("WTAB: %d bytes, expected %d" % (len(wtab), 4 + (windows * cbits + 7) // 8))
    if not padding_bits_zero(wtab[4:], windows, cbits):
        raise corrupt("WTAB: padding bits after the last count are not zero")
    counts = unpack_fields(wtab[4:], windows, cbits)
    # C36-C37
    total = 0
    for w, c in enumerate(counts):
        if c > h["count"] - total:
            raise corrupt("WTAB: window %d overflows the vector count" % w)
        total += c
    if total != h["count"] - h["invalid_count"]:
        raise corrupt("WTAB: the windows hold %d vectors, the header declares %d" % (total, h["count"] - h["invalid_count"]))
    # C38: DATA (its preamble and block layout were checked with its frame, C18)
    payload = dat["payload"]
    payload_size = (total * h["bits"] + 7) // 8
    if len(payload) != payload_size:
        raise corrupt("DATA: a payload of %d bytes, expected %d for %d codes of %d bits" % (len(payload), payload_size, total, h["bits"]))
    # C39: payload block checksums
    check_blocks(dat)
    # C40
    if not padding_bits_zero(payload, total, h["bits"]):
        raise corrupt("DATA: padding bits after the last code are not zero")
    h["windows"] = windows
    h["count_bits"] = cbits
    h["block_log2"] = dat["block_log2"]
    return counts, payload


def check_blocks(dat, where="DATA"):
    """The payload block checksums of a blocked chunk (C39, M15, C41)."""
    payload, bs = dat["payload"], 1 << dat["block_log2"]
    for b in range(dat["blocks"]):
        if u(dat["sums"], 4 * b, 4) != check32(payload[b * bs:(b + 1) * bs]):
            raise corrupt("%s: checksum mismatch in payload block %d" % (where, b))


def unpack_fields(buf, n, width):
    """The n fields of `width` bits packed LSB-first in buf (SPEC.md section 9), as Python ints."""
    if n == 0 or width == 0:
        return [0] * n
    if width <= 57:  # every field lies within the 8 bytes starting at its first byte
        b = np.frombuffer(bytes(buf) + b"\0" * 8, dtype=np.uint8)
        pos = np.arange(n, dtype=np.uint64) * np.uint64(width)
        byte = (pos >> np.uint64(3)).astype(np.int64)
        word = np.zeros(n, dtype=np.uint64)
        for i in range(8):
            word |= b[byte + i].astype(np.uint64) << np.uint64(8 * i)
        vals = (word >> (pos & np.uint64(7))) & np.uint64((1 << width) - 1)
        return [int(v) for v in vals]
    big = int.from_bytes(bytes(buf), "little")
    mask = (1 << width) - 1
    return [(big >> (j * width)) & mask for j in range(n)]


# ---- geometry (SPEC.md section 12) -------------------------------------------------------------


def dot(a, b):
    return (a[0] * b[0] + a[1] * b[1]) + a[2] * b[2]


def from_spherical(theta, phi):
    s = math.sin(theta)
    return (s * math.cos(phi), s * math.sin(phi), math.cos(theta))


def morton_decode(code):
    """Even bits -> x (polar index), odd bits -> y (azimuth index)."""
    x = y = 0
    for i in range(16):
        x |= ((code >> (2 * i)) & 1) << i
        y |= ((code >> (2 * i + 1)) & 1) << i
    return x, y


def window_rect(key, nbits):
    if nbits == 0:
        return 0.0, PI, -PI, PI
    u0, v0 = morton_decode((key << (32 - nbits)) & 0xFFFFFFFF)
    ub = nbits // 2
    vb = nbits - ub
    du = float(1 << (16 - ub))
    dv = float(1 << (16 - vb))
    theta0 = u0 / GRID * PI
    theta1 = (u0 + du) / GRID * PI
    phi0 = v0 / GRID * TWO_PI - PI
    phi1 = (v0 + dv) / GRID * TWO_PI - PI
    return theta0, theta1, phi0, phi1


def window_cap(rect):
    theta0, theta1, phi0, phi1 = rect
    phi_c = 0.5 * (phi0 + phi1)
    half = 0.5 * (phi1 - phi0)
    mid = 0.5 * (theta0 + theta1)
    theta_c = math.atan2(math.sin(mid), math.cos(mid) * math.cos(half))
    c = from_spherical(theta_c, phi_c)
    k = 0.0
    for th in (theta0, theta1):
        for ph in (phi0, phi1):
            b = from_spherical(th, ph)
            d = (b[0] - c[0], b[1] - c[1], b[2] - c[2])
            k = max(k, 0.25 * dot(d, d))
    return c, min(k, 1.0)


def any_orthogonal(n):
    sign = math.copysign(1.0, n[2])
    a = -1.0 / (sign + n[2])
    b = n[0] * n[1] * a
    return (1.0 + sign * n[0] * n[0] * a, sign * b, -sign * n[0])


def stretch(x, p0, scale):
    """The uniform mapping (SPEC.md section 13), vectorized over the rows of x (n, 3) float64.

    Every step is one IEEE-754 double operation, in the order the specification gives."""
    p = np.array(p0, dtype=np.float64)
    o = np.array(any_orthogonal(p0), dtype=np.float64)
    e = x - p
    omd = 0.5 * ((e[:, 0] * e[:, 0] + e[:, 1] * e[:, 1]) + e[:, 2] * e[:, 2])  # 1 - <x,p0>
    f = x + p
    opd = 0.5 * ((f[:, 0] * f[:, 0] + f[:, 1] * f[:, 1]) + f[:, 2] * f[:, 2])  # 1 + <x,p0>
    near = omd <= 1.0
    t = np.where(near[:, None], e + omd[:, None] * p, f - opd[:, None] * p)
    tl2 = (t[:, 0] * t[:, 0] + t[:, 1] * t[:, 1]) + t[:, 2] * t[:, 2]
    q = omd * scale
    s2 = np.maximum(q * (2.0 - q), 0.0)
    has_t = tl2 > 0.0
    ratio = np.sqrt(s2 / np.where(has_t, tl2, 1.0))
    fac = np.where(has_t, ratio, 0.0)
    g = np.where(has_t, 0.0, np.sqrt(s2))
    cq = 1.0 - q
    out = (cq[:, None] * p + fac[:, None] * t) + g[:, None] * o
    beyond = ~(q < 2.0)
    out[beyond] = -p
    return out


# ---- quantizers (SPEC.md section 14) -----------------------------------------------------------


def oct_decode(codes, bits):
    nx = 1 << ((bits + 1) // 2)
    ny = 1 << (bits // 2)
    sx, sy = 0.5 * nx, 0.5 * ny
    c = codes.astype(np.uint64)
    ix = (c % np.uint64(nx)).astype(np.float64)
    iy = (c // np.uint64(nx)).astype(np.float64)
    px = (ix + 0.5) / sx - 1.0
    py = (iy + 0.5) / sy - 1.0
    z = (1.0 - np.abs(px)) - np.abs(py)
    fold = z < 0.0
    fx = (1.0 - np.abs(py)) * np.where(px < 0.0, -1.0, 1.0)
    fy = (1.0 - np.abs(px)) * np.where(py < 0.0, -1.0, 1.0)
    px = np.where(fold, fx, px)
    py = np.where(fold, fy, py)
    inv = 1.0 / np.sqrt((px * px + py * py) + z * z)
    return np.stack([px * inv, py * inv, z * inv], axis=1)


GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_fast_trig = False


def sf_decode(codes, bits):
    c = codes.astype(np.uint64)
    inv_n = 1.0 / float(1 << bits)
    a = (2.0 * c.astype(np.float64) + 1.0) * inv_n
    z = 1.0 - a
    s = np.sqrt(a * (2.0 - a))
    with np.errstate(over="ignore"):
        frac = (c * GOLDEN).astype(np.float64) / 18446744073709551616.0  # product mod 2^64
    phi = TWO_PI * frac
    if _fast_trig:
        cos, sin = np.cos(phi), np.sin(phi)
    else:  # the C library's cos and sin, as libuvc uses (numpy's own differ in the last bit)
        cos = np.array([math.cos(t) for t in phi.tolist()], dtype=np.float64)
        sin = np.array([math.sin(t) for t in phi.tolist()], dtype=np.float64)
    return np.stack([s * cos, s * sin, z], axis=1)


# ---- codec 1: the order-free set codec (SPEC.md section 16) ----------------------------------

MAX_RINGS = 1 << 23
MAX_WIDTH = 1e15
MAX_CELLS = 1 << 62
RANS_BITS = 12
RANS_TOTAL = 1 << RANS_BITS
RANS_LOW = 1 << 23
MAX_SYMBOLS = 64
ESCAPE = MAX_SYMBOLS - 1
MODE_GAPS_RANS, MODE_COUNTS_RANS, MODE_GAPS_GOLOMB = 0, 1, 2
MODE_NAMES = {MODE_GAPS_RANS: "gaps-rans", MODE_COUNTS_RANS: "counts-rans", MODE_GAPS_GOLOMB: "gaps-golomb"}
MAX_SPLIT = 56  # k of the rANS modes
MAX_VALUE = 1 << 62  # a Golomb value is at most 2^62; a rANS-mode value is below 2^62
MAX_GOLOMB_M = 1 << 62
MAX_UNARY = 1 << 40  # the longest unary quotient of a Golomb value

# Taylor coefficients of sin (y^1, y^3, ..., y^17) and cos (y^0, y^2, ..., y^18): the doubles
# nearest +-1/k!, each an IEEE division of two exact doubles (SPEC.md section 16.2).
SIN_COEFFS = (1.0, -1.0 / 6, 1.0 / 120, -1.0 / 5040, 1.0 / 362880, -1.0 / 39916800, 1.0 / 6227020800.0,
              -1.0 / 1307674368000.0, 1.0 / 355687428096000.0)
COS_COEFFS = (1.0, -1.0 / 2, 1.0 / 24, -1.0 / 720, 1.0 / 40320, -1.0 / 3628800, 1.0 / 479001600.0,
              -1.0 / 87178291200.0, 1.0 / 20922789888000.0, -1.0 / 6402373705728000.0)


def sin_taylor(y):
    """y (c1 + y^2 (c3 + y^2 (... + y^2 c17))), Horner from the innermost term; floats or arrays."""
    y2 = y * y
    acc = SIN_COEFFS[-1]
    for c in reversed(SIN_COEFFS[:-1]):
        acc = c + y2 * acc
    return y * acc


def cos_taylor(y):
    y2 = y * y
    acc = COS_COEFFS[-1]
    for c in reversed(COS_COEFFS[:-1]):
        acc = c + y2 * acc
    return acc


def sinpi_half(x):
    """sin(pi x) for x in [0, 1/2] (arrays): sin_taylor(PI x) up to 1/4, cos_taylor(PI (1/2 - x)) above."""
    return np.where(x <= 0.25, sin_taylor(PI * x), cos_taylor(PI * (0.5 - x)))


def ring_edges(rings):
    """e_i for every ring i (in units of pi): the ring's boundary nearest the equator, mirrored into
    [0, 1/2], or 1/2 for the ring holding the equator; decided in integers."""
    i = np.arange(rings, dtype=np.int64)
    north = (i + 1).astype(np.float64) / float(rings)
    south = (rings - i).astype(np.float64) / float(rings)
    return np.where(2 * (i + 1) <= rings, north, np.where(2 * i >= rings, south, 0.5))


def ring_cells(rings, width):
    """n_i = max(1, ceil(width * sinpi(e_i))), at most 10^15, as an int64 array."""
    with np.errstate(invalid="ignore", over="ignore"):
        v = np.ceil(width * sinpi_half(ring_edges(rings)))
    n = np.where(v >= 1.0, np.minimum(v, 1e15), 1.0)  # NaN and values below 1 give 1
    return n.astype(np.int64)


def sincos_turns(t):
    """(sin, cos) of 2 pi t for t in [-1/2, 1/2] (arrays), by quarter turns and the polynomials."""
    q = np.floor(4.0 * t + 0.5)
    y = TWO_PI * (t - 0.25 * q)
    sy, cy = sin_taylor(y), cos_taylor(y)
    m = q.astype(np.int64) & 3
    s = np.select([m == 0, m == 1, m == 2], [sy, cy, -sy], -cy)
    c = np.select([m == 0, m == 1, m == 2], [cy, -sy, -cy], sy)
    return s, c


def best_candidate(t0, t1, half):
    """The representative of the cell [t0, t1] x [-half, half] (SPEC.md section 16.3): (sin, cos)
    of the polar angle, among 5 candidates given as atan2 arguments (a, b), that minimizes the
    largest squared chord to the corners at t0 and t1, and that squared chord."""
    s0, c0, s1, c1 = math.sin(t0), math.cos(t0), math.sin(t1), math.cos(t1)
    ch, sh = math.cos(half), math.sin(half)
    mid = 0.5 * (t0 + t1)
    sm, cm = math.sin(mid), math.cos(mid)
    candidates = ((sm, cm * ch), (s0 * ch, c0), (s1 * ch, c1), (0.0, 1.0), (0.0, -1.0))

    def chord2(st, ct, s, c):  # the squared chord from (st, 0, ct) to the corner (s ch, s sh, c)
        dx, dy, dz = st - s * ch, s * sh, ct - c
        return (dx * dx + dy * dy) + dz * dz

    best = (0.0, 1.0, 1e300)
    for a, b in candidates:
        r = math.sqrt(a * a + b * b)
        if not r > 0.0 or a < 0.0:  # no direction, or a polar angle outside [0, pi]
            continue
        st, ct = a / r, b / r
        w0, w1 = chord2(st, ct, s0, c0), chord2(st, ct, s1, c1)
        worst = w1 if w0 < w1 else w0  # C++ std::max(w0, w1)
        if worst < best[2]:  # strictly less: the first of equal ones wins
            best = (st, ct, worst)
    return best


def cell_radius(t0, t1, half):
    """The largest corner distance (radians) of the cell from its representative."""
    return 2.0 * math.asin(min(1.0, 0.5 * math.sqrt(best_candidate(t0, t1, half)[2])))


class _Bytes:
    """A bounds-checked reader of bytes; every failure is CORRUPT."""

    def __init__(self, buf, what):
        self.b, self.p, self.what = bytes(buf), 0, what

    def left(self):
        return len(self.b) - self.p

    def u8(self):
        if self.p >= len(self.b):
            raise corrupt("%s: cut short" % self.what)
        self.p += 1
        return self.b[self.p - 1]

    def take(self, n):
        if n > self.left():
            raise corrupt("%s: cut short" % self.what)
        self.p += n
        return self.b[self.p - n:self.p]

    def varint(self):
        """Canonical LEB128 of a u64: at most 10 bytes, the 10th at most 1, no final 0x00 group
        after the first byte."""
        v = 0
        for i in range(10):
            byte = self.u8()
            if i == 9 and byte > 1:
                raise corrupt("%s: a varint exceeds 64 bits" % self.what)
            v |= (byte & 0x7F) << (7 * i)
            if not byte & 0x80:
                if byte == 0 and i > 0:
                    raise corrupt("%s: a varint is not canonical (a final zero group)" % self.what)
                return v
        raise corrupt("%s: a varint exceeds 64 bits" % self.what)  # not reached: the 10th byte ends it


class _Bits:
    """An LSB-first raw bit stream (stream bit i is bit i mod 8 of byte i div 8)."""

    def __init__(self, buf, what):
        self.b, self.n, self.p, self.what = bytes(buf), 8 * len(buf), 0, what

    def overrun(self):
        return corrupt("%s: the raw bit stream ends early" % self.what)

    def bit(self):
        if self.p >= self.n:
            raise self.overrun()
        v = (self.b[self.p >> 3] >> (self.p & 7)) & 1
        self.p += 1
        return v

    def get(self, k):
        """k bits, the first read being bit 0 of the result."""
        if k == 0:
            return 0
        if self.p + k > self.n:
            raise self.overrun()
        first, last = self.p >> 3, (self.p + k - 1) >> 3
        w = int.from_bytes(self.b[first:last + 1], "little") >> (self.p & 7)
        self.p += k
        return w & ((1 << k) - 1)

    def zeros(self, limit):
        """The number of 0 bits before the next 1 bit (consumed); more than `limit` is CORRUPT."""
        z = 0
        while True:
            if self.p >= self.n:
                raise self.overrun()
            rest = self.b[self.p >> 3] >> (self.p & 7)
            if rest:
                tz = (rest & -rest).bit_length() - 1
                z += tz
                self.p += tz + 1
                break
            step = 8 - (self.p & 7)
            z += step
            self.p += step
            if z > limit:
                break
        if z > limit:
            raise corrupt("%s: a run of %d zero bits (at most %d)" % (self.what, z, limit))
        return z

    def gamma(self):
        """Elias gamma of v + 1: z zeros, a one, then the z low bits of v + 1 from the top."""
        z = self.zeros(63)
        w = 1
        for _ in range(z):
            w = (w << 1) | self.bit()
        return w - 1

    def at_end(self):
        """Every bit consumed but the zero padding of the last byte."""
        if (self.p + 7) // 8 != len(self.b):
            return False
        return self.p & 7 == 0 or (self.b[self.p >> 3] >> (self.p & 7)) == 0


def rans_symbols(freqs, stream, count, what):
    """Decodes `count` symbols of the static rANS stream (SPEC.md section 16.6)."""
    cum, c = [], 0
    slot_symbol = [0] * RANS_TOTAL
    for s, f in enumerate(freqs):
        cum.append(c)
        slot_symbol[c:c + f] = [s] * f
        c += f
    if len(stream) < 4:
        raise corrupt("%s: a rANS stream of %d bytes (at least 4)" % (what, len(stream)))
    x = int.from_bytes(stream[:4], "big")
    if not (RANS_LOW <= x < RANS_LOW << 8):
        raise corrupt("%s: the rANS initial state 0x%08x is outside [2^23, 2^31)" % (what, x))
    p, n = 4, len(stream)
    out = [0] * count
    mask = RANS_TOTAL - 1
    for i in range(count):
        slot = x & mask
        s = slot_symbol[slot]
        x = freqs[s] * (x >> RANS_BITS) + slot - cum[s]
        while x < RANS_LOW:
            if p == n:
                raise corrupt("%s: the rANS stream ends early" % what)
            x = (x << 8) | stream[p]
            p += 1
        out[i] = s
    if p != n:
        raise corrupt("%s: %d rANS bytes left over" % (what, n - p))
    if x != RANS_LOW:
        raise corrupt("%s: the rANS final state is 0x%08x, not 2^23" % (what, x))
    return out


def block_values(buf, count, what):
    """The mode, its parameter (k for the rANS modes, m for Golomb) and the `count` values of a
    block's bytes (SPEC.md section 16.6)."""
    r = _Bytes(buf, what)
    mode = r.u8()
    values = [0] * count
    if mode == MODE_GAPS_GOLOMB:
        m = r.varint()
        if not 1 <= m <= MAX_GOLOMB_M:
            raise corrupt("%s: Golomb parameter m = %d (1..2^62)" % (what, m))
        b = (m - 1).bit_length()
        u = (1 << b) - m
        bits = _Bits(r.take(r.left()), what)
        for i in range(count):
            q = bits.zeros(MAX_UNARY)
            rem = 0
            if b > 0:  # truncated binary, most significant bit first
                for _ in range(b - 1):
                    rem = (rem << 1) | bits.bit()
                if rem >= u:
                    rem = ((rem << 1) | bits.bit()) - u
            v = q * m + rem
            if v > MAX_VALUE:
                raise corrupt("%s: a value exceeds 2^62" % what)
            values[i] = v
        param = m
    elif mode in (MODE_GAPS_RANS, MODE_COUNTS_RANS):
        k = r.u8()
        if k > MAX_SPLIT:
            raise corrupt("%s: k = %d (at most %d)" % (what, k, MAX_SPLIT))
        nsym = r.u8()
        if not 1 <= nsym <= MAX_SYMBOLS:
            raise corrupt("%s: %d rANS symbols (1..64)" % (what, nsym))
        freqs = []
        for _ in range(nsym):
            f = r.varint()
            if f > RANS_TOTAL:
                raise corrupt("%s: a frequency of %d (at most 4096)" % (what, f))
            freqs.append(f)
        if sum(freqs) != RANS_TOTAL:
            raise corrupt("%s: the frequencies sum to %d, not 4096" % (what, sum(freqs)))
        length = r.varint()
        stream = r.take(length)
        symbols = rans_symbols(freqs, stream, count, what)
        bits = _Bits(r.take(r.left()), what)
        for i, q in enumerate(symbols):
            if q == ESCAPE:
                extra = bits.gamma()
                if extra > 1 << 62:
                    raise corrupt("%s: an escaped quotient too large" % what)
                q += extra
            if q << k >= MAX_VALUE:
                raise corrupt("%s: a value reaches 2^62" % what)
            values[i] = (q << k) | bits.get(k)
        param = k
    else:
        raise corrupt("%s: unknown block mode %d" % (what, mode))
    if not bits.at_end():
        raise corrupt("%s: the raw bit stream does not end in its last byte with zero padding" % what)
    return mode, param, values


def check_orderfree(h, chunks):
    """Codec 1 (SPEC.md section 16.7, M1-M16): returns the view of the DATA payload (the grid, the
    block directory and each block's sorted cells)."""
    # M1-M3
    if h["layout"] != 0:
        raise unsupported("layout %d is unknown" % h["layout"])
    if h["quantizer"] != QUANTIZER_RINGS:
        raise unsupported("quantizer %d is unknown for codec 1" % h["quantizer"])
    if h["bits"] != 0 or h["window_bits"] != 0 or h["required_flags"] != 0 or h["margin"] != 0.0:
        raise corrupt("header: codec 1 needs bits 0, window bits 0, no required flags and margin 0")
    # M4-M5
    if TAG_DATA not in chunks:
        raise corrupt("the data chunk 'DATA' is missing")
    if TAG_WTAB in chunks:
        raise corrupt("codec 1 has no window table, but the file holds 'WTAB'")
    dat = chunks[TAG_DATA]
    payload = dat["payload"]
    r = _Bytes(payload, "DATA: the ring grid's parameters")
    # M6-M9: the ring grid
    rings = r.varint()
    width = struct.unpack("<d", r.take(8))[0]
    nblocks = r.varint()
    if not 1 <= rings <= MAX_RINGS:
        raise corrupt("ring grid: %d rings is out of range (1..2^23)" % rings)
    if not (0.0 <= width <= MAX_WIDTH):
        raise corrupt("ring grid: width out of range")
    # M10-M13: the block directory
    valid = h["count"] - h["invalid_count"]
    if nblocks > rings:
        raise corrupt("DATA: more blocks than rings")
    r.what = "DATA: the block directory"
    blocks = []
    ring_sum = vec_sum = byte_sum = 0
    for b in range(nblocks):
        nr, nv, nb = r.varint(), r.varint(), r.varint()
        if nr == 0 or nr > rings - ring_sum:
            raise corrupt("DATA: the blocks' rings exceed the grid")
        if nv > valid - vec_sum:
            raise corrupt("DATA: the blocks hold more vectors than the header declares")
        if (nb == 0) != (nv == 0):
            raise corrupt("DATA: block %d has %d vectors in %d bytes (a block has bytes exactly when it has vectors)" % (b, nv, nb))
        if nb > len(payload):
            raise corrupt("DATA: a block is larger than the payload")
        blocks.append({"rings": nr, "vectors": nv, "bytes": nb, "first_ring": ring_sum, "first_vector": vec_sum})
        ring_sum += nr
        vec_sum += nv
        byte_sum += nb
    if ring_sum != rings:
        raise corrupt("DATA: the blocks do not cover every ring")
    if vec_sum != valid:
        raise corrupt("DATA: the blocks hold %d vectors, the header declares %d" % (vec_sum, valid))
    if byte_sum != r.left():
        raise corrupt("DATA: the blocks' sizes do not add up to the payload")
    # M14: the grid's cells (exact integers: the sum of up to 2^23 counts of up to 10^15)
    n = ring_cells(rings, width)
    hi, lo = n >> 25, n & ((1 << 25) - 1)
    if int(hi.sum()) * (1 << 25) + int(lo.sum()) > MAX_CELLS:
        raise corrupt("ring grid: more than 2^62 cells")
    offsets = np.zeros(rings + 1, dtype=np.int64)
    np.cumsum(n, out=offsets[1:])
    at = r.p
    for b in blocks:
        b["data"] = payload[at:at + b["bytes"]]
        at += b["bytes"]
        b["first_cell"] = int(offsets[b["first_ring"]])
        b["cells"] = int(offsets[b["first_ring"] + b["rings"]]) - b["first_cell"]
        b["mode"] = MODE_NAMES.get(b["data"][0], "unknown") if b["bytes"] else "empty"
    # M15: payload block checksums
    check_blocks(dat)
    # M16: every block's streams, before any output
    for idx, b in enumerate(blocks):
        b["cell_list"], param = block_cells(b, idx)
        if param is not None:
            b["m" if b["mode"] == "gaps-golomb" else "k"] = param
    h["rings"] = rings
    h["width"] = width
    h["cells"] = int(offsets[-1])
    h["block_log2"] = dat["block_log2"]
    h["blocks"] = [{k: v for k, v in b.items() if k not in ("data", "cell_list")} for b in blocks]
    return {"rings": rings, "width": width, "offsets": offsets, "cells_per_ring": n, "blocks": blocks}


def block_cells(b, idx):
    """M16: the sorted cells (global indices) of block b, from its bytes, and its mode's parameter
    (None for an empty block)."""
    what = "DATA: block %d" % idx
    if b["vectors"] == 0:  # no bytes either (M10)
        return [], None
    data, nv, cells, first = b["data"], b["vectors"], b["cells"], b["first_cell"]
    if data[0] == MODE_COUNTS_RANS:
        if cells > 64 * nv + (1 << 20):
            raise corrupt("%s: count mode over %d cells for %d vectors" % (what, cells, nv))
        mode, param, counts = block_values(data, cells, what)
        out, left = [], nv
        for c, m in enumerate(counts):
            if m > left:
                raise corrupt("%s: the counts exceed the block's %d vectors" % (what, nv))
            left -= m
            out.extend([first + c] * m)
        if left:
            raise corrupt("%s: the counts sum to %d, not %d" % (what, nv - left, nv))
        return out, param
    mode, param, gaps = block_values(data, nv, what)
    out, c, end = [], first, first + cells
    for g in gaps:
        if g >= end - c:
            raise corrupt("%s: a gap leaves the block's cells" % what)
        c += g
        out.append(c)
    return out, param


_libm_azimuth = False


def representatives(view, cells):
    """The decoded vectors (float32, shape (n, 3)) of global cell indices (SPEC.md section 16.3)."""
    cells = np.asarray(cells, dtype=np.int64)
    if len(cells) == 0:
        return np.zeros((0, 3), dtype=np.float32)
    offsets, n, rings = view["offsets"], view["cells_per_ring"], view["rings"]
    ring = np.searchsorted(offsets, cells, side="right") - 1
    j = cells - offsets[ring]
    h = PI / rings
    sin_t = np.zeros(rings)
    cos_t = np.zeros(rings)
    for i in np.unique(ring).tolist():
        t0 = float(i) * h
        t1 = PI if i + 1 == rings else float(i + 1) * h
        sin_t[i], cos_t[i], _ = best_candidate(t0, t1, PI / float(n[i]))
    inv_n = 1.0 / n[ring].astype(np.float64)
    t = (j.astype(np.float64) + 0.5) * inv_n - 0.5
    if _libm_azimuth:  # any sin/cos accurate to ~1e-15 (SPEC.md section 16.3): the C library's
        phi = (TWO_PI * t).tolist()
        s = np.array([math.sin(a) for a in phi])
        c = np.array([math.cos(a) for a in phi])
    else:
        s, c = sincos_turns(t)
    st, ct = sin_t[ring], cos_t[ring]
    return np.stack([(st * c).astype(np.float32), (st * s).astype(np.float32), ct.astype(np.float32)], axis=1)


def decode_orderfree(h, view):
    n = h["count"]
    out = np.zeros((n, 3), dtype=np.float32)  # invalid vectors (the last ones) stay (0, 0, 0)
    for b in view["blocks"]:  # every block was read by check_orderfree (M16)
        f = b["first_vector"]
        out[f:f + b["vectors"]] = representatives(view, b.pop("cell_list"))
    return out


# ---- decoding ----------------------------------------------------------------------------------


def decode(data, max_count=0):
    """Returns (header dict, float32 array of shape (count, 3)) or raises UvcError. max_count > 0:
    the output limit of SPEC.md section 18.1, checked after the container (C1..C23) and before the
    codec reads anything (UVC_ERROR_LIMIT)."""
    h, chunks, blocked_ancillary = parse(data)
    if max_count > 0 and h["count"] > max_count:
        raise UvcError("UVC_ERROR_LIMIT", "the file declares %d vectors, more than the limit of %d" % (h["count"], max_count))
    if h["codec"] == CODEC_SET:
        view = check_orderfree(h, chunks)
        check_ancillary(blocked_ancillary)
        return h, decode_orderfree(h, view)
    counts, payload = check_fixed(h, chunks)
    check_ancillary(blocked_ancillary)
    n = h["count"]
    valid = n - h["invalid_count"]
    bits = h["bits"]
    codes = np.array(unpack_fields(payload, valid, bits), dtype=np.uint64) if valid else np.zeros(0, np.uint64)
    q = oct_decode if h["quantizer"] == 0 else sf_decode
    y = q(codes, bits) if valid else np.zeros((0, 3))
    mapping = bool(h["required_flags"] & FLAG_MAPPING)
    nb = h["window_bits"]
    out = np.zeros((n, 3), dtype=np.float32)  # invalid vectors (the last ones) stay (0, 0, 0)
    start = 0
    for w, c in enumerate(counts):
        if c == 0:
            continue
        seg = y[start:start + c]
        if mapping and nb > 0:
            centre, k_geom = window_cap(window_rect(w, nb))
            k = min(1.0, k_geom * (1.0 + h["margin"]))
            if k < 1.0:
                seg = stretch(seg, centre, k)
        out[start:start + c] = seg.astype(np.float32)
        start += c
    return h, out


def self_test():
    # Published XXH64 values (seed 0), and the format's checksum, their low 32 bits.
    vectors = [(b"", 0xEF46DB3751D8E999), (b"a", 0xD24EC4F1A98C6E5B), (b"abc", 0x44BC2CF5AD770999),
               (b"Nobody inspects the spammish repetition", 0xFBCEA83C8A378BF1)]
    for s, want in vectors:
        got = xxh64_pure(s)
        if got != want or check32(s) != want & 0xFFFFFFFF:
            print("xxh64(%r) = %016x, expected %016x" % (s, got, want))
            return 1
    # Every path of the algorithm (32-byte stripes, 8-byte lanes, a 4-byte word, single bytes):
    # values of the xxHash library (libxxhash 0.8) for prefixes of a fixed byte sequence.
    rnd = bytes((i * 7 + 3) & 0xFF for i in range(1000))
    for k, want in ((37, 0xE32EF63802F5A3FD), (74, 0xD340158F8CF0FB15), (111, 0x6638CBBDD5D3E9AC),
                    (148, 0x097DBA50B0A3A0B0), (999, 0xC373150BE8D9AF9C)):
        if xxh64_pure(rnd[:k]) != want:
            print("xxh64 of %d bytes = %016x, expected %016x" % (k, xxh64_pure(rnd[:k]), want))
            return 1
    if _xxh64_fast is not None and any(xxh64_pure(rnd[:k]) != _xxh64_fast(rnd[:k]) for k in range(0, 1000, 7)):
        print("pure and xxhash-package XXH64 disagree")
        return 1
    print("self-test passed")
    return 0


def main(argv=None):
    global _use_pure, _fast_trig, _libm_azimuth
    ap = argparse.ArgumentParser(description="uvc container v1.0 reference decoder")
    ap.add_argument("input", nargs="*", help="a .uvc file (several with --many)")
    ap.add_argument("-o", "--output", help="write the decoded vectors as raw float32 xyz")
    ap.add_argument("--info", action="store_true", help="print the header as JSON")
    ap.add_argument("--many", action="store_true",
                    help="validate and decode every input; print one line per file, 'CODE_NAME<TAB>FILE' "
                         "(UVC_OK when accepted), and exit 0")
    ap.add_argument("--output-dir", help="with --many: write DIR/NAME.f32 for each accepted NAME.uvc")
    ap.add_argument("--pure-xxh64", action="store_true", help="do not use the xxhash package")
    ap.add_argument("--fast-trig", action="store_true",
                    help="numpy's cos/sin for sf (faster; may differ from libuvc in the last bit)")
    ap.add_argument("--libm-azimuth", action="store_true",
                    help="codec 1: the C library's sin/cos for the cell azimuths instead of the specified "
                         "polynomials (a conforming alternative; may differ from libuvc by a float32 rounding)")
    ap.add_argument("--max-count", type=int, default=0,
                    help="refuse a file declaring more vectors (UVC_ERROR_LIMIT) before reading its codec's data; 0: no limit")
    ap.add_argument("--self-test", action="store_true")
    a = ap.parse_args(argv)
    if a.pure_xxh64:
        _use_pure = True
    _fast_trig = a.fast_trig
    _libm_azimuth = a.libm_azimuth
    if a.self_test:
        return self_test()
    if a.many:
        for path in a.input:
            try:
                with open(path, "rb") as fh:
                    data = fh.read()
            except OSError as e:
                print("error: %s" % e, file=sys.stderr)
                return 2
            try:
                _, xyz = decode(data, a.max_count)
            except UvcError as e:
                print("%s\t%s" % (e.name, path))
                continue
            if a.output_dir:
                stem = os.path.basename(path)
                stem = stem[:-4] if stem.endswith(".uvc") else stem
                xyz.astype("<f4").tofile(os.path.join(a.output_dir, stem + ".f32"))
            print("UVC_OK\t%s" % path)
        return 0
    if len(a.input) != 1:
        ap.print_usage(sys.stderr)
        return 2
    try:
        with open(a.input[0], "rb") as fh:
            data = fh.read()
    except OSError as e:
        print("error: %s" % e, file=sys.stderr)
        return 2
    try:
        h, xyz = decode(data, a.max_count)
    except UvcError as e:
        print("error: %s (%d): %s" % (e.name, e.code, e.message), file=sys.stderr)
        return 10 + e.code
    if a.output:
        xyz.astype("<f4").tofile(a.output)
    if a.info or not a.output:
        print(json.dumps(h, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
