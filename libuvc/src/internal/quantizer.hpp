// Quantizers of the unit sphere: bits -> code, code -> vector. Each has the same small interface,
// used as a template parameter by the codec so the per-vector loop has no virtual calls:
//     explicit Q(int bits);                       // bits in [min_bits, max_bits]
//     uint32_t encode(const dvec3& unit) const;   // the code of the cell holding the vector
//     dvec3 decode(uint32_t code) const;          // the cell's representative, unit, in double
//     int neighbours(uint32_t code, uint32_t* out) const;
//         // code and the codes of the cells around it on the sphere (at most kMaxNeighbours), for
//         // the "precise" encoder that keeps whichever decodes nearest to the input
// Codes are < 2^bits. The decoders are specified in format/SPEC.md.
#pragma once

#include "sphere.hpp"

#include <cstdint>

namespace uvc::detail {

constexpr int kMaxNeighbours = 16;

// Octahedral map (Meyer et al. 2010; Cigolle et al. 2014): the sphere is projected onto the
// octahedron |x|+|y|+|z| = 1, the lower half folded over the corners into the square [-1,1]^2,
// and the square cut into nx * ny cells (nx = 2^ceil(bits/2), ny = 2^floor(bits/2)) whose centres
// are the representatives; code = iy * nx + ix. Centred cells put no representative on a fold, so
// the folds cost nothing and the codes are used in full (no snorm level is wasted).
class OctQuantizer {
 public:
  static constexpr int kMinBits = 2;
  static constexpr int kMaxBits = 32;
  explicit OctQuantizer(int bits);
  uint32_t encode(const dvec3& v) const;
  dvec3 decode(uint32_t code) const;
  int neighbours(uint32_t code, uint32_t* out) const;

 private:
  uint32_t nx_, ny_;
  double sx_, sy_;  // nx/2, ny/2
};

// Spherical Fibonacci point set with N = 2^bits points (Keinert et al. 2015):
//     z_i = 1 - (2 i + 1) / N,   phi_i = 2 pi frac(i * (Phi - 1)),
// with frac(i * (Phi - 1)) computed exactly in 64-bit fixed point as (i * 0x9E3779B97F4A7C15) mod 2^64
// divided by 2^64, so the points stay exact up to 2^32 where a double product i * Phi does not.
// encode() returns the index of the nearest point.
class SfQuantizer {
 public:
  static constexpr int kMinBits = 2;
  static constexpr int kMaxBits = 32;
  explicit SfQuantizer(int bits);
  uint32_t encode(const dvec3& v) const;
  dvec3 decode(uint32_t code) const;
  int neighbours(uint32_t code, uint32_t* out) const;

  // The closed-form inverse of Keinert et al. alone (no correction), for tests and the stability
  // benchmark: it fails with many points, see encode().
  uint32_t encode_closed_form(const dvec3& v) const;

 private:
  uint64_t n_;
  double inv_n_;
  int bits_;
};

}  // namespace uvc::detail
