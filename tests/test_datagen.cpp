// uvc-datagen's generators (data-gen/generators.hpp): the PRNG against its published reference
// outputs, determinism and golden values (the cross-platform contract), the statistics of the
// uniform set (with thresholds that broken generators fail), and the property each ray and
// adversarial set claims.
#include <gtest/gtest.h>

#ifndef UVC_HAVE_DATAGEN

TEST(Datagen, NotBuilt) { GTEST_SKIP() << "configure with UVC_BUILD_DATAGEN=ON to test uvc-datagen"; }

#else

#include "generators.hpp"
#include "internal/windows.hpp"
#include "vector_io.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <set>
#include <string>
#include <vector>

namespace {

using namespace uvc::datagen;
using uvc::detail::dvec3;

constexpr double kPi = 3.14159265358979323846;
constexpr float kDenormMin = std::numeric_limits<float>::denorm_min();

uint32_t bits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, 4);
  return b;
}

// FNV-1a 64 of the floats' little-endian bytes (so the same on any host).
uint64_t fnv1a(const std::vector<float>& xyz) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (float f : xyz) {
    const uint32_t b = bits(f);
    for (int k = 0; k < 4; ++k) {
      h ^= (b >> (8 * k)) & 0xffu;
      h *= 0x100000001b3ull;
    }
  }
  return h;
}

bool same_bytes(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * 4) == 0);
}

dvec3 at(const std::vector<float>& xyz, size_t i) { return dvec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]); }
double len(const dvec3& v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }
double angle(const dvec3& a, const dvec3& b) {
  const dvec3 c(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
  return std::atan2(len(c), a.x * b.x + a.y * b.y + a.z * b.z);
}

// Every generator with fixed parameters, for the determinism and golden tests.
struct Case {
  std::string name;
  std::function<std::vector<float>(uint64_t)> gen;
  bool uses_seed;
};
std::vector<Case> all_cases() {
  std::vector<Case> c;
  c.push_back({"uniform", [](uint64_t s) { return uniform(s, 5000); }, true});
  c.push_back({"camera", [](uint64_t s) { return camera_rays(s, Camera{40, 30, 60.0, false}); }, false});
  c.push_back({"camera-jitter", [](uint64_t s) { return camera_rays(s, Camera{40, 30, 75.0, true}); }, true});
  c.push_back({"bounce", [](uint64_t s) { return bounce_rays(s, 5000); }, true});
  for (const std::string& n : adversarial_names())
    c.push_back({n, [n](uint64_t s) { return adversarial(parse_adversarial(n), s, 5000); }, true});
  return c;
}

// ----- PRNG and trigonometry -----

TEST(DatagenRng, SplitMix64MatchesReference) {
  uint64_t state = 0;
  const uint64_t want[4] = {0xe220a8397b1dcdafull, 0x6e789e6aa1b965f4ull, 0x06c45d188009454full, 0xf88bb8a8724c81ecull};
  for (uint64_t w : want) EXPECT_EQ(splitmix64(state), w);
}

TEST(DatagenRng, Xoshiro256StarStarMatchesReference) {
  const uint64_t state[4] = {1, 2, 3, 4};
  Rng r = Rng::from_state(state);
  const uint64_t want[6] = {11520ull, 0ull, 1509978240ull, 1215971899390074240ull, 1216172134540287360ull, 607988272756665600ull};
  for (uint64_t w : want) EXPECT_EQ(r.next(), w);
}

TEST(DatagenRng, SeededBySplitMix64AndUniformIsTop53Bits) {
  uint64_t sm = 42;
  uint64_t state[4];
  for (uint64_t& s : state) s = splitmix64(sm);
  Rng a(42), b = Rng::from_state(state);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.next(), b.next());
  Rng c(42);
  b = Rng::from_state(state);
  for (int i = 0; i < 1000; ++i) {
    const uint64_t n = b.next();
    const double u = c.uniform();
    ASSERT_EQ(u, double(n >> 11) / 9007199254740992.0);
    ASSERT_TRUE(u >= 0.0 && u < 1.0);
  }
}

