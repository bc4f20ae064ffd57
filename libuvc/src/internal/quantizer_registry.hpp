// The quantizers a file may name (SPEC.md sections 6 and 14): one table of ids, names and the
// code widths a file may use. The codecs check headers and parameters against it, uvc_get_limits
// and uvc_quantizer_min_bits/max_bits report it, and the quantizer classes (quantizer.hpp) take
// their bit range from it.
#pragma once

#include "uvc/uvc.h"

#include <cstdint>

namespace uvc::detail {

struct QuantizerEntry {
  uint32_t id;
  const char* name;
  int min_bits, max_bits;  // the code widths of a file; 0, 0: the quantizer has no width parameter
};

// Indexed by id. Codec 0 takes the ones with a width (a parameter of uvc_encode; SPEC.md check
// C27), and so does codec 4 (image tiles, section 25); the others are codecs 1, 2 and 3's, chosen
// from the error bound.
constexpr QuantizerEntry kQuantizers[] = {
    {UVC_QUANTIZER_OCT, "oct", 8, 32},
    {UVC_QUANTIZER_SF, "sf", 8, 32},
    {UVC_QUANTIZER_RINGS, "rings", 0, 0},
    {UVC_QUANTIZER_IMAGE_GRID, "image-grid", 0, 0},  // codec 2's residual grid, from the bound (SPEC.md section 23)
    {UVC_QUANTIZER_CLOUD_GRID, "cloud-grid", 0, 0},  // codec 3's (section 24)
};
constexpr uint32_t kQuantizerCount = sizeof kQuantizers / sizeof kQuantizers[0];
static_assert(kQuantizers[UVC_QUANTIZER_OCT].id == UVC_QUANTIZER_OCT && kQuantizers[UVC_QUANTIZER_SF].id == UVC_QUANTIZER_SF &&
                  kQuantizers[UVC_QUANTIZER_RINGS].id == UVC_QUANTIZER_RINGS && kQuantizers[UVC_QUANTIZER_IMAGE_GRID].id == UVC_QUANTIZER_IMAGE_GRID &&
                  kQuantizers[UVC_QUANTIZER_CLOUD_GRID].id == UVC_QUANTIZER_CLOUD_GRID,
              "kQuantizers is indexed by id");

constexpr const QuantizerEntry* find_quantizer(uint32_t id) { return id < kQuantizerCount ? &kQuantizers[id] : nullptr; }

// A quantizer that uvc_encode_params.quantizer may name (one with a width: codec 0's).
constexpr bool quantizer_known(uint32_t id) { return find_quantizer(id) && find_quantizer(id)->max_bits > 0; }
constexpr int quantizer_min_bits(uint32_t id) { return quantizer_known(id) ? kQuantizers[id].min_bits : 0; }
constexpr int quantizer_max_bits(uint32_t id) { return quantizer_known(id) ? kQuantizers[id].max_bits : 0; }
constexpr const char* quantizer_name(uint32_t id) { return find_quantizer(id) ? kQuantizers[id].name : "unknown"; }

// Measured on 10^7 uniform vectors at 13 window bits (README, "Choosing the margin"): the max error
// is flat within 3% for margins 0.5..1 (the cap's rim maps to the antipode, where precision
// collapses, below that; code space is wasted above), and the mean grows with the margin.
// 0.75 keeps the max within 2% of its minimum for oct and sf at 16 and 22 bits.
inline double default_margin(int /*quantizer*/, int /*bits*/) { return 0.75; }

}  // namespace uvc::detail
