// The cloud codec (libuvc/src/cloud): round trips in both orders with the bound checked at every
// point, positions bit for bit or within position_error, invalid normals and NaN points kept bit
// for bit, 0 / 1 / 2 points and duplicates, the same bytes for 1, 2 and 7 threads, and decoders
// that fail cleanly (or decode safely) on every prefix and many bit flips of their payloads; the
// octree of reordered grids (its stored order, escapes, duplicates, hostile header fields).
#include "cloud/cloud_codec.hpp"
#include "uvc/uvc.h"
#include "splitmix.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

using namespace uvc::detail;
using namespace uvc::detail::cloud;

namespace {

using uvc_test::Rand;

// Points on a sphere of radius 0.5 and a wavy plane below it, with their exact normals, a little
// position noise, in scan-like order (sorted by one coordinate); some normals flipped outward-in.
struct Cloud {
  std::vector<float> p, n;
  size_t count() const { return p.size() / 3; }
};
Cloud make_cloud(size_t count, uint64_t seed, double noise = 1e-4) {
  Rand r{seed};
  Cloud c;
  for (size_t i = 0; i < count; ++i) {
    double q[3], m[3];
    if (i % 2) {
      double l = 0;
      for (double& v : m) v = r.normal(), l += v * v;
      l = std::sqrt(l);
      for (int k = 0; k < 3; ++k) m[k] /= l, q[k] = 0.5 * m[k];
      q[2] += 0.7;
    } else {
      q[0] = 2 * r.uniform() - 1, q[1] = 2 * r.uniform() - 1, q[2] = 0.05 * std::sin(3 * q[0]);
      m[0] = -0.15 * std::cos(3 * q[0]), m[1] = 0, m[2] = 1;
      const double l = std::sqrt(m[0] * m[0] + 1);
      m[0] /= l, m[2] /= l;
    }
    for (int k = 0; k < 3; ++k) {
      c.p.push_back(float(q[k] + noise * r.normal()));
      c.n.push_back(float(m[k]));
    }
  }
  return c;
}

double angle_deg(const float* a, const float* b) {
  double u[3], v[3], lu = 0, lv = 0;
  for (int c = 0; c < 3; ++c) u[c] = a[c], v[c] = b[c], lu += u[c] * u[c], lv += v[c] * v[c];
  for (int c = 0; c < 3; ++c) u[c] /= std::sqrt(lu), v[c] /= std::sqrt(lv);
  const double x[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  return std::atan2(std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]), u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) *
         (180 / 3.14159265358979323846);
}
bool valid_normal(const float* v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]) &&
         double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2] > 0;
}

Source source_of(const Cloud& c) {
  Source s;
  s.count = c.count();
  s.positions = c.p.data();
  s.normals = c.n.data();
  return s;
}

Decoded decode_ok(const Encoded& e, size_t count, int threads = 1) {
  Decoded d;
  const Status st = decode(e.positions.data(), e.positions.size(), e.normals.data(), e.normals.size(), count, threads, d);
  EXPECT_TRUE(st.ok()) << st.message;
  return d;
}

