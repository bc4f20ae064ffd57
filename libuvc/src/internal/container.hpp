// The uvc container (format/SPEC.md is the source of truth): a header, then chunks.
//   header: magic, version, header size, layout, codec, quantizer, bits, window bits, required
//           and optional flags, chunk count, file size, vector count, invalid count, margin,
//           declared max error, [fields of later minor versions], check
//   chunk:  tag (4 ASCII bytes), body size (u64), body, check
// Every check is the low 32 bits of XXH64 (seed 0). A chunk's check covers its tag, its size and
// its body, except that a blocked chunk (bit 63 of its size field; DATA is one) leaves its payload
// blocks to their own checks, so no byte is hashed twice. The flag is in the frame so that any
// reader can verify any chunk, unknown ones included. This layer frames and checks bytes only; what a chunk body means
// belongs to the codec.
#pragma once

#include "status.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace uvc::detail {

constexpr uint8_t kMagic[8] = {0x89, 'U', 'V', 'C', 0x0D, 0x0A, 0x1A, 0x0A};
constexpr size_t kHeaderSize = 68;      // what this version writes
constexpr size_t kMaxHeaderSize = 4096; // what a reader accepts (later minors may add fields)
constexpr size_t kChunkOverhead = 16;   // tag + size + check
// The most vectors a file may declare (SPEC.md section 6, check C11): what writers can write, and a
// bound a reader checks before anything else, since invalid vectors and codec 1's repeated cells
// cost no bytes.
constexpr uint64_t kMaxFileCount = 0xFFFFFFFFull;
constexpr uint64_t kChunkBlocked = uint64_t(1) << 63;  // in the size field: the body is blocked

enum : uint8_t { kLayoutSet = 0 };
enum : uint8_t { kCodecFixedRate = 0 };
enum : uint8_t { kFlagMapping = 1 };  // required flag bits known to this reader

constexpr uint32_t chunk_tag(const char (&s)[5]) {
  return uint32_t(uint8_t(s[0])) | uint32_t(uint8_t(s[1])) << 8 | uint32_t(uint8_t(s[2])) << 16 | uint32_t(uint8_t(s[3])) << 24;
}
constexpr uint32_t kTagWindows = chunk_tag("WTAB");
constexpr uint32_t kTagData = chunk_tag("DATA");

std::string tag_name(uint32_t tag);

struct Header {
  uint8_t major = 1, minor = 0;
  uint8_t layout = kLayoutSet, codec = kCodecFixedRate, quantizer = 0, bits = 16, window_bits = 0;
  uint8_t required_flags = 0, optional_flags = 0;
  uint32_t chunk_count = 0;
  uint64_t file_size = 0, count = 0, invalid_count = 0;
  double margin = 0.0, max_error_deg = 0.0;
};

struct Chunk {
  uint32_t tag = 0;
  const uint8_t* body = nullptr;
  uint64_t size = 0;
  uint64_t offset = 0;  // of the chunk's tag in the file, for messages
  // A blocked chunk's payload (after its block table), whose blocks carry their own checks.
  const uint8_t* payload = nullptr;
  uint64_t payload_size = 0;
  const uint8_t* block_checks = nullptr;
  int block_log2 = 0;
};

struct ParsedFile {
  Header header;
  std::vector<Chunk> chunks;
  const Chunk* find(uint32_t tag) const;
};

// Checks the magic, the version, the header check, the declared file size and every chunk's
// framing and check (not yet the payload blocks: first_bad_block); chunks with an unknown critical
// tag (upper-case first byte) are refused, unknown ancillary ones (lower-case) kept for the
// caller to skip.
Status parse_file(const uint8_t* data, size_t size, ParsedFile& out);

// The payload blocks of a blocked chunk: the index of the first damaged block, or -1.
int64_t first_bad_block(const Chunk& c);

// Writes the header at out[0..kHeaderSize).
void write_header(const Header& h, uint8_t* out);

// Frames a chunk whose body the caller has already written at out + 12 (size bytes); returns
// the chunk's total size. The check covers the frame and the body, or for a blocked chunk (its
// body made by write_blocked_body) the frame, the preamble and the block table.
size_t finish_chunk(uint8_t* out, uint32_t tag, uint64_t size);
size_t finish_blocked_chunk(uint8_t* out, uint32_t tag, uint64_t size);

// A blocked body: block_log2 (1 byte), 3 zero bytes, one check per 2^block_log2 payload bytes,
// the payload. blocked_body_size gives the body size for a payload size.
constexpr int kBlockLog2 = 16;
inline uint64_t block_count(uint64_t payload, int block_log2) { return (payload + (uint64_t(1) << block_log2) - 1) >> block_log2; }
inline uint64_t blocked_body_size(uint64_t payload, int block_log2) { return 4 + 4 * block_count(payload, block_log2) + payload; }
// Fills the preamble and the block checks of a body whose payload is already in place at
// body + 4 + 4 * blocks.
void write_blocked_body(uint8_t* body, uint64_t payload, int block_log2);
inline uint8_t* blocked_payload(uint8_t* body, uint64_t payload, int block_log2) { return body + 4 + 4 * block_count(payload, block_log2); }

// The check of the format: the low 32 bits of XXH64 with seed 0.
uint32_t check32(const void* data, size_t size);

}  // namespace uvc::detail
