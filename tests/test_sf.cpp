// The spherical Fibonacci quantizer (libuvc/src/quant_sf.cpp): decode as the file format defines
// it, encode against an exhaustive nearest-point reference at every depth, the closed form of
// Keinert et al. and where it fails, the neighbour lists, and the covering radius.
//
// "Nearest" is defined as the reference below computes it: the index i that minimizes
// squared_length(decode(i) - v) in double, the lower index on a tie.
#include "internal/quantizer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

using uvc::detail::angle_between;
using uvc::detail::dvec3;
using uvc::detail::kDegPerRad;
using uvc::detail::kMaxNeighbours;
using uvc::detail::kPi;
using uvc::detail::kTwoPi;
using uvc::detail::SfQuantizer;
using uvc::detail::squared_length;

constexpr double kPhi = 1.61803398874989484820458683436563811772;
// Files use the registry's widths (SfQuantizer::kMinBits..kMaxBits); the arithmetic holds below
// them too and is tested from 2 bits, where few points make the caps wide.
constexpr int kLeastBits = 2;
static_assert(kLeastBits < SfQuantizer::kMinBits, "the small depths below are below the file range");
constexpr int kDepths[] = {8, 12, 16, 20, 22, 23, 24, 26, 28, 30, 32};

// ---- sampling: std::mt19937_64 and our own uniform numbers (the std distributions differ
// between standard libraries) ----

double uniform01(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1p-53; }

dvec3 random_unit(std::mt19937_64& rng) {
  const double z = 2.0 * uniform01(rng) - 1.0, phi = kTwoPi * uniform01(rng) - kPi;
  const double s = std::sqrt((1.0 - z) * (1.0 + z));
  return dvec3(s * std::cos(phi), s * std::sin(phi), z);
}

// A unit vector at polar angle theta from +z (or from -z when south), azimuth phi.
dvec3 at_pole(double theta, double phi, bool south) {
  const double s = std::sin(theta), c = std::cos(theta);
  return dvec3(s * std::cos(phi), s * std::sin(phi), south ? -c : c);
}

uint64_t random_index(std::mt19937_64& rng, uint64_t n) { return rng() % n; }

// ---- the format's definition of the points, copied from the file format (format/SPEC.md) ----

dvec3 format_point(int bits, uint64_t i) {
  const double inv_n = 1.0 / double(uint64_t(1) << bits);
  const double a = (2.0 * double(i) + 1.0) * inv_n;
  const double z = 1.0 - a;
  const double s = std::sqrt(a * (2.0 - a));
  const double phi = kTwoPi * (double(i * 0x9E3779B97F4A7C15ull) / 18446744073709551616.0);
  return dvec3(s * std::cos(phi), s * std::sin(phi), z);
}

bool same_bits(const dvec3& a, const dvec3& b) {
  const double pa[3] = {a.x, a.y, a.z}, pb[3] = {b.x, b.y, b.z};
  return std::memcmp(pa, pb, sizeof pa) == 0;
}

// ---- the reference: the exact nearest point by exhaustion ----
//
// For any two vectors |z_i - v.z| <= |p_i - v|, so once a point at distance d is known only the
// indices whose z_i lies within d of v.z can be nearer. The scan walks outwards from v's latitude
// in both directions (alternating, so d shrinks early) and each direction stops at the first
// z_i beyond the current best d (z_i decreases with i). It is slow (about 4 sqrt(N) points near
// the equator, 2.5e5 at 2^32) and depends on nothing but decode().
struct Nearest {
  uint64_t index;
  double d2;
  uint64_t visited;
};

