// Spherical Fibonacci quantizer: decode (fixed by the file format), an exact nearest-point encoder,
// the closed form of Keinert et al. 2015 for comparison, and the lattice neighbours.
//
// Why encode() is exact ("nearest": least squared_length(decode(i) - v) as computed in double,
// the lower index on a tie).
//  - The lattice. Write the phase of point i as the integer u_i = i K mod 2^64 (K =
//    0x9E3779B97F4A7C15; decode() takes phi_i = 2 pi u_i / 2^64). The pairs (i, y) with
//    y = i K mod 2^64 form a lattice L of determinant 2^64, and for every j >= 2 the vectors
//    (F_j, e_j), (F_{j+1}, e_{j+1}), F the Fibonacci numbers and e_j = F_j K - F_{j-1} 2^64 (the
//    signed residue of F_j K, checked at compile time below), are a basis of L: their determinant
//    is 2^64 (F_{j+1} F_{j-1} - F_j^2) = (-1)^j 2^64 (Cassini).
//  - Bounds without trigonometry. With s = sin(theta_v), |p_i - v|^2 = dz^2 + (s_i - s)^2 +
//    4 s_i s sin^2(dphi / 2), and dphi comes exactly from the integers u_i - u_v; Taylor's
//    x - x^3/6 <= sin(x) <= x - x^3/6 + x^5/120 bound it from both sides.
//  - The search. The least upper bound B over a few points (the corners of v's lattice cell)
//    bounds the answer's distance: the answer lies in the cap of chord radius sqrt(B) around v
//    (after a slack that exceeds every rounding of bounds and distances), hence in that cap's band
//    of latitudes (an index interval, z_i decreasing in i) and, when the cap holds no pole, within
//    its half-width in azimuth asin(sin(alpha) / s) of v's phase: a box of L, whose points are
//    enumerated with the basis above (rows b, then columns a), each tested in exact integer
//    arithmetic. When the cap holds or nearly holds a pole every index of the band is tried (few
//    there). The box is widened by a relative 1e-9 and an absolute 1e-11 (chord) over the
//    rounding of everything that enters it.
//  - The answer. Every candidate whose lower bound is within the slack of B may be the nearest;
//    when that is a single point it is the nearest (every other one is farther by more than the
//    roundings), otherwise their exact distances, computed as the definition computes them,
//    decide.
//  - The shortcut. When the box lies within lattice coordinates (-1, 2)^2 of the cell's corner,
//    its lattice points are among the four corners: no enumeration. The basis is the one of the
//    local zone (reduced for the sphere's metric at v, as in Keinert et al.), so this holds for
//    all but a few vectors near the poles or with very few points. The zone and the guess affect
//    the speed only, never the result.
#include "internal/quantizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace uvc::detail {

