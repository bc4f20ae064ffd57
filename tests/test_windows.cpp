// Window keys, rectangles and caps (paper Sec. 2.2 and 2.4).
#include "internal/morton.hpp"
#include "internal/windows.hpp"
#include "support/dvectors.hpp"

#include <gtest/gtest.h>

using namespace uvc::detail;

namespace {
dvec3 random_unit(uvc::test::Rng& r) { return uvc::test::random_dvec(r); }

// True if v lies in the rectangle (up to tol radians of rounding).
bool in_rect(const dvec3& v, const WindowRect& r, double tol) {
  const double th = polar_angle(v), ph = azimuth(v);
  const bool pole = th < tol || th > kPi - tol;  // every azimuth holds the poles
  return th >= r.theta0 - tol && th <= r.theta1 + tol && (pole || (ph >= r.phi0 - tol && ph <= r.phi1 + tol));
}
}  // namespace

TEST(Windows, FastAtanMatchesLibm) {
  uvc::test::Rng r(3);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double a = r.uniform(), b = r.uniform();
    worst = std::max(worst, std::abs(atan2_positive(a, b) - std::atan2(a, b)));
  }
  for (double a : {0.0, 1e-300, 1e-20, 0.41421356237309503, 0.41421356237309506, 1.0})
    worst = std::max(worst, std::abs(atan2_positive(a, 1.0) - std::atan2(a, 1.0)));
  EXPECT_LT(worst, 3e-14);
}

TEST(Windows, FastKeyMatchesReferenceKeyAwayFromBoundaries) {
  for (int bits : {1, 2, 5, 8, 13, 16, 20}) {
    uvc::test::Rng r{uint64_t(bits)};
    const WindowKeyer keyer(bits);
    int differ = 0;
    for (int i = 0; i < 100000; ++i) {
      const dvec3 v = random_unit(r);
      const uint32_t a = keyer(v), b = window_key(v, bits);
      if (a != b) {
        ++differ;
        // only where both windows' rectangles hold the vector (within rounding)
        EXPECT_TRUE(in_rect(v, window_rect(a, bits), 1e-12)) << bits;
        EXPECT_TRUE(in_rect(v, window_rect(b, bits), 1e-12)) << bits;
      }
    }
    EXPECT_LE(differ, 2) << bits;
  }
}

TEST(Windows, KeyIsScaleInvariant) {
  uvc::test::Rng r(9);
  const WindowKeyer keyer(13);
  for (int i = 0; i < 10000; ++i) {
    const dvec3 v = random_unit(r);
    for (double s : {1e-30, 1e-5, 7.0, 1e30}) EXPECT_EQ(keyer(v * s), keyer(v));
  }
}

TEST(Windows, EveryVectorLiesInItsWindowsCap) {
  // Including vectors on the window borders, the poles and the seams of the azimuth.
  for (int bits : {0, 1, 2, 3, 7, 13, 20}) {
    const WindowKeyer keyer(bits);
    uvc::test::Rng r(100 + uint64_t(bits));
    std::vector<dvec3> vs;
    for (int i = 0; i < 20000; ++i) vs.push_back(random_unit(r));
    const int ub = bits / 2, vb = bits - ub;
    for (int i = 0; i <= (1 << ub); ++i)
      for (int j = 0; j <= (1 << vb) && j < 64; ++j) {
        const double th = i * kPi / (1 << ub), ph = -kPi + j * kTwoPi / (1 << vb);
        for (double e : {-1e-12, 0.0, 1e-12}) vs.push_back(glm::normalize(from_spherical(th + e, ph + e)));
      }
    vs.push_back(dvec3(0, 0, 1));
    vs.push_back(dvec3(0, 0, -1));
    vs.push_back(dvec3(-1, 0, 0));
    vs.push_back(dvec3(-1, -0.0, 0));
    for (const dvec3& v : vs) {
      const uint32_t key = keyer(v);
      ASSERT_LT(key, bits ? (1u << bits) : 1u);
      if (bits == 0) continue;
      const WindowCap cap = window_cap(window_rect(key, bits));
      // inside the geometric cap up to rounding: (1 - <v,c>)/2 <= k_geom
      ASSERT_LE(0.5 * one_minus_dot(v, cap.centre), cap.k_geom * (1.0 + 1e-9) + 1e-300) << "bits " << bits;
    }
  }
}

