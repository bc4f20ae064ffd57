#include "internal/container.hpp"

#include "internal/bytes.hpp"

#include <xxhash.h>

#include <cstring>

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "uvc's fast paths assume a little-endian host");

namespace uvc::detail {

uint32_t xxh32(const void* data, size_t size) { return XXH32(data, size, 0); }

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
  o[17] = h.flags;
  // 18..19 reserved, zero
  store_le(o + 20, h.chunk_count, 4);
  store_le(o + 24, h.file_size, 8);
  store_le(o + 32, h.count, 8);
  store_le(o + 40, h.invalid_count, 8);
  store_f64(o + 48, h.margin);
  store_f64(o + 56, h.max_error_deg);
  store_le(o + 64, xxh32(o, 64), 4);
}

size_t finish_chunk(uint8_t* out, uint32_t tag, uint64_t size) {
  store_le(out, tag, 4);
  store_le(out + 4, size, 8);
  store_le(out + 12 + size, xxh32(out + 12, size_t(size)), 4);
  return size_t(kChunkOverhead + size);
}

void write_block_checksums(const uint8_t* payload, uint64_t size, int block_log2, uint8_t* out) {
  const uint64_t n = block_count(size, block_log2), bs = uint64_t(1) << block_log2;
#pragma omp parallel for schedule(static)
  for (int64_t b = 0; b < int64_t(n); ++b) {
    const uint64_t begin = uint64_t(b) * bs, len = (begin + bs <= size) ? bs : size - begin;
    store_le(out + 4 * b, xxh32(payload + begin, size_t(len)), 4);
  }
}

int64_t first_bad_block(const uint8_t* payload, uint64_t size, int block_log2, const uint8_t* sums) {
  const uint64_t n = block_count(size, block_log2), bs = uint64_t(1) << block_log2;
  int64_t bad = int64_t(n);
#pragma omp parallel for schedule(static) reduction(min : bad)
  for (int64_t b = 0; b < int64_t(n); ++b) {
    const uint64_t begin = uint64_t(b) * bs, len = (begin + bs <= size) ? bs : size - begin;
    if (xxh32(payload + begin, size_t(len)) != uint32_t(load_le(sums + 4 * b, 4)) && b < bad) bad = b;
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
  if (size < kHeaderSize)
    return fail(UVC_ERROR_TRUNCATED, "truncated: " + std::to_string(size) + " bytes, shorter than the " + std::to_string(kHeaderSize) + "-byte header");
  Header& h = out.header;
  h.major = d[8];
  h.minor = d[9];
  if (h.major != 1)
    return fail(UVC_ERROR_VERSION, "container version " + std::to_string(h.major) + "." + std::to_string(h.minor) +
                                       " is not supported (this reader knows major version 1)");
  const uint64_t header_size = load_le(d + 10, 2);
  if (header_size != kHeaderSize)
    return fail(UVC_ERROR_CORRUPT, "header size field is " + std::to_string(header_size) + ", expected " + std::to_string(kHeaderSize));
  if (uint32_t(load_le(d + 64, 4)) != xxh32(d, 64)) return fail(UVC_ERROR_CORRUPT, "header checksum mismatch (bytes 0..67 are damaged)");
  h.layout = d[12];
  h.codec = d[13];
  h.quantizer = d[14];
  h.bits = d[15];
  h.window_bits = d[16];
  h.flags = d[17];
  if (load_le(d + 18, 2) != 0) return fail(UVC_ERROR_CORRUPT, "reserved header bytes 18..19 are not zero");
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
  if (h.invalid_count > h.count) return fail(UVC_ERROR_CORRUPT, "header: invalid count exceeds the vector count");
  if (!(h.margin >= 0.0) || !(h.margin <= 1e6)) return fail(UVC_ERROR_CORRUPT, "header: margin out of range");
  if (!(h.max_error_deg >= 0.0) || !(h.max_error_deg <= 180.0)) return fail(UVC_ERROR_CORRUPT, "header: declared max error out of range");
  if (h.chunk_count > (size - kHeaderSize) / kChunkOverhead) return fail(UVC_ERROR_CORRUPT, "header: chunk count exceeds what the file can hold");

  uint64_t pos = kHeaderSize;
  for (uint32_t i = 0; i < h.chunk_count; ++i) {
    if (size - pos < kChunkOverhead)
      return fail(UVC_ERROR_TRUNCATED, "truncated: chunk " + std::to_string(i) + " at byte " + std::to_string(pos) + " has no room for its frame");
    Chunk c;
    c.offset = pos;
    c.tag = uint32_t(load_le(d + pos, 4));
    c.size = load_le(d + pos + 4, 8);
    if (c.size > size - pos - kChunkOverhead)
      return fail(UVC_ERROR_TRUNCATED, "chunk '" + tag_name(c.tag) + "' at byte " + std::to_string(pos) + " declares " + std::to_string(c.size) + " bytes, more than the file holds");
    c.body = d + pos + 12;
    if (uint32_t(load_le(c.body + c.size, 4)) != xxh32(c.body, size_t(c.size)))
      return fail(UVC_ERROR_CORRUPT, "checksum mismatch in chunk '" + tag_name(c.tag) + "' at byte " + std::to_string(pos));
    const char first = char(c.tag & 0xff);
    const bool known = c.tag == kTagWindows || c.tag == kTagData;
    if (!known && first >= 'A' && first <= 'Z')
      return fail(UVC_ERROR_UNSUPPORTED, "critical chunk '" + tag_name(c.tag) + "' is unknown to this reader (written by a newer uvc?)");
    for (const Chunk& prev : out.chunks)
      if (prev.tag == c.tag) return fail(UVC_ERROR_CORRUPT, "chunk '" + tag_name(c.tag) + "' appears twice");
    out.chunks.push_back(c);
    pos += kChunkOverhead + c.size;
  }
  if (pos != size) return fail(UVC_ERROR_CORRUPT, "the chunks end at byte " + std::to_string(pos) + " but the file has " + std::to_string(size));
  return Status::success();
}

}  // namespace uvc::detail