namespace {
constexpr double kPhi = 1.61803398874989484820458683436563811772;
constexpr uint64_t kGoldenFrac = 0x9E3779B97F4A7C15ull;  // round((Phi - 1) * 2^64)
constexpr double kTwoPow64 = 18446744073709551616.0;
constexpr double kTwoPow63 = 9223372036854775808.0;
constexpr double kSqrt5 = 2.23606797749978969640917366873127624;
constexpr double kInvLog2PhiSquared = 0.72021004520627830;  // 1 / log2(Phi^2)
constexpr double kTurnsPerRadian64 = kTwoPow64 / kTwoPi;     // radians to units of 2^-64 turn

// frac(i * (Phi - 1)) in [0, 1), exact modulo 2^64 fixed point.
inline double golden_frac(uint64_t i) { return double(i * kGoldenFrac) / kTwoPow64; }

// The two's-complement value of u, in [-2^63, 2^63).
constexpr int64_t to_signed(uint64_t u) {
  return u < (uint64_t(1) << 63) ? int64_t(u) : -int64_t(~u) - 1;
}

// Fibonacci numbers F_j and e_j, the signed residue of F_j K modulo 2^64: the index step F_j moves
// the phase by e_j / 2^64 turn, about (-1)^(j+1) (Phi - 1)^j.
constexpr int kFibCount = 64;
constexpr int kMaxZone = 40;  // far above any zone up to 2^32 points (25 there)
struct FibTable {
  uint64_t f[kFibCount];
  int64_t e[kFibCount];
};
constexpr FibTable make_fib_table() {
  FibTable t{};
  t.f[0] = 0;
  t.f[1] = 1;
  for (int j = 2; j < kFibCount; ++j) t.f[j] = t.f[j - 1] + t.f[j - 2];
  for (int j = 0; j < kFibCount; ++j) t.e[j] = to_signed(t.f[j] * kGoldenFrac);
  return t;
}
constexpr FibTable kFib = make_fib_table();

// High 64 bits of a * b.
constexpr uint64_t mul_hi(uint64_t a, uint64_t b) {
  const uint64_t a0 = a & 0xffffffffu, a1 = a >> 32, b0 = b & 0xffffffffu, b1 = b >> 32;
  const uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
  const uint64_t mid = (p00 >> 32) + (p01 & 0xffffffffu) + (p10 & 0xffffffffu);
  return p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
}
// e_j == F_j K - F_{j-1} 2^64 exactly, for every basis in use: then (F_j, e_j), (F_{j+1}, e_{j+1})
// have determinant +-2^64 and span the lattice.
constexpr bool residues_are_cassini() {
  for (int j = 2; j <= kMaxZone + 1; ++j) {
    const uint64_t lo = kFib.f[j] * kGoldenFrac, hi = mul_hi(kFib.f[j], kGoldenFrac);
    const bool ok = lo < (uint64_t(1) << 63) ? hi == kFib.f[j - 1] : hi + 1 == kFib.f[j - 1];
    if (!ok) return false;
  }
  return true;
}
static_assert(residues_are_cassini(), "the Fibonacci steps must span the lattice of the points");

// floor(log_{Phi^2}(x)) to within one (log2 read off the bits of x), clamped to [2, kMaxZone]:
// the zone whose basis is reduced for the sphere's metric where x = N pi sqrt(5) sin^2(theta).
inline int zone_of(double x) {
  if (!(x >= 8.0)) return 2;  // also NaN
  uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  const double log2x = double(int(b >> 52) - 1023) + double(b & ((uint64_t(1) << 52) - 1)) * 0x1p-52;
  return std::min(int(log2x * kInvLog2PhiSquared), kMaxZone);
}

// floor(x) and ceil(x) for |x| < 2^62 (no call into libm on a baseline x86-64).
inline int64_t floor_i(double x) {
  const int64_t i = int64_t(x);
  return i - int64_t(double(i) > x);
}
inline int64_t ceil_i(double x) {
  const int64_t i = int64_t(x);
  return i + int64_t(double(i) < x);
}

// The azimuth phi in [-pi, pi] as a phase, in units of 2^-64 turn (-pi and pi are the same phase).
inline uint64_t phase_of(double phi) {
  const double w = std::min(std::max(phi * kTurnsPerRadian64, -kTwoPow63), kTwoPow63 - 2048.0);
  return uint64_t(int64_t(w));
}
}  // namespace

SfQuantizer::SfQuantizer(int bits) : n_(uint64_t(1) << bits), inv_n_(1.0 / double(uint64_t(1) << bits)), bits_(bits) {}

dvec3 SfQuantizer::decode(uint32_t code) const {
  const double a = (2.0 * double(code) + 1.0) * inv_n_;  // 1 - z, exact
  const double z = 1.0 - a;
  const double s = std::sqrt(a * (2.0 - a));              // sqrt(1 - z^2) without cancellation
  const double phi = kTwoPi * golden_frac(code);
  return dvec3(s * std::cos(phi), s * std::sin(phi), z);
}

double SfQuantizer::distance2(uint64_t code, const dvec3& v) const {
  return squared_length(decode(uint32_t(code)) - v);
}

