// Quantizers of the unit sphere: bits -> code, code -> vector. Each has the same small interface,
// used as a template parameter by the codec so the per-vector loop has no virtual calls:
//     explicit Q(int bits);                       // bits in [kMinBits, kMaxBits]: the registry's range
//     uint32_t encode(const dvec3& unit) const;   // the code of the cell holding the vector
//     dvec3 decode(uint32_t code) const;          // the cell's representative, unit, in double
//     int neighbours(uint32_t code, uint32_t* out) const;
//         // code and the codes of the cells around it on the sphere (at most kMaxNeighbours), for
//         // the "precise" encoder that keeps whichever decodes nearest to the input
// Codes are < 2^bits. The decoders are specified in format/SPEC.md.
#pragma once

#include "quantizer_registry.hpp"
#include "sphere.hpp"

#include <algorithm>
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
  static constexpr int kMinBits = quantizer_min_bits(UVC_QUANTIZER_OCT);
  static constexpr int kMaxBits = quantizer_max_bits(UVC_QUANTIZER_OCT);
  explicit OctQuantizer(int bits)
      : nx_(1u << ((bits + 1) / 2)), ny_(1u << (bits / 2)), x_bits_((bits + 1) / 2), sx_(0.5 * nx_), sy_(0.5 * ny_), rx_(2.0 / nx_), ry_(2.0 / ny_) {}
  uint32_t encode(const dvec3& v) const { return encode_xyz(v.x, v.y, v.z); }
  dvec3 decode(uint32_t code) const {
    dvec3 v;
    decode_xyz(code, v.x, v.y, v.z);
    return v;
  }
  int neighbours(uint32_t code, uint32_t* out) const;

  // Branch-free element forms (the hemisphere is a select: on real sets it is unpredictable), so
  // that batch loops over them vectorize.
  uint32_t encode_xyz(double x, double y, double z) const {
    const double r = 1.0 / (std::abs(x) + std::abs(y) + std::abs(z));
    const double px = x * r, py = y * r;
    const double fx = (1.0 - std::abs(py)) * sign_not_zero(px);
    const double fy = (1.0 - std::abs(px)) * sign_not_zero(py);
    const bool lower = z < 0.0;
    return cell(select(lower, fy, py), sy_, ny_) * nx_ + cell(select(lower, fx, px), sx_, nx_);
  }
  void decode_xyz(uint32_t code, double& x, double& y, double& z) const {
    const uint32_t ix = code & (nx_ - 1), iy = code >> x_bits_;
    const double px = (double(ix) + 0.5) * rx_ - 1.0;  // rx = 1/sx is a power of two: exactly (ix + 0.5) / sx
    const double py = (double(iy) + 0.5) * ry_ - 1.0;
    const double pz = 1.0 - std::abs(px) - std::abs(py);
    const double fx = (1.0 - std::abs(py)) * sign_not_zero(px);
    const double fy = (1.0 - std::abs(px)) * sign_not_zero(py);
    const bool lower = pz < 0.0;
    const double ux = select(lower, fx, px), uy = select(lower, fy, py);
    const double inv = 1.0 / std::sqrt(ux * ux + uy * uy + pz * pz);
    x = ux * inv;
    y = uy * inv;
    z = pz * inv;
  }

 private:
  static double sign_not_zero(double v) { return select(v < 0.0, -1.0, 1.0); }
  static uint32_t cell(double p, double half, uint32_t n) {  // p in [-1, 1] -> [0, n)
    // p is within [-1, 1] up to rounding, so s is within [0, n] (n <= 2^16): int32 suffices, and
    // it is the conversion SIMD units have
    const double s = std::min(std::max((p + 1.0) * half, 0.0), double(n - 1));
    return uint32_t(static_cast<int32_t>(s));
  }
  uint32_t nx_, ny_;
  int x_bits_;
  double sx_, sy_;  // nx/2, ny/2
  double rx_, ry_;  // 2/nx, 2/ny
};

// Spherical Fibonacci point set with N = 2^bits points (Keinert et al. 2015):
//     z_i = 1 - (2 i + 1) / N,   phi_i = 2 pi frac(i * (Phi - 1)),
// with frac(i * (Phi - 1)) computed exactly in 64-bit fixed point as (i * 0x9E3779B97F4A7C15) mod 2^64
// divided by 2^64, so the points stay exact up to 2^32 where a double product i * Phi does not.
//
// encode() is exact: it returns the index i that minimizes squared_length(decode(i) - v) as
// computed in double, the lower index on a tie, for every v (normalized first when |v| is not 1;
// 0 for a zero, NaN or Inf vector) and every depth; quant_sf.cpp gives the argument. In the
// plane (index, phase) the points are a lattice: the search bounds the distances of the four
// corners of v's lattice cell, and then either proves that the answer is among them or
// enumerates, in exact integer arithmetic, every lattice point of a box that holds the cap the
// bounds allow. About 115 ns a vector at every depth (one core of the development machine);
// tests/test_sf.cpp checks it against an exhaustive search.
class SfQuantizer {
 public:
  static constexpr int kMinBits = quantizer_min_bits(UVC_QUANTIZER_SF);
  static constexpr int kMaxBits = quantizer_max_bits(UVC_QUANTIZER_SF);
  explicit SfQuantizer(int bits);
  uint32_t encode(const dvec3& v) const;
  dvec3 decode(uint32_t code) const;
  int neighbours(uint32_t code, uint32_t* out) const;

  // The closed-form inverse of Keinert et al. alone (Listing 1 of the paper, in double precision,
  // no correction), for tests and the stability benchmark. Nothing proves it nearest; in double
  // it was on every vector tried up to 2^32 points (ties aside), whereas the published float
  // implementations fail from 2^23 points (tests/test_sf.cpp documents both).
  uint32_t encode_closed_form(const dvec3& v) const;

  // encode() without its shortcut (the four corners of the lattice cell when they provably hold
  // the answer): every candidate of the search box is enumerated. Same result, for tests.
  uint32_t encode_full_search(const dvec3& v) const;

  uint64_t size() const { return n_; }  // N = 2^bits
  int bits() const { return bits_; }

 private:
  double distance2(uint64_t code, const dvec3& v) const;  // squared_length(decode(code) - v)
  template <bool kShortcut>
  uint32_t search(const dvec3& v) const;  // encode() for |v| = 1 within 1e-12
  template <bool kShortcut>
  uint32_t search_any(const dvec3& v) const;  // encode() for any v

  uint64_t n_;
  double inv_n_;
  int bits_;
};

}  // namespace uvc::detail