// Every point back: the order a permutation (identity with keep_order), positions bit for bit
// (or within position_error), valid normals within the bound and the declared max, invalid
// normals bit for bit; returns the max error measured here.
double check_round_trip(const Cloud& c, const Params& p, const Encoded& e, const Decoded& d) {
  const size_t n = c.count();
  EXPECT_EQ(d.count, n);
  EXPECT_EQ(e.order.size(), n);
  EXPECT_EQ(d.normals.size(), 3 * n);
  EXPECT_EQ(d.positions.size(), 3 * n * 4);
  if (d.count != n || e.order.size() != n || d.normals.size() != 3 * n || d.positions.size() != 12 * n) return 1e9;
  std::vector<uint8_t> seen(n, 0);
  double max_err = 0, max_pos = 0;
  for (size_t s = 0; s < n; ++s) {
    const size_t i = e.order[s];
    EXPECT_LT(i, n);
    if (i >= n) return 1e9;
    EXPECT_FALSE(seen[i]) << "point " << i << " stored twice";
    seen[i] = 1;
    if (p.keep_order) {
      EXPECT_EQ(i, s);
    }
    for (int k = 0; k < 3; ++k) {
      float f;
      std::memcpy(&f, d.positions.data() + 4 * (3 * s + size_t(k)), 4);
      const float src = c.p[3 * i + size_t(k)];
      if (p.position_error == 0 || !std::isfinite(src)) {
        EXPECT_EQ(std::memcmp(&f, &src, 4), 0) << "position " << i << "." << k;
      } else {
        max_pos = std::max(max_pos, std::fabs(double(f) - double(src)));
      }
    }
    const float* a = &c.n[3 * i];
    const float* b = &d.normals[3 * s];
    if (!valid_normal(a)) {
      EXPECT_EQ(std::memcmp(a, b, 12), 0) << "invalid normal " << i << " not kept bit for bit";
      continue;
    }
    const double err = angle_deg(a, b);
    EXPECT_LE(err, p.max_error_deg) << "normal " << i;
    max_err = std::max(max_err, err);
  }
  EXPECT_LE(max_pos, p.position_error);
  EXPECT_LE(max_pos, e.max_position_error + 1e-12);
  EXPECT_LE(max_err, e.max_error_deg * (1 + 1e-9) + 1e-12);
  EXPECT_EQ(d.max_error_deg, e.max_error_deg);
  // The declared maximum is uvc_angular_errors' figure, bit for bit: the codec measures with it.
  std::vector<uint64_t> perm(e.order.begin(), e.order.end());
  uvc_error_stats es{};
  es.struct_size = sizeof es;
  uvc_status st;
  EXPECT_EQ(uvc_angular_errors(d.normals.data(), 12, c.n.data(), 12, n, perm.data(), 1, nullptr, &es, &st), UVC_OK);
  EXPECT_EQ(es.count ? es.max_deg : 0.0, e.max_error_deg);
  return max_err;
}

TEST(CloudCodec, BoundAtEveryPointBothOrders) {
  const Cloud c = make_cloud(5000, 1);
  for (double bound : {1e-5, 0.05, 0.25, 1.0, 5.0, 90.0, 180.0}) {
    for (bool keep : {false, true}) {
      Params p;
      p.max_error_deg = bound;
      p.keep_order = keep;
      Encoded e;
      ASSERT_TRUE(encode(source_of(c), p, e).ok());
      EXPECT_LE(e.max_error_deg, bound);
      EXPECT_GT(e.max_error_deg, 0);
      check_round_trip(c, p, e, decode_ok(e, c.count()));
    }
  }
}

TEST(CloudCodec, EveryPredictorRoundTrips) {
  // the decoder takes the per-point predictors (plane, quadric of the k nearest) too
  const Cloud c = make_cloud(2000, 15);
  for (int pr : {0, 1, 2}) {
    for (int k : {3, 16, 64}) {
      for (bool keep : {false, true}) {
        Params p;
        p.predictor = pr;
        p.neighbours = k;
        p.keep_order = keep;
        p.max_error_deg = 0.1;
        Encoded e;
        ASSERT_TRUE(encode(source_of(c), p, e).ok());
        EXPECT_EQ(e.normals[1], pr);
        EXPECT_EQ(e.normals[2], k);
        check_round_trip(c, p, e, decode_ok(e, c.count()));
      }
    }
  }
}

TEST(CloudCodec, DefaultNeighbourhoodIsTheSmallerOfBothEncodes) {
  // With no k asked for, the encoder codes the normals with k 48 and k 16 and keeps the smaller
  // stream: a noisy cloud (large patches average the noise) and a clean one (small patches follow
  // the curvature) each get theirs, and the stream says which.
  // Above 2^15 points the encoder decides on runs of the cloud, then codes it once: on these
  // clouds, whose margins are wide, the same choice.
  int small_won = 0, large_won = 0;
  for (size_t count : {6000, 70000})
  for (double noise : {3e-3, 0.0}) {
    const Cloud c = make_cloud(count, 21, noise);
    for (double bound : count > 10000 ? std::vector<double>{0.5} : std::vector<double>{0.06, 0.5}) {
      Params p;
      p.max_error_deg = bound;
      Encoded chosen, k48, k16;
      ASSERT_TRUE(encode(source_of(c), p, chosen).ok());
      p.neighbours = 48;
      ASSERT_TRUE(encode(source_of(c), p, k48).ok());
      p.neighbours = 16;
      ASSERT_TRUE(encode(source_of(c), p, k16).ok());
      const bool small = k16.normals.size() < k48.normals.size();
      (small ? small_won : large_won)++;
      const Encoded& smaller = small ? k16 : k48;
      EXPECT_EQ(chosen.normals, smaller.normals) << count << " points, noise " << noise << ", bound " << bound;
      EXPECT_EQ(chosen.max_error_deg, smaller.max_error_deg);
      p.neighbours = 0;
      check_round_trip(c, p, chosen, decode_ok(chosen, c.count()));
    }
  }
  EXPECT_GT(small_won, 0);  // both choices occur on these clouds
  EXPECT_GT(large_won, 0);
}

