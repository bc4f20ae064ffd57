#!/usr/bin/env python3
"""Helper of make_golden.sh: writes the source vectors, derives the hand-made valid files and the
files that must be rejected. Byte layouts follow format/SPEC.md; the checksum (the low 32 bits of
XXH64, seed 0) comes from the reference decoder (format/reference_decoder.py), whose pure-Python
XXH64 is checked against the published test values.

    golden_tool.py sources DIR          write DIR/<source>.f32 for every source set
    golden_tool.py derive V1DIR         write the derived valid goldens (from the CLI-made ones)
    golden_tool.py reject V1DIR REJDIR  write REJDIR/*.uvc and REJDIR/MANIFEST.tsv
    golden_tool.py hostile DIR          write DIR/*.uvc and DIR/MANIFEST.tsv: tiny files declaring huge counts
"""

import os
import struct
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "format"))
import reference_decoder as ref  # noqa: E402

def check32(data):
    return ref.xxh64_pure(data) & 0xFFFFFFFF


# ---- sources -----------------------------------------------------------------------------------


def unit_rows(a):
    return a / np.linalg.norm(a, axis=1, keepdims=True)


def sources():
    """Deterministic source sets (numpy's PCG64 with fixed seeds)."""
    out = {}
    rng = np.random.default_rng(20261214)
    # 300 directions uniform on the sphere, with random lengths 0.5..2 (the encoder normalizes).
    v = unit_rows(rng.normal(size=(300, 3))) * rng.uniform(0.5, 2.0, size=(300, 1))
    out["uniform300"] = v
    # 400 clustered normals (three tight clusters, like the faces of a scanned object), then the
    # special directions: the axes, the poles, the azimuth seam with +0 and -0 in y.
    rng = np.random.default_rng(7)
    c = []
    for centre, spread, n in (((0.3, 0.2, 0.93), 0.03, 150), ((-0.7, 0.7, -0.1), 0.05, 120), ((0.0, -0.2, -0.98), 0.02, 114)):
        c.append(unit_rows(np.array(centre) + spread * rng.normal(size=(n, 3))))
    special = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1], [-1, -0.0, 0], [-1, 0.0, 0],
                        [-1, -1e-30, 0], [-1, 1e-30, 0], [1e-30, 0, 1], [0, 0, 3], [0.6, 0.8, 0], [-0.6, -0.8, 0],
                        [0.57735027, 0.57735027, 0.57735027], [-0.48, 0.6, -0.64]], dtype=np.float64)
    out["clustered400"] = np.concatenate(c + [special])
    # 256 vectors of which 9 are invalid (NaN, infinite or zero length), spread through the set.
    rng = np.random.default_rng(99)
    v = unit_rows(rng.normal(size=(256, 3)))
    bad = {3: [np.nan, 0, 0], 17: [0, 0, 0], 40: [np.inf, 1, 0], 41: [-0.0, 0.0, -0.0], 99: [1, 2, np.nan],
           128: [0, -np.inf, 0], 200: [np.nan, np.nan, np.nan], 254: [0, 0, 0], 255: [np.inf, np.inf, np.inf]}
    for i, b in bad.items():
        v[i] = b
    v[60] = [1e-40, 0, 0]  # a float32 subnormal: valid (non-zero length in double)
    v[61] = [3e38, -3e38, 1e38]  # near FLT_MAX: valid (finite squared length in double)
    out["invalid256"] = v
    # Only invalid vectors: the window table is all zero and the payload empty.
    out["allinvalid5"] = np.array([[0, 0, 0], [np.nan, 0, 0], [0, np.inf, 0], [0, 0, 0], [-np.inf, 0, np.nan]])
    out["empty0"] = np.zeros((0, 3))
    # The worked examples of SPEC.md section 21.
    out["example5"] = np.array([[0, 0, 1], [0.36, 0.48, 0.8], [0.48, 0.6, 0.64], [-1.6, 0, -1.2], [0.6, 0.48, 0.64]])
    # For codec 1: 1000 uniform directions, and 2000 vectors that are 100 directions 20 times each
    # (in a shuffled order), whose cells repeat.
    rng = np.random.default_rng(20261216)
    out["uniform1000"] = unit_rows(rng.normal(size=(1000, 3)))
    d = np.repeat(unit_rows(rng.normal(size=(100, 3))), 20, axis=0)
    out["dups2000"] = d[rng.permutation(len(d))]
    return {k: np.asarray(v, dtype="<f4") for k, v in out.items()}


def write_sources(d):
    os.makedirs(d, exist_ok=True)
    with np.errstate(invalid="ignore"):
        for name, v in sources().items():
            v.tofile(os.path.join(d, name + ".f32"))


# ---- byte surgery ------------------------------------------------------------------------------


class File:
    """A .uvc file as header bytes plus a list of [tag, body, blocked] chunks, re-serialized on
    demand.

    The header keeps its size (bytes 10..11); its checksum is its last 4 bytes. Serializing writes
    each chunk's size field (its body size, bit 63 set when the chunk is blocked) and its checksum
    over its tag, size field and body, except for a blocked chunk, whose checksum covers its frame,
    preamble and block table: its block checksums are kept as they are (fix_blocks recomputes
    them)."""

    def __init__(self, data):
        data = bytes(data)
        hs = struct.unpack_from("<H", data, 10)[0]
        self.header = bytearray(data[:hs])
        self.chunks = []
        pos = hs
        for _ in range(struct.unpack_from("<I", data, 20)[0]):
            tag = data[pos:pos + 4]
            field = struct.unpack_from("<Q", data, pos + 4)[0]
            size = field & ref.BLOCKED_SIZE_MASK
            self.chunks.append([bytes(tag), bytearray(data[pos + 12:pos + 12 + size]), bool(field >> 63)])
            pos += 16 + size
        assert pos == len(data)

    def chunk(self, tag):
        for c in self.chunks:
            if c[0] == tag:
                return c[1]
        raise KeyError(tag)

    def set(self, off, fmt, value):
        struct.pack_into("<" + fmt, self.header, off, value)

    def grow_header(self, size, fill):
        """Grows the header to `size` bytes: fields of a later minor version (`fill`, repeated) go
        between the 1.0 fields and the checksum, which moves to the new end."""
        extra = size - 68
        self.header = self.header[:64] + bytearray((fill * extra)[:extra]) + bytearray(4)
        self.set(10, "H", size)

    def fix_blocks(self, tag=b"DATA"):
        """Recomputes a blocked chunk's block checksums from its payload."""
        fix_block_sums(self.chunk(tag))

    def set_payload(self, payload, block_log2=16, tag=b"DATA"):
        """Replaces a blocked chunk's payload (new block table and checksums)."""
        for c in self.chunks:
            if c[0] == tag:
                c[1][:] = blocked_body(payload, block_log2)
                return
        raise KeyError(tag)

    def payload(self, tag=b"DATA"):
        d = self.chunk(tag)
        blocks, _ = ref.block_layout(len(d), d[0])
        return bytes(d[4 + 4 * blocks:])

    @staticmethod
    def frame(tag, body, blocked=False):
        frame = tag + struct.pack("<Q", len(body) | (ref.BLOCKED_FLAG if blocked else 0)) + bytes(body)
        checked = len(body)
        if blocked and len(body) >= 4:
            lay = ref.block_layout(len(body), body[0])
            if lay is not None:
                checked = 4 + 4 * lay[0]
        return frame + struct.pack("<I", check32(frame[:12 + checked]))

    def bytes(self, fix_counts=True, fix_header_sum=True):
        body = b"".join(File.frame(*c) for c in self.chunks)
        h = bytearray(self.header)
        if fix_counts:
            struct.pack_into("<I", h, 20, len(self.chunks))
            struct.pack_into("<Q", h, 24, len(h) + len(body))
        if fix_header_sum:
            struct.pack_into("<I", h, len(h) - 4, check32(h[:-4]))
        return bytes(h) + body


def fix_block_sums(d):
    """Recomputes the block checksums of a blocked body (bytearray) from its payload."""
    blocks, payload_size = ref.block_layout(len(d), d[0])
    bs = 1 << d[0]
    payload = bytes(d[4 + 4 * blocks:])
    for b in range(blocks):
        struct.pack_into("<I", d, 4 + 4 * b, check32(payload[b * bs:(b + 1) * bs]))


def blocked_body(payload, block_log2):
    """A blocked body: L, 3 zero bytes, the block checksums, the payload."""
    bs = 1 << block_log2
    sums = b"".join(struct.pack("<I", check32(payload[i:i + bs])) for i in range(0, len(payload), bs))
    return bytearray(bytes([block_log2, 0, 0, 0]) + sums + bytes(payload))


def fix_header(data):
    """Recomputes the header checksum of raw bytes (and nothing else), at the end of the header
    that bytes 10..11 declare."""
    d = bytearray(data)
    hs = struct.unpack_from("<H", d, 10)[0]
    struct.pack_into("<I", d, hs - 4, check32(d[:hs - 4]))
    return bytes(d)


def reblock(f, block_log2):
    """Rewrites the DATA chunk with another block size (its block checksums recomputed)."""
    f.set_payload(f.payload(), block_log2)


def read(p):
    with open(p, "rb") as fh:
        return fh.read()


def write(p, data):
    with open(p, "wb") as fh:
        fh.write(data)


# ---- codec 1 byte surgery ------------------------------------------------------------------------
# Writers for the streams of SPEC.md section 16, to make valid files the encoder does not write
# (several blocks, every mode) and files with one precise defect.


def varint(v):
    out = bytearray()
    while v >= 0x80:
        out.append((v & 0x7F) | 0x80)
        v >>= 7
    out.append(v)
    return bytes(out)


