#include "internal/quantizer.hpp"

#include <algorithm>

namespace uvc::detail {

namespace {
constexpr double kPhi = 1.61803398874989484820458683436563811772;
constexpr uint64_t kGoldenFrac = 0x9E3779B97F4A7C15ull;  // round((Phi - 1) * 2^64)
constexpr double kTwoPow64 = 18446744073709551616.0;

// frac(i * (Phi - 1)) in [0, 1), exact modulo 2^64 fixed point.
inline double golden_frac(uint64_t i) { return double(i * kGoldenFrac) / kTwoPow64; }
}  // namespace

SfQuantizer::SfQuantizer(int bits) : n_(uint64_t(1) << bits), inv_n_(1.0 / double(uint64_t(1) << bits)), bits_(bits) {}

dvec3 SfQuantizer::decode(uint32_t code) const {
  const double a = (2.0 * double(code) + 1.0) * inv_n_;  // 1 - z, exact
  const double z = 1.0 - a;
  const double s = std::sqrt(a * (2.0 - a));              // sqrt(1 - z^2) without cancellation
  const double phi = kTwoPi * golden_frac(code);
  return dvec3(s * std::cos(phi), s * std::sin(phi), z);
}

uint32_t SfQuantizer::encode_closed_form(const dvec3& p) const {
  // Keinert et al. 2015, Listing 1, in double precision.
  const double n = double(n_);
  const double phi = std::min(std::atan2(p.y, p.x), kPi);
  const double cos_theta = p.z;
  const double one_minus_z2 = std::max(0.0, (1.0 - cos_theta) * (1.0 + cos_theta));
  const double k = std::max(2.0, std::floor(std::log(n * kPi * std::sqrt(5.0) * one_minus_z2) / std::log(kPhi * kPhi)));
  const double fk = std::pow(kPhi, k) / std::sqrt(5.0);
  const double f0 = std::round(fk), f1 = std::round(fk * kPhi);
  const double ka0 = -2.0 * f0 / n, ka1 = -2.0 * f1 / n;
  auto fr = [](double v) { return v - std::floor(v); };
  const double kb0 = kTwoPi * fr((f0 + 1.0) * kPhi) - kTwoPi * (kPhi - 1.0) + 0.0;
  const double kb1 = kTwoPi * fr((f1 + 1.0) * kPhi) - kTwoPi * (kPhi - 1.0) + 0.0;
  // Solve [kb0 kb1; ka0 ka1] * c = (phi, z - (1 - 1/n)) for the lattice cell.
  const double det = kb0 * ka1 - kb1 * ka0;
  const double rz = cos_theta - (1.0 - 1.0 / n);
  const double c0 = std::floor((ka1 * phi - kb1 * rz) / det);
  const double c1 = std::floor((-ka0 * phi + kb0 * rz) / det);
  double best = 8.0;
  uint32_t best_i = 0;
  for (int s = 0; s < 4; ++s) {
    const double i = f0 * (c0 + double(s & 1)) + f1 * (c1 + double(s >> 1));
    const double ic = std::min(std::max(i, 0.0), n - 1.0);
    const dvec3 q = decode(uint32_t(ic));
    const double d = squared_length(q - p);
    if (d < best) { best = d; best_i = uint32_t(ic); }
  }
  return best_i;
}

uint32_t SfQuantizer::encode(const dvec3& p) const {
  // Closed form, then a descent over the lattice neighbours so a wrong guess is corrected.
  uint32_t best = encode_closed_form(p);
  double best_d = squared_length(decode(best) - p);
  uint32_t cand[kMaxNeighbours];
  for (int iter = 0; iter < 64; ++iter) {
    const int m = neighbours(best, cand);
    uint32_t next = best;
    double next_d = best_d;
    for (int j = 1; j < m; ++j) {
      const double d = squared_length(decode(cand[j]) - p);
      if (d < next_d || (d == next_d && cand[j] < next)) { next_d = d; next = cand[j]; }
    }
    if (next == best) break;
    best = next;
    best_d = next_d;
  }
  return best;
}

int SfQuantizer::neighbours(uint32_t code, uint32_t* out) const {
  // Near point i the set is locally a lattice whose basis steps are Fibonacci numbers F_k, with k
  // given by the local zone: the neighbours are i +- F_k for a few k around it.
  const dvec3 p = decode(code);
  const double one_minus_z2 = std::max(1e-300, (1.0 - p.z) * (1.0 + p.z));
  const double zone = std::floor(std::log(double(n_) * kPi * std::sqrt(5.0) * one_minus_z2) / std::log(kPhi * kPhi));
  int k = std::max(2, int(zone));
  int n = 0;
  out[n++] = code;
  for (int j = k - 2; j <= k + 3 && n + 2 <= kMaxNeighbours; ++j) {
    const double f = std::round(std::pow(kPhi, j) / std::sqrt(5.0));
    if (f < 1.0 || f >= double(n_)) continue;
    const uint64_t step = uint64_t(f);
    if (code >= step) out[n++] = uint32_t(code - step);
    if (uint64_t(code) + step < n_) out[n++] = uint32_t(code + step);
  }
  (void)bits_;
  return n;
}

}  // namespace uvc::detail