TEST(DatagenTrig, SinCosAccurateAndExactAtQuarterTurns) {
  Rng rng(3);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double t = 4.0 * rng.uniform() - 2.0;
    double s, c;
    sincos_turns(t, s, c);
    worst = std::max({worst, std::fabs(s - std::sin(2.0 * kPi * t)), std::fabs(c - std::cos(2.0 * kPi * t))});
    const double r = (rng.uniform() - 0.5) * 1.5;  // radians, both paths of sincos_rad
    sincos_rad(r, s, c);
    worst = std::max({worst, std::fabs(s - std::sin(r)), std::fabs(c - std::cos(r))});
  }
  EXPECT_LT(worst, 2e-15);  // libm's own error and the rounding of 2 pi t included

  const double quarters[][3] = {{0.0, 0.0, 1.0}, {0.25, 1.0, 0.0}, {0.5, 0.0, -1.0}, {0.75, -1.0, 0.0},
                                {1.0, 0.0, 1.0}, {-0.25, -1.0, 0.0}, {-0.5, 0.0, -1.0}, {-1.0, 0.0, 1.0}};
  for (const auto& q : quarters) {
    double s, c;
    sincos_turns(q[0], s, c);
    EXPECT_EQ(s, q[1]) << q[0];
    EXPECT_EQ(c, q[2]) << q[0];
    EXPECT_FALSE(s == 0.0 && std::signbit(s)) << "-0 sine at " << q[0];
    EXPECT_FALSE(c == 0.0 && std::signbit(c)) << "-0 cosine at " << q[0];
  }
}

// ----- the contract: determinism and golden values -----

TEST(DatagenContract, SameSeedSameBytesDifferentSeedDifferentBytes) {
  for (const Case& c : all_cases()) {
    const std::vector<float> a = c.gen(7), b = c.gen(7), d = c.gen(8);
    EXPECT_TRUE(same_bytes(a, b)) << c.name;
    EXPECT_EQ(a.size(), c.name == "camera" || c.name == "camera-jitter" ? size_t(40 * 30 * 3) : size_t(5000 * 3)) << c.name;
    if (c.uses_seed) {
      EXPECT_FALSE(same_bytes(a, d)) << c.name;
    } else {
      EXPECT_TRUE(same_bytes(a, d)) << c.name << " should not depend on the seed";
    }
  }
}

TEST(DatagenContract, ShorterRunsArePrefixes) {
  const std::vector<float> a = uniform(5, 1000), b = uniform(5, 100);
  EXPECT_TRUE(same_bytes(std::vector<float>(a.begin(), a.begin() + 300), b));
  for (const std::string& n : adversarial_names()) {
    const std::vector<float> x = adversarial(parse_adversarial(n), 5, 1000), y = adversarial(parse_adversarial(n), 5, 37);
    EXPECT_TRUE(same_bytes(std::vector<float>(x.begin(), x.begin() + 37 * 3), y)) << n;
  }
  const std::vector<float> p = bounce_rays(5, 1000), q = bounce_rays(5, 10);
  EXPECT_TRUE(same_bytes(std::vector<float>(p.begin(), p.begin() + 30), q));
}

TEST(DatagenContract, GoldenUniformSeed1) {
  // uvc-datagen uniform --seed 1: any change to the PRNG, the sampling or the rounding shows here.
  const float want[4][3] = {{-0x1.d0160ap-1f, -0x1.df5f82p-4f, 0x1.9f957cp-2f},
                            {-0x1.88d394p-1f, 0x1.3f7d12p-1f, 0x1.2f8976p-3f},
                            {0x1.23b354p-1f, 0x1.712ba8p-1f, 0x1.93d248p-2f},
                            {-0x1.823412p-2f, 0x1.654c4p-2f, -0x1.b73fecp-1f}};
  const std::vector<float> got = uniform(1, 4);
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(bits(got[size_t(3 * i + k)]), bits(want[i][k])) << "vector " << i << " component " << k;
  EXPECT_EQ(fnv1a(uniform(1, 1000000)), 0xe70cafac3295479dull) << "the first million vectors of seed 1 changed";
}

