// data-gen's scanned clouds (data-gen/clouds.hpp): reproducible, exact normals on their shapes,
// scanner order, surfels.
#include "clouds.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace {

using namespace uvc::datagen;

TEST(CloudDatagen, SameSeedSameFloatsOtherSeedOthers) {
  ScanParams p;
  p.count = 3000;
  p.surfels = true;
  const ScanCloud a = scan_cloud(5, p), b = scan_cloud(5, p), c = scan_cloud(6, p);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.radius, b.radius);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_NE(a.positions, c.positions);
  ASSERT_EQ(a.positions.size(), 3 * 3000u);
  ASSERT_EQ(a.radius.size(), 3000u);
  for (float r : a.radius) EXPECT_GT(r, 0.0f);
}

TEST(CloudDatagen, NormalsAreExactOnTheShapes) {
  ScanParams p;
  p.count = 2000;
  p.noise = 0;
  p.shapes = {Shape::sphere};
  const ScanCloud s = scan_cloud(1, p);
  for (size_t i = 0; i < p.count; ++i) {
    const double c[3] = {1.2, 0.3, 0.35};
    double l = 0;
    for (int k = 0; k < 3; ++k) {
      const double d = (s.positions[3 * i + k] - c[k]) / 0.35;
      EXPECT_NEAR(d, s.normals[3 * i + k], 1e-5);
      l += double(s.normals[3 * i + k]) * s.normals[3 * i + k];
    }
    EXPECT_NEAR(l, 1.0, 1e-6);
  }
  p.shapes = {Shape::cylinder};
  const ScanCloud y = scan_cloud(1, p);
  for (size_t i = 0; i < p.count; ++i) {
    EXPECT_EQ(y.normals[3 * i + 2], 0.0f);
    EXPECT_NEAR((y.positions[3 * i] + 0.9) / 0.25, y.normals[3 * i], 1e-5);
  }
}

TEST(CloudDatagen, NoiseMovesPointsOffTheSurfaceByAboutItsDeviation) {
  ScanParams p;
  p.count = 20000;
  p.noise = 1e-3;
  p.shapes = {Shape::sphere};
  const ScanCloud s = scan_cloud(2, p);
  double sum2 = 0;
  for (size_t i = 0; i < p.count; ++i) {
    const double dx = s.positions[3 * i] - 1.2, dy = s.positions[3 * i + 1] - 0.3, dz = s.positions[3 * i + 2] - 0.35;
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz) - 0.35;
    sum2 += r * r;
  }
  // The radial part of an isotropic noise of deviation sigma per coordinate has deviation sigma.
  EXPECT_NEAR(std::sqrt(sum2 / double(p.count)), 1e-3, 1e-4);
}

TEST(CloudDatagen, ScannerOrderSweepsInAzimuth) {
  ScanParams p;
  p.count = 20000;
  const ScanCloud s = scan_cloud(3, p);
  // Seen from the scanner at (0.3, -2.5, 1.2), the azimuth never goes back by more than a bin
  // (1e-3 pseudo-angle units is under 2.1e-3 rad): one sweep.
  double prev = -1;
  size_t back = 0;
  for (size_t i = 0; i < p.count; ++i) {
    double az = std::atan2(s.positions[3 * i + 1] + 2.5, s.positions[3 * i] - 0.3);
    if (az < 0) az += 2 * 3.14159265358979323846;
    back += az < prev - 0.005;
    prev = az;
  }
  EXPECT_EQ(back, 0u);
}

TEST(CloudDatagen, BadParametersAreRefused) {
  ScanParams p;
  p.shapes.clear();
  EXPECT_THROW(scan_cloud(1, p), std::invalid_argument);
  p = ScanParams{};
  p.noise = -1;
  EXPECT_THROW(scan_cloud(1, p), std::invalid_argument);
  EXPECT_THROW(parse_shape("cube"), std::invalid_argument);
  EXPECT_EQ(parse_shape("torus"), Shape::torus);
  p = ScanParams{};
  p.count = 0;
  EXPECT_TRUE(scan_cloud(1, p).positions.empty());
}

}  // namespace
