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

// A ring's representative: the sine and cosine of its polar angle, the azimuth step, and the
// largest distance of its cells from their representatives (the ring's error bound).
struct RingRep {
  double sin_t = 0, cos_t = 1, inv_n = 1, n = 1, error = 0;
};

// The representative of ring i of `rings` with n cells. The middle meridian's candidates: the
// point equidistant from the cell's top and bottom corners, the points nearest each pair of
// corners, and the poles; the winner has the least largest corner distance (format/SPEC.md).
RingRep ring_rep(uint32_t rings, uint32_t i, uint64_t n);

// The representative of cell j from its ring's parameters: the one formula the decoder and the
// encoder's check use.
inline void represent(const RingRep& r, double j, float out[3]) {
  double s, c;
  sincos_turns((j + 0.5) * r.inv_n - 0.5, s, c);
  out[0] = float(r.sin_t * c);
  out[1] = float(r.sin_t * s);
  out[2] = float(r.cos_t);
}

// represent() for a batch of n <= 64 cells, lane i from (sin_t, cos_t, inv_n, j)[i], written as
// float triplets at out + i * stride bytes: the decoder's hot loop, vectorized.
void represent_batch(const double* sin_t, const double* cos_t, const double* inv_n, const double* j, int n, float* out, size_t stride);

// The cells per ring for (rings, width): n_i = max(1, ceil(width * sinpi(e_i))).
uint64_t ring_cell_count(uint32_t rings, double width, uint32_t i);

// The encoder's view of a grid: every ring's cell offset and representative in tables, or, for a
// grid of many more rings than vectors (`tables` false), no table at all: each ring's cell count
// and representative computed when asked (the same values), so that a few vectors on a fine grid
// cost time and memory in the vectors, not in the rings.
class RingGrid {
 public:
  // Validates (rings, width) and builds the tables if asked. Errors: UVC_ERROR_CORRUPT.
  Status build(uint32_t rings, double width, bool tables = true);
  uint32_t rings() const { return rings_; }
  double width() const { return width_; }
  bool has_tables() const { return tables_; }
  uint64_t ring_cells(uint32_t i) const { return tables_ ? offset_[i + 1] - offset_[i] : ring_cell_count(rings_, width_, i); }
  RingRep rep(uint32_t i) const { return tables_ ? rep_[i] : ring_rep(rings_, i, ring_cell_count(rings_, width_, i)); }
  double ring_error(uint32_t i) const { return rep(i).error; }
  void representative(uint32_t ring, uint64_t j, float out[3]) const { represent(rep(ring), double(j), out); }
  // The first cell of each of the given rings (sorted, each at most rings()): from the table, or
  // by one pass over the rings' cell counts.
  std::vector<uint64_t> offsets_of(const std::vector<uint32_t>& sorted_rings) const;
  // The cell of a unit vector: ring by polar angle, cell by azimuth (exact up to rounding).
  void cell_of(double x, double y, double z, uint32_t& ring, uint64_t& j) const;
  // cell_of and representative for a batch of unit vectors, with the error proxy of each
  // (num / den = sin^2 of the error; see kernels.hpp): the encoder's hot loop, vectorized.
  void cells_batch(const double* x, const double* y, const double* z, int n, uint32_t* ring, uint64_t* j, float* rep, double* num,
                   double* den) const;

 private:
  uint32_t rings_ = 0;
  double width_ = 0;
  bool tables_ = true;
  std::vector<uint64_t> offset_;  // rings + 1
  std::vector<RingRep> rep_;
};

// Checks (rings, width) and returns the total cell count, without tables. Errors: CORRUPT.
Status ring_grid_cells(uint32_t rings, double width, uint64_t& cells);

// The largest corner distance of a cell theta in [t0, t1] x azimuth half-width `half` from its
// representative (the grid chooser's cost; ring_rep uses the same rule).
double cell_radius(double t0, double t1, double half);

// The grid with the fewest cells whose every cell lies within `radius` of its representative.
// Fails with UVC_ERROR_BOUND if no grid of at most kMaxRings rings achieves it.
Status choose_ring_grid(double radius, uint32_t& rings, double& width);

}  // namespace uvc::detail