TEST(DatagenContract, GoldenHashOfEveryGenerator) {
  // Snapshots of this implementation (uniform's also matches an independent transcription of
  // README.md). A change here breaks the contract: regenerate only with a new contract version.
  const std::vector<std::pair<std::string, uint64_t>> want = {
      {"uniform", 0xf1608acf07d2bc7bull},        {"camera", 0x4d3a5a27764be90dull},
      {"camera-jitter", 0xf9cbc44a5004be13ull},  {"bounce", 0x34f7d84206bceaf6ull},
      {"identical", 0x90a99a2e57b161c5ull},      {"antipodal", 0xe9a223f9ec634faaull},
      {"poles", 0x07af4560faeacb3aull},          {"seams", 0xf50575e603800d79ull},
      {"window-borders", 0xdf0557c033df0e88ull}, {"tiny-cap", 0xa93a09cc4f5cc425ull},
      {"near-unit", 0x2204cdd5d8007676ull},      {"great-circle", 0xf108927260ac35c5ull},
      {"invalid", 0xaf847bf0e7c75815ull},
  };
  std::vector<Case> cases = all_cases();
  for (const Case& c : cases) {
    const uint64_t h = fnv1a(c.gen(1));
    bool found = false;
    for (const auto& w : want)
      if (w.first == c.name) {
        found = true;
        EXPECT_EQ(h, w.second) << c.name << " output changed (seed 1)";
      }
    if (!found) {
      ADD_FAILURE() << "no golden hash for " << c.name << ": 0x" << std::hex << h;
    }
  }
}

TEST(DatagenContract, FilesHoldExactlyTheFloats) {
  const std::vector<float> v = adversarial(Adversarial::invalid, 9, 333);  // NaN and -0 included
  const std::string dir = ::testing::TempDir();
  for (const std::string name : {"datagen_rt.f32", "datagen_rt.npy"}) {
    const std::string path = dir + "/" + name;
    uvc::io::write_vectors(path, v.data(), v.size() / 3);
    const uvc::io::Vectors back = uvc::io::read_vectors(path);
    EXPECT_TRUE(same_bytes(back.xyz, v)) << name;
    std::remove(path.c_str());
  }
}

TEST(DatagenContract, RejectsBadParameters) {
  EXPECT_THROW(uniform(1, kMaxCount + 1), std::invalid_argument);
  EXPECT_TRUE(uniform(1, 0).empty());
  EXPECT_THROW(camera_rays(1, Camera{0, 10, 60.0, false}), std::invalid_argument);
  EXPECT_THROW(camera_rays(1, Camera{10, 10, 0.0, false}), std::invalid_argument);
  EXPECT_THROW(camera_rays(1, Camera{10, 10, 180.0, false}), std::invalid_argument);
  EXPECT_THROW(camera_rays(1, Camera{10, 10, std::nan(""), false}), std::invalid_argument);
  EXPECT_THROW(camera_rays(1, Camera{100000, 100000, 60.0, false}), std::invalid_argument);
  EXPECT_THROW(parse_adversarial("nope"), std::invalid_argument);
  for (const std::string& n : adversarial_names()) EXPECT_EQ(adversarial_name(parse_adversarial(n)), n);
}

// ----- uniform: unit and statistically uniform -----

// Why a set fails the uniformity checks, or "" when it passes. Thresholds are 5 sigma for n
// vectors (a correct generator fails one with probability about 1e-5 over all checks), far
// inside what hemisphere-only, half-azimuth or uniform-in-theta generators produce.
std::string uniformity_failure(const std::vector<float>& xyz) {
  const size_t n = xyz.size() / 3;
  const double dn = double(n);
  double mean[3] = {0, 0, 0};
  size_t octant[8] = {0};
  const int kZBins = 20, kPhiBins = 16;
  std::vector<size_t> zbin(kZBins), phibin(kPhiBins);
  for (size_t i = 0; i < n; ++i) {
    const dvec3 v = at(xyz, i);
    mean[0] += v.x, mean[1] += v.y, mean[2] += v.z;
    ++octant[(v.x < 0) | (v.y < 0) << 1 | (v.z < 0) << 2];
    ++zbin[std::min(kZBins - 1, int((v.z + 1.0) * 0.5 * kZBins))];
    ++phibin[std::min(kPhiBins - 1, int((std::atan2(v.y, v.x) + kPi) / (2 * kPi) * kPhiBins))];
  }
  const double mean_tol = 5.0 * std::sqrt(1.0 / 3.0 / dn);  // each component has variance 1/3
  for (int k = 0; k < 3; ++k)
    if (std::fabs(mean[k] / dn) > mean_tol) return "mean component " + std::to_string(k) + " = " + std::to_string(mean[k] / dn);
  auto bins_ok = [&](const size_t* c, int m, const char* what) -> std::string {
    const double p = 1.0 / m, e = dn * p, tol = 5.0 * std::sqrt(dn * p * (1 - p));
    for (int b = 0; b < m; ++b)
      if (std::fabs(double(c[b]) - e) > tol)
        return std::string(what) + " bin " + std::to_string(b) + " holds " + std::to_string(c[b]) + ", expected " + std::to_string(e);
    return "";
  };
  std::string why = bins_ok(octant, 8, "octant");
  if (why.empty()) why = bins_ok(zbin.data(), kZBins, "z");
  if (why.empty()) why = bins_ok(phibin.data(), kPhiBins, "phi");
  return why;
}

