// Error-bounded predictive codec for normal maps (issue 8, docs/image-codec.md): arrays in, one
// self-describing payload out, no file formats. Internal API; the container and the C API wrap it.
//
// Promise: every valid pixel, as written in the output pixel type, is within max_error_deg of its
// source (the source normalized in double). The encoder measures that on the decoded, output-typed
// value of every pixel and declares the measured maximum in the payload.
#pragma once

#include "internal/status.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace uvc::detail::image {

enum class PixelType : uint8_t {
  f32 = 0,  // float components
  f16 = 1,  // IEEE half components
  u8 = 2,   // tangent convention n = 2 v / 255 - 1
  u16 = 3,  // n = 2 v / 65535 - 1
};
int pixel_bytes(PixelType t);  // bytes of one component

// Prediction of a pixel from its decoded neighbours W, N, NW (and NE); docs/image-codec.md measures them.
enum class Predictor : uint8_t {
  west = 0,     // W
  smooth = 1,   // W + (NE - NW) / 2: exact on linear variation, the least noise gain of the four (1.22)
  planar = 2,   // W + N - NW (noise gain 1.73)
  med = 3,      // LOCO-I's median edge detector, per component
  wide = 4,     // W, N, NW, NE, WW and NN: linear-exact, the least noise gain (0.94)
  adaptive = 5, // wide, W, N and NE weighted by their errors at the neighbours (tangent path only)
  linear = 6,   // per stripe least-squares taps, y also from x's residual (lattice path only, payload version 2)
  count = 7,
};

// Payload versions: 1 (predictors 0..5); 2 (format 1.3) adds the lattice path's linear predictor;
// 3 (format 1.4) adds the lattice path's token stripes. A writer writes the lowest version its
// stripes need, so every other payload stays as it was.
constexpr uint8_t kPayloadVersion = 1, kPayloadVersionLinear = 2, kPayloadVersionTokens = 3;
inline bool payload_version_known(uint8_t v) { return v >= kPayloadVersion && v <= kPayloadVersionTokens; }

struct Source {
  uint32_t width = 0, height = 0;
  // Unit vectors (any non-zero length: they are normalized in double), pixel (x, y) at
  // xyz[y * row_stride + x * pixel_stride + {0, 1, 2}]; strides in floats.
  const float* xyz = nullptr;
  size_t pixel_stride = 3, row_stride = 0;  // row_stride 0: width * pixel_stride
  // Optional: nonzero where a pixel holds a normal, width * height bytes row-major. Invalid
  // pixels are not coded and decode as (0, 0, 0).
  const uint8_t* mask = nullptr;
  // Optional, for u8 / u16 output: the source's own integer values (3 per pixel, row-major). They
  // become the reference (n = 2 v / M - 1) and `lossless` restores them bit for bit; xyz may then be null.
  const uint16_t* ints = nullptr;
};

struct Params {
  double max_error_deg = 0.5;
  PixelType type = PixelType::f32;
  bool lossless = false;  // u8 / u16: the source's lattice values exactly
  int threads = 1;
  // Each stripe picks the smallest of its candidates; a value here fixes that choice instead.
  int predictor = -1;        // a Predictor, or -1: adaptive (float, half); wide and linear (u8) and planar (u16) tried
  double step_factor = 0;    // float path: grid step / (sqrt(2) * bound); 0: the measured default, 0.95
  int delta = -1;            // integer path: quantizer half-width in lattice steps; -1: candidates from the bound
  uint32_t stripe_rows = 0;  // 0: about 2^17 pixels per stripe; stripes decode independently
  bool hex_grid = false;     // float path: hexagonal residual grid (measured: no gain, docs/image-codec.md)
  // Lattice path: a stripe is written as a token stripe (a table lookup per integer to decode,
  // against 3-8 binary decisions) where that costs at most kTokenSlack more bytes than the
  // adaptive coder (-1, the default), never (0), or always (1).
  int token_stripes = -1;
  // The newest payload version the file may use (a reader of format 1.1 or 1.2 knows 1, of 1.3
  // knows 2): 1 leaves out the linear predictor and token stripes, 2 token stripes.
  uint8_t max_version = kPayloadVersionTokens;
};

struct Encoded {
  std::vector<uint8_t> payload;
  double max_error_deg = 0;  // measured on the output-typed values, as declared in the payload
};

// Errors: UVC_ERROR_ARGUMENT (sizes, strides, bound, type), UVC_ERROR_INPUT (a valid pixel with
// NaN, Inf or zero length), UVC_ERROR_MEMORY. Never throws.
Status encode(const Source& src, const Params& params, Encoded& out);

struct Decoded {
  uint32_t width = 0, height = 0;
  PixelType type = PixelType::f32;
  double max_error_deg = 0;
  std::vector<uint8_t> mask;  // 1 valid, 0 not; width * height
  std::vector<float> xyz;     // 3 per pixel: the output-typed value as float (u8/u16: 2 v / M - 1); invalid 0
  std::vector<uint8_t> typed; // 3 components per pixel in the output type, little-endian; invalid 0
};

// Safe on any bytes: every field is range-checked and every size bounded by what the bytes can
// hold before anything is allocated. Errors: UVC_ERROR_TRUNCATED, UVC_ERROR_CORRUPT,
// UVC_ERROR_UNSUPPORTED (a version or pixel type this reader does not know), UVC_ERROR_MEMORY.
// Never throws.
Status decode(const uint8_t* data, size_t size, int threads, Decoded& out);

}  // namespace uvc::detail::image