TEST(CloudCodec, PredictionMakesNormalsCheap) {
  // the normals of a smooth surface cost far less than a fixed-rate code of the same bound
  // (about 2 log2(90 / bound) bits: 13.3 at 0.5 degrees)
  const Cloud c = make_cloud(20000, 2, 2e-5);
  Params p;
  p.max_error_deg = 0.5;
  Encoded e;
  ASSERT_TRUE(encode(source_of(c), p, e).ok());
  EXPECT_LT(8.0 * double(e.normals.size()) / double(c.count()), 4.0);
  // lossless positions: below the 96 raw bits
  EXPECT_LT(8.0 * double(e.positions.size()) / double(c.count()), 96.0);
}

TEST(CloudCodec, ReorderedIsAPermutationAndKeepOrderIsIdentity) {
  const Cloud c = make_cloud(3000, 3);
  Params p;
  Encoded e;
  ASSERT_TRUE(encode(source_of(c), p, e).ok());
  bool identity = true;
  for (size_t s = 0; s < e.order.size(); ++s) identity = identity && e.order[s] == s;
  EXPECT_FALSE(identity);  // the scan order is not the Morton order
  check_round_trip(c, p, e, decode_ok(e, c.count()));
}

TEST(CloudCodec, ZeroOneTwoPoints) {
  for (size_t n : {0, 1, 2}) {
    for (bool keep : {false, true}) {
      const Cloud c = make_cloud(n, 4);
      Params p;
      p.keep_order = keep;
      Encoded e;
      ASSERT_TRUE(encode(source_of(c), p, e).ok()) << n;
      check_round_trip(c, p, e, decode_ok(e, n));
    }
  }
  Source empty;  // no arrays at all
  Encoded e;
  EXPECT_TRUE(encode(empty, Params(), e).ok());
}

TEST(CloudCodec, DuplicatePoints) {
  Cloud c = make_cloud(3000, 5);
  for (size_t i = 0; i < 2000; ++i)  // 2000 points at one place, normals all over
    for (int k = 0; k < 3; ++k) c.p[3 * i + size_t(k)] = 0.25f;
  for (bool keep : {false, true}) {
    Params p;
    p.keep_order = keep;
    p.max_error_deg = 0.2;
    Encoded e;
    ASSERT_TRUE(encode(source_of(c), p, e).ok());
    check_round_trip(c, p, e, decode_ok(e, c.count()));
  }
}

TEST(CloudCodec, InvalidNormalsAndNaNPointsKeptBitForBit) {
  Cloud c = make_cloud(3000, 6);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  uint32_t payload_nan = 0x7FC12345u;
  float odd_nan;
  std::memcpy(&odd_nan, &payload_nan, 4);
  for (size_t i = 0; i < c.count(); i += 97) {
    c.n[3 * i] = nan;
    c.n[3 * i + 1 + (i % 2)] = -0.0f;
  }
  for (size_t i = 5; i < c.count(); i += 131) c.n[3 * i] = c.n[3 * i + 1] = c.n[3 * i + 2] = 0.0f;
  for (size_t i = 7; i < c.count(); i += 151) c.n[3 * i + 2] = -inf;
  for (size_t i = 11; i < c.count(); i += 101) c.p[3 * i + (i % 3)] = odd_nan;  // NaN points
  c.p[3 * 13] = inf;
  c.n[3 * 17 + 1] = odd_nan;
  for (bool keep : {false, true}) {
    for (double perr : {0.0, 1e-3}) {
      Params p;
      p.keep_order = keep;
      p.position_error = perr;
      Encoded e;
      ASSERT_TRUE(encode(source_of(c), p, e).ok());
      check_round_trip(c, p, e, decode_ok(e, c.count()));
    }
  }
}

