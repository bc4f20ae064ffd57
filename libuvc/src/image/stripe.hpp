// One stripe of the image codec: rows [y0, y1) coded as one range-coder stream, predicted only from
// pixels of the same stripe, so stripes encode and decode independently (and in parallel).
// Two paths share the layout (docs/image-codec.md):
//  - tangent: float / half output; residual on a square grid in the stereographic plane at the
//    prediction (tangent.cpp);
//  - lattice: u8 / u16 output; x, y residuals quantized on the integer lattice, z from unit length
//    plus a correction (lattice.cpp).
#pragma once

#include "image/image_codec.hpp"
#include "image/range_coder.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

// The per-pixel helpers of the stripe loops: inlined (GCC leaves some out, at a measured 10-30 %
// of decoding time).
#if defined(__GNUC__)
#define UVC_PIXEL_INLINE __attribute__((always_inline)) inline
#else
#define UVC_PIXEL_INLINE inline
#endif

namespace uvc::detail::image {

using glm::dvec3;

// The lattice path's linear predictor (Predictor::linear, docs/image-codec.md): fixed-point taps
// (units of 2^-12) on the decoded neighbours W, N, NW, NE, WW, NN, NEE, NNW, NNE, and a bias. x: 9
// taps on x, 9 on y; y: 9 on y, 9 on x, and one on the pixel's own decoded x; z: 9 on z.
struct LinearCoefs {
  static constexpr int kMaxTaps = 19, kShift = 12;
  static constexpr int taps(int c) { return c == 0 ? 18 : c == 1 ? 19 : 9; }
  int32_t tap[3][kMaxTaps] = {};
  int32_t bias[3] = {};
};
// What the taps take in a stripe's stream: 16 bits a tap and 32 a bias (104 bytes).
constexpr double kLinearTapBytes = ((LinearCoefs::taps(0) + LinearCoefs::taps(1) + LinearCoefs::taps(2)) * 16 + 3 * 32) / 8.0;

struct StripeParams {
  PixelType type = PixelType::f32;
  Predictor predictor = Predictor::med;
  bool has_mask = false;
  double step = 0;        // tangent: grid step, radians in the stereographic plane
  bool hex = false;       // tangent: hexagonal grid (else square)
  int delta = 0;          // lattice: quantizer half-width in lattice steps
  bool lossless = false;  // lattice: code the source's lattice values exactly
  uint8_t version = 1;    // decoder: the payload's version (2 allows the linear predictor, 3 token stripes)
  bool tokens = false;    // encoder, lattice: also code the stripe as a token stripe (StripeOut::token_bytes)
  LinearCoefs linear;     // encoder, linear predictor: the stripe's fitted taps (the decoder reads its own)
  double tan_bound = 0;   // encoder: a pixel passes when |a x r| <= tan_bound * <a, r>
  uint32_t width = 0, y0 = 0, y1 = 0;
};

struct StripeOut {
  std::vector<uint8_t> bytes;
  std::vector<uint8_t> token_bytes;  // with StripeParams::tokens: the same pixels as a token stripe
  Predictor predictor = Predictor::west;  // the one the stripe used (linear needs payload version 2)
  bool token = false;                     // bytes hold a token stripe (payload version 3)
  double max_ratio = 0;  // largest |a x r| / <a, r> over the stripe's valid pixels
  bool bad_input = false;
  uint64_t bad_index = 0;
};

inline bool source_valid(const Source& s, uint32_t x, uint32_t y) { return !s.mask || s.mask[size_t(y) * s.width + x] != 0; }

// The reference of a source pixel, normalized in double; false if it is not finite or of zero length.
inline bool source_vector(const Source& s, PixelType t, uint32_t x, uint32_t y, dvec3& out) {
  if (s.ints && (t == PixelType::u8 || t == PixelType::u16)) {
    const uint16_t* v = s.ints + 3 * (size_t(y) * s.width + x);
    const double m = t == PixelType::u8 ? 255.0 : 65535.0;
    out = dvec3(2.0 * v[0] / m - 1.0, 2.0 * v[1] / m - 1.0, 2.0 * v[2] / m - 1.0);
  } else {
    const size_t rs = s.row_stride ? s.row_stride : size_t(s.width) * s.pixel_stride;
    const float* p = s.xyz + size_t(y) * rs + size_t(x) * s.pixel_stride;
    out = dvec3(p[0], p[1], p[2]);
    if (!std::isfinite(out.x) || !std::isfinite(out.y) || !std::isfinite(out.z)) return false;
  }
  const double len = glm::length(out);
  if (!(len > 0)) return false;
  out /= len;
  return true;
}

// tan of the angle between a and b (any non-zero lengths); +inf from 90 degrees on.
inline double angle_ratio(const dvec3& a, const dvec3& b) {
  const double d = glm::dot(a, b);
  if (!(d > 0)) return HUGE_VAL;
  return glm::length(glm::cross(a, b)) / d;
}
// angle_ratio(a, b) <= tan_bound, without its square root and division.
inline bool within(const dvec3& a, const dvec3& b, double tan_bound) {
  const double d = glm::dot(a, b);
  if (!(d > 0)) return false;
  const dvec3 c = glm::cross(a, b);
  return glm::dot(c, c) <= (tan_bound * d) * (tan_bound * d);
}

// Mask bit of pixel x from its stripe neighbours (outside the stripe counts as invalid); F: the
// coder's flag context (an adaptive Bit, or a token stripe's table).
template <class F>
struct MaskContexts {
  F bit[32];
  F& at(const uint8_t* cur, const uint8_t* prev, uint32_t x, uint32_t width) {
    int c = 0;
    if (x > 0) c |= cur[x - 1];
    if (prev) {
      c |= prev[x] << 1;
      if (x > 0) c |= prev[x - 1] << 2;
      if (x + 1 < width) c |= prev[x + 1] << 3;
    } else {
      c |= 16;
    }
    return bit[c];
  }
};
using MaskModel = MaskContexts<Bit>;

// Sum of the neighbours' residual magnitudes: W + N + (NW + NE) / 2, a neighbour outside the
// stripe counting 0. The rows come from RowWindow: one zero on either side, and a row of zeros
// above the first, so no neighbour needs a test.
UVC_PIXEL_INLINE uint32_t activity(const uint32_t* cur, const uint32_t* prev, uint32_t x) {
  const ptrdiff_t i = ptrdiff_t(x);  // i - 1 is -1 at the left edge: the zero before the row
  return cur[i - 1] + prev[i] + (prev[i - 1] + prev[i + 1]) / 2;
}

// The rows a stripe coder keeps: pixels of rows y, y - 1 and y - 2 (the wide predictor reaches NN),
// and two per-pixel magnitudes and the validity of rows y and y - 1 (for the contexts). Pointers
// into rows above the stripe are null, but for the magnitudes: zeros there, and one zero at either
// end of every magnitude row (activity()).
template <class Px>
class RowWindow {
 public:
  struct View {
    Px* cur;
    const Px* prev;
    const Px* prev2;
    uint32_t* mc;  // first magnitude, this row and the row above
    const uint32_t* mp;
    uint32_t* zc;  // second magnitude
    const uint32_t* zp;
    uint8_t* vc;  // validity
    const uint8_t* vp;
  };
  explicit RowWindow(uint32_t w) {
    for (auto& r : px_) r.resize(w);
    for (int i = 0; i < 2; ++i) m0_[i].assign(size_t(w) + 2, 0), m1_[i].assign(size_t(w) + 2, 0), valid_[i].assign(w, 0);
    zeros_.assign(size_t(w) + 2, 0);
  }
  View at(uint32_t row) {  // row: y - y0
    const int c = int(row & 1), o = c ^ 1;
    const bool first = row == 0;
    return {px_[row % 3].data(),        first ? nullptr : px_[(row + 2) % 3].data(),
            row < 2 ? nullptr : px_[(row + 1) % 3].data(),
            m0_[c].data() + 1,          (first ? zeros_ : m0_[o]).data() + 1,
            m1_[c].data() + 1,          (first ? zeros_ : m1_[o]).data() + 1,
            valid_[c].data(),           first ? nullptr : valid_[o].data()};
  }