Nearest brute_nearest(const SfQuantizer& q, const dvec3& v, int64_t exclude = -1) {
  const int64_t n = int64_t(q.size());
  const double inv_n = 1.0 / double(n);
  auto z_of = [&](int64_t i) { return 1.0 - (2.0 * double(i) + 1.0) * inv_n; };
  int64_t i0 = std::llround(0.5 * (double(n) * (1.0 - v.z) - 1.0));
  i0 = std::min(std::max(i0, int64_t(0)), n - 1);
  if (i0 == exclude) i0 = i0 + 1 < n ? i0 + 1 : i0 - 1;
  Nearest best{uint64_t(i0), squared_length(q.decode(uint32_t(i0)) - v), 1};
  auto visit = [&](int64_t i) {
    ++best.visited;
    if (i == exclude) return;
    const double d2 = squared_length(q.decode(uint32_t(i)) - v);
    if (d2 < best.d2 || (d2 == best.d2 && uint64_t(i) < best.index)) best.index = uint64_t(i), best.d2 = d2;
  };
  // The computed distance of a point is within 1e-14 of its true distance: stop only beyond that.
  auto reach = [&] { return std::sqrt(best.d2) * (1.0 + 1e-9) + 1e-14; };
  int64_t up = i0 + 1, down = i0 - 1;
  bool go_up = up < n, go_down = down >= 0;
  while (go_up || go_down) {
    if (go_up) {
      if (v.z - z_of(up) > reach()) go_up = false;
      else visit(up++), go_up = up < n;
    }
    if (go_down) {
      if (z_of(down) - v.z > reach()) go_down = false;
      else visit(down--), go_down = down >= 0;
    }
  }
  return best;
}

// How many random vectors a depth can afford against the reference (its cost grows as sqrt(N)).
int random_count(int bits) {
  if (bits <= 20) return 3000;
  if (bits <= 24) return 1500;
  if (bits <= 26) return 600;
  if (bits <= 28) return 300;
  if (bits <= 30) return 150;
  return 100;
}

// The vectors where a nearest-point search is most likely to go wrong, at one depth.
std::vector<dvec3> adversarial(const SfQuantizer& q, std::mt19937_64& rng) {
  const uint64_t n = q.size();
  std::vector<dvec3> out;
  // Both poles exactly, and within 1e-9 of them, at several azimuths (the seam at -pi/pi included).
  out.push_back(dvec3(0, 0, 1));
  out.push_back(dvec3(0, 0, -1));
  for (bool south : {false, true})
    for (double phi : {0.0, 1.0, 2.5, kPi, -kPi, -2.0, 0.5 * kPi, -0.5 * kPi}) {
      out.push_back(at_pole(1e-9, phi, south));
      out.push_back(at_pole(1e-12, phi, south));
      out.push_back(dvec3(1e-9 * std::cos(phi), 1e-9 * std::sin(phi), south ? -1.0 : 1.0));
      // within a few cells of the pole, where the spiral starts and ends
      out.push_back(at_pole(uniform01(rng) * 3.0 / std::sqrt(double(n)), phi, south));
    }
  // The equator, and phi = +-pi exactly (atan2(+0, -x) = pi, atan2(-0, -x) = -pi).
  for (int k = 0; k < 16; ++k) out.push_back(dvec3(std::cos(k * kPi / 8), std::sin(k * kPi / 8), 0.0));
  for (double z : {-0.999, -0.6, -0.1, 0.0, 0.2, 0.7, 0.9999}) {
    const double s = std::sqrt((1.0 - z) * (1.0 + z));
    out.push_back(dvec3(-s, 0.0, z));
    out.push_back(dvec3(-s, -0.0, z));
  }
  // The points themselves, their midpoints with their lattice neighbours, and the Voronoi vertices
  // (circumcentres) of triangles of neighbours, where two or three points tie.
  std::vector<uint64_t> ids = {0, 1, 2, 3, n / 2, n - 4, n - 3, n - 2, n - 1};
  for (int k = 0; k < 12; ++k) ids.push_back(random_index(rng, n));
  for (uint64_t i : ids) {
    const dvec3 p = q.decode(uint32_t(i));
    out.push_back(p);
    uint32_t nb[kMaxNeighbours];
    const int m = q.neighbours(uint32_t(i), nb);
    for (int a = 1; a < m; ++a) {
      const dvec3 mid = p + q.decode(nb[a]);
      if (squared_length(mid) > 0.0) out.push_back(glm::normalize(mid));
    }
    for (int a = 1; a < std::min(m, 5); ++a)
      for (int b = a + 1; b < std::min(m, 5); ++b) {
        dvec3 c = glm::cross(q.decode(nb[a]) - p, q.decode(nb[b]) - p);
        if (!(squared_length(c) > 0.0)) continue;
        c = glm::normalize(c);
        out.push_back(glm::dot(c, p) >= 0.0 ? c : -c);
      }
  }
  // Points moved along their meridian or parallel by up to the spacing: the answer then lies at
  // the edge of the latitude band or of the azimuth range that the search derives.
  const double spacing = std::sqrt(4.0 * kPi / double(n));
  for (size_t k = 0; k < ids.size(); ++k) {
    const dvec3 p = q.decode(uint32_t(ids[k]));
    const double theta = std::atan2(std::hypot(p.x, p.y), p.z), phi = std::atan2(p.y, p.x);
    for (double f : {-0.9, -0.45, 0.45, 0.9}) {
      const double t = std::min(std::max(theta + f * spacing, 0.0), kPi);
      out.push_back(dvec3(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t)));
      const double ph = phi + f * spacing / std::max(std::sin(theta), 1e-300);
      out.push_back(dvec3(std::sin(theta) * std::cos(ph), std::sin(theta) * std::sin(ph), std::cos(theta)));
    }
  }
  // The borders of the zones of the closed form (where its local basis changes).
  for (int k = 2; k < 60; ++k) {
    const double one_minus_z2 = std::pow(kPhi, 2.0 * k) / (double(n) * kPi * std::sqrt(5.0));
    if (one_minus_z2 >= 1.0) break;
    const double z = std::sqrt(1.0 - one_minus_z2);
    for (double sz : {z, -z}) {
      const double s = std::sqrt((1.0 - sz) * (1.0 + sz)), phi = kTwoPi * uniform01(rng);
      out.push_back(dvec3(s * std::cos(phi), s * std::sin(phi), sz));
    }
  }
  return out;
}