TEST(CloudCodec, PositionErrorBound) {
  const Cloud c = make_cloud(4000, 7);
  for (double perr : {1e-5, 5e-4, 0.01, 0.3}) {
    for (bool keep : {false, true}) {
      Params p;
      p.keep_order = keep;
      p.position_error = perr;
      Encoded e;
      ASSERT_TRUE(encode(source_of(c), p, e).ok());
      EXPECT_LE(e.max_position_error, perr);
      EXPECT_GT(e.max_position_error, 0);
      const Decoded d = decode_ok(e, c.count());
      EXPECT_EQ(d.max_position_error, e.max_position_error);
      check_round_trip(c, p, e, d);
    }
  }
  // coarser grids cost fewer bits
  Params fine, coarse;
  fine.position_error = 1e-5;
  coarse.position_error = 1e-3;
  Encoded ef, ec;
  ASSERT_TRUE(encode(source_of(c), fine, ef).ok());
  ASSERT_TRUE(encode(source_of(c), coarse, ec).ok());
  EXPECT_LT(ec.positions.size(), ef.positions.size());
}

TEST(CloudCodec, PositionErrorBelowTheFloatSpacingStaysLossless) {
  Cloud c = make_cloud(500, 8);
  for (float& v : c.p) v += 1000.0f;  // float32 spacing 6.1e-5 here
  Params p;
  p.position_error = 1e-6;
  Encoded e;
  ASSERT_TRUE(encode(source_of(c), p, e).ok());
  EXPECT_EQ(e.max_position_error, 0);
  p.position_error = 0;  // the round trip is then checked bit for bit
  check_round_trip(c, p, e, decode_ok(e, c.count()));
}

TEST(CloudCodec, DoublePositions) {
  const Cloud c = make_cloud(2000, 9);
  std::vector<double> p64(c.p.size());
  Rand r{10};
  for (size_t i = 0; i < p64.size(); ++i) p64[i] = double(c.p[i]) + 1e-9 * r.normal();
  p64[30] = std::numeric_limits<double>::quiet_NaN();
  for (double perr : {0.0, 1e-4}) {
    Source s = source_of(c);
    s.position_type = PositionType::f64;
    s.positions = p64.data();
    Params p;
    p.position_error = perr;
    Encoded e;
    ASSERT_TRUE(encode(s, p, e).ok());
    const Decoded d = decode_ok(e, c.count());
    ASSERT_EQ(d.position_type, PositionType::f64);
    ASSERT_EQ(d.positions.size(), p64.size() * 8);
    for (size_t st = 0; st < c.count(); ++st)
      for (int k = 0; k < 3; ++k) {
        double v;
        std::memcpy(&v, d.positions.data() + 8 * (3 * st + size_t(k)), 8);
        const double src = p64[3 * size_t(e.order[st]) + size_t(k)];
        if (perr == 0 || !std::isfinite(src)) {
          EXPECT_EQ(std::memcmp(&v, &src, 8), 0);
        } else {
          EXPECT_LE(std::fabs(v - src), perr);
        }
      }
  }
}

TEST(CloudCodec, SameBytesForAnyThreadCount) {
  const Cloud c = make_cloud(9000, 11);  // above the size where predictions run in parallel
  for (bool keep : {false, true}) {
    std::vector<uint8_t> pos1, nrm1;
    std::vector<float> dec1;
    for (int threads : {1, 2, 7}) {
      Params p;
      p.keep_order = keep;
      p.threads = threads;
      p.max_error_deg = 0.1;
      Encoded e;
      ASSERT_TRUE(encode(source_of(c), p, e).ok());
      const Decoded d = decode_ok(e, c.count(), threads);
      if (threads == 1) {
        pos1 = e.positions, nrm1 = e.normals, dec1 = d.normals;
        continue;
      }
      EXPECT_EQ(e.positions, pos1) << threads;
      EXPECT_EQ(e.normals, nrm1) << threads;
      EXPECT_EQ(d.normals, dec1) << threads;
    }
  }
}

