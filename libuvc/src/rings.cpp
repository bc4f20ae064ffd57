#include "internal/rings.hpp"

#include "internal/parallel.hpp"
#include "internal/simd.hpp"
#include "internal/windows.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace uvc::detail {

double sinpi_half(double x) {
  // sin(pi x) = sin(y) for x <= 1/4, cos(pi (1/2 - x)) above: both arguments within pi/4
  return x <= 0.25 ? sin_taylor(kPi * x) : cos_taylor(kPi * (0.5 - x));
}

namespace {
// e_i in units of pi: the boundary of ring i nearest the equator (mirrored into [0, 1/2], where
// sin(pi e) = sin(pi (1 - e))), or 1/2 for the ring that holds the equator. Decided in integers.
double ring_edge(uint32_t rings, uint32_t i) {
  if (2ull * (i + 1) <= rings) return double(i + 1) / double(rings);
  if (2ull * i >= rings) return double(rings - i) / double(rings);
  return 0.5;
}
}  // namespace

uint64_t ring_cell_count(uint32_t rings, double width, uint32_t i) {
  const double v = std::ceil(width * sinpi_half(ring_edge(rings, i)));
  if (!(v >= 1.0)) return 1;
  if (v >= 1e15) return uint64_t(1e15);
  return uint64_t(v);
}

Status ring_grid_cells(uint32_t rings, double width, uint64_t& cells) {
  if (rings < 1 || rings > kMaxRings) return fail(UVC_ERROR_CORRUPT, "ring grid: " + std::to_string(rings) + " rings is out of range (1..2^23)");
  if (!(width >= 0.0) || !(width <= 1e15)) return fail(UVC_ERROR_CORRUPT, "ring grid: width out of range (0..1e15)");
  cells = 0;
  for (uint32_t i = 0; i < rings; ++i) {
    cells += ring_cell_count(rings, width, i);
    if (cells > (uint64_t(1) << 62)) return fail(UVC_ERROR_CORRUPT, "ring grid: more than 2^62 cells");
  }
  return Status::success();
}

namespace {
// The best of the representative candidates of a cell: (sin, cos) of its polar angle and the
// squared chord to its farthest corner. Candidates come as atan2 arguments (a, b), whose sine and
// cosine are a/r and b/r, so none needs an arc function; chords have no cancellation.
struct Best {
  double sin_t, cos_t, chord2;
};
// The sines and cosines of a ring's polar bounds and middle, computed once for every cell width
// the grid chooser tries on that ring.
struct RingTrig {
  double s0, c0, s1, c1, sm, cm;
  RingTrig(double t0, double t1)
      : s0(std::sin(t0)), c0(std::cos(t0)), s1(std::sin(t1)), c1(std::cos(t1)), sm(std::sin(0.5 * (t0 + t1))), cm(std::cos(0.5 * (t0 + t1))) {}
};
Best best_candidate(const RingTrig& r, double half) {
  const double s0 = r.s0, c0 = r.c0, s1 = r.s1, c1 = r.c1, sm = r.sm, cm = r.cm;
  const double ch = std::cos(half), sh = std::sin(half);
  const double cand[5][2] = {{sm, cm * ch}, {s0 * ch, c0}, {s1 * ch, c1}, {0.0, 1.0}, {0.0, -1.0}};
  // the corners seen from azimuth 0: (s ch, s sh, c) for s, c of t0 and t1
  auto chord2 = [&](double st, double ct, double s, double c) {
    const double dx = st - s * ch, dy = s * sh, dz = ct - c;
    return dx * dx + dy * dy + dz * dz;
  };
  Best best{0.0, 1.0, 1e300};
  for (const auto& c : cand) {
    const double r = std::sqrt(c[0] * c[0] + c[1] * c[1]);
    if (!(r > 0.0) || c[0] < 0.0) continue;  // no direction, or outside [0, pi]
    const double st = c[0] / r, ct = c[1] / r;
    const double worst = std::max(chord2(st, ct, s0, c0), chord2(st, ct, s1, c1));
    if (worst < best.chord2) best = Best{st, ct, worst};
  }
  return best;
}
double ring_t1(uint32_t rings, uint32_t i) { return i + 1 == rings ? kPi : double(i + 1) * (kPi / rings); }
double arc_of_chord2(double c2) { return 2.0 * std::asin(std::min(1.0, 0.5 * std::sqrt(c2))); }
}  // namespace

double cell_radius(double t0, double t1, double half) { return arc_of_chord2(best_candidate(RingTrig(t0, t1), half).chord2); }

