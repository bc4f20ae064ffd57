#include "internal/container.hpp"

#include "cloud/cloud_layout.hpp"  // layout hook: cloud
#include "internal/bytes.hpp"
#include "internal/parallel.hpp"

#include <xxhash.h>

#include <cstdio>
#include <cstring>

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "uvc's fast paths assume a little-endian host");

namespace uvc::detail {

uint32_t check32(const void* data, size_t size) { return uint32_t(XXH64(data, size, 0)); }

std::string tag_name(uint32_t tag) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = char(tag >> (8 * i));
    s += (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  return s;
}

const Chunk* ParsedFile::find(uint32_t tag) const {
  for (const Chunk& c : chunks)
    if (c.tag == tag) return &c;
  return nullptr;
}

void write_header(const Header& h, uint8_t* o) {
  std::memset(o, 0, kHeaderSize);
  std::memcpy(o, kMagic, 8);
  o[8] = h.major;
  o[9] = h.minor;
  store_le(o + 10, kHeaderSize, 2);
  o[12] = h.layout;
  o[13] = h.codec;
  o[14] = h.quantizer;
  o[15] = h.bits;
  o[16] = h.window_bits;
  o[17] = h.required_flags;
  o[18] = h.optional_flags;
  // 19 reserved, zero
  store_le(o + 20, h.chunk_count, 4);
  store_le(o + 24, h.file_size, 8);
  store_le(o + 32, h.count, 8);
  store_le(o + 40, h.invalid_count, 8);
  store_f64(o + 48, h.margin);
  store_f64(o + 56, h.max_error_deg);
  store_le(o + kHeaderSize - 4, check32(o, kHeaderSize - 4), 4);
}

namespace {

// The number of blocks of a blocked body of `size` bytes: the least b with 4 + 4b + payload = size
// and payload in ((b-1) 2^log2, b 2^log2] (a size that fits none is caught by the caller).
uint64_t blocks_of_body(uint64_t size, int block_log2) {
  const uint64_t bs = uint64_t(1) << block_log2;
  return (size - 4 + bs + 3) / (bs + 4);
}

// The block layout of a blocked chunk (bit 63 of its size field): its check covers its frame and
// block table, each payload block has its own check.
Status layout_chunk(Chunk& c) {
  const std::string where = "chunk '" + tag_name(c.tag) + "' at byte " + std::to_string(c.offset);
  if (c.size < 4) return fail(UVC_ERROR_CORRUPT, where + ": shorter than its 4-byte block preamble");
  c.block_log2 = c.body[0];
  if (c.block_log2 < 10 || c.block_log2 > 30 || c.body[1] || c.body[2] || c.body[3])
    return fail(UVC_ERROR_CORRUPT, where + ": bad block size or reserved bytes in its preamble");
  const uint64_t blocks = blocks_of_body(c.size, c.block_log2);
  if (4 + 4 * blocks > c.size) return fail(UVC_ERROR_CORRUPT, where + ": its block table does not fit");
  c.payload_size = c.size - 4 - 4 * blocks;
  if (block_count(c.payload_size, c.block_log2) != blocks) return fail(UVC_ERROR_CORRUPT, where + ": its size fits no block table");
  c.block_checks = c.body + 4;
  c.payload = c.body + 4 + 4 * blocks;
  return Status::success();
}

}  // namespace

namespace {
size_t frame_chunk(uint8_t* out, uint32_t tag, uint64_t size, uint64_t checked, bool blocked) {
  store_le(out, tag, 4);
  store_le(out + 4, size | (blocked ? kChunkBlocked : 0), 8);
  store_le(out + 12 + size, check32(out, size_t(12 + checked)), 4);
  return size_t(kChunkOverhead + size);
}
}  // namespace

size_t finish_chunk(uint8_t* out, uint32_t tag, uint64_t size) { return frame_chunk(out, tag, size, size, false); }

size_t finish_blocked_chunk(uint8_t* out, uint32_t tag, uint64_t size) {
  return frame_chunk(out, tag, size, 4 + 4 * blocks_of_body(size, out[12]), true);
}

void write_blocked_body(uint8_t* body, uint64_t payload, int block_log2) {
  body[0] = uint8_t(block_log2);
  body[1] = body[2] = body[3] = 0;
  const uint64_t n = block_count(payload, block_log2), bs = uint64_t(1) << block_log2;
  const uint8_t* p = body + 4 + 4 * n;
#pragma omp parallel for num_threads(team()) schedule(static)
  for (int64_t b = 0; b < int64_t(n); ++b) {
    const uint64_t begin = uint64_t(b) * bs, len = (begin + bs <= payload) ? bs : payload - begin;
    store_le(body + 4 + 4 * b, check32(p + begin, size_t(len)), 4);
  }
}

int64_t first_bad_block(const Chunk& c) {
  if (!c.block_checks) return -1;
  const uint64_t n = block_count(c.payload_size, c.block_log2), bs = uint64_t(1) << c.block_log2;
  int64_t bad = int64_t(n);
#pragma omp parallel for num_threads(team()) schedule(static) reduction(min : bad)
  for (int64_t b = 0; b < int64_t(n); ++b) {
    const uint64_t begin = uint64_t(b) * bs, len = (begin + bs <= c.payload_size) ? bs : c.payload_size - begin;
    if (check32(c.payload + begin, size_t(len)) != uint32_t(load_le(c.block_checks + 4 * b, 4)) && b < bad) bad = b;
  }
  return bad == int64_t(n) ? -1 : bad;
}

Status parse_file(const uint8_t* d, size_t size, ParsedFile& out) {
  out = ParsedFile{};
  if (size == 0) return fail(UVC_ERROR_NOT_UVC, "empty file (0 bytes), not a uvc file");
  // The magic catches text-mode damage as PNG's does: 0x89 (high bit), CR LF, ^Z, LF.
  const size_t m = size < 8 ? size : 8;
  if (std::memcmp(d, kMagic, m) != 0) {
    if (size >= 4 && std::memcmp(d + 1, "UVC", 3) == 0)
      return fail(UVC_ERROR_CORRUPT, "damaged uvc magic (line endings or the high bit changed in transfer?)");
    return fail(UVC_ERROR_NOT_UVC, "not a uvc file (the magic bytes do not match)");
  }
  if (size < 12) return fail(UVC_ERROR_TRUNCATED, "truncated: " + std::to_string(size) + " bytes, shorter than a header");
  Header& h = out.header;
  h.major = d[8];
  h.minor = d[9];
  if (h.major != 1)
    return fail(UVC_ERROR_VERSION, "container version " + std::to_string(h.major) + "." + std::to_string(h.minor) +
                                       " is not supported (this reader knows major version 1)");
  const uint64_t hs = load_le(d + 10, 2);
  if (hs < kHeaderSize || hs > kMaxHeaderSize || (h.minor == 0 && hs != kHeaderSize))
    return fail(UVC_ERROR_CORRUPT, "header size field is " + std::to_string(hs) + " (version 1.0 headers have " + std::to_string(kHeaderSize) + " bytes)");
  if (size < hs) return fail(UVC_ERROR_TRUNCATED, "truncated: " + std::to_string(size) + " bytes, shorter than the " + std::to_string(hs) + "-byte header");
  if (uint32_t(load_le(d + hs - 4, 4)) != check32(d, size_t(hs - 4)))
    return fail(UVC_ERROR_CORRUPT, "header checksum mismatch (bytes 0.." + std::to_string(hs - 5) + " are damaged)");
  h.layout = d[12];
  h.codec = d[13];
  h.quantizer = d[14];
  h.bits = d[15];
  h.window_bits = d[16];
  h.required_flags = d[17];
  h.optional_flags = d[18];  // a reader ignores the optional flags it does not know
  if (d[19] != 0) return fail(UVC_ERROR_CORRUPT, "reserved header byte 19 is not zero");
  if (h.required_flags & ~kFlagMapping) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02x", unsigned(h.required_flags));
    return fail(UVC_ERROR_UNSUPPORTED, std::string("required header flags ") + hex + " include bits this reader does not know");
  }
  h.chunk_count = uint32_t(load_le(d + 20, 4));
  h.file_size = load_le(d + 24, 8);
  h.count = load_le(d + 32, 8);
  h.invalid_count = load_le(d + 40, 8);
  h.margin = load_f64(d + 48);
  h.max_error_deg = load_f64(d + 56);
  if (h.file_size != size) {
    if (size < h.file_size)
      return fail(UVC_ERROR_TRUNCATED, "truncated: the file has " + std::to_string(size) + " bytes, its header declares " + std::to_string(h.file_size));
    return fail(UVC_ERROR_CORRUPT, "the file has " + std::to_string(size - h.file_size) + " bytes after the " + std::to_string(h.file_size) + " its header declares");
  }
  if (h.count > kMaxFileCount)
    return fail(UVC_ERROR_CORRUPT, "header: the file declares " + std::to_string(h.count) + " vectors, more than the 4294967295 a file may hold");
  if (h.invalid_count > h.count) return fail(UVC_ERROR_CORRUPT, "header: invalid count exceeds the vector count");
  if (!(h.margin >= 0.0) || !(h.margin <= 1e6)) return fail(UVC_ERROR_CORRUPT, "header: margin out of range");
  if (!(h.max_error_deg >= 0.0) || !(h.max_error_deg <= 180.0)) return fail(UVC_ERROR_CORRUPT, "header: declared max error out of range");
  if (h.chunk_count > (size - hs) / kChunkOverhead) return fail(UVC_ERROR_CORRUPT, "header: chunk count exceeds what the file can hold");

