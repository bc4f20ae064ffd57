// Fixed-rate tiles (format 1.2, SPEC.md section 25): codec 4 of the image layout. The image is cut
// into T x T tiles; each tile gets its own spherical cap (centre and ratio, stored) and the
// paper's uniform mapping (Eq. 19, mapping.hpp) stretches the cap onto the sphere before the
// fixed-width oct or sf code. Every tile's record has a size that follows from the geometry alone,
// so its offset is computed, and one tile decodes without the others. Arrays in, a payload out, as
// image_codec.hpp; image_file.cpp puts it in the container.
#pragma once

#include "image/image_codec.hpp"
#include "internal/status.hpp"

#include <cstddef>
#include <cstdint>

namespace uvc::detail::image::tiles {

constexpr uint8_t kCodecTiles = 4;  // UVC_CODEC_IMAGE_TILES
constexpr int kMinTileLog2 = 3, kMaxTileLog2 = 8;  // tiles of 8 .. 256 pixels a side
constexpr size_t kPayloadHeader = 24;

struct Params {
  PixelType type = PixelType::f32;
  int quantizer = 0;  // UVC_QUANTIZER_OCT or UVC_QUANTIZER_SF
  int bits = 16;      // 8..32
  int tile_log2 = 5;
  double margin = 0.25;  // on each tile's ratio (measured, SPEC.md 25.7; informative: k is stored)
  int cap_iterations = 8;  // steps towards the smallest cap around the tile's normals (0: the mean's cap)
  int threads = 1;
};

// Errors: UVC_ERROR_ARGUMENT (sizes, quantizer, bits, tile size), UVC_ERROR_INPUT (a valid pixel
// with NaN, Inf or zero length), UVC_ERROR_MEMORY. Never throws.
Status encode(const Source& src, const Params& params, Encoded& out);

// The payload's header, checked, and where each tile's record lies (its size follows from the
// geometry alone).
struct Layout {
  PixelType type = PixelType::f32;
  int quantizer = 0, bits = 0, tile_log2 = 0;
  uint32_t width = 0, height = 0, tiles_x = 0, tiles_y = 0;
  double max_error_deg = 0;
  uint32_t tile_width(uint32_t tx) const;
  uint32_t tile_height(uint32_t ty) const;
  uint64_t record_bytes(uint32_t w, uint32_t h) const;  // 6 + ceil(w h b / 8)
  uint64_t offset(uint32_t tx, uint32_t ty) const;      // of the record in the payload
  uint64_t payload_bytes() const;
};
// The header and the payload's size (SPEC.md 25.3, T1..T3): UNSUPPORTED (version), CORRUPT.
Status read_layout(const uint8_t* data, size_t size, Layout& out);

// One tile, after read_layout: its checks (T4..T6), then its pixels at row stride `row` (pixels)
// into xyz (3 floats each), typed (3 values of the type each) and mask; `invalid` the pixels
// without a normal. Any output may be null.
Status decode_tile(const uint8_t* data, const Layout& L, uint32_t tx, uint32_t ty, float* xyz, uint8_t* typed, uint8_t* mask, size_t row,
                   uint64_t& invalid);

// Every tile, as image::decode does for codec 2.
Status decode(const uint8_t* data, size_t size, int threads, Decoded& out);

}  // namespace uvc::detail::image::tiles