TEST(DatagenUniform, UnitLengthToFloatPrecision) {
  const std::vector<float> v = uniform(2, 1000000);
  double worst = 0.0;
  for (size_t i = 0; i < v.size() / 3; ++i) worst = std::max(worst, std::fabs(len(at(v, i)) - 1.0));
  EXPECT_LT(worst, 1.5e-7);  // about 2.5 float ulps of 1
  EXPECT_GT(worst, 0.0);     // sanity: the test sees float rounding
}

TEST(DatagenUniform, StatisticallyUniform) {
  for (uint64_t seed : {1ull, 2ull, 0xdeadbeefull}) {
    const std::vector<float> v = uniform(seed, 1000000);
    EXPECT_EQ(uniformity_failure(v), "") << "seed " << seed;
  }
}

TEST(DatagenUniform, BrokenGeneratorsFailTheSameChecks) {
  const std::vector<float> good = uniform(1, 1000000);
  std::vector<float> upper = good, half_phi = good, theta_uniform;
  for (size_t i = 0; i < good.size(); i += 3) {
    upper[i + 2] = std::fabs(upper[i + 2]);        // only the upper hemisphere
    half_phi[i + 1] = std::fabs(half_phi[i + 1]);  // phi only in [0, pi]
  }
  Rng rng(1);
  for (int i = 0; i < 1000000; ++i) {  // the classic mistake: theta uniform instead of cos(theta)
    const double th = kPi * rng.uniform(), ph = 2 * kPi * rng.uniform();
    theta_uniform.insert(theta_uniform.end(), {float(std::sin(th) * std::cos(ph)), float(std::sin(th) * std::sin(ph)), float(std::cos(th))});
  }
  EXPECT_NE(uniformity_failure(upper), "");
  EXPECT_NE(uniformity_failure(half_phi), "");
  EXPECT_NE(uniformity_failure(theta_uniform), "");
}

// ----- rays -----

void expect_camera(const Camera& cam) {
  const std::vector<float> v = camera_rays(11, cam);
  ASSERT_EQ(v.size(), size_t(cam.width) * cam.height * 3);
  const double t = std::tan(cam.fov_deg * kPi / 360.0), aspect = double(cam.width) / cam.height;
  double max_x = 0, max_y = 0;
  for (size_t i = 0; i < v.size() / 3; ++i) {
    const dvec3 d = at(v, i);
    ASSERT_LT(d.z, 0.0) << i;
    ASSERT_NEAR(len(d), 1.0, 1.5e-7) << i;
    max_x = std::max(max_x, std::fabs(d.x / -d.z));
    max_y = std::max(max_y, std::fabs(d.y / -d.z));
    // Row-major from the top-left: x grows along a row, y falls down the columns.
    const size_t col = i % cam.width, row = i / cam.width;
    if (!cam.jitter && col > 0) {
      ASSERT_GT(d.x / -d.z, at(v, i - 1).x / -at(v, i - 1).z) << i;
    }
    if (!cam.jitter && row > 0) {
      ASSERT_LT(d.y / -d.z, at(v, i - cam.width).y / -at(v, i - cam.width).z) << i;
    }
  }
  // The rays span the field of view: pixel centres reach (1 - 1/size) of the half extent;
  // jittered samples stay inside it and come close to it.
  if (cam.jitter) {
    EXPECT_LE(max_y, t * (1 + 1e-6));
    EXPECT_GE(max_y, t * (1 - 2.0 / cam.height));
    EXPECT_LE(max_x, t * aspect * (1 + 1e-6));
    EXPECT_GE(max_x, t * aspect * (1 - 2.0 / cam.width));
  } else {
    EXPECT_NEAR(max_y, t * (1 - 1.0 / cam.height), 1e-6 * t);
    EXPECT_NEAR(max_x, t * aspect * (1 - 1.0 / cam.width), 1e-6 * t * aspect);
    if (cam.width > 1) {
      EXPECT_LT(at(v, 0).x, 0.0);  // top-left first
    }
    if (cam.height > 1) {
      EXPECT_GT(at(v, 0).y, 0.0);
    }
  }
}