TEST(CloudCodec, Arguments) {
  const Cloud c = make_cloud(10, 12);
  Encoded e;
  for (double bound : {0.0, -1.0, 181.0, std::nan("")}) {
    Params p;
    p.max_error_deg = bound;
    EXPECT_EQ(encode(source_of(c), p, e).code, UVC_ERROR_ARGUMENT) << bound;
  }
  for (double perr : {-1.0, std::numeric_limits<double>::infinity(), std::nan("")}) {
    Params p;
    p.position_error = perr;
    EXPECT_EQ(encode(source_of(c), p, e).code, UVC_ERROR_ARGUMENT) << perr;
  }
  Source s = source_of(c);
  s.normals = nullptr;
  EXPECT_EQ(encode(s, Params(), e).code, UVC_ERROR_ARGUMENT);
  s = source_of(c);
  s.positions = nullptr;
  EXPECT_EQ(encode(s, Params(), e).code, UVC_ERROR_ARGUMENT);
  Decoded d;  // a count the streams cannot hold
  ASSERT_TRUE(encode(source_of(c), Params(), e).ok());
  EXPECT_NE(decode(e.positions.data(), e.positions.size(), e.normals.data(), e.normals.size(), size_t(1) << 40, 1, d).code,
            UVC_OK);
}

// Every prefix fails; bit flips fail or decode to something of the right shape (never crash).
void hostile(const std::vector<uint8_t>& pos, const std::vector<uint8_t>& nrm, size_t count) {
  Decoded d;
  for (size_t len = 0; len < pos.size(); ++len)
    EXPECT_FALSE(decode(pos.data(), len, nrm.data(), nrm.size(), count, 1, d).ok()) << "positions prefix " << len;
  for (size_t len = 0; len < nrm.size(); ++len)
    EXPECT_FALSE(decode(pos.data(), pos.size(), nrm.data(), len, count, 1, d).ok()) << "normals prefix " << len;
  Rand r{99};
  for (int t = 0; t < 300; ++t) {
    std::vector<uint8_t> p = pos, n = nrm;
    std::vector<uint8_t>& v = t % 2 ? n : p;
    const size_t at = size_t(r.next() % v.size());
    v[at] ^= uint8_t(1u << (r.next() % 8));
    const Status st = decode(p.data(), p.size(), n.data(), n.size(), count, 1 + t % 3, d);
    if (st.ok()) {
      EXPECT_EQ(d.normals.size(), 3 * count);
      EXPECT_EQ(d.count, count);
    }
  }
}

TEST(CloudCodec, PrefixesAndBitFlips) {
  for (double perr : {0.0, 1e-3}) {
    const Cloud c = make_cloud(60, 13);
    Params p;
    p.position_error = perr;
    Encoded e;
    ASSERT_TRUE(encode(source_of(c), p, e).ok());
    hostile(e.positions, e.normals, c.count());
  }
}

TEST(CloudCodec, HostileHeaderFieldsDecodeSafely) {
  const Cloud c = make_cloud(400, 14);
  Encoded e;
  ASSERT_TRUE(encode(source_of(c), Params(), e).ok());
  // the normals header's float64 fields (step at 4, declared error at 12, cell size at 20) set to
  // extreme values: refused, or decoded without harm (a huge cell puts every point in one cell)
  for (size_t at : {4, 12, 20})
    for (double v : {0.0, -1.0, 1e-300, 1e300, std::numeric_limits<double>::infinity(), std::nan("")}) {
      std::vector<uint8_t> n = e.normals;
      std::memcpy(n.data() + at, &v, 8);
      Decoded d;
      const Status st = decode(e.positions.data(), e.positions.size(), n.data(), n.size(), c.count(), 1, d);
      if (st.ok()) {
        EXPECT_EQ(d.normals.size(), 3 * c.count());
      }
    }
}

// ---- the octree (positions stream version 2, mode 2) ----

double f64_at(const std::vector<uint8_t>& v, size_t at) {
  double d;
  std::memcpy(&d, v.data() + at, 8);
  return d;
}
uint64_t spread(uint64_t v) {  // every bit to every third
  uint64_t r = 0;
  for (int b = 0; b < 21; ++b) r |= ((v >> b) & 1) << (3 * b);
  return r;
}