TEST(Windows, CapCornersAreEquidistantAndCapIsSmall) {
  for (int bits : {3, 9, 13, 17}) {
    const uint32_t windows = 1u << bits;
    for (uint32_t key = 0; key < windows; key += std::max(1u, windows / 997)) {
      const WindowRect rect = window_rect(key, bits);
      const WindowCap cap = window_cap(rect);
      double lo = 1e9, hi = 0;
      for (double th : {rect.theta0, rect.theta1})
        for (double ph : {rect.phi0, rect.phi1}) {
          const double k = 0.25 * squared_length(from_spherical(th, ph) - cap.centre);
          lo = std::min(lo, k);
          hi = std::max(hi, k);
        }
      EXPECT_NEAR(lo / hi, 1.0, 1e-9) << bits << " " << key;
      EXPECT_DOUBLE_EQ(cap.k_geom, hi);
      // the centre lies inside the rectangle
      const double th = polar_angle(cap.centre);
      EXPECT_GE(th, rect.theta0 - 1e-12);
      EXPECT_LE(th, rect.theta1 + 1e-12);
    }
  }
}

TEST(Windows, RectanglesTileTheSphere) {
  // The windows' areas sum to 4 pi and each key decodes to its own rectangle.
  for (int bits : {1, 4, 13}) {
    double area = 0;
    for (uint32_t key = 0; key < (1u << bits); ++key) {
      const WindowRect r = window_rect(key, bits);
      area += (std::cos(r.theta0) - std::cos(r.theta1)) * (r.phi1 - r.phi0);
      const dvec3 mid = from_spherical(0.5 * (r.theta0 + r.theta1), 0.5 * (r.phi0 + r.phi1));
      EXPECT_EQ(window_key(mid, bits), key);
    }
    EXPECT_NEAR(area, 4 * kPi, 1e-9);
  }
}

TEST(Windows, RatioIsClampedToOne) {
  EXPECT_DOUBLE_EQ(window_ratio(0.6, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(window_ratio(1e-4, 0.75), 1.75e-4);
  EXPECT_DOUBLE_EQ(window_ratio(0.0, 0.75), 0.0);
}

TEST(Morton, BothPathsAgree) {
  if (!cpu_has_bmi2()) GTEST_SKIP() << "this CPU has no BMI2; the portable path is the only one";
  uvc::test::Rng r(1);
  for (int i = 0; i < 200000; ++i) {
    const uint32_t x = uint32_t(r.next()) & 0xFFFF, y = uint32_t(r.next()) & 0xFFFF;
    const uint32_t a = morton_encode_portable(x, y), b = morton_encode_bmi2(x, y);
    ASSERT_EQ(a, b);
    uint32_t px, py, bx, by;
    morton_decode_portable(a, px, py);
    morton_decode_bmi2(a, bx, by);
    ASSERT_EQ(px, x);
    ASSERT_EQ(py, y);
    ASSERT_EQ(bx, x);
    ASSERT_EQ(by, y);
  }
  EXPECT_EQ(morton_encode_portable(0xFFFF, 0), 0x55555555u);
  EXPECT_EQ(morton_encode_portable(0, 0xFFFF), 0xAAAAAAAAu);
}

TEST(Morton, PathCanBeForced) {
  EXPECT_TRUE(set_morton_path(MortonPath::portable));
  EXPECT_FALSE(morton_uses_bmi2());
  EXPECT_EQ(morton_encode(3, 5), morton_encode_portable(3, 5));
  EXPECT_TRUE(set_morton_path(MortonPath::automatic));
  EXPECT_EQ(morton_uses_bmi2(), cpu_has_bmi2());
}