TEST(DatagenRays, CameraLooksDownMinusZAndCoversTheFov) {
  expect_camera(Camera{64, 48, 60.0, false});
  expect_camera(Camera{64, 48, 60.0, true});
  expect_camera(Camera{31, 77, 120.0, false});
  expect_camera(Camera{200, 100, 150.0, true});
  expect_camera(Camera{1, 1, 10.0, false});
  const std::vector<float> centre = camera_rays(1, Camera{3, 3, 90.0, false});
  EXPECT_EQ(at(centre, 4), dvec3(0.0, 0.0, -1.0));  // the middle pixel looks straight ahead
}

TEST(DatagenRays, BounceRaysAreUnitCosineWeightedAndClustered) {
  const size_t n = 200000;
  std::vector<float> normals;
  const std::vector<float> v = bounce_rays(4, n, &normals);
  ASSERT_EQ(v.size(), n * 3);
  ASSERT_EQ(normals.size(), n * 3);
  double sum_cos = 0, sum_cos2 = 0, mean[3] = {0, 0, 0};
  std::set<std::vector<float>> plane_normals;
  size_t curved = 0;
  for (size_t i = 0; i < n; ++i) {
    const dvec3 d = at(v, i), nn = at(normals, i);
    ASSERT_NEAR(len(d), 1.0, 1.5e-7) << i;
    ASSERT_NEAR(len(nn), 1.0, 1.5e-7) << i;
    const double c = d.x * nn.x + d.y * nn.y + d.z * nn.z;
    ASSERT_GE(c, -1e-6) << "ray " << i << " leaves below its surface";
    sum_cos += c, sum_cos2 += c * c;
    mean[0] += d.x, mean[1] += d.y, mean[2] += d.z;
    const int zeros = (nn.x == 0) + (nn.y == 0) + (nn.z == 0);
    if (zeros == 2) plane_normals.insert({float(nn.x), float(nn.y), float(nn.z)});
    else ++curved;
  }
  // Cosine-weighted: E[cos] = 2/3 and E[cos^2] = 1/2 (uniform on the hemisphere: 1/2 and 1/3).
  EXPECT_NEAR(sum_cos / n, 2.0 / 3.0, 5e-3);
  EXPECT_NEAR(sum_cos2 / n, 0.5, 5e-3);
  // The scene's floor, back wall and both side walls are hit, and the spheres.
  EXPECT_EQ(plane_normals.size(), 4u);
  EXPECT_GT(curved, n / 50);
  // Strongly non-uniform: a uniform set's mean is within ~0.005 of 0.
  const double m = std::sqrt(mean[0] * mean[0] + mean[1] * mean[1] + mean[2] * mean[2]) / n;
  EXPECT_GT(m, 0.2);
  EXPECT_NE(uniformity_failure(v), "");
}

// ----- adversarial kinds: each has the property it claims -----

TEST(DatagenAdversarial, IdenticalIsOneVector) {
  const std::vector<float> v = adversarial(Adversarial::identical, 3, 1000);
  for (size_t i = 1; i < 1000; ++i) ASSERT_EQ(std::memcmp(&v[0], &v[3 * i], 12), 0) << i;
  EXPECT_NEAR(len(at(v, 0)), 1.0, 1.5e-7);
  EXPECT_TRUE(same_bytes(std::vector<float>(v.begin(), v.begin() + 3), uniform(3, 1)));
}