uint32_t SfQuantizer::encode_closed_form(const dvec3& p) const {
  // Keinert et al. 2015, Listing 1 (inverseSF), in double precision. The listing finds the corner's
  // index as floor(n/2 - cos(theta) n/2) from the corner's cos(theta), first reflected into [-1, 1]
  // (clamp(c, -1, 1) * 2 - c); here the same index is computed exactly from the lattice
  // coordinates: i = F0 c0 + F1 c1, reflected to -1 - i below 0 and to 2N - 1 - i above N - 1.
  // A corner still outside after the reflection gives NaN in the listing and is never chosen.
  // Ties keep the first corner, as in the listing.
  const double n = double(n_);
  const double phi = std::min(std::atan2(p.y, p.x), kPi);
  const double cos_theta = p.z;
  const double k = std::max(2.0, std::floor(std::log(n * kPi * std::sqrt(5.0) * (1.0 - cos_theta * cos_theta)) /
                                            std::log(kPhi * kPhi)));
  const double fk = std::pow(kPhi, k) / std::sqrt(5.0);
  const double f0 = std::round(fk), f1 = std::round(fk * kPhi);
  auto madfrac = [](double a, double b) { return a * b - std::floor(a * b); };
  // B = [b00 b01; b10 b11] maps lattice coordinates c to (phi, cos(theta) - (1 - 1/n)).
  const double b00 = kTwoPi * madfrac(f0 + 1.0, kPhi - 1.0) - kTwoPi * (kPhi - 1.0);
  const double b01 = kTwoPi * madfrac(f1 + 1.0, kPhi - 1.0) - kTwoPi * (kPhi - 1.0);
  const double b10 = -2.0 * f0 / n, b11 = -2.0 * f1 / n;
  const double det = b00 * b11 - b01 * b10;
  const double y0 = phi, y1 = cos_theta - (1.0 - 1.0 / n);
  const double c0 = std::floor((b11 * y0 - b01 * y1) / det);
  const double c1 = std::floor((b00 * y1 - b10 * y0) / det);
  double best = std::numeric_limits<double>::infinity();
  uint32_t j = 0;
  for (int s = 0; s < 4; ++s) {
    double i = f0 * (c0 + double(s & 1)) + f1 * (c1 + double(s >> 1));
    if (i < 0.0) i = -1.0 - i;
    if (i > n - 1.0) i = 2.0 * n - 1.0 - i;
    if (!(i >= 0.0 && i <= n - 1.0)) continue;
    const double d = squared_length(decode(uint32_t(i)) - p);
    if (d < best) {
      best = d;
      j = uint32_t(i);
    }
  }
  return j;
}

uint32_t SfQuantizer::encode(const dvec3& v) const { return search_any<true>(v); }
uint32_t SfQuantizer::encode_full_search(const dvec3& v) const { return search_any<false>(v); }

template <bool kShortcut>
uint32_t SfQuantizer::search_any(const dvec3& v) const {
  const double r2 = squared_length(v);
  if (std::abs(r2 - 1.0) <= 1e-12) return search<kShortcut>(v);  // false for NaN
  // Zero, NaN or Inf (the codec rejects or sets these aside before): code 0.
  if (!(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z))) return 0;
  const double m = std::max(std::max(std::abs(v.x), std::abs(v.y)), std::abs(v.z));
  if (!(m > 0.0)) return 0;
  // Not unit: the nearest point of v / |v| (the same point in exact arithmetic), scaled by the
  // largest component first so that tiny or huge vectors neither underflow nor overflow.
  const dvec3 w = v / m;
  return search<kShortcut>(w / std::sqrt(squared_length(w)));
}