 private:
  std::vector<Px> px_[3];
  std::vector<uint32_t> m0_[2], m1_[2], zeros_;  // magnitudes: index 0 and w + 1 stay 0
  std::vector<uint8_t> valid_[2];
};

void encode_tangent(const Source& s, const StripeParams& p, StripeOut& out);
bool decode_tangent(const uint8_t* data, size_t n, const StripeParams& p, Decoded& out);
void encode_lattice(const Source& s, const StripeParams& p, StripeOut& out);
// The linear predictor's least squares over a stripe's source lattice values: the centred Gram
// matrices of x's and y's features (x's 9 neighbours, y's, the pixel's own x, y)
// and of z's (z's 9 neighbours, the pixel's z), their means and the count; fitted once per stripe,
// solved for each quantizer half-width the stripe tries.
struct LinearFit {
  static constexpr int kXY = 20, kZ = 10;
  double g[kXY][kXY] = {}, gz[kZ][kZ] = {};
  double mean[kXY] = {}, meanz[kZ] = {};
  double n = 0;
};
void fit_linear(const Source& s, const StripeParams& p, LinearFit& fit);
void solve_linear(const LinearFit& fit, int delta, double noise_share, LinearCoefs& out);
bool decode_lattice(const uint8_t* data, size_t n, const StripeParams& p, Decoded& out);

}  // namespace uvc::detail::image