std::string show(const dvec3& v) {
  char b[160];
  std::snprintf(b, sizeof b, "(%.17g, %.17g, %.17g)", v.x, v.y, v.z);
  return b;
}

std::string depth_name(const ::testing::TestParamInfo<int>& info) { return "bits" + std::to_string(info.param); }

class SfDepth : public ::testing::TestWithParam<int> {};

}  // namespace

// ---- decode ----

TEST(SfDecode, IsBitIdenticalToTheFormatDefinition) {
  std::mt19937_64 rng(11);
  for (int bits = kLeastBits; bits <= SfQuantizer::kMaxBits; ++bits) {
    const SfQuantizer q(bits);
    const uint64_t n = uint64_t(1) << bits;
    ASSERT_EQ(q.size(), n);
    std::vector<uint64_t> ids = {0, 1, n / 2, n - 2, n - 1};
    for (int k = 0; k < 2000; ++k) ids.push_back(random_index(rng, n));
    for (uint64_t i : ids) {
      const dvec3 p = q.decode(uint32_t(i));
      ASSERT_TRUE(same_bits(p, format_point(bits, i))) << "bits " << bits << " code " << i << " " << show(p);
      ASSERT_EQ(p.z, 1.0 - double(2 * i + 1) / double(n)) << "z is exact";
      ASSERT_NEAR(squared_length(p), 1.0, 1e-15);
    }
  }
}

// ---- encode against the reference ----

TEST_P(SfDepth, EncodeIsTheNearestPointForRandomVectors) {
  const int bits = GetParam();
  const SfQuantizer q(bits);
  std::mt19937_64 rng(0x5F5EED00u + uint64_t(bits));
  const int count = random_count(bits);
  int wrong = 0;
  for (int k = 0; k < count; ++k) {
    const dvec3 v = random_unit(rng);
    const Nearest r = brute_nearest(q, v);
    const uint32_t e = q.encode(v), f = q.encode_full_search(v);
    if ((e != r.index || f != r.index) && ++wrong <= 5)
      ADD_FAILURE() << "bits " << bits << " v=" << show(v) << " encode " << e << " (d2 " << squared_length(q.decode(e) - v)
                    << ") full search " << f << " nearest " << r.index << " (d2 " << r.d2 << ")";
  }
  EXPECT_EQ(wrong, 0) << "of " << count;
}

