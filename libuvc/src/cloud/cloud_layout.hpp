// The cloud layout in the container (format 1.1, layout 2, codec 3, quantizer 4; SPEC.md section
// 24): the chunks around the cloud codec's streams, their checks, and the hooks api.cpp calls.
#pragma once

#include "internal/codec.hpp"
#include "internal/container.hpp"
#include "internal/status.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace uvc::detail::cloud {

enum : uint8_t { kLayoutCloud = 2, kCodecCloud = 3, kQuantizerCloudGrid = 4 };

constexpr uint32_t kTagCloud = chunk_tag("PCLD");      // the description
constexpr uint32_t kTagPositions = chunk_tag("POSN");  // the positions stream
constexpr uint32_t kTagNormals = chunk_tag("PNRM");    // the normals stream
constexpr uint32_t kTagProperties = chunk_tag("PROP"); // one stream per other property
constexpr uint32_t kTagFaces = chunk_tag("PFAC");      // mesh faces
constexpr uint32_t kTagText = chunk_tag("ptxt");       // the source's comments (ancillary)

// Whether a critical tag is one of this layout's (container.cpp's hook).
bool is_cloud_tag(uint32_t tag);

enum class Role : uint8_t { position = 0, normal = 3, property = 6 };  // position x,y,z = 0..2, normal 3..5

struct Column {
  uint8_t role = 6;  // 0..2 position x,y,z; 3..5 normal x,y,z; 6 property
  uint8_t type = 0;  // uvc_scalar_type
  std::string name;
};

struct Description {
  uint8_t position_type = 6, normal_type = 6, keep_order = 0;
  double requested_max_error_deg = 0, requested_position_error = 0, max_position_error = 0;
  std::vector<Column> columns;     // the source's order
  uint64_t face_count = 0;
  uint8_t face_size_type = 1, face_index_type = 4;
  std::string face_property = "vertex_indices";
  size_t property_count() const { return columns.size() - 6; }
};

// A parsed and checked cloud file: its description and where each stream is.
struct CloudFile {
  Description d;
  const Chunk* positions = nullptr;
  const Chunk* normals = nullptr;
  const Chunk* faces = nullptr;
  const Chunk* text = nullptr;
  std::vector<const uint8_t*> property_data;  // per property stream
  std::vector<uint64_t> property_size;
};

// The layout's checks on a parsed file (api.cpp's check_codec hook): header fields, chunks,
// description, stream tables. The streams themselves are checked when decoded.
Status check_cloud(const ParsedFile& f);
Status read_cloud(const ParsedFile& f, CloudFile& out);

struct Decoded;
// The positions and normals, checked against the header and the description.
Status decode_points(const ParsedFile& f, const CloudFile& c, int threads, Decoded& dec);
bool valid_normal(const float* n);
std::vector<uint8_t> description_body(const Description& d);

// uvc_decode's hook: the normals, in stored order (invalid ones with their source bits).
Status decode_cloud_normals(const ParsedFile& f, float* xyz, size_t stride);
// The codec table's entry (codecs.cpp): no windows or blocks to report, and uvc_file_order refused
// (a cloud's order comes from uvc_cloud_order, which matches positions too).
Status stats(const ParsedFile& f, CodecStats& out);
Status file_order(const ParsedFile& f, const VectorsIn& in, uint64_t* permutation);

size_t scalar_size(uint32_t type);

}  // namespace uvc::detail::cloud