TEST(CloudOctree, ReorderedGridsUseItOthersDoNot) {
  const Cloud c = make_cloud(4000, 30);
  Params p;
  p.position_error = 5e-4;
  Encoded oct, diff, keep, lossless;
  ASSERT_TRUE(encode(source_of(c), p, oct).ok());
  EXPECT_EQ(oct.positions[0], 2);  // version 2, mode 2
  EXPECT_EQ(oct.positions[2], 2);
  p.position_coder = 1;
  ASSERT_TRUE(encode(source_of(c), p, diff).ok());
  EXPECT_EQ(diff.positions[0], 1);
  EXPECT_EQ(diff.positions[2], 1);
  p.position_coder = -1;
  p.keep_order = true;  // keep-order keeps the differences
  ASSERT_TRUE(encode(source_of(c), p, keep).ok());
  EXPECT_EQ(keep.positions[0], 1);
  EXPECT_EQ(keep.positions[2], 1);
  p.keep_order = false;
  p.position_error = 0;
  ASSERT_TRUE(encode(source_of(c), p, lossless).ok());
  EXPECT_EQ(lossless.positions[0], 1);
  EXPECT_EQ(lossless.positions[2], 0);
  // the octree codes this surface in fewer bits than the differences do, same grid, same bound
  EXPECT_LT(oct.positions.size(), diff.positions.size());
  EXPECT_EQ(f64_at(oct.positions, 4), f64_at(diff.positions, 4));
  p.position_error = 5e-4;
  check_round_trip(c, p, oct, decode_ok(oct, c.count()));
  p.position_coder = 1;
  check_round_trip(c, p, diff, decode_ok(diff, c.count()));
}

TEST(CloudOctree, StoredOrderIsTheMortonOrderOfTheGridTiesByInputIndex) {
  Cloud c = make_cloud(3000, 31);
  for (size_t i = 0; i < 300; ++i)  // duplicates of other points, and runs of one place
    for (int k = 0; k < 3; ++k) c.p[3 * (i + 1000) + size_t(k)] = c.p[3 * (i % 7) + size_t(k)];
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 40; i < c.count(); i += 211) c.p[3 * i + 1] = nan;  // escaped: last, input order
  Params p;
  p.position_error = 2e-3;
  Encoded e;
  ASSERT_TRUE(encode(source_of(c), p, e).ok());
  ASSERT_EQ(e.positions[2], 2);
  const Decoded d = decode_ok(e, c.count());
  check_round_trip(c, p, e, d);
  const double step = f64_at(e.positions, 4);
  uint64_t prev_key = 0;
  uint32_t prev_index = 0;
  bool escaped = false;
  size_t grid = 0;
  for (size_t s = 0; s < c.count(); ++s) {
    const size_t i = e.order[s];
    bool finite = true;
    for (int k = 0; k < 3; ++k) finite = finite && std::isfinite(c.p[3 * i + size_t(k)]);
    if (!finite) {  // after every grid point
      if (escaped) {
        EXPECT_GT(i, prev_index);
      }
      escaped = true, prev_index = uint32_t(i);
      continue;
    }
    ASSERT_FALSE(escaped) << "a grid point after an escaped one, at " << s;
    uint64_t key = 0;
    for (int k = 0; k < 3; ++k) {
      float f;
      std::memcpy(&f, d.positions.data() + 4 * (3 * s + size_t(k)), 4);
      const double q = std::nearbyint((double(f) - f64_at(e.positions, 12 + 8 * size_t(k))) / step);
      key |= spread(uint64_t(q)) << (2 - k);
    }
    if (grid++) {
      EXPECT_GE(key, prev_key) << s;
      if (key == prev_key) {
        EXPECT_GT(i, prev_index) << s;
      }
    }
    prev_key = key, prev_index = uint32_t(i);
  }
  uint32_t escapes;
  std::memcpy(&escapes, e.positions.data() + 44, 4);
  EXPECT_EQ(size_t(escapes), c.count() - grid);
  EXPECT_GT(escapes, 0u);
}