TEST_P(SfDepth, EncodeIsTheNearestPointForAdversarialVectors) {
  const int bits = GetParam();
  const SfQuantizer q(bits);
  std::mt19937_64 rng(0xAD0E00u + uint64_t(bits));
  const std::vector<dvec3> vs = adversarial(q, rng);
  int wrong = 0;
  for (const dvec3& v : vs) {
    const Nearest r = brute_nearest(q, v);
    const uint32_t e = q.encode(v), f = q.encode_full_search(v);
    if ((e != r.index || f != r.index) && ++wrong <= 5)
      ADD_FAILURE() << "bits " << bits << " v=" << show(v) << " encode " << e << " (d2 " << squared_length(q.decode(e) - v)
                    << ") full search " << f << " nearest " << r.index << " (d2 " << r.d2 << ")";
  }
  EXPECT_EQ(wrong, 0) << "of " << vs.size();
}

INSTANTIATE_TEST_SUITE_P(Depths, SfDepth, ::testing::ValuesIn(kDepths), depth_name);

TEST(SfEncode, EveryDecodedPointEncodesToItsCode) {
  // decode(encode(decode(i))) == decode(i) and encode(decode(i)) == i, at every depth, for both
  // ends of the spiral, the polar caps and random codes.
  for (int bits = kLeastBits; bits <= SfQuantizer::kMaxBits; ++bits) {
    const SfQuantizer q(bits);
    const uint64_t n = q.size();
    std::mt19937_64 rng(0xC0DEu + uint64_t(bits));
    std::vector<uint64_t> ids = {0, 1, 2, n / 2 - 1, n / 2, n - 3, n - 2, n - 1};
    for (int k = 0; k < 20000; ++k) ids.push_back(random_index(rng, n));
    for (uint64_t k = 0; k < std::min<uint64_t>(n, 2000); ++k) ids.push_back(k), ids.push_back(n - 1 - k);
    for (uint64_t i : ids) {
      const dvec3 p = q.decode(uint32_t(i));
      ASSERT_EQ(q.encode(p), i) << "bits " << bits << " " << show(p);
      ASSERT_TRUE(same_bits(q.decode(q.encode(p)), p));
      ASSERT_EQ(q.encode_full_search(p), i) << "bits " << bits << " " << show(p);
    }
  }
}

TEST(SfEncode, SmallDepthsAreExactEverywhere) {
  // Few points: the caps are wide and the general enumeration and the polar scan are taken often.
  std::mt19937_64 rng(7);
  for (int bits = kLeastBits; bits < SfQuantizer::kMinBits; ++bits) {
    const SfQuantizer q(bits);
    std::vector<dvec3> vs = adversarial(q, rng);
    for (int k = 0; k < 5000; ++k) vs.push_back(random_unit(rng));
    for (const dvec3& v : vs) {
      const uint64_t r = brute_nearest(q, v).index;
      ASSERT_EQ(q.encode(v), r) << "bits " << bits << " v=" << show(v);
      ASSERT_EQ(q.encode_full_search(v), r) << "bits " << bits << " v=" << show(v);
    }
  }
}

TEST(SfEncode, NonUnitAndInvalidInput) {
  // Not unit: the nearest point of v / |v|. Points are far from any tie, so scaling cannot move them.
  std::mt19937_64 rng(5);
  for (int bits : {8, 20, 32}) {
    const SfQuantizer q(bits);
    for (int k = 0; k < 200; ++k) {
      const uint64_t i = random_index(rng, q.size());
      const dvec3 p = q.decode(uint32_t(i));
      for (double scale : {1e-300, 1e-5, 0.5, 3.0, 1e7, 1e300}) ASSERT_EQ(q.encode(scale * p), i) << bits << " " << scale;
    }
  }
  const SfQuantizer q(16);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(q.encode(dvec3(0, 0, 0)), 0u);
  EXPECT_EQ(q.encode(dvec3(nan, 0, 1)), 0u);
  EXPECT_EQ(q.encode(dvec3(0, nan, 1)), 0u);
  EXPECT_EQ(q.encode(dvec3(0, 0, nan)), 0u);
  EXPECT_EQ(q.encode(dvec3(inf, 0, 0)), 0u);
}

