// The codec seam: what every codec implements, and the table (codecs.cpp) that picks one by the
// header's (layout, codec). The container (container.hpp) has already checked what all files
// share: header, chunk frames and checks, block tables. A codec owns everything after: its header
// fields, which chunks it needs and what they hold, their payload blocks, and its output.
//
// Entries are plain function pointers, called once per C API call; each codec's per-vector loops
// stay templates inside its own file.
#pragma once

#include "container.hpp"
#include "status.hpp"

#include "uvc/uvc.h"

#include <cstddef>
#include <cstdint>

namespace uvc::detail {

// Strided float xyz input: vector i at xyz + i * stride bytes.
struct VectorsIn {
  const float* xyz;
  size_t count;
  size_t stride;  // bytes
  const float* at(size_t i) const { return reinterpret_cast<const float*>(reinterpret_cast<const char*>(xyz) + i * stride); }
};

// What uvc_inspect reports beyond the header.
struct CodecStats {
  uint64_t windows = 0, nonempty_windows = 0;  // a window table's windows, and those holding vectors
  uint64_t blocks = 0;                         // a blocked payload's coding blocks
  bool has_blocks = false;                     // 0.1.0 callers, without uvc_info.blocks, get them as windows
  uint32_t image_width = 0, image_height = 0;  // layout 1
};

// The set layout (0): a set of float vectors in, an xyz array in file order out. The C API has
// checked the arguments and what every set codec's parameters share (struct size, invalid policy,
// the range of max_error_deg); each codec checks the rest of its parameters in bound and encode.
struct SetCodec {
  Status (*bound)(const uvc_encode_params& p, uint64_t count, uint64_t& bytes);
  Status (*encode)(const VectorsIn& in, const uvc_encode_params& p, uint8_t* dst, size_t capacity, size_t* written, uint64_t* permutation);
  // After Codec::check accepted the file: the valid vectors in file order (the caller writes the
  // invalid ones, last, as zeros), and the encoder's permutation recomputed from the source.
  Status (*decode)(const ParsedFile& f, float* xyz, size_t stride);
  Status (*order)(const ParsedFile& f, const VectorsIn& in, uint64_t* permutation);
};

// One (layout, codec) pairing of the table.
struct Codec {
  uint8_t layout;
  uint8_t id;
  const char* name;  // uvc_codec_name
  // Every check of the file that the container leaves to the codec, in SPEC.md's order, before
  // anything is decoded: its header fields, its chunks (present, well-formed, consistent), the
  // payload block checks of the chunks it reads. The dispatcher has matched layout and codec.
  Status (*check)(const ParsedFile& f);
  Status (*stats)(const ParsedFile& f, CodecStats& out);  // after check
  // The layout's own operations (their inputs and outputs differ by layout): exactly one is set.
  // A layout that joins adds its pointer here, defaulted to null so that no other entry changes.
  const SetCodec* set = nullptr;
  // The other layouts' normals as plain vectors, for uvc_decode and uvc_file_order (null:
  // UNSUPPORTED): every one of the file's `count` vectors in file order, and the order that
  // ties a reference to them.
  Status (*vectors)(const ParsedFile& f, float* xyz, size_t stride) = nullptr;
  Status (*vectors_order)(const ParsedFile& f, const VectorsIn& in, uint64_t* permutation) = nullptr;
};

// The entry for a parsed header, or the error a reader reports (SPEC.md section 18: C24, then the
// codec's layout check).
Status find_codec(const Header& h, const Codec*& out);
// The set codec that uvc_encode_params asks for (max_error_deg > 0: order-free, else fixed-rate).
const Codec& set_codec_for(const uvc_encode_params& p);
// The name of a codec id (any layout), or nullptr.
const char* codec_name(uint32_t codec);
// The name of a layout id, or nullptr.
const char* layout_name(uint32_t layout);

}  // namespace uvc::detail
