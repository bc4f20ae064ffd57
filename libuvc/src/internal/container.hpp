// The uvc container (format/SPEC.md is the source of truth): a fixed header, then chunks.
//   header: magic, version, layout, codec, quantizer, bits, window bits, flags, chunk count,
//           file size, vector count, invalid count, margin, declared max error, XXH32 of the rest
//   chunk:  tag (4 ASCII bytes), body size (u64), body, XXH32 of the body
// This layer frames and checks bytes only; what a chunk body means belongs to the codec.
#pragma once

#include "status.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace uvc::detail {

constexpr uint8_t kMagic[8] = {0x89, 'U', 'V', 'C', 0x0D, 0x0A, 0x1A, 0x0A};
constexpr size_t kHeaderSize = 68;
constexpr size_t kChunkOverhead = 16;  // tag + size + checksum

enum : uint8_t { kLayoutSet = 0 };
enum : uint8_t { kCodecFixedRate = 0 };
enum : uint8_t { kFlagMapping = 1 };

constexpr uint32_t chunk_tag(const char (&s)[5]) {
  return uint32_t(uint8_t(s[0])) | uint32_t(uint8_t(s[1])) << 8 | uint32_t(uint8_t(s[2])) << 16 | uint32_t(uint8_t(s[3])) << 24;
}
constexpr uint32_t kTagWindows = chunk_tag("WTAB");
constexpr uint32_t kTagData = chunk_tag("DATA");

std::string tag_name(uint32_t tag);

struct Header {
  uint8_t major = 1, minor = 0;
  uint8_t layout = kLayoutSet, codec = kCodecFixedRate, quantizer = 0, bits = 16, window_bits = 0, flags = 0;
  uint32_t chunk_count = 0;
  uint64_t file_size = 0, count = 0, invalid_count = 0;
  double margin = 0.0, max_error_deg = 0.0;
};

struct Chunk {
  uint32_t tag = 0;
  const uint8_t* body = nullptr;
  uint64_t size = 0;
  uint64_t offset = 0;  // of the chunk's tag in the file, for messages
};

struct ParsedFile {
  Header header;
  std::vector<Chunk> chunks;
  const Chunk* find(uint32_t tag) const;
};

// Checks the magic, the version, the header checksum, the declared file size and every chunk's
// framing and checksum; chunks with an unknown upper-case (critical) tag are refused, unknown
// lower-case (ancillary) ones are kept for the caller to skip.
Status parse_file(const uint8_t* data, size_t size, ParsedFile& out);

// Writes the header at out[0..kHeaderSize).
void write_header(const Header& h, uint8_t* out);

// Frames a chunk whose body the caller has already written at out + 12 (size bytes); returns the
// chunk's total size.
size_t finish_chunk(uint8_t* out, uint32_t tag, uint64_t size);

// Block checksums of a payload (format/SPEC.md, "DATA chunk"): XXH32 of each 2^block_log2 bytes.
constexpr int kBlockLog2 = 16;
inline uint64_t block_count(uint64_t payload, int block_log2) { return (payload + (uint64_t(1) << block_log2) - 1) >> block_log2; }
void write_block_checksums(const uint8_t* payload, uint64_t size, int block_log2, uint8_t* out);
// Returns the index of the first block whose checksum fails, or -1.
int64_t first_bad_block(const uint8_t* payload, uint64_t size, int block_log2, const uint8_t* sums);

uint32_t xxh32(const void* data, size_t size);

}  // namespace uvc::detail