// ---- the closed form of Keinert et al. ----

namespace {

// Listing 1 of Keinert et al. at the precision of the published implementations (the shadertoy
// original and the C++ port of the uvc paper's authors): the lattice basis, its inverse and the
// right-hand side (phi, cos(theta) - m) in float, the rest in double. A corner out of [0, N) gets a
// NaN distance, so when all four are out the answer stays 0, the far end of the spiral.
uint32_t closed_form_at_float_precision(const SfQuantizer& q, const dvec3& p) {
  const double n = double(q.size()), m = 1.0 - 1.0 / n;
  const double phi = std::min(std::atan2(p.y, p.x), kPi), cos_theta = p.z;
  const double k = std::max(2.0, std::floor(std::log(n * kPi * std::sqrt(5.0) * (1.0 - cos_theta * cos_theta)) /
                                            std::log(kPhi * kPhi)));
  const double fk = std::pow(kPhi, k) / std::sqrt(5.0);
  const double f0 = std::round(fk), f1 = std::round(fk * kPhi);
  auto frac = [](double x) { return x - std::floor(x); };
  const float ka0 = float(2.0 * f0 / n), ka1 = float(2.0 * f1 / n);
  const float kb0 = float(kTwoPi * (frac((f0 + 1.0) * kPhi) - (kPhi - 1.0)));
  const float kb1 = float(kTwoPi * (frac((f1 + 1.0) * kPhi) - (kPhi - 1.0)));
  const float det = ka1 * kb0 - ka0 * kb1;
  const float x = float(phi), y = float(cos_theta - m);
  const double c0 = std::floor((ka1 / det) * x + (kb1 / det) * y);
  const double c1 = std::floor((-ka0 / det) * x + (-kb0 / det) * y);
  double best = 8.0;
  uint32_t j = 0;
  for (int s = 0; s < 4; ++s) {
    const double i = f0 * (c0 + double(s & 1)) + f1 * (c1 + double(s >> 1));
    const double z = m - 2.0 * i / n, sin_theta = std::sqrt(1.0 - z * z);  // NaN out of [0, N)
    const double ph = kTwoPi * frac(i * kPhi);
    const dvec3 c(float(std::cos(ph) * sin_theta), float(std::sin(ph) * sin_theta), float(z));
    const double d = squared_length(c - p);
    if (d < best) best = d, j = uint32_t(int64_t(i));
  }
  return j;
}

struct Failure {
  int bits = 0;  // 0: none found
  dvec3 v{0.0};
  uint32_t got = 0, nearest = 0;
  double error_deg = 0.0, nearest_deg = 0.0;
};

std::string describe(const char* what, const Failure& f) {
  char b[400];
  if (f.bits == 0) {
    std::snprintf(b, sizeof b, "%s: none at any depth 8..32", what);
  } else {
    std::snprintf(b, sizeof b, "%s: first at 2^%d points, v = %s: index %u at %.6f deg, nearest %u at %.6f deg", what,
                  f.bits, show(f.v).c_str(), f.got, f.error_deg, f.nearest, f.nearest_deg);
  }
  return b;
}

}  // namespace