RingRep ring_rep(uint32_t rings, uint32_t i, uint64_t n) {
  const Best b = best_candidate(RingTrig(double(i) * (kPi / rings), ring_t1(rings, i)), kPi / double(n));
  RingRep r;
  r.sin_t = b.sin_t;
  r.cos_t = b.cos_t;
  r.inv_n = 1.0 / double(n);
  r.n = double(n);
  r.error = arc_of_chord2(b.chord2);
  return r;
}

Status RingGrid::build(uint32_t rings, double width, bool tables) {
  uint64_t cells;
  UVC_TRY(ring_grid_cells(rings, width, cells));
  rings_ = rings;
  width_ = width;
  tables_ = tables;
  offset_.clear();
  rep_.clear();
  if (!tables) return Status::success();
  offset_.assign(size_t(rings) + 1, 0);
  for (uint32_t i = 0; i < rings; ++i) offset_[i + 1] = offset_[i] + ring_cell_count(rings, width, i);
  rep_.assign(rings, RingRep{});
#pragma omp parallel for num_threads(team()) schedule(static)
  for (int64_t i = 0; i < int64_t(rings); ++i) rep_[size_t(i)] = ring_rep(rings, uint32_t(i), ring_cells(uint32_t(i)));
  return Status::success();
}

std::vector<uint64_t> RingGrid::offsets_of(const std::vector<uint32_t>& sorted_rings) const {
  std::vector<uint64_t> out(sorted_rings.size());
  uint32_t r = 0;
  uint64_t offset = 0;
  for (size_t k = 0; k < sorted_rings.size(); ++k) {
    if (tables_) {
      out[k] = offset_[sorted_rings[k]];
      continue;
    }
    for (; r < sorted_rings[k]; ++r) offset += ring_cell_count(rings_, width_, r);
    out[k] = offset;
  }
  return out;
}

UVC_CLONES void RingGrid::cells_batch(const double* x, const double* y, const double* z, int n, uint32_t* ring, uint64_t* jout, float* rep,
                                      double* num, double* den) const {
  alignas(32) double phi[64], fr[64];
  const double rings = double(rings_);
  for (int i = 0; i < n; ++i) {  // polar angle -> ring, azimuth
    const double theta = polar_angle_fast(std::sqrt(x[i] * x[i] + y[i] * y[i]), z[i]);
    phi[i] = azimuth_fast(x[i], y[i]);
    fr[i] = std::min(std::max(std::floor(theta * (rings / kPi)), 0.0), rings - 1.0);
  }
  alignas(32) double sn[64], cs[64], inv[64], cnt[64], fj[64];
  for (int i = 0; i < n; ++i) {  // gather each lane's ring
    ring[i] = uint32_t(fr[i]);
    const RingRep r = this->rep(ring[i]);
    sn[i] = r.sin_t, cs[i] = r.cos_t, inv[i] = r.inv_n, cnt[i] = r.n;
  }
  for (int i = 0; i < n; ++i) {
    fj[i] = std::min(std::max(std::floor((phi[i] + kPi) * (cnt[i] / kTwoPi)), 0.0), cnt[i] - 1.0);
    RingRep r;
    r.sin_t = sn[i], r.cos_t = cs[i], r.inv_n = inv[i];
    represent(r, fj[i], rep + 3 * i);
  }
  for (int i = 0; i < n; ++i) {
    jout[i] = uint64_t(fj[i]);
    // the proxy of kernels.hpp, inlined here so this loop vectorizes with the rest
    const double bx = rep[3 * i], by = rep[3 * i + 1], bz = rep[3 * i + 2];
    const double cx = y[i] * bz - z[i] * by, cy = z[i] * bx - x[i] * bz, cz = x[i] * by - y[i] * bx;
    const double bb = bx * bx + by * by + bz * bz, cc = cx * cx + cy * cy + cz * cz;
    num[i] = select(x[i] * bx + y[i] * by + z[i] * bz > 0.0, cc, 4.0 * bb);
    den[i] = bb;
  }
}

UVC_CLONES void represent_batch(const double* sin_t, const double* cos_t, const double* inv_n, const double* j, int n, float* out, size_t stride) {
  float tmp[3 * 64];
  for (int i = 0; i < n; ++i) {
    RingRep r;
    r.sin_t = sin_t[i], r.cos_t = cos_t[i], r.inv_n = inv_n[i];
    represent(r, j[i], tmp + 3 * i);
  }
  char* o = reinterpret_cast<char*>(out);
  if (stride == 12) std::memcpy(o, tmp, size_t(n) * 12);
  else
    for (int i = 0; i < n; ++i) std::memcpy(o + size_t(i) * stride, tmp + 3 * i, 12);
}