class Bits:
    """An LSB-first raw bit stream writer."""

    def __init__(self):
        self.v = 0
        self.n = 0

    def put(self, v, k):
        self.v |= (v & ((1 << k) - 1)) << self.n
        self.n += k

    def gamma(self, v):
        w = v + 1
        n = w.bit_length()
        self.put(0, n - 1)
        for b in range(n - 1, -1, -1):
            self.put((w >> b) & 1, 1)

    def bytes(self):
        return self.v.to_bytes((self.n + 7) // 8, "little")


def golomb_bits(values, m, quotients=None):
    """The raw bit stream of Golomb-coded values (SPEC.md section 16.6): for each, q zeros and a one,
    then r = v mod m in truncated binary, most significant bit first. `quotients` may replace the
    quotient of value i (quotients[i], the remainder kept), to write a value beyond 2^62."""
    b = Bits()
    nb = (m - 1).bit_length()
    u = (1 << nb) - m
    for i, v in enumerate(values):
        q, r = divmod(v, m)
        if quotients and i in quotients:
            q = quotients[i]
        b.put(0, q)
        b.put(1, 1)
        if nb:
            code, n = (r, nb - 1) if r < u else (r + u, nb)
            for bit in range(n - 1, -1, -1):
                b.put((code >> bit) & 1, 1)
    return b


def golomb_nbits(values, m):
    return golomb_bits(values, m).n


def golomb_block(values, m, quotients=None):
    """A block of mode 2: the mode, the varint m, the raw bit stream."""
    return bytes([ref.MODE_GAPS_GOLOMB]) + varint(m) + golomb_bits(values, m, quotients).bytes()


def rans_encode(symbols, freqs, x0=ref.RANS_LOW):
    """Static rANS, encoded backwards so that the decoder reads forwards; x0 is the state the
    decoder must end in (2^23 in a valid stream)."""
    cum = [0]
    for f in freqs:
        cum.append(cum[-1] + f)
    out = bytearray()
    x = x0
    for s in reversed(symbols):
        f = freqs[s]
        x_max = ((ref.RANS_LOW >> ref.RANS_BITS) << 8) * f
        while x >= x_max:
            out.append(x & 0xFF)
            x >>= 8
        x = ((x // f) << ref.RANS_BITS) + (x % f) + cum[s]
    for b in range(4):
        out.append((x >> (8 * b)) & 0xFF)
    return bytes(reversed(out))


def frequencies(hist):
    """Counts scaled to frequencies summing to 4096, every used symbol at least 1."""
    total = sum(hist)
    f = [max(1, (c * ref.RANS_TOTAL) // total) if c else 0 for c in hist]
    big = max(range(len(f)), key=lambda s: f[s])
    f[big] += ref.RANS_TOTAL - sum(f)
    assert f[big] >= 1 and sum(f) == ref.RANS_TOTAL
    return f


def rans_block(mode, values, k, x0=ref.RANS_LOW, edit_freqs=None):
    raw = Bits()
    symbols = []
    for v in values:
        q = v >> k
        if q >= ref.ESCAPE:
            symbols.append(ref.ESCAPE)
            raw.gamma(q - ref.ESCAPE)
        else:
            symbols.append(q)
        raw.put(v, k)
    nsym = max(symbols) + 1 if symbols else 1
    hist = [symbols.count(s) for s in range(nsym)] if symbols else [1]
    freqs = frequencies(hist)
    stream = rans_encode(symbols, freqs, x0)
    if edit_freqs:
        freqs = edit_freqs(list(freqs))
    return (bytes([mode, k, nsym]) + b"".join(varint(f) for f in freqs) + varint(len(stream)) + stream + raw.bytes())


def gaps_of(cells, first_cell):
    out, prev = [], first_cell
    for c in cells:
        out.append(c - prev)
        prev = c
    return out


def counts_of(cells, first_cell, ncells):
    out = [0] * ncells
    for c in cells:
        out[c - first_cell] += 1
    return out


class SetPayload:
    """The DATA payload of a codec-1 file: the ring count (varint), the width (f64), the block count
    (varint), the block directory, the block bytes."""

    def __init__(self, payload):
        r = ref._Bytes(payload, "grid")
        self.rings = r.varint()
        self.width = struct.unpack("<d", r.take(8))[0]
        nb = r.varint()
        self.dir = [[r.varint(), r.varint(), r.varint()] for _ in range(nb)]
        at = r.p
        self.blocks = []
        for e in self.dir:
            self.blocks.append(bytes(payload[at:at + e[2]]))
            at += e[2]
        assert at == len(payload)

    def set_block(self, i, data):
        self.blocks[i] = bytes(data)
        self.dir[i][2] = len(data)

    def grid(self, nblocks=None):
        """The ring count, the width and the block count, as written."""
        nb = len(self.dir) if nblocks is None else nblocks
        return varint(self.rings) + struct.pack("<d", self.width) + varint(nb)

    def bytes(self, nblocks=None, directory=None, grid=None):
        d = directory if directory is not None else b"".join(varint(x) for e in self.dir for x in e)
        g = grid if grid is not None else self.grid(nblocks)
        return g + d + b"".join(self.blocks)


def set_view(data):
    """The reference decoder's view of a valid codec-1 file, with each block's sorted cells
    (cell_list) and its mode's parameter (k or m)."""
    h, chunks, _ = ref.parse(data)
    view = ref.check_orderfree(h, chunks)
    return h, view


MIXED_CUTS = (40, 64, 80, 100, 120)  # the ring boundaries of set_blocks_mixed.uvc after its empty block
MIXED_MODES = (None, ("golomb", 13), ("rans", 0), ("counts", 0), ("rans", 3), ("golomb", 16), ("golomb", 1))


def set_blocks_mixed(v1):
    """set_u1000_1deg.uvc re-coded in 7 blocks that use every mode: an empty block (the rings
    around the north pole that hold no vector), then gaps with Golomb at m = 13 (truncated binary
    remainders of 3 and 4 bits), gaps with rANS at k = 0 (many escapes), per-cell counts, gaps with
    rANS at k = 3, gaps with Golomb at m = 16 (Rice: 4-bit remainders) and at m = 1 (unary only)."""
    src = read(os.path.join(v1, "set_u1000_1deg.uvc"))
    h, view = set_view(src)
    cells = [c for b in view["blocks"] for c in b["cell_list"]]
    offsets, rings = view["offsets"], view["rings"]
    ring = np.searchsorted(offsets, cells, side="right") - 1
    first_used = int(ring.min())
    assert first_used >= 1, "ring 0 holds a vector: no empty block at the pole"
    cuts = [0, first_used] + list(MIXED_CUTS) + [rings]
    f = File(src)
    p = SetPayload(f.payload())
    p.dir, p.blocks = [], []
    for i in range(len(cuts) - 1):
        r0, r1 = cuts[i], cuts[i + 1]
        first, end = int(offsets[r0]), int(offsets[r1])
        mine = [c for c in cells if first <= c < end]
        assert bool(mine) == (MIXED_MODES[i] is not None), i
        if not mine:
            data = b""
        elif MIXED_MODES[i][0] == "golomb":
            data = golomb_block(gaps_of(mine, first), MIXED_MODES[i][1])
        elif MIXED_MODES[i][0] == "rans":
            data = rans_block(ref.MODE_GAPS_RANS, gaps_of(mine, first), MIXED_MODES[i][1])
        else:
            data = rans_block(ref.MODE_COUNTS_RANS, counts_of(mine, first, end - first), MIXED_MODES[i][1])
        p.dir.append([r1 - r0, len(mine), len(data)])
        p.blocks.append(data)
    f.set_payload(p.bytes())
    return f.bytes()


def blocked_ancillary(v1):
    """oct8_w3.uvc with two blocked ancillary chunks a 1.0 reader does not know: 'blob' (1 KiB blocks,
    a 1500-byte payload: two blocks, the last partial) before DATA, and an empty blocked 'bnil' (a
    4-byte body: no block, no payload) at the end. A 1.0 reader checks and skips them."""
    f = File(read(os.path.join(v1, "oct8_w3.uvc")))
    blob = bytes((i * 37 + 11) & 0xFF for i in range(1500))
    f.chunks.insert(1, [b"blob", blocked_body(blob, 10), True])
    f.chunks.append([b"bnil", blocked_body(b"", 12), True])
    return f.bytes()


# ---- derived valid goldens ---------------------------------------------------------------------


def minor1_ancillary(v1):
    """oct8_w3.uvc as a later minor version (1.1) could write it: an 80-byte header (12 bytes of
    fields a 1.0 reader does not know, before the header checksum), an unknown optional flag, and
    unknown ancillary chunks, `note` twice (before WTAB and between WTAB and DATA) and an empty
    `zz\0\1` at the end. A 1.0 reader must decode it exactly as the original."""
    f = File(read(os.path.join(v1, "oct8_w3.uvc")))
    f.header[9] = 1
    f.header[18] = 0x80  # an optional flag this reader does not know: ignored
    f.grow_header(80, b"\xa5later minor fields")
    f.chunks.insert(0, [b"note", bytearray(b"ancillary chunk: readers that do not know it skip it\n")])
    f.chunks.insert(2, [b"note", bytearray(b"a second note: ancillary chunks may repeat\n")])
    f.chunks.append([b"zz\x00\x01", bytearray(b"")])  # empty body; bytes 1..3 of a tag are not checked
    return f


def derive(v1):
    write(os.path.join(v1, "oct8_w3_minor1_ancillary.uvc"), minor1_ancillary(v1).bytes())
    # The same codes with 1 KiB payload blocks instead of the encoder's 64 KiB: 2 blocks.
    f = File(read(os.path.join(v1, "sf32_w3.uvc")))
    reblock(f, 10)
    write(os.path.join(v1, "sf32_w3_blocks1k.uvc"), f.bytes())
    write(os.path.join(v1, "oct8_w3_blocked_ancillary.uvc"), blocked_ancillary(v1))
    write(os.path.join(v1, "set_blocks_mixed.uvc"), set_blocks_mixed(v1))
    for name, data in set_example5_limits(v1).items():
        write(os.path.join(v1, name + ".uvc"), data)


def recode_single_block(src, make):
    """A one-block codec-1 file with its block's bytes replaced by make(gaps of its cells)."""
    h, view = set_view(src)
    b = view["blocks"][0]
    assert len(view["blocks"]) == 1
    f = File(src)
    p = SetPayload(f.payload())
    p.set_block(0, make(gaps_of(b["cell_list"], b["first_cell"])))
    f.set_payload(p.bytes())
    return f.bytes()


def set_example5_limits(v1):
    """set_example5_1deg.uvc re-coded at the limits of the block parameters (SPEC.md section 16.6):
    gaps with rANS at k = 56 (one symbol: every quotient 0, 56 raw bits per value), and gaps with
    Golomb at m = 2^62 (62-bit remainders, a 9-byte varint m)."""
    src = read(os.path.join(v1, "set_example5_1deg.uvc"))
    return {
        "set_example5_rans_k56": recode_single_block(src, lambda g: rans_block(ref.MODE_GAPS_RANS, g, 56)),
        "set_example5_golomb_m2pow62": recode_single_block(src, lambda g: golomb_block(g, 1 << 62)),
    }


# ---- files that must be rejected ---------------------------------------------------------------


def reject(v1, rej):
    os.makedirs(rej, exist_ok=True)
    base = read(os.path.join(v1, "oct8_w3.uvc"))
    small = read(os.path.join(v1, "allinvalid5.uvc"))
    rows = []

    def add(name, data, code, why):
        try:  # the reference decoder (the specification) must agree with the expected code
            ref.decode(data)
            got = "UVC_OK"
        except ref.UvcError as e:
            got = e.name
        assert got == code, "%s: the reference decoder says %s, expected %s" % (name, got, code)
        assert name + ".uvc" not in [r[0] for r in rows], name
        if name.startswith("set_") and not why.startswith("from v1/"):
            why = "from v1/set_example5_1deg.uvc: " + why
        write(os.path.join(rej, name + ".uvc"), data)
        rows.append((name + ".uvc", code, why))

    def header_field(off, fmt, value, src=base):
        d = bytearray(src)
        struct.pack_into("<" + fmt, d, off, value)
        return fix_header(d)

    def chunk_edit(edit, src=base):
        f = File(src)
        edit(f)
        return f.bytes()

    def raw_field(off, fmt, value, src=base):  # no checksum recomputed
        d = bytearray(src)
        struct.pack_into("<" + fmt, d, off, value)
        return bytes(d)

    def flip(src, off, mask):
        d = bytearray(src)
        d[off] ^= mask
        return bytes(d)

    n = len(base)
    wtab_at = 68  # the offset of base's WTAB chunk (its tag)
    # -- framing and transport damage
    add("empty", b"", "UVC_ERROR_NOT_UVC", "0 bytes")
    add("not_uvc_png", b"\x89PNG\r\n\x1a\n" + base[8:], "UVC_ERROR_NOT_UVC", "PNG's magic in place of uvc's")
    add("not_uvc_text", b"x y z\n0 0 1\n", "UVC_ERROR_NOT_UVC", "a text file")
    add("truncated_magic", base[:5], "UVC_ERROR_TRUNCATED", "the first 5 bytes (a prefix of the magic)")
    add("truncated_header", base[:40], "UVC_ERROR_TRUNCATED", "the first 40 bytes")
    add("truncated_header_only", base[:68], "UVC_ERROR_TRUNCATED", "the header alone")
    add("truncated_last_byte", base[:-1], "UVC_ERROR_TRUNCATED", "the last byte missing")
    add("trailing_byte", base + b"\0", "UVC_ERROR_CORRUPT", "one zero byte appended")
    add("trailing_file", base + base, "UVC_ERROR_CORRUPT", "two files concatenated")
    add("text_crlf_to_lf", base.replace(b"\r\n", b"\n"), "UVC_ERROR_CORRUPT", "text-mode damage: every CR LF turned into LF")
    add("text_lf_to_crlf", base.replace(b"\n", b"\r\n"), "UVC_ERROR_CORRUPT", "text-mode damage: every LF turned into CR LF")
    add("high_bit_stripped", bytes([base[0] & 0x7F]) + base[1:], "UVC_ERROR_CORRUPT", "7-bit transfer: byte 0 0x89 became 0x09")
    add("ctrl_z_dropped", base[:6] + base[7:], "UVC_ERROR_CORRUPT", "the ^Z (byte 6) removed")
    # -- header fields (header checksum recomputed, so only the field is wrong)
    add("version_2", header_field(8, "B", 2), "UVC_ERROR_VERSION", "major version 2")
    add("version_0", header_field(8, "B", 0), "UVC_ERROR_VERSION", "major version 0")
    add("version_2_bad_sum", bytes(base[:8]) + b"\x02" + base[9:], "UVC_ERROR_VERSION",
        "major version 2, header checksum not recomputed (the version is checked first)")
    add("header_size_69", header_field(10, "H", 69), "UVC_ERROR_CORRUPT", "header size field 69 at minor version 0")
    grown0 = File(base)
    grown0.grow_header(72, b"\0")
    add("header_size_72_minor0", grown0.bytes(), "UVC_ERROR_CORRUPT",
        "a well-formed 72-byte header (checksum at 68..71, chunks after it) at minor version 0, whose header must have 68 bytes")
    add("header_size_67_minor1", raw_field(10, "H", 67, header_field(9, "B", 1)), "UVC_ERROR_CORRUPT",
        "minor version 1, header size field 67 (less than 68)")
    add("header_size_4097_minor1", raw_field(10, "H", 4097, header_field(9, "B", 1)), "UVC_ERROR_CORRUPT",
        "minor version 1, header size field 4097 (more than 4096)")
    grown1 = File(base)
    grown1.set(9, "B", 1)
    grown1.grow_header(76, b"\x11")
    g = bytearray(grown1.bytes())
    struct.pack_into("<I", g, 64, check32(g[:64]))  # the checksum where a 68-byte header has it, not at the end
    g[72:76] = b"\0\0\0\0"
    add("header_grown_checksum_at_64", bytes(g), "UVC_ERROR_CORRUPT",
        "minor version 1, a 76-byte header whose checksum is at bytes 64..67 instead of its last 4 bytes 72..75")
    add("header_grown_truncated", raw_field(10, "H", 2048, header_field(9, "B", 1)), "UVC_ERROR_TRUNCATED",
        "minor version 1, header size field 2048: the 418-byte file ends inside its header")
    add("header_checksum", flip(base, 64, 1), "UVC_ERROR_CORRUPT", "header checksum bit 0 flipped")
    add("header_count_flip", flip(base, 32, 4), "UVC_ERROR_CORRUPT", "a bit of the vector count flipped (header checksum not recomputed)")
    add("reserved_header_byte_19", header_field(19, "B", 0x80), "UVC_ERROR_CORRUPT", "reserved byte 19 set to 0x80")
    add("reserved_header_byte_19_bit0", header_field(19, "B", 0x01), "UVC_ERROR_CORRUPT", "reserved byte 19 set to 1")
    add("required_flag_1", header_field(17, "B", 0x03), "UVC_ERROR_UNSUPPORTED", "required flag bit 1 set (a required flag this reader does not know)")
    add("required_flag_7", header_field(17, "B", 0x81), "UVC_ERROR_UNSUPPORTED", "required flag bit 7 set (a required flag this reader does not know)")
    add("required_flag_before_file_size", header_field(24, "Q", n + 1, header_field(17, "B", 0x02)), "UVC_ERROR_UNSUPPORTED",
        "an unknown required flag and a wrong file size (the flags are checked first)")
    add("file_size_larger", header_field(24, "Q", n + 1), "UVC_ERROR_TRUNCATED", "file size field one more than the file")
    add("file_size_smaller", header_field(24, "Q", n - 1), "UVC_ERROR_CORRUPT", "file size field one less than the file")
    add("invalid_exceeds_count", header_field(40, "Q", 301), "UVC_ERROR_CORRUPT", "invalid count 301 > count 300")
    add("margin_negative", header_field(48, "d", -0.5), "UVC_ERROR_CORRUPT", "margin -0.5")
    add("margin_nan", header_field(48, "d", float("nan")), "UVC_ERROR_CORRUPT", "margin NaN")
    add("margin_huge", header_field(48, "d", 2e6), "UVC_ERROR_CORRUPT", "margin 2e6 > 1e6")
    add("max_error_181", header_field(56, "d", 181.0), "UVC_ERROR_CORRUPT", "declared max error 181 degrees")
    add("max_error_inf", header_field(56, "d", float("inf")), "UVC_ERROR_CORRUPT", "declared max error +inf")
    add("chunk_count_huge", header_field(20, "I", 0xFFFFFFFF), "UVC_ERROR_CORRUPT", "chunk count 2^32-1")
    add("chunk_count_0", header_field(20, "I", 0), "UVC_ERROR_CORRUPT", "chunk count 0 (the chunks do not fill the file)")
    add("chunk_count_3", header_field(20, "I", 3), "UVC_ERROR_CORRUPT", "chunk count 3 (no room for a third chunk's frame)")
    # Unknown ids: 255, not the next free id, which a later minor version is likelier to define.
    add("layout_255", header_field(12, "B", 255), "UVC_ERROR_UNSUPPORTED", "layout 255 (unknown)")
    add("codec_255", header_field(13, "B", 255), "UVC_ERROR_UNSUPPORTED", "codec 255 (unknown)")
    add("quantizer_255", header_field(14, "B", 255), "UVC_ERROR_UNSUPPORTED", "quantizer 255 (unknown)")
    add("bits_7", header_field(15, "B", 7), "UVC_ERROR_CORRUPT", "7 bits per vector")
    add("bits_33", header_field(15, "B", 33), "UVC_ERROR_CORRUPT", "33 bits per vector")
    add("window_bits_21", header_field(16, "B", 21), "UVC_ERROR_CORRUPT", "21 window bits")
    add("window_bits_4", header_field(16, "B", 4), "UVC_ERROR_CORRUPT", "4 window bits (the window table has 8 entries)")
    # -- chunk framing
    add("unknown_critical_chunk", chunk_edit(lambda f: f.chunks.insert(1, [b"ZZZZ", bytearray(b"x")])),
        "UVC_ERROR_UNSUPPORTED", "an unknown critical chunk 'ZZZZ' (frame, counts and checksums all valid)")
    add("tag_digit", chunk_edit(lambda f: f.chunks.insert(1, [b"1abc", bytearray(b"x")])),
        "UVC_ERROR_CORRUPT", "a chunk tagged '1abc' (first byte not a letter; frame, counts and checksums all valid)")
    add("tag_at_sign", chunk_edit(lambda f: f.chunks.append([b"@ABC", bytearray(b"")])),
        "UVC_ERROR_CORRUPT", "a chunk tagged '@ABC' at the end (0x40, just below 'A'; checksums valid)")
    add("duplicate_chunk", chunk_edit(lambda f: f.chunks.append([b"WTAB", bytearray(f.chunk(b"WTAB"))])),
        "UVC_ERROR_CORRUPT", "the WTAB chunk twice (a critical chunk may appear once)")
    add("duplicate_data", chunk_edit(lambda f: f.chunks.append([b"DATA", bytearray(f.chunk(b"DATA")), True])),
        "UVC_ERROR_CORRUPT", "the DATA chunk twice")
    add("missing_wtab", chunk_edit(lambda f: f.chunks.__setitem__(0, [b"wtab", f.chunks[0][1]])),
        "UVC_ERROR_CORRUPT", "WTAB renamed to the ancillary 'wtab' (checksum recomputed): no window table")
    add("missing_data", chunk_edit(lambda f: f.chunks.pop()), "UVC_ERROR_CORRUPT", "no DATA chunk")
    add("tag_flip_critical", flip(base, wtab_at + 3, 0x01), "UVC_ERROR_CORRUPT",
        "WTAB's tag byte 3 flipped to 'WTAC' (the chunk checksum covers the tag: not an unknown critical chunk)")
    anc = minor1_ancillary(v1).bytes()
    add("tag_flip_ancillary", flip(anc, 80 + 1, 0x01), "UVC_ERROR_CORRUPT",
        "from v1/oct8_w3_minor1_ancillary.uvc: the first 'note' tag flipped to 'nnte' (its chunk checksum catches it)")
    add("chunk_size_flip", flip(base, wtab_at + 4, 0x02), "UVC_ERROR_CORRUPT",
        "bit 1 of WTAB's size flipped, 10 -> 8 (the chunk checksum covers the size)")
    add("chunk_size_larger", bytes(base[:72]) + struct.pack("<Q", struct.unpack_from("<Q", base, 72)[0] + 1) + base[80:],
        "UVC_ERROR_CORRUPT", "WTAB's size field one more")
    add("chunk_size_huge", bytes(base[:72]) + struct.pack("<Q", 1 << 40) + base[80:],
        "UVC_ERROR_CORRUPT", "WTAB's size field 2^40 (more than the file holds)")
    add("chunk_checksum", flip(base, n - 1, 0x80), "UVC_ERROR_CORRUPT", "DATA's chunk checksum bit 31 flipped")

    # -- WTAB
    def wtab(i, v):
        return lambda f: f.chunk(b"WTAB").__setitem__(i, v)

    add("wtab_entry_format_255", chunk_edit(wtab(0, 255)), "UVC_ERROR_UNSUPPORTED", "window table entry format 255 (unknown)")
    add("wtab_count_bits_65", chunk_edit(wtab(1, 65)), "UVC_ERROR_CORRUPT", "window count width 65")
    add("wtab_count_bits_wrong", chunk_edit(lambda f: f.chunk(b"WTAB").__setitem__(1, f.chunk(b"WTAB")[1] + 1)),
        "UVC_ERROR_CORRUPT", "window count width one more (the table size no longer matches)")
    add("wtab_reserved", chunk_edit(wtab(3, 1)), "UVC_ERROR_CORRUPT", "window table reserved byte 3 set")
    add("wtab_sum", chunk_edit(lambda f: f.chunk(b"WTAB").__setitem__(4, f.chunk(b"WTAB")[4] ^ 1)),
        "UVC_ERROR_CORRUPT", "window 0's count changed by one (the counts no longer add up)")
    w0 = read(os.path.join(v1, "oct16_w0.uvc"))
    add("wtab_padding", chunk_edit(lambda f: f.chunk(b"WTAB").__setitem__(5, f.chunk(b"WTAB")[5] | 0x80), w0), "UVC_ERROR_CORRUPT",
        "from v1/oct16_w0.uvc (one 9-bit count, 300): the last padding bit of the counts set, chunk checksum recomputed")

    # -- DATA
    add("data_block_log2_9", chunk_edit(lambda f: f.chunk(b"DATA").__setitem__(0, 9)), "UVC_ERROR_CORRUPT", "payload block size 2^9")
    add("data_block_log2_31", chunk_edit(lambda f: f.chunk(b"DATA").__setitem__(0, 31)), "UVC_ERROR_CORRUPT", "payload block size 2^31")
    add("data_reserved", chunk_edit(lambda f: f.chunk(b"DATA").__setitem__(2, 1)), "UVC_ERROR_CORRUPT", "DATA reserved byte 2 set")
    add("data_short", chunk_edit(lambda f: f.chunk(b"DATA").pop()), "UVC_ERROR_CORRUPT", "DATA one byte short (checksums valid)")
    add("data_long", chunk_edit(lambda f: f.chunk(b"DATA").append(0)), "UVC_ERROR_CORRUPT", "DATA one byte long (checksums valid)")
    add("data_no_block_table", chunk_edit(lambda f: f.chunk(b"DATA").__delitem__(slice(7, None))), "UVC_ERROR_CORRUPT",
        "DATA's body cut to 7 bytes: its preamble and 3 bytes, too short for a block checksum (checksums valid)")
    b1k = read(os.path.join(v1, "sf32_w3_blocks1k.uvc"))
    add("data_size_fits_no_blocks", chunk_edit(lambda f: f.chunk(b"DATA").__delitem__(slice(1034, None)), b1k), "UVC_ERROR_CORRUPT",
        "from v1/sf32_w3_blocks1k.uvc: DATA cut to 1034 bytes, which no block table of 1 KiB blocks fits "
        "(one block would hold 1026 bytes, two would leave the second empty); checksums valid")
    data_at = wtab_at + 16 + len(File(base).chunk(b"WTAB"))  # base's DATA chunk (its tag)
    assert base[data_at:data_at + 4] == b"DATA"
    add("payload_bit_flip", flip(base, n - 4 - 100, 0x10), "UVC_ERROR_CORRUPT",
        "one payload bit flipped: its block checksum catches it (the DATA chunk checksum does not cover the payload)")
    add("block_checksum_flip", flip(base, data_at + 16, 0x01), "UVC_ERROR_CORRUPT",
        "bit 0 of payload block 0's checksum flipped (the DATA chunk checksum covers the block table)")

    def payload_flip_blocks_fixed(f):
        d = f.chunk(b"DATA")
        d[len(d) - 100] ^= 0x10
        f.fix_blocks()

    g = bytearray(chunk_edit(payload_flip_blocks_fixed))
    g[n - 4:] = base[n - 4:]  # the DATA chunk checksum as it was
    add("payload_flip_block_recomputed", bytes(g), "UVC_ERROR_CORRUPT",
        "one payload bit flipped and its block checksum recomputed, the DATA chunk checksum not (it covers the block table)")
    d = bytearray(b1k)
    d[len(d) - 4 - 300] ^= 0x04  # in payload block 1 (of 2; the payload ends before the 4-byte chunk checksum)
    add("payload_block1_damaged", bytes(d), "UVC_ERROR_CORRUPT",
        "from v1/sf32_w3_blocks1k.uvc: a bit of payload block 1 (the second, partial block) flipped; block 0 is intact")
    add("data_padding", chunk_edit(lambda f: (f.chunk(b"DATA").__setitem__(-1, f.chunk(b"DATA")[-1] | 0x80), f.fix_blocks()),
                                   read(os.path.join(v1, "oct11_w13.uvc"))), "UVC_ERROR_CORRUPT",
        "from v1/oct11_w13.uvc (300 codes of 11 bits: 4 padding bits): the last padding bit set, block and chunk checksums recomputed")
    # The smallest valid file minus its DATA block structure: count 5, all invalid, empty payload.
    add("allinvalid_count_6", fix_header(small[:32] + struct.pack("<Q", 6) + small[40:]), "UVC_ERROR_CORRUPT",
        "from v1/allinvalid5.uvc: count 6 with 5 invalid and no window entry (the counts no longer add up)")

    # -- the blocked flag (bit 63 of a chunk's size field)
    def set_flag(tag, blocked):
        def edit(f):
            for c in f.chunks:
                if c[0] == tag:
                    c[2] = blocked
        return edit

    add("data_not_blocked", chunk_edit(set_flag(b"DATA", False)), "UVC_ERROR_CORRUPT",
        "DATA without the blocked flag, its chunk checksum recomputed over its whole body (DATA must be blocked)")
    add("data_flag_cleared", flip(base, data_at + 11, 0x80), "UVC_ERROR_CORRUPT",
        "bit 63 of DATA's size field cleared, nothing recomputed")

    def wtab_blocked(f):
        f.chunks[0][1] = blocked_body(bytes(f.chunks[0][1]), 10)
        f.chunks[0][2] = True

    add("wtab_blocked", chunk_edit(wtab_blocked), "UVC_ERROR_CORRUPT",
        "WTAB as a well-formed blocked chunk (1 KiB blocks, its body as the payload, every checksum valid): WTAB must not be blocked")
    add("unknown_critical_blocked", chunk_edit(lambda f: f.chunks.insert(1, [b"ZZZZ", blocked_body(b"xyz" * 500, 10), True])),
        "UVC_ERROR_UNSUPPORTED", "an unknown critical blocked chunk 'ZZZZ' (two 1 KiB blocks, every checksum valid)")
    add("ancillary_blocked_block_log2_9", chunk_edit(lambda f: f.chunks.insert(1, [b"blob", bytearray(b"\x09\0\0\0" + b"x" * 40), True])),
        "UVC_ERROR_CORRUPT", "an ancillary chunk 'blob' flagged blocked with block size 2^9 in its preamble (chunk checksum valid)")
    add("ancillary_blocked_no_table", chunk_edit(lambda f: f.chunks.insert(1, [b"blob", bytearray(b"\x0a\0\0\0abc"), True])),
        "UVC_ERROR_CORRUPT", "an ancillary chunk 'blob' flagged blocked whose 7-byte body fits no block table")
    ba = read(os.path.join(v1, "oct8_w3_blocked_ancillary.uvc"))
    blob_at = 68 + 16 + len(File(ba).chunks[0][1])  # after WTAB
    assert ba[blob_at:blob_at + 4] == b"blob"
    add("ancillary_blocked_table_flip", flip(ba, blob_at + 16 + 4, 0x01), "UVC_ERROR_CORRUPT",
        "from v1/oct8_w3_blocked_ancillary.uvc: a bit of the 'blob' chunk's second block checksum flipped "
        "(its chunk checksum covers the block table)")

    blob_payload_at = blob_at + 12 + 4 + 4 * 2  # its preamble and two block checksums
    add("ancillary_blocked_payload_flip", flip(ba, blob_payload_at + 1024 + 100, 0x08), "UVC_ERROR_CORRUPT",
        "from v1/oct8_w3_blocked_ancillary.uvc: a bit of the 'blob' chunk's payload block 1 flipped (its block checksum "
        "catches it, although a reader skips the chunk; every other byte intact)")
    baf = File(ba)
    baf.chunk(b"WTAB")[0] = 255
    add("ancillary_blocked_payload_flip_wtab_format_255", flip(baf.bytes(), blob_payload_at + 1024 + 100, 0x08), "UVC_ERROR_UNSUPPORTED",
        "from v1/oct8_w3_blocked_ancillary.uvc: the damage of ancillary_blocked_payload_flip.uvc and WTAB entry format 255 "
        "(chunk checksum recomputed): the skipped chunks' payload blocks are checked last (C41), after the codec's checks")

    # -- codec 1 (from v1/set_example5_1deg.uvc unless said otherwise)
    s5 = read(os.path.join(v1, "set_example5_1deg.uvc"))
    mixed = read(os.path.join(v1, "set_blocks_mixed.uvc"))
    c400 = read(os.path.join(v1, "set_c400_1deg.uvc"))
    dups = read(os.path.join(v1, "set_dups2000_3deg.uvc"))
    fine = read(os.path.join(v1, "set_u1000_0p01deg.uvc"))
    empty = read(os.path.join(v1, "set_empty0_1deg.uvc"))

    def set_edit(src, edit):
        """Applies edit(SetPayload) and rewrites DATA with every checksum recomputed; edit may
        return the payload bytes itself."""
        f = File(src)
        p = SetPayload(f.payload())
        out = edit(p)
        f.set_payload(out if isinstance(out, (bytes, bytearray)) else p.bytes())
        return f.bytes()

    def grid(rings=None, width=None):
        def edit(p):
            if rings is not None:
                p.rings = rings
            if width is not None:
                p.width = width
        return edit

    for name, field, value, code, why in (
            ("set_layout_1", (12, "B"), 1, "UVC_ERROR_UNSUPPORTED", "layout 1 (unknown)"),
            ("set_quantizer_0", (14, "B"), 0, "UVC_ERROR_UNSUPPORTED",
             "quantizer 0 with codec 1 (codec 1 knows quantizer 2 only; a later minor version may define others)"),
            ("set_quantizer_3", (14, "B"), 3, "UVC_ERROR_UNSUPPORTED", "quantizer 3 with codec 1 (unknown)"),
            ("set_bits_16", (15, "B"), 16, "UVC_ERROR_CORRUPT", "bits 16 with codec 1 (must be 0)"),
            ("set_window_bits_3", (16, "B"), 3, "UVC_ERROR_CORRUPT", "window bits 3 with codec 1 (must be 0)"),
            ("set_mapping_flag", (17, "B"), 1, "UVC_ERROR_CORRUPT", "the mapping flag with codec 1 (no required flag is defined for it)"),
            ("set_margin_0p75", (48, "d"), 0.75, "UVC_ERROR_CORRUPT", "margin 0.75 with codec 1 (must be 0)")):
        add(name, header_field(field[0], field[1], value, s5), code, why)
    add("set_quantizer_3_bits_16", header_field(15, "B", 16, header_field(14, "B", 3, s5)), "UVC_ERROR_UNSUPPORTED",
        "quantizer 3 and bits 16 with codec 1: the quantizer is checked first")
    add("codec1_on_fixed_rate_file", header_field(13, "B", 1), "UVC_ERROR_UNSUPPORTED",
        "v1/oct8_w3.uvc with codec 1 in its header: its quantizer 0 is unknown to codec 1 (checked before its 8 bits and its WTAB)")
    add("set_wtab_present", chunk_edit(lambda f: f.chunks.insert(0, [b"WTAB", bytearray(b"\0\0\0\0"), False]), s5), "UVC_ERROR_CORRUPT",
        "a WTAB chunk (a well-formed empty window table, checksums valid) in a codec-1 file")
    add("set_data_missing", chunk_edit(lambda f: f.chunks.__setitem__(0, [b"data", f.chunks[0][1], True]), s5), "UVC_ERROR_CORRUPT",
        "DATA renamed to the ancillary 'data' (a valid blocked chunk): no DATA chunk")
    add("set_data_not_blocked", chunk_edit(set_flag(b"DATA", False), s5), "UVC_ERROR_CORRUPT",
        "DATA without the blocked flag, its chunk checksum recomputed over its whole body")

    def blob_after_data(f):
        f.chunks.append([b"blob", blocked_body(bytes((i * 11 + 5) & 0xFF for i in range(300)), 10), True])

    sba = File(s5)
    blob_after_data(sba)
    sba = bytearray(sba.bytes())
    sba[-4 - 100] ^= 0x20  # in the blob's payload (before its chunk checksum)
    add("set_ancillary_blocked_payload_flip", bytes(sba), "UVC_ERROR_CORRUPT",
        "a blocked ancillary chunk 'blob' (1 KiB blocks, a 300-byte payload) after DATA, a bit of its payload flipped: refused "
        "after the codec's checks pass")
    # the grid's parameters: varint R, f64 W, varint B
    r5 = len(varint(SetPayload(File(s5).payload()).rings))
    add("set_payload_empty", set_edit(s5, lambda p: b""), "UVC_ERROR_CORRUPT", "an empty DATA payload (no ring count)")
    add("set_grid_cut_in_width", set_edit(s5, lambda p: p.grid()[:r5 + 7]), "UVC_ERROR_CORRUPT",
        "DATA's payload cut to the ring count and 7 bytes of the width")
    add("set_grid_no_block_count", set_edit(s5, lambda p: p.grid()[:r5 + 8]), "UVC_ERROR_CORRUPT",
        "DATA's payload cut after the width: no block count")
    add("set_rings_varint_overlong", set_edit(s5, lambda p: p.bytes(grid=b"\x80\x81\x00" + struct.pack("<d", p.width) + varint(1))),
        "UVC_ERROR_CORRUPT", "the ring count 128 written as 80 81 00, a varint with a redundant final zero group")
    add("set_block_count_varint_overlong", set_edit(s5, lambda p: p.bytes(grid=varint(p.rings) + struct.pack("<d", p.width) + b"\x81\x00")),
        "UVC_ERROR_CORRUPT", "the block count 1 written as 81 00, a varint with a redundant final zero group")

    def draft_layout(p):
        """The payload as earlier drafts of 1.0 wrote it: u32 R, f64 W, u32 B, the directory, and
        the block as Rice codes (mode 2, a k byte, q zeros and a one, k remainder bits)."""
        b = view5["blocks"][0]
        k = 11
        raw = Bits()
        for g in gaps_of(b["cell_list"], b["first_cell"]):
            raw.put(0, g >> k)
            raw.put(1, 1)
            raw.put(g, k)
        block = bytes([2, k]) + raw.bytes()
        return struct.pack("<IdI", p.rings, p.width, 1) + varint(p.rings) + varint(5) + varint(len(block)) + block

    h5, view5 = set_view(s5)
    add("set_draft_layout", set_edit(s5, draft_layout), "UVC_ERROR_CORRUPT",
        "the payload in the layout of earlier drafts of 1.0 (u32 ring count, f64 width, u32 block count; a Rice block with a k "
        "byte): its first bytes 80 00 are not a canonical varint")
    add("set_rings_0", set_edit(s5, grid(rings=0)), "UVC_ERROR_CORRUPT", "0 rings")
    add("set_rings_2pow23_plus_1", set_edit(s5, grid(rings=(1 << 23) + 1)), "UVC_ERROR_CORRUPT", "2^23 + 1 rings (at most 2^23)")
    add("set_width_negative", set_edit(s5, grid(width=-1.0)), "UVC_ERROR_CORRUPT", "width -1")
    add("set_width_nan", set_edit(s5, grid(width=float("nan"))), "UVC_ERROR_CORRUPT", "width NaN")
    add("set_width_2e15", set_edit(s5, grid(width=2e15)), "UVC_ERROR_CORRUPT", "width 2e15 (at most 1e15)")

    def huge_grid(p):
        p.rings, p.width = 1 << 23, 1e12
        p.dir[0][0] = p.rings

    cells_huge = int(ref.ring_cells(1 << 23, 1e12).sum())
    assert (1 << 62) < cells_huge < (1 << 64) - (1 << 62)
    add("set_cells_over_2pow62", set_edit(s5, huge_grid), "UVC_ERROR_CORRUPT",
        "2^23 rings of width 1e12, both in range, in one block holding the 5 vectors: the grid has %d cells, more than 2^62 "
        "(checked after the directory)" % cells_huge)
    add("set_blocks_exceed_rings", set_edit(s5, lambda p: p.bytes(nblocks=p.rings + 1)), "UVC_ERROR_CORRUPT",
        "a block count of rings + 1 (129)")
    add("set_directory_cut", set_edit(s5, lambda p: p.grid()), "UVC_ERROR_CORRUPT",
        "one block announced, the payload ends after the grid's parameters (the directory is cut short)")
    add("set_directory_varint_overlong", set_edit(s5, lambda p: p.bytes(directory=b"\x80\x81\x00" + varint(5) + varint(p.dir[0][2]))),
        "UVC_ERROR_CORRUPT", "the block's ring count 128 written as 80 81 00, a varint with a redundant final zero group")
    add("set_directory_varint_65_bits", set_edit(s5, lambda p: p.bytes(directory=b"\xff" * 9 + b"\x02" + varint(5) + varint(p.dir[0][2]))),
        "UVC_ERROR_CORRUPT", "the block's ring count a 10-byte varint whose last byte is 2 (more than 64 bits)")

    def no_block(p):
        p.dir, p.blocks = [], []

    add("set_no_block", set_edit(empty, no_block), "UVC_ERROR_CORRUPT",
        "from v1/set_empty0_1deg.uvc (no vector): its one empty block removed, block count 0 (the blocks must cover every ring, "
        "even without a vector)")

    def dir_entry(i, j, value):
        def edit(p):
            p.dir[i][j] = value
        return edit

    add("set_directory_rings_0", set_edit(mixed, dir_entry(0, 0, 0)), "UVC_ERROR_CORRUPT",
        "from v1/set_blocks_mixed.uvc: block 0 with 0 rings")
    add("set_directory_rings_short", set_edit(mixed, lambda p: p.dir[-1].__setitem__(0, p.dir[-1][0] - 1)), "UVC_ERROR_CORRUPT",
        "from v1/set_blocks_mixed.uvc: the last block one ring shorter (the blocks do not cover every ring)")
    add("set_directory_rings_over", set_edit(mixed, lambda p: p.dir[-1].__setitem__(0, p.dir[-1][0] + 1)), "UVC_ERROR_CORRUPT",
        "from v1/set_blocks_mixed.uvc: the last block one ring longer (the blocks exceed the grid)")
    add("set_directory_vectors_over", set_edit(s5, dir_entry(0, 1, 6)), "UVC_ERROR_CORRUPT",
        "the block holds 6 vectors, the header declares 5")
    add("set_directory_vectors_short", header_field(32, "Q", 6, s5), "UVC_ERROR_CORRUPT",
        "header count 6, the block holds 5 (the directory's vectors do not add up to the header's valid count)")
    add("set_directory_bytes_over", set_edit(s5, lambda p: p.dir[0].__setitem__(2, p.dir[0][2] + 1)), "UVC_ERROR_CORRUPT",
        "the block's size one more than its bytes (the block sizes do not add up to the payload)")
    add("set_directory_bytes_huge", set_edit(s5, dir_entry(0, 2, 1 << 40)), "UVC_ERROR_CORRUPT",
        "the block's size 2^40 (larger than the payload)")
    add("set_directory_no_bytes", set_edit(s5, lambda p: p.set_block(0, b"")), "UVC_ERROR_CORRUPT",
        "the block holds 5 vectors in 0 bytes (its bytes removed, the sizes consistent)")
    add("set_directory_bytes_no_vectors", set_edit(mixed, lambda p: p.set_block(0, b"\x02\x01")), "UVC_ERROR_CORRUPT",
        "from v1/set_blocks_mixed.uvc: the empty block 0 (no vector) given the 2 bytes 02 01 of a Golomb block of no value "
        "(a block has bytes exactly when it holds vectors)")
    d = bytearray(s5)
    d[-5] ^= 0x04
    add("set_payload_bit_flip", bytes(d), "UVC_ERROR_CORRUPT", "a bit of the block's raw stream flipped: the payload block checksum catches it")

    def block_edit(i, fn):
        def edit(p):
            p.set_block(i, fn(bytearray(p.blocks[i])))
        return edit

    def set_byte(off, value, xor=False):
        def fn(b):
            b[off] = b[off] ^ value if xor else value
            return b
        return fn

    b5 = view5["blocks"][0]
    gaps5 = gaps_of(b5["cell_list"], b5["first_cell"])
    assert b5["mode"] == "gaps-golomb", b5["mode"]
    m5 = b5["m"]
    golomb5 = golomb_block(gaps5, m5)
    assert golomb5 == bytes(b5["data"]), "the Golomb writer does not reproduce libuvc's block"
    head5 = 1 + len(varint(m5))  # the mode and the varint m

    def first_refused_flip(src, i, start):
        """The first bit flip of block i's bytes from byte `start` on that the decoder refuses
        (a flip may also give another valid stream)."""
        size = len(SetPayload(File(src).payload()).blocks[i])
        for bit in range(8 * start, 8 * size):
            g = set_edit(src, block_edit(i, set_byte(bit // 8, 1 << (bit % 8), xor=True)))
            try:
                ref.decode(g)
            except ref.UvcError:
                return bit, g
        raise AssertionError("no flip refused")

    bit, g = first_refused_flip(s5, 0, head5)
    add("set_stream_inconsistent", g, "UVC_ERROR_CORRUPT",
        "bit %d of the (Golomb) block's raw stream flipped (the first flip that leaves no valid stream), every checksum "
        "recomputed: only the codec catches it" % (bit - 8 * head5))
    add("set_mode_3", set_edit(s5, block_edit(0, set_byte(0, 3))), "UVC_ERROR_CORRUPT", "block mode 3 (unknown)")
    add("set_golomb_m_0", set_edit(s5, lambda p: p.set_block(0, b"\x02\x00" + p.blocks[0][head5:])), "UVC_ERROR_CORRUPT",
        "the Golomb parameter m = 0 (1..2^62)")
    add("set_golomb_m_over_2pow62", set_edit(s5, lambda p: p.set_block(0, b"\x02" + varint((1 << 62) + 1) + p.blocks[0][head5:])),
        "UVC_ERROR_CORRUPT", "the Golomb parameter m = 2^62 + 1 (at most 2^62)")
    add("set_golomb_value_wraps", set_edit(s5, lambda p: p.set_block(0, golomb_block(gaps5, 1 << 62, quotients={0: 4}))),
        "UVC_ERROR_CORRUPT", "the block re-coded with Golomb m = 2^62, the first value with quotient 4: 4 * 2^62 + r is over 2^62 "
        "(in 64-bit arithmetic it wraps to r, the original gap, and the file would decode as the original)")
    add("set_golomb_value_2pow62_plus_1", set_edit(s5, lambda p: p.set_block(0, golomb_block([(1 << 62) + 1] + gaps5[1:], 1 << 62))),
        "UVC_ERROR_CORRUPT", "the block re-coded with Golomb m = 2^62, the first value 2^62 + 1 (q = 1, r = 1): one more than "
        "the largest value")
    mb = SetPayload(File(mixed).payload())
    assert mb.blocks[2][0] == ref.MODE_GAPS_RANS
    add("set_k_57", set_edit(mixed, block_edit(2, set_byte(1, 57))), "UVC_ERROR_CORRUPT",
        "from v1/set_blocks_mixed.uvc: block 2 (gaps with rANS, k = 0) with its k byte set to 57 (at most 56)")
    add("set_rans_value_wraps", set_edit(s5, lambda p: p.set_block(0, rans_block(ref.MODE_GAPS_RANS, [(256 << 56) | gaps5[0]] + gaps5[1:], 56))),
        "UVC_ERROR_CORRUPT", "the block re-coded as gaps with rANS at k = 56, the first value's quotient 256 (an escape, e = 193): "
        "(256 << 56) + r is over 2^62 (in 64-bit arithmetic it wraps to r, the original gap)")
    add("set_rans_value_2pow62", set_edit(s5, lambda p: p.set_block(0, rans_block(ref.MODE_GAPS_RANS, [(64 << 56) | gaps5[0]] + gaps5[1:], 56))),
        "UVC_ERROR_CORRUPT", "the block re-coded as gaps with rANS at k = 56, the first value's quotient 64 (an escape, e = 1): "
        "the value reaches 2^62 (a rANS-mode value is below 2^62)")
    add("set_rans_k56_raw_bit55", set_edit(s5, lambda p: p.set_block(0, rans_block(ref.MODE_GAPS_RANS,
                                                                                   [g | (1 << 55) if i == 2 else g for i, g in enumerate(gaps5)], 56))),
        "UVC_ERROR_CORRUPT", "the block re-coded as gaps with rANS at k = 56 (one symbol), bit 55 of the third value's raw bits set "
        "(at bit 4 of its byte): the gap leaves the block")
    nbits = golomb_nbits(gaps5, m5)
    assert nbits % 8, "no padding bit in set_example5_1deg's block"
    add("set_padding_nonzero", set_edit(s5, block_edit(0, set_byte(-1, 0x80, xor=True))), "UVC_ERROR_CORRUPT",
        "the last padding bit of the (Golomb) block's raw stream set (%d bits in %d bytes)" % (nbits, (nbits + 7) // 8))
    add("set_raw_extra_byte", set_edit(s5, lambda p: p.set_block(0, p.blocks[0] + b"\0")), "UVC_ERROR_CORRUPT",
        "a zero byte appended to the block (the raw stream must end in its last byte)")
    add("set_raw_short", set_edit(s5, lambda p: p.set_block(0, p.blocks[0][:-1])), "UVC_ERROR_CORRUPT",
        "the block's last byte removed (the raw stream ends early)")
    last_fix = list(gaps5)
    last_fix[-1] += b5["cells"] - (b5["cell_list"][-1] - b5["first_cell"])
    add("set_gap_beyond_grid", set_edit(s5, lambda p: p.set_block(0, golomb_block(last_fix, m5))), "UVC_ERROR_CORRUPT",
        "the last gap made to reach the first cell after the grid (Golomb, re-coded)")

    hm, viewm = set_view(mixed)
    bm = viewm["blocks"]
    assert [b["mode"] for b in bm] == ["empty", "gaps-golomb", "gaps-rans", "counts-rans", "gaps-rans", "gaps-golomb", "gaps-golomb"], \
        [b["mode"] for b in bm]

    def regap(i, change, mode="golomb", param=13, **kw):
        def edit(p):
            b = bm[i]
            g = gaps_of(b["cell_list"], b["first_cell"])
            change(g, b)
            p.set_block(i, golomb_block(g, param) if mode == "golomb" else rans_block(ref.MODE_GAPS_RANS, g, param, **kw))
        return edit

    def into_next_block(g, b):
        g[-1] += b["cells"] - (b["cell_list"][-1] - b["first_cell"])

    add("set_gap_leaves_block", set_edit(mixed, regap(1, into_next_block)), "UVC_ERROR_CORRUPT",
        "from v1/set_blocks_mixed.uvc: block 1's last gap made to reach block 2's first cell (inside the grid, outside the "
        "block; Golomb, re-coded)")
    add("set_gap_leaves_block_rans", set_edit(mixed, regap(4, into_next_block, mode="rans", param=3)), "UVC_ERROR_CORRUPT",
        "from v1/set_blocks_mixed.uvc: block 4's last gap made to reach block 5's first cell (gaps with rANS, re-coded)")
    add("set_rans_final_state", set_edit(mixed, regap(2, lambda g, b: None, mode="rans", param=0, x0=ref.RANS_LOW + 1)), "UVC_ERROR_CORRUPT",
        "from v1/set_blocks_mixed.uvc: block 2 re-coded from the rANS state 2^23 + 1: its symbols decode, but the final state is "
        "not 2^23")
    b2 = bytes(bm[2]["data"])
    nsym2 = b2[2]
    r2 = ref._Bytes(b2[3:], "x")
    for _ in range(nsym2):
        r2.varint()
    len_at = 3 + r2.p
    slen = r2.varint()
    stream_at = 3 + r2.p
    add("set_rans_initial_state_low", set_edit(mixed, block_edit(2, set_byte(stream_at, 0x00))), "UVC_ERROR_CORRUPT",
        "from v1/set_blocks_mixed.uvc: block 2's rANS stream starts with 00 (initial state below 2^23)")
    add("set_rans_initial_state_high", set_edit(mixed, block_edit(2, set_byte(stream_at, 0x80))), "UVC_ERROR_CORRUPT",
        "from v1/set_blocks_mixed.uvc: block 2's rANS stream starts with 80 (initial state 2^31 or more)")

    def stream_len(delta, insert=b""):
        def fn(b):
            return bytearray(b[:len_at] + varint(slen + delta) + b[stream_at:stream_at + slen] + insert + b[stream_at + slen:])
        return fn

    add("set_rans_byte_left_over", set_edit(mixed, block_edit(2, stream_len(1, b"\x5a"))), "UVC_ERROR_CORRUPT",
        "from v1/set_blocks_mixed.uvc: a byte added at the end of block 2's rANS stream (its length one more): not every "
        "stream byte is consumed")
    add("set_rans_stream_3_bytes", set_edit(mixed, block_edit(2, lambda b: bytearray(b[:len_at] + varint(3) + b[stream_at:]))),
        "UVC_ERROR_CORRUPT", "from v1/set_blocks_mixed.uvc: block 2's rANS stream length 3 (at least 4)")
    add("set_rans_nsym_0", set_edit(mixed, block_edit(2, set_byte(2, 0))), "UVC_ERROR_CORRUPT",
        "from v1/set_blocks_mixed.uvc: block 2 with 0 rANS symbols")
    add("set_rans_nsym_65", set_edit(mixed, block_edit(2, set_byte(2, 65))), "UVC_ERROR_CORRUPT",
        "from v1/set_blocks_mixed.uvc: block 2 with 65 rANS symbols (at most 64)")

    def freq_minus_one(fr):
        i = max(range(len(fr)), key=lambda s: fr[s])
        fr[i] -= 1
        return fr

    add("set_rans_frequencies_4095", set_edit(mixed, regap(2, lambda g, b: None, mode="rans", param=0, edit_freqs=freq_minus_one)),
        "UVC_ERROR_CORRUPT", "from v1/set_blocks_mixed.uvc: block 2's largest frequency one less (they sum to 4095)")
    add("set_rans_frequency_4097", set_edit(mixed, regap(2, lambda g, b: None, mode="rans", param=0,
                                                         edit_freqs=lambda fr: [4097] + [0] * (len(fr) - 1))),
        "UVC_ERROR_CORRUPT", "from v1/set_blocks_mixed.uvc: block 2's first frequency 4097, the others 0")
    raw2 = sum(2 * ((g - ref.ESCAPE) + 1).bit_length() - 1 for g in gaps_of(bm[2]["cell_list"], bm[2]["first_cell"]) if g >= ref.ESCAPE)
    assert bm[2]["data"][1] == 0 and raw2 % 8 != 0, "block 2's raw stream (gamma codes only, k = 0) has no padding bit"
    add("set_rans_raw_padding", set_edit(mixed, block_edit(2, set_byte(-1, 0x80, xor=True))), "UVC_ERROR_CORRUPT",
        "from v1/set_blocks_mixed.uvc: the last padding bit of block 2's raw stream (after its rANS stream) set")

    def recount(change):
        def edit(p):
            b = bm[3]
            c = counts_of(b["cell_list"], b["first_cell"], b["cells"])
            change(c)
            p.set_block(3, rans_block(ref.MODE_COUNTS_RANS, c, 0))
        return edit

    def first_nonzero(c):
        return next(i for i, x in enumerate(c) if x)

    add("set_counts_exceed", set_edit(mixed, recount(lambda c: c.__setitem__(0, c[0] + 1))), "UVC_ERROR_CORRUPT",
        "from v1/set_blocks_mixed.uvc: block 3 (counts) with its first cell's count one more: the counts exceed the block's vectors")
    add("set_counts_short", set_edit(mixed, recount(lambda c: c.__setitem__(first_nonzero(c), c[first_nonzero(c)] - 1))),
        "UVC_ERROR_CORRUPT", "from v1/set_blocks_mixed.uvc: block 3 (counts) with one count one less: the counts sum to one less "
        "than the block's vectors")
    hf, viewf = set_view(fine)
    assert viewf["blocks"][0]["cells"] > 64 * viewf["blocks"][0]["vectors"] + (1 << 20)
    add("set_counts_too_many_cells", set_edit(fine, block_edit(0, set_byte(0, ref.MODE_COUNTS_RANS))), "UVC_ERROR_CORRUPT",
        "from v1/set_u1000_0p01deg.uvc: the block's mode set to counts over its %d cells for %d vectors (more than 64 per vector "
        "+ 2^20)" % (viewf["blocks"][0]["cells"], viewf["blocks"][0]["vectors"]))
    hc, viewc = set_view(c400)
    bc = viewc["blocks"][0]
    assert bc["mode"] == "gaps-rans"
    gc = gaps_of(bc["cell_list"], bc["first_cell"])
    kc = bc["data"][1]
    assert any((g >> kc) >= ref.ESCAPE for g in gc), "no escape in set_c400_1deg"
    add("set_escape_gamma_cut", set_edit(c400, lambda p: p.set_block(0, p.blocks[0][:-((kc * len(gc)) // 8 + 2)])),
        "UVC_ERROR_CORRUPT", "from v1/set_c400_1deg.uvc: the block's raw stream (Elias gamma codes of escapes, and k bits per value) "
        "cut short")
    hd, viewd = set_view(dups)
    assert viewd["blocks"][0]["mode"] == "counts-rans"
    bit, g = first_refused_flip(dups, 0, len(viewd["blocks"][0]["data"]) // 2)
    add("set_counts_stream_flip", g, "UVC_ERROR_CORRUPT",
        "from v1/set_dups2000_3deg.uvc (counts with rANS): bit %d of the block flipped (the first from its middle on that "
        "leaves no valid stream), every checksum recomputed" % bit)

    with open(os.path.join(rej, "MANIFEST.tsv"), "w") as fh:
        fh.write("# file\texpected code\twhat is wrong (derived from v1/oct8_w3.uvc unless it says otherwise)\n")
        for r in rows:
            fh.write("%s\t%s\t%s\n" % r)


# ---- hostile files: tiny, valid checksums, huge declared counts ---------------------------------
# Made from scratch (not derived), each as small as its kind allows, for the limits of SPEC.md
# section 18.1: libuvc must refuse or bound each in little time and memory (tests/test_hostile.cpp).


def whole_file(codec, quantizer, bits, count, invalid, chunks, max_error_deg=0.0):
    """A version 1.0 file: the header, then the chunks [(tag, body, blocked)], every checksum valid."""
    body = b"".join(File.frame(tag, b, blocked) for tag, b, blocked in chunks)
    h = bytearray(68)
    h[0:8] = ref.MAGIC
    h[8], h[9] = 1, 0
    struct.pack_into("<H", h, 10, 68)
    h[12], h[13], h[14], h[15], h[16] = 0, codec, quantizer, bits, 0
    struct.pack_into("<IQQQdd", h, 20, len(chunks), 68 + len(body), count, invalid, 0.0, max_error_deg)
    struct.pack_into("<I", h, 64, check32(h[:64]))
    return bytes(h) + body


def fixed_file(count, invalid):
    """Codec 0, oct8, one window holding the count - invalid valid vectors (codes 0)."""
    valid = count - invalid
    cw = valid.bit_length()
    table = bytes([0, cw, 0, 0]) + valid.to_bytes((cw + 7) // 8, "little")
    return whole_file(0, 0, 8, count, invalid, [(b"WTAB", table, False), (b"DATA", blocked_body(bytes(valid), 16), True)])


# One rANS symbol of frequency 4096, k = 0: any number of zero values in 10 bytes (SPEC.md 16.6).
FREE_ZEROS_RANS = bytes([0, 1]) + varint(4096) + varint(4) + struct.pack(">I", ref.RANS_LOW)


def set_file(count, invalid, rings, width, directory, blocks, nblocks=None, max_error_deg=180.0):
    """Codec 1: the grid (rings, width), the directory [(rings, vectors, bytes)] and the blocks."""
    nb = len(directory) if nblocks is None else nblocks
    payload = (varint(rings) + struct.pack("<d", width) + varint(nb) + b"".join(varint(x) for e in directory for x in e) + b"".join(blocks))
    return whole_file(1, ref.QUANTIZER_RINGS, 0, count, invalid, [(b"DATA", blocked_body(payload, 16), True)], max_error_deg)


def one_cell(count, invalid=0):
    """count - invalid vectors in the one cell of a one-ring grid, in a block of 10 bytes."""
    block = bytes([ref.MODE_GAPS_RANS]) + FREE_ZEROS_RANS
    return set_file(count, invalid, 1, 0.0, [(1, count - invalid, len(block))], [block])


def image_declaring(src, width, height):
    """A 1.1 image file (a tests/golden/1.1 one) made to declare width x height pixels: IMAG's data
    window, the header's count and the DATA payload's header say so, every checksum valid; its
    stripes stay those of the small image, so only a full decode finds them short (SPEC.md 23)."""
    f = File(read(os.path.join(HERE, "1.1", src)))
    imag = f.chunk(b"IMAG")
    struct.pack_into("<II", imag, 0, width, height)
    struct.pack_into("<II", imag, 24, width, height)  # the display window: the data window
    p = f.payload()
    pos = 4
    for _ in range(3):  # width, height, rows per stripe (varints)
        while p[pos] & 0x80:
            pos += 1
        pos += 1
    old_rows = ref_varints(p[4:pos])[2]
    f.set_payload(p[:4] + varint(width) + varint(height) + varint(min(old_rows, height)) + p[pos:])
    f.set(32, "Q", width * height)
    return f.bytes()


def ref_varints(b):
    out, v, shift = [], 0, 0
    for x in b:
        v |= (x & 0x7F) << shift
        shift += 7
        if not x & 0x80:
            out.append(v)
            v, shift = 0, 0
    return out


def cloud_declaring(src, count):
    """A 1.1 cloud file (a tests/golden/1.1 one) whose header declares count points, every checksum
    valid: its streams hold the small cloud's points, so only decoding them finds them short."""
    f = File(read(os.path.join(HERE, "1.1", src)))
    f.set(32, "Q", count)
    return f.bytes()


def hostile(d):
    os.makedirs(d, exist_ok=True)
    rows = []

    def add(name, data, inspect_code, decode_code, limited_code, why):
        """The codes of uvc_inspect, of uvc_decode into 16 vectors, and of a decode with an output
        limit of 16 vectors, which the reference decoder (decode(data, max_count=16)) must give too:
        the limit comes before the codec's data, so that even the files it would take hours to
        read in Python are answered at once. The reference decoder reads format 1.0: a file of
        layout 1 or 2 it refuses as UNSUPPORTED (its limit is libuvc's alone)."""
        try:
            ref.decode(data, max_count=16)
            got = "UVC_OK"
        except ref.UvcError as e:
            got = e.name
        want = limited_code if data[12] == 0 else "UVC_ERROR_UNSUPPORTED"
        assert got == want, "%s: the reference decoder says %s, expected %s" % (name, got, want)
        write(os.path.join(d, name + ".uvc"), data)
        rows.append((name + ".uvc", inspect_code, decode_code, limited_code, "%d bytes: %s" % (len(data), why)))

    C, OK, SMALL, LIMIT = "UVC_ERROR_CORRUPT", "UVC_OK", "UVC_ERROR_BUFFER_TOO_SMALL", "UVC_ERROR_LIMIT"
    wrap = 0x5555555555555556  # * 12 + 12 wraps to 20 bytes in 64 bits
    add("fixed_count_wraps_alloc", fixed_file(wrap, wrap), C, C, C,
        "codec 0, count = invalid count = 0x5555555555555556 (12 bytes a vector wraps to 20 bytes): more than 2^32 - 1 (C11)")
    add("fixed_invalid_2p62", fixed_file((1 << 62) + 300, 1 << 62), C, C, C,
        "codec 0, 300 valid vectors and 2^62 invalid ones: more than 2^32 - 1 (C11)")
    add("fixed_invalid_2p32m1", fixed_file((1 << 32) - 1, (1 << 32) - 1), OK, SMALL, LIMIT,
        "codec 0, 2^32 - 1 invalid vectors and no code: valid, 48 GiB of output (the most codec 0 allows)")
    add("set_count_2p64m1", set_file((1 << 64) - 1, (1 << 64) - 6, 1, 0.0, [(1, 5, 10)], [bytes([0]) + FREE_ZEROS_RANS]), C, C, C,
        "codec 1, count 2^64 - 1, 5 valid vectors in one cell: more than 2^32 - 1 (C11)")
    add("set_count_wraps_alloc", set_file(wrap, wrap, 1, 0.0, [(1, 0, 0)], []), C, C, C,
        "codec 1, count = invalid count = 0x5555555555555556, no valid vector: more than 2^32 - 1 (C11)")
    add("set_one_cell_2p40", one_cell(1 << 40), C, C, C, "codec 1, 2^40 vectors in one cell, in 10 bytes: more than 2^32 - 1 (C11)")
    add("set_one_cell_2p62", one_cell(1 << 62), C, C, C, "codec 1, 2^62 vectors in one cell: more than 2^32 - 1 (C11)")
    add("set_one_cell_2p32m1", one_cell((1 << 32) - 1), OK, SMALL, LIMIT,
        "codec 1, 2^32 - 1 vectors in one cell, in 10 bytes: valid, 48 GiB of output (the most codec 1 allows)")
    add("set_one_cell_2p28", one_cell(1 << 28), OK, SMALL, LIMIT, "codec 1, 2^28 vectors in one cell: valid, 3 GiB of output")
    add("set_one_cell_2p26", one_cell(1 << 26), OK, SMALL, LIMIT, "codec 1, 2^26 vectors in one cell: valid, 768 MiB of output")
    add("set_invalid_2p32m1", set_file((1 << 32) - 1, (1 << 32) - 1, 1, 0.0, [(1, 0, 0)], []), OK, SMALL, LIMIT,
        "codec 1, 2^32 - 1 invalid vectors and an empty block: valid, 48 GiB of output")
    add("set_blocks_2p23_no_directory", set_file(0, 0, 1 << 23, 0.0, [], [], nblocks=1 << 23), C, C, C,
        "codec 1, 2^23 rings and 2^23 blocks declared, no directory entry (a directory must fit the payload before it is read)")
    # 2^23 rings of one cell each, one vector in cell 0 (a Golomb block, m = 1: the bit 1).
    add("set_rings_2p23_one_vector", set_file(1, 0, 1 << 23, 0.0, [(1 << 23, 1, 3)], [golomb_block([0], 1)]), OK, OK, OK,
        "codec 1, 2^23 rings (the most) and one vector: valid; decoding it keeps nothing per ring")
    counts_block = bytes([ref.MODE_COUNTS_RANS]) + FREE_ZEROS_RANS
    cells = int(ref.ring_cells(1 << 23, 32768.0).sum())
    add("set_counts_free_zeros", set_file(1 << 26, 0, 1 << 23, 32768.0, [(1 << 23, 1 << 26, len(counts_block))], [counts_block]), C, SMALL, LIMIT,
        "codec 1, per-cell counts over %d cells for 2^26 vectors, in a 10-byte stream of zero counts: they sum to 0 (M16; "
        "read in O(1), as the zero-cost stream it is)" % cells)
    # Images and clouds (format 1.1): no bound in their size (SPEC.md 18.1), so the limit is the
    # caller's; uvc_image_describe, uvc_cloud_inspect_with_params and their decoders take it too.
    add("image_65535x65535", image_declaring("image-u8-alpha.uvc", 65535, 65535), OK, SMALL, LIMIT,
        "layout 1, a 3 x 2 image's stripes under an IMAG declaring 65535 x 65535 pixels (about 2^32): its description is "
        "valid, 48 GiB of float output; the stripes are short")
    add("image_4096x4096", image_declaring("image-f32-background.uvc", 4096, 4096), C, SMALL, LIMIT,
        "layout 1, a 2 x 2 image's stripes under an IMAG declaring 4096 x 4096 = 2^24 pixels (inspect decodes up to 2^24): "
        "the stripes are short")
    add("cloud_points_2p32m1", cloud_declaring("cloud-empty.uvc", (1 << 32) - 1), OK, SMALL, LIMIT,
        "layout 2, an empty cloud's streams under a header declaring 2^32 - 1 points: its description is valid, "
        "48 GiB of positions; the streams are short")
    add("cloud_points_2p28", cloud_declaring("cloud-empty.uvc", 1 << 28), OK, SMALL, LIMIT,
        "layout 2, an empty cloud's streams under a header declaring 2^28 points: its description is valid, 3 GiB of "
        "positions; the streams are short")
    with open(os.path.join(d, "MANIFEST.tsv"), "w") as fh:
        fh.write("# file\tuvc_inspect\tuvc_decode into 16 vectors\tdecoding with max_count 16 (libuvc and the reference decoder)\t"
                 "what it is (made by golden_tool.py hostile)\n")
        for r in rows:
            fh.write("%s\t%s\t%s\t%s\t%s\n" % r)


def main():
    if len(sys.argv) >= 3 and sys.argv[1] == "sources":
        write_sources(sys.argv[2])
    elif len(sys.argv) >= 3 and sys.argv[1] == "derive":
        derive(sys.argv[2])
    elif len(sys.argv) >= 3 and sys.argv[1] == "hostile":
        hostile(sys.argv[2])
    elif len(sys.argv) >= 4 and sys.argv[1] == "reject":
        reject(sys.argv[2], sys.argv[3])
    else:
        print(__doc__, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