TEST(SfClosedForm, WhereItMissesTheNearestPoint) {
  // For each depth: the exact poles, 1000 vectors within one cell of the south pole, 1000 within
  // ten, 500 within ten of the north pole, 1500 random ones. Truth is encode() (checked against the
  // reference above); each first failure is confirmed against the reference itself.
  Failure lib_miss, lib_far, ref_miss, ref_far;
  long lib_misses = 0, ref_misses = 0, total = 0;
  for (int bits = 8; bits <= 32; ++bits) {
    const SfQuantizer q(bits);
    const double cell = 1.0 / std::sqrt(double(q.size()));
    std::mt19937_64 rng(0xCF00u + uint64_t(bits));
    std::vector<dvec3> vs = {dvec3(0, 0, 1), dvec3(0, 0, -1)};
    for (int k = 0; k < 1000; ++k) vs.push_back(at_pole(uniform01(rng) * cell, kTwoPi * uniform01(rng), true));
    for (int k = 0; k < 1000; ++k) vs.push_back(at_pole(uniform01(rng) * 10 * cell, kTwoPi * uniform01(rng), true));
    for (int k = 0; k < 500; ++k) vs.push_back(at_pole(uniform01(rng) * 10 * cell, kTwoPi * uniform01(rng), false));
    for (int k = 0; k < 1500; ++k) vs.push_back(random_unit(rng));
    for (const dvec3& v : vs) {
      ++total;
      const uint32_t truth = q.encode(v);
      const double truth_d2 = squared_length(q.decode(truth) - v);
      auto check = [&](uint32_t got, Failure& miss, Failure& far, long& misses) {
        if (got == truth || !(squared_length(q.decode(got) - v) > truth_d2)) return;  // equal, or a tie
        ++misses;
        const double err = angle_between(q.decode(got), v) * kDegPerRad;
        const bool first_miss = miss.bits == 0, first_far = far.bits == 0 && err > 170.0;
        if (!first_miss && !first_far) return;
        const Nearest r = brute_nearest(q, v);
        ASSERT_EQ(r.index, truth) << show(v);
        EXPECT_NE(got, r.index);
        EXPECT_GT(squared_length(q.decode(got) - v), r.d2);
        const Failure f{bits, v, got, truth, err, angle_between(q.decode(truth), v) * kDegPerRad};
        if (first_miss) miss = f;
        if (first_far) far = f;
      };
      check(q.encode_closed_form(v), lib_miss, lib_far, lib_misses);
      check(closed_form_at_float_precision(q, v), ref_miss, ref_far, ref_misses);
    }
  }
  std::printf("[closed form] %ld vectors over depths 8..32\n", total);
  std::printf("[closed form] double precision (SfQuantizer::encode_closed_form), %ld misses\n  %s\n  %s\n", lib_misses,
              describe("miss", lib_miss).c_str(), describe("error > 170 deg", lib_far).c_str());
  std::printf("[closed form] float precision (the published implementations), %ld misses\n  %s\n  %s\n", ref_misses,
              describe("miss", ref_miss).c_str(), describe("error > 170 deg", ref_far).c_str());
  // In double precision the listing finds the nearest point on every vector here: its cell is
  // misplaced by about 0.05 cell at 2^32 (the lattice basis is rounded to 1e-16 relative and the
  // cell coordinates reach N / F_k), far below what takes a corner of the cell out of the race.
  EXPECT_EQ(lib_miss.bits, 0) << describe("miss", lib_miss);
  EXPECT_EQ(lib_far.bits, 0) << describe("far", lib_far);
  // In float it fails from 2^23 points, within one cell of the south pole, where cos(theta) - m
  // ~ -2 keeps 24 bits: the four corners fall beyond index N - 1 and the answer stays point 0,
  // the far end of the spiral (error ~180 degrees).
  EXPECT_EQ(ref_miss.bits, 23) << describe("miss", ref_miss);
  EXPECT_EQ(ref_far.bits, 23) << describe("far", ref_far);
  EXPECT_GT(ref_far.error_deg, 179.0);
}

TEST(SfClosedForm, IsTheNearestPointOrATieOnRandomVectors) {
  // The listing, in double, at every depth: never farther than encode() on these vectors (it
  // keeps the first of tied corners, so the index may differ on an exact tie).
  for (int bits = kLeastBits; bits <= SfQuantizer::kMaxBits; ++bits) {
    const SfQuantizer q(bits);
    std::mt19937_64 rng(0xCF10u + uint64_t(bits));
    for (int k = 0; k < 4000; ++k) {
      const dvec3 v = random_unit(rng);
      const uint32_t c = q.encode_closed_form(v), e = q.encode(v);
      ASSERT_LT(c, q.size());
      if (c != e) {
        ASSERT_EQ(squared_length(q.decode(c) - v), squared_length(q.decode(e) - v)) << bits << " " << show(v);
      }
    }
  }
}