TEST(CloudOctree, SmallCloudsDuplicatesAndOnePlace) {
  for (size_t n : {0, 1, 2, 3, 9}) {
    const Cloud c = make_cloud(n, 32);
    Params p;
    p.position_error = 1e-3;
    Encoded e;
    ASSERT_TRUE(encode(source_of(c), p, e).ok()) << n;
    EXPECT_EQ(e.positions[2], 2) << n;
    check_round_trip(c, p, e, decode_ok(e, n));
  }
  Cloud same = make_cloud(500, 33);  // every point at one place: a tree of depth 0
  for (size_t i = 0; i < same.count(); ++i)
    for (int k = 0; k < 3; ++k) same.p[3 * i + size_t(k)] = 0.125f * float(k + 1);
  Params p;
  p.position_error = 1e-3;
  Encoded e;
  ASSERT_TRUE(encode(source_of(same), p, e).ok());
  EXPECT_EQ(e.positions[2], 2);
  EXPECT_EQ(e.positions[48], 0);
  check_round_trip(same, p, e, decode_ok(e, same.count()));
  Cloud nan = make_cloud(20, 34);  // every point escaped: no tree
  for (size_t i = 0; i < nan.count(); ++i) nan.p[3 * i] = std::numeric_limits<float>::quiet_NaN();
  ASSERT_TRUE(encode(source_of(nan), p, e).ok());
  EXPECT_EQ(e.positions[2], 2);
  check_round_trip(nan, p, e, decode_ok(e, nan.count()));
}

TEST(CloudOctree, GridsFinerThan21BitsKeepTheDifferences) {
  const Cloud c = make_cloud(2000, 35);  // extent about 2: over 2^21 steps of 8e-7
  std::vector<double> p64(c.p.begin(), c.p.end());
  Source s = source_of(c);
  s.position_type = PositionType::f64;
  s.positions = p64.data();
  for (double perr : {4e-7, 1e-5}) {
    Params p;
    p.position_error = perr;
    Encoded e;
    ASSERT_TRUE(encode(s, p, e).ok());
    EXPECT_EQ(e.positions[2], perr < 1e-6 ? 1 : 2) << perr;
    const Decoded d = decode_ok(e, c.count());
    for (size_t st = 0; st < c.count(); ++st)
      for (int k = 0; k < 3; ++k) {
        double v;
        std::memcpy(&v, d.positions.data() + 8 * (3 * st + size_t(k)), 8);
        EXPECT_LE(std::fabs(v - p64[3 * size_t(e.order[st]) + size_t(k)]), perr);
      }
  }
}

TEST(CloudOctree, SameBytesForAnyThreadCount) {
  const Cloud c = make_cloud(9000, 36);
  std::vector<uint8_t> pos1, nrm1;
  for (int threads : {1, 2, 7}) {
    Params p;
    p.threads = threads;
    p.position_error = 1e-3;
    Encoded e;
    ASSERT_TRUE(encode(source_of(c), p, e).ok());
    ASSERT_EQ(e.positions[2], 2);
    if (threads == 1) {
      pos1 = e.positions, nrm1 = e.normals;
      continue;
    }
    EXPECT_EQ(e.positions, pos1) << threads;
    EXPECT_EQ(e.normals, nrm1) << threads;
  }
}