TEST(DatagenAdversarial, AntipodalIsTwoTightOppositeClusters) {
  const size_t n = 10000;
  const std::vector<float> v = adversarial(Adversarial::antipodal, 3, n);
  const dvec3 c = at(uniform(3, 1), 0);
  const double r = antipodal_radius();
  EXPECT_NEAR(r, 0.01 * kPi / 180.0, 1e-15);
  double widest = 0;
  for (size_t i = 0; i < n; ++i) {
    const double a = angle(at(v, i), i % 2 ? -c : c);
    ASSERT_LE(a, r + 2e-7) << i;
    widest = std::max(widest, a);
    ASSERT_NEAR(len(at(v, i)), 1.0, 1.5e-7);
  }
  EXPECT_GT(widest, 0.9 * r);  // the clusters fill their caps rather than collapsing
}

TEST(DatagenAdversarial, PolesAreExactOrWithin1e7Rad) {
  const size_t n = 10000;
  const std::vector<float> v = adversarial(Adversarial::poles, 5, n);
  const float exact[8][3] = {{0.f, 0.f, 1.f}, {0.f, -0.f, 1.f}, {-0.f, 0.f, 1.f}, {-0.f, -0.f, 1.f},
                             {0.f, 0.f, -1.f}, {0.f, -0.f, -1.f}, {-0.f, 0.f, -1.f}, {-0.f, -0.f, -1.f}};
  for (int i = 0; i < 8; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(bits(v[size_t(3 * i + k)]), bits(exact[i][k])) << i;
  size_t below_1e30 = 0, north = 0;
  for (size_t i = 8; i < n; ++i) {
    const dvec3 d = at(v, i);
    ASSERT_EQ(std::fabs(d.z), 1.0) << i;  // cos of <= 1e-7 rad rounds to 1 in float
    const double off = std::atan2(std::hypot(d.x, d.y), std::fabs(d.z));
    ASSERT_GT(off, 0.0) << i;
    ASSERT_LE(off, kPoleOffset * (1 + 1e-6)) << i;
    below_1e30 += off < 1e-30;
    north += d.z > 0;
  }
  EXPECT_GT(below_1e30, n / 20);  // the log-spread half reaches far below 1e-7
  EXPECT_EQ(north, (n - 8) / 2);
}

TEST(DatagenAdversarial, SeamsLieOnTheOctahedralFolds) {
  const size_t n = 6 + 8 * 300;
  const std::vector<float> v = adversarial(Adversarial::seams, 6, n);
  const float vertices[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(v[size_t(3 * i + k)], vertices[i][k]);
  const float zeros[8] = {0.0f, -0.0f, kDenormMin, -kDenormMin, FLT_MIN, -FLT_MIN, 0x1p-24f, -0x1p-24f};
  bool neg_side[3] = {false, false, false}, pos_side[3] = {false, false, false};
  for (size_t i = 6; i < n; ++i) {
    const size_t g = (i - 6) / 8, pos = (i - 6) % 8;
    const int plane = int(g % 3);
    ASSERT_EQ(bits(v[3 * i + size_t(plane)]), bits(zeros[pos])) << i;
    const float a = v[3 * i + size_t((plane + 1) % 3)], b = v[3 * i + size_t((plane + 2) % 3)];
    ASSERT_NEAR(std::sqrt(double(a) * a + double(b) * b), 1.0, 1.5e-7) << i;
    // Within a group only the seam coordinate changes.
    const size_t first = 6 + g * 8;
    ASSERT_EQ(a, v[3 * first + size_t((plane + 1) % 3)]);
    ASSERT_EQ(b, v[3 * first + size_t((plane + 2) % 3)]);
    // The far side of each fold is reached too (for z = 0, |x| + |y| = 1 is the fold itself).
    (b < 0 ? neg_side : pos_side)[plane] = true;
  }
  for (int p = 0; p < 3; ++p) EXPECT_TRUE(neg_side[p] && pos_side[p]) << p;
}

TEST(DatagenAdversarial, WindowBordersStraddleEvery13BitWindowBoundary) {
  std::vector<BorderGroup> groups;
  const size_t n = 10000;
  const std::vector<float> v = window_borders(8, n, &groups);
  EXPECT_TRUE(same_bytes(v, adversarial(Adversarial::window_borders, 8, n)));
  const uvc::detail::WindowKeyer fast(13);
  std::set<int> theta_seen, phi_seen;
  size_t total = 0, key_checks = 0;
  for (const BorderGroup& g : groups) {
    ASSERT_EQ(g.first, total);
    total += g.size;
    if (g.size < 3) continue;  // cut short by count
    const dvec3 below = at(v, g.first), on = at(v, g.first + 1), above = at(v, g.first + 2);
    const float on_f = v[3 * (g.first + 1) + size_t(g.axis)];
    // Only component `axis` differs, by one float step each way.
    for (size_t k = 0; k < g.size; ++k)
      for (int c = 0; c < 3; ++c)
        if (c != g.axis) {
          ASSERT_EQ(v[3 * (g.first + k) + size_t(c)], v[3 * g.first + size_t(c)]);
        }
    ASSERT_EQ(v[3 * g.first + size_t(g.axis)], std::nextafter(on_f, -INFINITY));
    ASSERT_EQ(v[3 * (g.first + 2) + size_t(g.axis)], std::nextafter(on_f, INFINITY));
    ASSERT_EQ(g.size, on_f == 0.0f ? 4u : 3u);
    if (g.size == 4) {
      ASSERT_EQ(bits(v[3 * (g.first + 3) + size_t(g.axis)]), bits(-0.0f));
    }
    ASSERT_NEAR(len(on), 1.0, 1.5e-7);
    double off_below, off_on, off_above;
    if (g.is_theta) {
      ASSERT_TRUE(g.index >= 1 && g.index <= 63);
      ASSERT_EQ(g.axis, 2);
      theta_seen.insert(g.index);
      const double tb = g.index * kPi / 64;
      auto theta = [](const dvec3& d) { return std::atan2(std::hypot(d.x, d.y), d.z); };
      off_below = theta(below) - tb, off_on = theta(on) - tb, off_above = theta(above) - tb;
    } else {
      ASSERT_TRUE(g.index >= 0 && g.index <= 127);
      phi_seen.insert(g.index);
      const double pb = -kPi + g.index * 2 * kPi / 128;
      auto off = [pb](const dvec3& d) { return std::remainder(std::atan2(d.y, d.x) - pb, 2 * kPi); };
      off_below = off(below), off_on = off(on), off_above = off(above);
    }
    ASSERT_LE(std::fabs(off_on), 1e-6) << (g.is_theta ? "theta " : "phi ") << g.index;
    ASSERT_LE(off_below * off_above, 0.0) << (g.is_theta ? "theta " : "phi ") << g.index << " not straddled";
    // Where the step is visible in double (not a +-denormal around 0), the neighbours fall in
    // different 13-bit windows, with the reference key and with the fast one.
    if (on_f != 0.0f) {
      ++key_checks;
      EXPECT_NE(uvc::detail::window_key(below, 13), uvc::detail::window_key(above, 13)) << g.is_theta << " " << g.index;
      EXPECT_NE(fast(below), fast(above)) << g.is_theta << " " << g.index;
    }
  }
  EXPECT_EQ(total, n);
  EXPECT_EQ(theta_seen.size(), 63u);
  EXPECT_EQ(phi_seen.size(), 128u);
  EXPECT_GT(key_checks, groups.size() * 9 / 10);
}

TEST(DatagenAdversarial, TinyCapIsWithinAThousandthOfADegree) {
  const size_t n = 10000;
  const std::vector<float> v = adversarial(Adversarial::tiny_cap, 9, n);
  const dvec3 c = at(uniform(9, 1), 0);
  const double r = tiny_cap_radius();
  EXPECT_NEAR(r, 0.001 * kPi / 180.0, 1e-15);
  double widest = 0;
  std::set<std::vector<float>> distinct;
  for (size_t i = 0; i < n; ++i) {
    const double a = angle(at(v, i), c);
    ASSERT_LE(a, r + 2e-7) << i;
    widest = std::max(widest, a);
    distinct.insert({v[3 * i], v[3 * i + 1], v[3 * i + 2]});
  }
  EXPECT_GT(widest, 0.9 * r);
  EXPECT_GT(distinct.size(), n / 2);  // not collapsed to a few floats
}

TEST(DatagenAdversarial, NearUnitAreOffByAnUlpOrScaled) {
  const size_t n = 7 * 500;
  const std::vector<float> v = adversarial(Adversarial::near_unit, 10, n);
  for (size_t g = 0; g < n / 7; ++g) {
    const size_t b = 7 * g;
    const dvec3 u = at(v, b);
    ASSERT_NEAR(len(u), 1.0, 1.5e-7);
    for (int k = 0; k < 3; ++k) {
      const float f = v[3 * b + size_t(k)];
      ASSERT_EQ(v[3 * (b + 1) + size_t(k)], std::nextafter(f, std::copysign(INFINITY, f)));
      ASSERT_EQ(v[3 * (b + 2) + size_t(k)], std::nextafter(f, 0.0f));
    }
    ASSERT_GT(len(at(v, b + 1)), len(u));
    ASSERT_LT(len(at(v, b + 2)), len(u));
    const double scales[4] = {1e-30, 1e30, 1e-40, 3e38};
    for (int s = 0; s < 4; ++s) {
      const dvec3 w = at(v, b + 3 + size_t(s));
      const double tol = s == 2 ? 1e-3 : 1e-6;  // 1e-40 is subnormal: about 13 bits left
      ASSERT_TRUE(std::isfinite(w.x) && std::isfinite(w.y) && std::isfinite(w.z));
      ASSERT_NEAR(len(w) / scales[s], 1.0, tol) << g << " " << s;
      ASSERT_LE(angle(w, u), tol) << g << " " << s;
    }
    // What makes them adversarial: the length squared in float underflows or overflows.
    const float* tiny = &v[3 * (b + 3)];
    const float* huge = &v[3 * (b + 4)];
    ASSERT_EQ(tiny[0] * tiny[0] + tiny[1] * tiny[1] + tiny[2] * tiny[2], 0.0f);
    ASSERT_TRUE(std::isinf(huge[0] * huge[0] + huge[1] * huge[1] + huge[2] * huge[2]));
  }
}

TEST(DatagenAdversarial, GreatCircleIsOnePlane) {
  const size_t n = 5000;
  const std::vector<float> v = adversarial(Adversarial::great_circle, 12, n);
  const dvec3 a = at(v, 0), b = at(v, 1);
  dvec3 nn(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
  nn /= len(nn);
  double spread = 0;
  for (size_t i = 0; i < n; ++i) {
    const dvec3 d = at(v, i);
    ASSERT_NEAR(len(d), 1.0, 1.5e-7);
    ASSERT_LT(std::fabs(d.x * nn.x + d.y * nn.y + d.z * nn.z), 1e-5) << i;  // the normal is estimated from floats
    spread = std::max(spread, angle(d, a));
  }
  EXPECT_GT(spread, 3.1);  // all the way round
}

TEST(DatagenAdversarial, InvalidHasTheBadVectorsAtKnownPlaces) {
  const size_t n = 4 * 8 * 3;
  const std::vector<float> v = adversarial(Adversarial::invalid, 13, n);
  std::set<int> kinds;
  for (size_t i = 0; i < n; ++i) {
    const dvec3 d = at(v, i);
    const bool finite = std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z);
    if (i % 4 != 3) {
      ASSERT_TRUE(finite) << i;
      ASSERT_NEAR(len(d), 1.0, 1.5e-7) << i;
    } else {
      ASSERT_TRUE(!finite || (d.x == 0 && d.y == 0 && d.z == 0)) << i;
      kinds.insert(int((i / 4) % 8));
    }
  }
  EXPECT_EQ(kinds.size(), 8u);
  EXPECT_EQ(bits(v[3 * 11]), 0x7fc00000u);  // the third bad vector: quiet NaN with this exact pattern
  EXPECT_EQ(bits(v[3 * 19]), 0xffc00000u);  // the fifth: negative quiet NaN
}

}  // namespace

#endif  // UVC_HAVE_DATAGEN
