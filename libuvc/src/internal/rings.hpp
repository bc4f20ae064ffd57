// The ring grid: the quantizer of the order-free codec (format/SPEC.md, "Codec 1").
//
// R latitude rings of equal height pi/R; ring i holds n_i = max(1, ceil(W * sinpi(e_i))) cells of
// equal azimuth width, where e_i (in units of pi) is the ring's boundary nearest the equator (1/2
// for the ring that holds it) and sinpi is a fixed Taylor polynomial evaluated with IEEE-exact
// operations only, so every platform derives the same integer structure from (R, W). Cells are
// numbered ring by ring from the north pole, west to east from azimuth -pi. A cell's
// representative lies on its middle meridian at the polar angle that minimizes the largest
// distance to its corners: its error bound.
#pragma once

#include "sphere.hpp"
#include "status.hpp"

#include <cstdint>
#include <vector>

namespace uvc::detail {

constexpr uint32_t kMaxRings = 1u << 23;
// Larger cells could hold their representative's antipode, where the corner bound fails.
constexpr double kMaxCellRadius = 30.0 * kPi / 180.0;

// sin(pi x) for x in [0, 1/2], and sin, cos of y for |y| <= pi/4: Taylor polynomials (to x^17 and
// x^18), exact rational coefficients, evaluated with + and * only: deterministic and ~1 ulp.
double sinpi_half(double x);
inline double sin_taylor(double y) {
  const double y2 = y * y;
  return y * (1.0 + y2 * (-1.0 / 6 + y2 * (1.0 / 120 + y2 * (-1.0 / 5040 + y2 * (1.0 / 362880 + y2 * (-1.0 / 39916800 + y2 * (1.0 / 6227020800.0 +
         y2 * (-1.0 / 1307674368000.0 + y2 * (1.0 / 355687428096000.0)))))))));
}
inline double cos_taylor(double y) {
  const double y2 = y * y;
  return 1.0 + y2 * (-0.5 + y2 * (1.0 / 24 + y2 * (-1.0 / 720 + y2 * (1.0 / 40320 + y2 * (-1.0 / 3628800 + y2 * (1.0 / 479001600.0 +
         y2 * (-1.0 / 87178291200.0 + y2 * (1.0 / 20922789888000.0 + y2 * (-1.0 / 6402373705728000.0)))))))));
}
// sin and cos of 2 pi t for t in [-1/2, 1/2], branch-free (quadrant by selects).
inline void sincos_turns(double t, double& s, double& c) {
  const double q = std::floor(4.0 * t + 0.5);  // nearest quarter turn, -2..2
  const double y = kTwoPi * (t - 0.25 * q);    // in [-pi/4, pi/4]
  const double sy = sin_taylor(y), cy = cos_taylor(y);
  const int m = int(q) & 3;
  s = select(m == 0, sy, select(m == 1, cy, select(m == 2, -sy, -cy)));
  c = select(m == 0, cy, select(m == 1, -sy, select(m == 2, -cy, sy)));
}

class RingGrid {
 public:
  // Validates and builds the integer structure (cell counts, offsets). Errors: UVC_ERROR_CORRUPT.
  Status build(uint32_t rings, double width);
  uint32_t rings() const { return rings_; }
  double width() const { return width_; }
  uint64_t cells() const { return offset_.back(); }
  uint64_t ring_cells(uint32_t i) const { return offset_[i + 1] - offset_[i]; }
  uint64_t ring_offset(uint32_t i) const { return offset_[i]; }
  // The ring holding cell c (binary search).
  uint32_t ring_of(uint64_t cell) const;

  // Computes every ring's representative polar angle and error bound (before any use of them).
  void prepare_all();
  // The representative of cell j of ring i, as the decoder outputs it (float triplet).
  void representative(uint32_t ring, uint64_t j, float out[3]) const {
    const RingRep& r = rep_[ring];
    represent(r.sin_t, r.cos_t, r.inv_n, double(j), out);
  }
  // The same from a ring's parameters: the one formula the decoder and the encoder's check use.
  static void represent(double sin_t, double cos_t, double inv_n, double j, float out[3]) {
    double s, c;
    sincos_turns((j + 0.5) * inv_n - 0.5, s, c);
    out[0] = float(sin_t * c);
    out[1] = float(sin_t * s);
    out[2] = float(cos_t);
  }
  // cell_of and representative for a batch of unit vectors, with the error proxy of each
  // (num / den = sin^2 of the error; see kernels.hpp): the encoder's hot loop, vectorized.
  void cells_batch(const double* x, const double* y, const double* z, int n, uint32_t* ring, uint64_t* j, float* rep, double* num,
                   double* den) const;
  // The cell of a unit vector: ring by polar angle, cell by azimuth (exact up to rounding).
  void cell_of(double x, double y, double z, uint32_t& ring, uint64_t& j) const;
  // The largest distance (radians) of ring i's cells from their representative.
  double ring_error(uint32_t i) const { return rep_[i].error; }

  // The largest corner distance of a cell theta in [t0, t1] x half-width h, from the point on its
  // middle meridian that minimizes it; writes that polar angle. Used to build and to choose grids.
  static double cell_radius(double t0, double t1, double half, double* theta);

 private:
  struct RingRep {
    double sin_t = 0, cos_t = 1, inv_n = 1, n = 1, error = 0;
  };
  uint32_t rings_ = 0;
  double width_ = 0;
  std::vector<uint64_t> offset_;  // rings + 1
  std::vector<RingRep> rep_;
};

// The cells per ring for (rings, width): n_i = max(1, ceil(width * sinpi(e_i))).
uint64_t ring_cell_count(uint32_t rings, double width, uint32_t i);

// The grid with the fewest cells whose every cell lies within `radius` of its representative.
// Fails with UVC_ERROR_BOUND if no grid of at most kMaxRings rings achieves it.
Status choose_ring_grid(double radius, uint32_t& rings, double& width);

}  // namespace uvc::detail