// ---- neighbours ----

TEST(SfNeighbours, AreValidDistinctAndHoldTheNearestOtherPoint) {
  std::mt19937_64 rng(3);
  for (int bits = kLeastBits; bits <= SfQuantizer::kMaxBits; ++bits) {
    const SfQuantizer q(bits);
    const uint64_t n = q.size();
    std::vector<uint64_t> ids;
    for (uint64_t k = 0; k < std::min<uint64_t>(n, 64); ++k) ids.push_back(k), ids.push_back(n - 1 - k);
    for (int k = 0; k < 3000; ++k) ids.push_back(random_index(rng, n));
    int checked_nearest = 0;
    for (uint64_t i : ids) {
      uint32_t nb[kMaxNeighbours];
      const int m = q.neighbours(uint32_t(i), nb);
      ASSERT_GE(m, 1);
      ASSERT_LE(m, kMaxNeighbours);
      ASSERT_EQ(nb[0], i);
      for (int a = 0; a < m; ++a) {
        ASSERT_LT(uint64_t(nb[a]), n) << "bits " << bits << " code " << i;
        for (int b = 0; b < a; ++b) ASSERT_NE(nb[a], nb[b]) << "bits " << bits << " code " << i;
      }
      // The nearest other point is one of them (the reference is slow at high depth: fewer there).
      if (n > 1 && (bits <= 20 || checked_nearest < (bits <= 26 ? 100 : 30))) {
        ++checked_nearest;
        const Nearest r = brute_nearest(q, q.decode(uint32_t(i)), int64_t(i));
        ASSERT_NE(std::find(nb, nb + m, uint32_t(r.index)), nb + m) << "bits " << bits << " code " << i << " nearest other " << r.index;
      }
    }
  }
}

// ---- covering radius ----

namespace {
// The covering radius (the largest distance from any unit vector to its nearest point), measured
// by the bench over random vectors, both poles and the circumcentres of every local triangle
// (exhaustively to 2^17 points, then around the poles, the zone borders and 2e5 random points):
// ~2.7282 / sqrt(N) rad, reached next to the poles. Degrees, for N = 2^8 .. 2^32.
constexpr double kCoveringRadiusDeg[25] = {
    9.77204484647, 6.90894988549, 4.88502929132, 3.45411723164, 2.44238702428,
    1.72701329243, 1.22117745222, 0.863500961875, 0.610586715278, 0.431749769805,
    0.305293106181, 0.215874795992, 0.152646521655, 0.107937386882, 0.0763232568979,
    0.0539686920516, 0.0381616279578, 0.0269843458522, 0.0190808139175, 0.0134921729044,
    0.00954040695106, 0.00674608644947, 0.00477020347457, 0.0033730432244, 0.00238510173717,
};
}  // namespace

TEST(SfCoveringRadius, NoVectorIsFartherThanTheMeasuredRadius) {
  std::printf("[covering radius] bits  sampled max error (deg)  measured radius (deg)\n");
  for (int bits = 8; bits <= 32; ++bits) {
    const SfQuantizer q(bits);
    std::mt19937_64 rng(0xC0FEu + uint64_t(bits));
    std::vector<dvec3> vs = adversarial(q, rng);
    for (int k = 0; k < 20000; ++k) vs.push_back(random_unit(rng));
    double worst = 0.0;
    for (const dvec3& v : vs) worst = std::max(worst, angle_between(q.decode(q.encode(v)), v) * kDegPerRad);
    std::printf("[covering radius] %4d  %.9f  %.9f\n", bits, worst, kCoveringRadiusDeg[bits - 8]);
    EXPECT_LE(worst, kCoveringRadiusDeg[bits - 8] * (1.0 + 1e-9)) << "bits " << bits;
    EXPECT_GT(worst, 0.5 * kCoveringRadiusDeg[bits - 8]) << "bits " << bits;
  }
}