  uint64_t pos = hs;
  for (uint32_t i = 0; i < h.chunk_count; ++i) {
    if (size - pos < kChunkOverhead)
      return fail(UVC_ERROR_CORRUPT, "chunk " + std::to_string(i) + " at byte " + std::to_string(pos) + " has no room for its frame");
    Chunk c;
    c.offset = pos;
    c.tag = uint32_t(load_le(d + pos, 4));
    const uint64_t size_field = load_le(d + pos + 4, 8);
    const bool blocked = (size_field & kChunkBlocked) != 0;
    c.size = size_field & ~kChunkBlocked;
    const std::string where = "chunk '" + tag_name(c.tag) + "' at byte " + std::to_string(pos);
    if (c.size > size - pos - kChunkOverhead) return fail(UVC_ERROR_CORRUPT, where + " declares " + std::to_string(c.size) + " bytes, more than the file holds");
    c.body = d + pos + 12;
    const char first = char(c.tag & 0xff);
    const bool critical = first >= 'A' && first <= 'Z', ancillary = first >= 'a' && first <= 'z';
    if (!critical && !ancillary) return fail(UVC_ERROR_CORRUPT, where + ": a tag must start with an ASCII letter");
    if (blocked) UVC_TRY(layout_chunk(c));
    if ((c.tag == kTagData && !blocked) || (c.tag == kTagWindows && blocked))
      return fail(UVC_ERROR_CORRUPT, where + (blocked ? " must not be blocked" : " must be blocked"));
    const uint64_t checked = c.block_checks ? uint64_t(c.payload - c.body) : c.size;
    if (uint32_t(load_le(c.body + c.size, 4)) != check32(d + pos, size_t(12 + checked))) return fail(UVC_ERROR_CORRUPT, "checksum mismatch in " + where);
    const bool known = c.tag == kTagWindows || c.tag == kTagData || c.tag == chunk_tag("IMAG")  // layout hook: image
                       || cloud::is_cloud_tag(c.tag);                                           // layout hook: cloud
    if (!known && critical) return fail(UVC_ERROR_UNSUPPORTED, "critical " + where + " is unknown to this reader (written by a newer uvc?)");
    if (critical)
      for (const Chunk& prev : out.chunks)
        if (prev.tag == c.tag) return fail(UVC_ERROR_CORRUPT, "critical chunk '" + tag_name(c.tag) + "' appears twice");
    out.chunks.push_back(c);
    pos += kChunkOverhead + c.size;
  }
  if (pos != size) return fail(UVC_ERROR_CORRUPT, "the chunks end at byte " + std::to_string(pos) + " but the file has " + std::to_string(size));
  return Status::success();
}

}  // namespace uvc::detail
