// The uniform mapping (paper Eq. 19) at every edge of its domain.
#include "internal/mapping.hpp"
#include "internal/windows.hpp"
#include "support/dvectors.hpp"

#include <gtest/gtest.h>

using namespace uvc::detail;

namespace {

dvec3 random_unit(uvc::test::Rng& r) { return uvc::test::random_dvec(r); }

// A unit vector at angle a from unit p, towards unit direction t (orthogonal to p).
dvec3 at_angle(const dvec3& p, const dvec3& t, double a) { return std::cos(a) * p + std::sin(a) * t; }

}  // namespace

TEST(Mapping, CentreMapsToItself) {
  const dvec3 p0 = glm::normalize(dvec3(0.3, -0.2, 0.9));
  for (double scale : {1e-12, 1e-3, 1.0, 1e3, 1e12}) {
    const dvec3 y = stretch(p0, p0, scale);
    EXPECT_LT(angle_between(y, p0), 1e-15) << scale;
    EXPECT_NEAR(glm::length(y), 1.0, 1e-15);
  }
}

TEST(Mapping, AntipodeWithUnitScaleStaysAntipode) {
  const dvec3 p0 = glm::normalize(dvec3(0.3, -0.2, 0.9));
  const dvec3 y = stretch(-p0, p0, 1.0);
  EXPECT_LT(angle_between(y, -p0), 1e-15);
}

TEST(Mapping, AntipodeShrunkLandsOnTheCapRim) {
  // Decoding the antipode with ratio k gives a point of the cap's rim: 1 - <x,p0> = 2k.
  const dvec3 p0 = glm::normalize(dvec3(-0.5, 0.1, 0.2));
  for (double k : {1e-9, 1e-4, 0.01, 0.3, 0.999}) {
    const dvec3 x = stretch(-p0, p0, k);
    EXPECT_NEAR(glm::length(x), 1.0, 1e-15);
    EXPECT_NEAR(one_minus_dot(x, p0) / (2.0 * k), 1.0, 1e-12) << k;
  }
}

TEST(Mapping, OutsideTheCapMapsToTheAntipode) {
  // 1 - <x,p0> beyond 2k (only from rounding or a too-small cap): q >= 2, the image of the rim.
  const dvec3 p0(0.0, 0.0, 1.0);
  const double k = 1e-4;
  const dvec3 x = at_angle(p0, dvec3(1, 0, 0), 2.1 * std::acos(1.0 - 2.0 * k));
  const dvec3 y = stretch(x, p0, 1.0 / k);
  EXPECT_EQ(y, -p0);
  EXPECT_FALSE(std::isnan(y.x));
}

TEST(Mapping, NanFreeForEveryScaleAndDirection) {
  uvc::test::Rng r(5);
  for (int i = 0; i < 20000; ++i) {
    const dvec3 p0 = random_unit(r), x = random_unit(r);
    const double scale = std::pow(10.0, -15.0 + 30.0 * r.uniform());
    const dvec3 y = stretch(x, p0, scale);
    ASSERT_TRUE(std::isfinite(y.x) && std::isfinite(y.y) && std::isfinite(y.z)) << i;
    ASSERT_NEAR(glm::length(y), 1.0, 1e-14) << i;
  }
}

TEST(Mapping, InverseUndoesForwardInsideTheCap) {
  uvc::test::Rng r(7);
  for (double k : {1e-10, 1e-6, 3e-4, 0.05, 0.5, 1.0}) {
    const double radius = std::acos(1.0 - 2.0 * k);
    double worst = 0;
    for (int i = 0; i < 5000; ++i) {
      const dvec3 p0 = random_unit(r);
      const dvec3 t = glm::normalize(glm::cross(p0, random_unit(r)));
      const dvec3 x = at_angle(p0, t, radius * std::sqrt(r.uniform()) * 0.999);
      const dvec3 back = stretch(stretch(x, p0, 1.0 / k), p0, k);
      worst = std::max(worst, angle_between(back, x) / std::max(radius, 1e-300));
    }
    // Relative to the cap's size the round trip is exact to ~1e-10 even for tiny caps: no
    // cancellation in 1 - <x,p0>.
    EXPECT_LT(worst, 1e-9) << "k = " << k;
  }
}

TEST(Mapping, NearTheCentreKeepsRelativePrecision) {
  // A vector 1e-9 rad from the centre of a cap of k = 1e-12 lands at a well-defined place: the
  // naive 1 - dot(x, p0) would be 0 or 1.1e-16 here.
  const dvec3 p0(0.0, 0.0, 1.0), t(1.0, 0.0, 0.0);
  const double k = 1e-12;
  const double a = 1e-9;
  const dvec3 y = stretch(at_angle(p0, t, a), p0, 1.0 / k);
  // 1 - cos(a) = a^2/2 -> times 1/k -> 1 - <y,p0> = 0.5
  EXPECT_NEAR(one_minus_dot(y, p0), 0.5 * a * a / k, 1e-9);
  EXPECT_GT(y.x, 0.0);  // and in the right direction
}

TEST(Mapping, UniformInTheCapBecomesUniformOnTheSphere) {
  // The mapping is equal-area: 1 - <y,p0> is uniform on [0, 2] when x is uniform in the cap.
  uvc::test::Rng r(11);
  const dvec3 p0 = glm::normalize(dvec3(1, 2, 3));
  const dvec3 t0 = glm::normalize(glm::cross(p0, dvec3(0, 0, 1)));
  const dvec3 t1 = glm::cross(p0, t0);
  const double k = 0.01;
  int bins[10] = {0};
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform() * 2.0 * k;  // 1 - <x,p0>, uniform in the cap
    const double a = std::acos(1.0 - u), phi = kTwoPi * r.uniform();
    const dvec3 x = std::cos(a) * p0 + std::sin(a) * (std::cos(phi) * t0 + std::sin(phi) * t1);
    const double q = one_minus_dot(stretch(x, p0, 1.0 / k), p0);
    bins[std::min(9, int(q / 0.2))]++;
  }
  for (int b = 0; b < 10; ++b) EXPECT_NEAR(bins[b], n / 10, 5 * std::sqrt(n / 10.0)) << "bin " << b;
}

TEST(Mapping, IdentityScaleIsIdentity) {
  uvc::test::Rng r(13);
  for (int i = 0; i < 10000; ++i) {
    const dvec3 p0 = random_unit(r), x = random_unit(r);
    EXPECT_LT(angle_between(stretch(x, p0, 1.0), x), 1e-14);
  }
}