TEST(CloudOctree, HostileStreamsFailCleanly) {
  Cloud c = make_cloud(80, 37);
  for (int k = 0; k < 3; ++k) c.p[3 * 5 + size_t(k)] = c.p[3 * 6 + size_t(k)];  // a duplicate
  c.p[3 * 9] = std::numeric_limits<float>::infinity();  // an escaped point
  Params p;
  p.position_error = 1e-3;
  Encoded e;
  ASSERT_TRUE(encode(source_of(c), p, e).ok());
  ASSERT_EQ(e.positions[2], 2);
  hostile(e.positions, e.normals, c.count());
  // the octree header's fields: the escaped count (44) and the depth (48) at any value, the count
  // of points too large for the bytes: refused or decoded to the right shape
  for (uint32_t v : {0u, 1u, 2u, 79u, 80u, 81u, 1u << 20, 0xFFFFFFFFu}) {
    std::vector<uint8_t> pos = e.positions;
    std::memcpy(pos.data() + 44, &v, 4);
    Decoded d;
    const Status st = decode(pos.data(), pos.size(), e.normals.data(), e.normals.size(), c.count(), 1, d);
    if (st.ok()) {
      EXPECT_EQ(d.count, c.count());
    }
  }
  for (int depth : {0, 1, 5, 21, 22, 255}) {
    std::vector<uint8_t> pos = e.positions;
    pos[48] = uint8_t(depth);
    Decoded d;
    const Status st = decode(pos.data(), pos.size(), e.normals.data(), e.normals.size(), c.count(), 1, d);
    if (depth > 21) {
      EXPECT_EQ(st.code, UVC_ERROR_CORRUPT);
    }
    if (st.ok()) {
      EXPECT_EQ(d.count, c.count());
    }
  }
  for (size_t n : {size_t(0), size_t(79), size_t(81), size_t(1) << 31}) {
    Decoded d;
    EXPECT_FALSE(decode(e.positions.data(), e.positions.size(), e.normals.data(), e.normals.size(), n, 1, d).ok()) << n;
  }
  std::vector<uint8_t> pos = e.positions;  // another mode under version 2
  pos[2] = 1;
  Decoded d;
  EXPECT_EQ(decode(pos.data(), pos.size(), e.normals.data(), e.normals.size(), c.count(), 1, d).code, UVC_ERROR_CORRUPT);
  pos[0] = 3;  // a later version
  EXPECT_EQ(decode(pos.data(), pos.size(), e.normals.data(), e.normals.size(), c.count(), 1, d).code, UVC_ERROR_UNSUPPORTED);
}

TEST(CloudProperty, RoundTrips) {
  Rand r{20};
  const size_t n = 3000;
  for (size_t eb : {1, 2, 3, 4, 8, 12}) {
    for (int kind = 0; kind < 3; ++kind) {  // random, smooth ramp, constant
      std::vector<uint8_t> v(n * eb);
      for (size_t i = 0; i < n; ++i)
        for (size_t b = 0; b < eb; ++b)
          v[i * eb + b] = kind == 0 ? uint8_t(r.next()) : kind == 1 ? uint8_t(((i * 3) >> (8 * (b % 4))) + (r.next() & 1)) : 7;
      std::vector<uint8_t> enc, dec;
      ASSERT_TRUE(encode_property(v.data(), n, eb, enc).ok());
      ASSERT_TRUE(decode_property(enc.data(), enc.size(), n, eb, dec).ok());
      EXPECT_EQ(dec, v) << eb << " " << kind;
      if (kind == 2) {
        EXPECT_LT(enc.size(), n * eb / 20);
      } else if (kind == 0) {
        EXPECT_LT(enc.size(), n * eb + n * eb / 20 + 16);
      }
    }
  }
  std::vector<uint8_t> enc, dec;
  ASSERT_TRUE(encode_property(nullptr, 0, 4, enc).ok());
  EXPECT_TRUE(decode_property(enc.data(), enc.size(), 0, 4, dec).ok());
  EXPECT_TRUE(dec.empty());
  EXPECT_EQ(encode_property(enc.data(), 1, 0, enc).code, UVC_ERROR_ARGUMENT);
}

TEST(CloudProperty, PrefixesAndBitFlips) {
  std::vector<uint8_t> v(200 * 4);
  for (size_t i = 0; i < v.size(); ++i) v[i] = uint8_t(i * 7 + (i >> 3));
  std::vector<uint8_t> enc, dec;
  ASSERT_TRUE(encode_property(v.data(), 200, 4, enc).ok());
  for (size_t len = 0; len < enc.size(); ++len)
    EXPECT_FALSE(decode_property(enc.data(), len, 200, 4, dec).ok()) << len;
  for (size_t at = 0; at < enc.size(); ++at)
    for (int b = 0; b < 8; ++b) {
      std::vector<uint8_t> e = enc;
      e[at] ^= uint8_t(1u << b);
      if (decode_property(e.data(), e.size(), 200, 4, dec).ok()) {
        EXPECT_EQ(dec.size(), v.size());
      }
    }
  EXPECT_NE(decode_property(enc.data(), enc.size(), size_t(1) << 40, 4, dec).code, UVC_OK);
}

}  // namespace
