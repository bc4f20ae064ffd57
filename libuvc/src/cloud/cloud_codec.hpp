// Error-bounded codec for point clouds and surfels (issue 9): arrays in, one self-describing
// payload per stream out, no file formats. Internal API; the container (SPEC.md section 24) and
// the C API wrap it.
//
// Promise: every point comes back. Positions come back bit for bit (position_error == 0) or within
// position_error per coordinate; every valid normal, as written in float32, is within
// max_error_deg of its source; the encoder measures that on the decoded float32 value of every
// normal with uvc_angular_errors' own measure (error_deg, internal/kernels.hpp) and declares the
// measured maximum. Invalid normals (NaN, Inf, zero
// length) and NaN positions come back with the source's bits.
#pragma once

#include "internal/status.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace uvc::detail::cloud {

enum class PositionType : uint8_t { f32 = 0, f64 = 1 };

struct Source {
  size_t count = 0;
  PositionType position_type = PositionType::f32;
  const void* positions = nullptr;  // count * 3 values of position_type, xyz interleaved
  const float* normals = nullptr;   // count * 3 floats, xyz interleaved; any non-zero length
};

struct Params {
  double max_error_deg = 0.5;
  double position_error = 0;  // 0: positions lossless; > 0: within this per coordinate
  bool keep_order = false;    // false: the codec picks the order that codes best
  int threads = 1;
  // Design measurements (docs/cloud-codec.md); the defaults are the measured best.
  int neighbours = 0;  // k of the normal predictor, 3 .. 64 (grid cells of about k / 4 points); 0: the smaller of 48 and 16
  int predictor = -1;  // 0: plane of the k nearest; 1: quadric fitted to the k nearest;
                       // 2 or -1: one quadric per grid cell, fitted to the 27 cells around it
  int position_coder = -1;  // quantized and reordered: -1 the octree (mode 2) where it applies, 1 Morton differences (mode 1)
};

struct Encoded {
  // Stored (file) order: stored point i is source point order[i]. Identity with keep_order.
  // The container moves every other property with this order.
  std::vector<uint32_t> order;
  std::vector<uint8_t> positions;  // the positions stream
  std::vector<uint8_t> normals;    // the normals stream (decoded after, and predicted from, the positions)
  double max_error_deg = 0;        // measured on the decoded float32 normals
  double max_position_error = 0;   // measured; 0 when lossless
};

// Errors: UVC_ERROR_ARGUMENT (count over 2^32 - 1, bounds, null arrays), UVC_ERROR_MEMORY.
// Never throws.
Status encode(const Source& src, const Params& params, Encoded& out);

struct Decoded {
  size_t count = 0;
  PositionType position_type = PositionType::f32;
  std::vector<uint8_t> positions;  // count * 3 values of position_type, little-endian, stored order
  std::vector<float> normals;      // count * 3, stored order
  double max_error_deg = 0, max_position_error = 0;
};

// Safe on any bytes (every size bounded by what the bytes hold before allocation). `count` is the
// container's point count. Errors: UVC_ERROR_TRUNCATED, UVC_ERROR_CORRUPT, UVC_ERROR_UNSUPPORTED,
// UVC_ERROR_MEMORY. Never throws.
Status decode(const uint8_t* positions, size_t positions_size, const uint8_t* normals, size_t normals_size,
              size_t count, int threads, Decoded& out);

// Lossless coding of one fixed-size property (colour channel, radius, intensity, any PLY scalar)
// in stored order: `count` elements of `elem_bytes` bytes each, little-endian.
Status encode_property(const uint8_t* bytes, size_t count, size_t elem_bytes, std::vector<uint8_t>& out);
Status decode_property(const uint8_t* data, size_t size, size_t count, size_t elem_bytes, std::vector<uint8_t>& out);

}  // namespace uvc::detail::cloud