template <bool kShortcut>
uint32_t SfQuantizer::search(const dvec3& p) const {
  const double n = double(n_);
  const int64_t last = int64_t(n_) - 1;
  const double z = p.z;
  const double s2 = p.x * p.x + p.y * p.y;
  const double s = std::sqrt(s2);                      // sin(theta_v)
  const double inv_s = 1.0 / s;                        // inf at a pole, where it is not used
  const double t = 0.5 * (n * (1.0 - z) - 1.0);        // v's latitude as a real index
  const uint64_t u = phase_of(std::atan2(p.y, p.x));  // v's azimuth as a phase
  auto rel_phase = [u](int64_t i) { return to_signed(uint64_t(i) * kGoldenFrac - u); };

  // Bounds on the squared distance of point i, without trigonometry:
  //     |p_i - v|^2 = dz^2 + (s_i - s)^2 + 4 s_i s sin^2(dphi / 2),
  // exact for any v with sin(theta_v) = s (|v| need not be 1), and x - x^3/6 <= sin(x) <=
  // x - x^3/6 + x^5/120 for x in [0, pi/2]. The exact distance (through decode(), as the reference
  // computes it) is then needed only for the few points whose lower bound could beat the least
  // upper bound: decode() is most of the cost of a candidate.
  struct Bounds {
    double lo, hi;
  };
  auto bounds = [&](int64_t i) {
    const double a = (2.0 * double(i) + 1.0) * inv_n_;  // 1 - z_i, exact
    const double dz = (1.0 - a) - z;
    const double si = std::sqrt(a * (2.0 - a));
    const double ds = si - s;
    const double x = std::abs(double(rel_phase(i))) * (kPi / kTwoPow64);  // |dphi| / 2
    const double x2 = x * x;
    const double sin_lo = x * (1.0 - x2 * (1.0 / 6.0));
    const double sin_hi = sin_lo + x * x2 * x2 * (1.0 / 120.0);
    const double base = dz * dz + ds * ds, k = 4.0 * si * s;
    return Bounds{base + k * sin_lo * sin_lo, base + k * sin_hi * sin_hi};
  };
  // Slack over the rounding of the bounds and of the exact distances: for a squared distance d^2
  // both are below 3e-14 d + 1e-30 (the phase of v is rounded to about 3e-15 rad).
  auto slack = [](double d2) { return 1e-7 * d2 + 1e-18; };

  // The local basis: index steps p1, p2 move the phase by q1, q2. A point (x, y) relative to a
  // lattice point, x an index step and y a phase step, has lattice coordinates
  // a = (q2 x - p2 y) / det, b = (p1 y - q1 x) / det, det = (-1)^j 2^64 (Cassini).
  const int j = zone_of(n * (kPi * kSqrt5) * s2);
  const int64_t p1 = int64_t(kFib.f[j]), p2 = int64_t(kFib.f[j + 1]);
  const int64_t q1 = kFib.e[j], q2 = kFib.e[j + 1];
  const double dp1 = double(p1), dp2 = double(p2), dq1 = double(q1), dq2 = double(q2);
  const double inv_det = (j & 1) ? -0x1p-64 : 0x1p-64;

  // 1. The cell of the lattice around v, seen from the point ib of v's latitude: lattice
  //    coordinates (a, b) of v in [0, 1)^2 from its corner c.
  const int64_t ib = std::min(std::max(floor_i(t + 0.5), int64_t(0)), last);
  const double ti = t - double(ib), tu = -double(rel_phase(ib));  // v relative to ib
  const int64_t c = ib + floor_i((dq2 * ti - dp2 * tu) * inv_det) * p1 + floor_i((dp1 * tu - dq1 * ti) * inv_det) * p2;

  // 2. Its four corners c + a (p1, q1) + b (p2, q2), a, b in {0, 1} (clamped into [0, N), which
  //    only repeats a point), and the least upper bound among them.
  int64_t four[4];
  double four_lo[4], four_hi[4];
  for (int m = 0; m < 4; ++m) {
    four[m] = std::min(std::max(c + (m & 1) * p1 + (m >> 1) * p2, int64_t(0)), last);
    const Bounds b = bounds(four[m]);
    four_lo[m] = b.lo;
    four_hi[m] = b.hi;
  }
  double best_hi = std::min(std::min(four_hi[0], four_hi[1]), std::min(four_hi[2], four_hi[3]));
  int64_t best_hi_at = four[0];  // a point whose upper bound is best_hi
  for (int m = 1; m < 4; ++m)
    if (four_hi[m] == best_hi) best_hi_at = four[m];

  // The answer among candidates that hold every point whose lower bound is within slack of the
  // least upper bound: when that is one point, its computed distance is the least of all (the
  // slack exceeds the rounding of both bounds and distances), otherwise the exact distances decide.
  int64_t best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  auto consider = [&](int64_t i) {
    const double e = distance2(uint64_t(i), p);
    if (e < best_d || (e == best_d && i < best)) {
      best_d = e;
      best = i;
    }
  };
  auto choose = [&](const int64_t* cand, const double* cand_lo, int count) {
    const double limit = best_hi + slack(best_hi);
    int k = 0;
    int64_t only = -1;
    for (int m = 0; m < count; ++m)
      if (cand_lo[m] <= limit && cand[m] != only) only = cand[m], ++k;
    if (k == 1) return only;
    for (int m = 0; m < count; ++m)
      if (cand_lo[m] <= limit) consider(cand[m]);
    return best >= 0 ? best : best_hi_at;  // never empty: best_hi_at is a candidate
  };

  // 3. The cap of chord radius d around v (angular radius alpha) holds every point that can be
  //    the nearest: its latitudes theta_v +- alpha give the index band [lo, hi].
  //    cos(alpha) = 1 - d^2 / 2 and sin(alpha) = d sqrt(1 - d^2 / 4) <= d, which only widens it.
  const double d = std::sqrt(best_hi + slack(best_hi)) * (1.0 + 1e-9) + 1e-11;
  const double cos_a = 1.0 - 0.5 * d * d;
  const bool north = z >= cos_a, south = -z >= cos_a;  // the cap holds a pole
  const double z_hi = north ? 1.0 : z * cos_a + s * d;
  const double z_lo = south ? -1.0 : z * cos_a - s * d;
  const int64_t lo = std::max(floor_i(0.5 * (n * (1.0 - z_hi) - 1.0)) - 1, int64_t(0));
  const int64_t hi = std::min(ceil_i(0.5 * (n * (1.0 - z_lo) - 1.0)) + 1, last);
  // The cap's half-width in azimuth is asin(sin(alpha) / s) <= asin(x), x = d / s, and asin(x) <=
  // x (1 + 0.33 x^2) for x in [0, 0.7]; beyond, the band is scanned whole (step 5).
  const double x_hw = (north || south) ? 1.0 : d * inv_s;
  const bool narrow = x_hw <= 0.7;
  // The half-width as a phase, in units of 2^-64 turn, widened over the rounding of v's azimuth.
  auto phase_half_width = [&] {
    return int64_t(x_hw * (1.0 + 0.33 * x_hw * x_hw) * kTurnsPerRadian64 * (1.0 + 1e-9)) + (int64_t(1) << 24);
  };

  if (kShortcut && narrow) {
    // 4. The points that can be the nearest are the lattice points of the box [lo, hi] x [-w, w]
    //    (index, phase relative to v). When the box lies within lattice coordinates (-1, 2)^2
    //    from c, they are among the four corners.
    const int64_t w = phase_half_width();
    const double uc = double(rel_phase(c));
    const double x0 = double(lo - c), x1 = double(hi - c);
    const double y0 = -double(w) - uc, y1 = double(w) - uc;
    const double ax0 = dq2 * x0 * inv_det, ax1 = dq2 * x1 * inv_det, ay0 = -dp2 * y0 * inv_det, ay1 = -dp2 * y1 * inv_det;
    const double bx0 = -dq1 * x0 * inv_det, bx1 = -dq1 * x1 * inv_det, by0 = dp1 * y0 * inv_det, by1 = dp1 * y1 * inv_det;
    const double a_min = std::min(ax0, ax1) + std::min(ay0, ay1), a_max = std::max(ax0, ax1) + std::max(ay0, ay1);
    const double b_min = std::min(bx0, bx1) + std::min(by0, by1), b_max = std::max(bx0, bx1) + std::max(by0, by1);
    constexpr double kIn = 0.999;  // lattice coordinates are computed to far better than 1e-3
    if (a_min > -kIn && a_max < 1.0 + kIn && b_min > -kIn && b_max < 1.0 + kIn) return uint32_t(choose(four, four_lo, 4));
  }

  // 5. Otherwise (few points, or near a pole): every lattice point of the box, or every index of
  //    the band when the cap holds or nearly holds a pole (the band then holds few points). The
  //    candidates kept are those whose lower bound is within slack of the least upper bound.
  constexpr int kCap = 32;
  int64_t cand[kCap];
  double cand_lo[kCap];
  int count = 0;
  bool overflow = false;
  auto offer = [&](int64_t i) {
    const Bounds b = bounds(i);
    if (b.hi < best_hi) best_hi = b.hi, best_hi_at = i;
    if (b.lo > best_hi + slack(best_hi)) return;
    if (count == kCap) {  // drop those a better bound has ruled out since
      int k = 0;
      for (int m = 0; m < count; ++m)
        if (cand_lo[m] <= best_hi + slack(best_hi)) cand[k] = cand[m], cand_lo[k++] = cand_lo[m];
      count = k;
      if (count == kCap) {
        overflow = true;
        return;
      }
    }
    cand[count] = i;
    cand_lo[count++] = b.lo;
  };
  auto enumerate = [&](auto&& visit) {
    if (!narrow) {
      for (int64_t i = lo; i <= hi; ++i) visit(i);
      return;
    }
    const int64_t w = phase_half_width();
    const double uc = double(rel_phase(c));
    const double x0 = double(lo - c), x1 = double(hi - c);
    const double y0 = -double(w) - uc, y1 = double(w) - uc;
    const double bc[4] = {(dp1 * y0 - dq1 * x0) * inv_det, (dp1 * y0 - dq1 * x1) * inv_det,
                          (dp1 * y1 - dq1 * x0) * inv_det, (dp1 * y1 - dq1 * x1) * inv_det};
    const int64_t b_first = floor_i(std::min(std::min(bc[0], bc[1]), std::min(bc[2], bc[3])));
    const int64_t b_last = ceil_i(std::max(std::max(bc[0], bc[1]), std::max(bc[2], bc[3])));
    for (int64_t b = b_first; b <= b_last; ++b) {
      // a p1 + b p2 in [x0, x1] and a q1 + b q2 in [y0, y1].
      const double xb = double(b) * dp2, yb = double(b) * dq2;
      double a_lo = (x0 - xb) / dp1, a_hi = (x1 - xb) / dp1;
      double c_lo = (y0 - yb) / dq1, c_hi = (y1 - yb) / dq1;
      if (q1 < 0) std::swap(c_lo, c_hi);
      a_lo = std::max(a_lo, c_lo);
      a_hi = std::min(a_hi, c_hi);
      if (!(a_lo <= a_hi + 1.0)) continue;
      const int64_t a_last = ceil_i(a_hi);
      for (int64_t a = floor_i(a_lo); a <= a_last; ++a) {
        const int64_t i = c + a * p1 + b * p2;
        if (i < lo || i > hi) continue;
        const int64_t ui = rel_phase(i);
        if (ui < -w || ui > w) continue;
        visit(i);
      }
    }
  };
  enumerate(offer);
  if (!overflow) return uint32_t(choose(cand, cand_lo, count));
  const double limit = best_hi + slack(best_hi);
  enumerate([&](int64_t i) {
    if (bounds(i).lo <= limit) consider(i);
  });
  return uint32_t(best >= 0 ? best : best_hi_at);
}

int SfQuantizer::neighbours(uint32_t code, uint32_t* out) const {
  // Near point i the set is locally a lattice whose basis steps are Fibonacci numbers F_k, with k
  // given by the local zone: the neighbours are i +- F_j for j in [k - 2, k + 3], each step once
  // (F_1 = F_2), all inside [0, N).
  const double a = (2.0 * double(code) + 1.0) * inv_n_;  // 1 - z
  const double one_minus_z2 = std::max(1e-300, a * (2.0 - a));
  const double zone = std::floor(std::log(double(n_) * kPi * std::sqrt(5.0) * one_minus_z2) / std::log(kPhi * kPhi));
  const int k = std::min(std::max(2, int(zone)), kMaxZone);
  int m = 0;
  out[m++] = code;
  for (int j = std::max(2, k - 2); j <= k + 3 && m + 2 <= kMaxNeighbours; ++j) {
    const uint64_t step = kFib.f[j];
    if (step >= n_) break;
    if (code >= step) out[m++] = uint32_t(code - step);
    if (uint64_t(code) + step < n_) out[m++] = uint32_t(code + step);
  }
  return m;
}

}  // namespace uvc::detail