void RingGrid::cell_of(double x, double y, double z, uint32_t& ring, uint64_t& j) const {
  // atan2 to 2e-14 rad by sphere.hpp's polynomial; a vector this close to a boundary may land in
  // the neighbouring cell, which the encoder's check then corrects.
  const double theta = polar_angle_fast(std::sqrt(x * x + y * y), z);
  const double phi = azimuth_fast(x, y);
  const double fi = std::floor(theta * (double(rings_) / kPi));
  ring = uint32_t(std::min(std::max(fi, 0.0), double(rings_ - 1)));
  const uint64_t n = ring_cells(ring);
  const double fj = std::floor((phi + kPi) * (double(n) / kTwoPi));
  j = uint64_t(std::min(std::max(fj, 0.0), double(n - 1)));
}

Status choose_ring_grid(double radius, uint32_t& best_rings, double& best_width) {
  // Square cells are the best rectangles: height pi/R near sqrt(2) radius. Try ring counts around
  // that and keep the grid with the fewest cells.
  if (!(radius > 0.0)) return fail(UVC_ERROR_BOUND, "the error bound leaves no room for quantization");
  radius = std::min(radius, kMaxCellRadius);
  const double r0 = kPi / (std::sqrt(2.0) * radius);
  if (r0 > 0.9 * kMaxRings) return fail(UVC_ERROR_BOUND, "the bound needs more than 2^23 rings");
  uint64_t best_cells = std::numeric_limits<uint64_t>::max();
  best_rings = 0;
  const std::vector<double> factors = r0 < 20000 ? std::vector<double>{1.00, 1.03, 1.06, 1.10, 1.15, 1.22, 1.3} : std::vector<double>{1.0, 1.06};
  for (double f : factors) {
    const uint32_t rings = uint32_t(std::max(1.0, std::ceil(r0 * f)));
    if (rings > kMaxRings) continue;
    const double h = kPi / rings;
    if (h / 2 >= radius) continue;
    // The least width for which every ring's cells are within the radius: ring i needs n cells,
    // and n_i = ceil(W s_i) >= n  <=>  W > (n - 1) / s_i. The grid is symmetric.
    double width = 0.0;
    bool ok = true;
#pragma omp parallel for num_threads(team()) schedule(dynamic, 256) reduction(max : width) reduction(&& : ok)
    for (int64_t ii = 0; ii < int64_t((rings + 1) / 2); ++ii) {
      const uint32_t i = uint32_t(ii);
      const double t0 = i * h, t1 = std::min((i + 1) * h, kPi);
      const RingTrig trig(t0, t1);
      auto fits = [&](double n) { return arc_of_chord2(best_candidate(trig, kPi / n).chord2) <= radius; };
      // The least n, searched from the flat estimate: usually one or two evaluations.
      const double half_w = std::sqrt(std::max(radius * radius - 0.25 * h * h, 1e-300));
      double hi = std::max(1.0, std::ceil(kPi * std::sin(std::min(t1, 0.5 * kPi)) / half_w));
      if (fits(hi)) {
        while (hi > 1 && fits(hi - 1)) hi -= 1;
      } else {
        double step = 1;
        while (!fits(hi + step)) {
          step *= 2;
          if (hi + step > 1e15) { ok = false; break; }
        }
        if (!ok) continue;
        double lo = hi + step / 2;  // does not fit (or is hi)
        hi += step;
        while (hi - lo > 1) {
          const double m = std::floor(0.5 * (lo + hi));
          if (fits(m)) hi = m;
          else lo = m;
        }
      }
      width = std::max(width, (hi - 1.0) / sinpi_half(ring_edge(rings, i)));
    }
    if (!ok) continue;
    // Nudge the width up so that the integer formula gives every ring its cells.
    width = std::nextafter(width * (1.0 + 1e-15), std::numeric_limits<double>::infinity());
    uint64_t cells = 0;
    for (uint32_t i = 0; i < rings; ++i) cells += ring_cell_count(rings, width, i);
    if (cells < best_cells) {
      best_cells = cells;
      best_rings = rings;
      best_width = width;
    }
  }
  if (best_rings == 0) return fail(UVC_ERROR_BOUND, "no ring grid meets the bound");
  return Status::success();
}

}  // namespace uvc::detail
