// The order-free, error-bounded codec (codec 1): the bound holds on every set, the permutation
// round-trips, the ring grid and the entropy coder behave at their edges.
#include "internal/entropy.hpp"
#include "internal/kernels.hpp"
#include "internal/rings.hpp"
#include "support/vectors.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

using namespace uvc::test;
using namespace uvc::detail;

namespace {

uvc_encode_params bounded(double deg) {
  uvc_encode_params p;
  uvc_encode_params_init(&p);
  p.max_error_deg = deg;
  return p;
}

// Encodes within deg, decodes, and checks every vector against the bound through the permutation.
Encoded round_trip(const std::vector<float>& src, double deg, const std::string& what) {
  Encoded e = encode(src, bounded(deg));
  EXPECT_EQ(e.code, UVC_OK) << what << ": " << e.message;
  if (e.code != UVC_OK) return e;
  EXPECT_EQ(e.info.codec, 1u) << what;
  uvc_code c;
  const std::vector<float> dec = decode(e.bytes, &c);
  EXPECT_EQ(c, UVC_OK) << what;
  const double measured = max_error_deg(src, dec, e.perm);
  EXPECT_EQ(measured, e.info.max_error_deg) << what;  // declared = measured, exactly
  EXPECT_LE(measured, deg) << what;
  std::vector<uint64_t> sorted = e.perm;
  std::sort(sorted.begin(), sorted.end());
  for (size_t i = 0; i < sorted.size(); ++i) EXPECT_EQ(sorted[i], i) << what;
  return e;
}

std::vector<float> cluster(size_t n, double spread, uint64_t seed) {
  Rng r(seed);
  std::vector<float> v;
  for (size_t i = 0; i < n; ++i) v.insert(v.end(), {float(0.3 + spread * r.uniform()), float(-0.5 + spread * r.uniform()), 0.8f});
  return v;
}

}  // namespace

TEST(OrderFree, BoundHoldsOnEverySetAndBound) {
  std::vector<std::pair<std::string, std::vector<float>>> sets;
  sets.push_back({"uniform", uniform_vectors(20000, 1)});
  sets.push_back({"one", {0.6f, 0.8f, 0.f}});
  sets.push_back({"two antipodal", {0, 0, 1, 0, 0, -1}});
  sets.push_back({"identical", std::vector<float>(3 * 3000, 0.57735027f)});
  sets.push_back({"cluster", cluster(5000, 1e-3, 2)});
  {
    std::vector<float> v;
    for (int i = 0; i < 2000; ++i) v.insert(v.end(), {0.f, 0.f, (i & 1) ? 1.f : -1.f});  // the poles
    for (int i = 0; i < 2000; ++i) v.insert(v.end(), {-1.f, (i & 1) ? 0.f : -0.f, 0.f});  // azimuth +-pi
    sets.push_back({"poles and seam", v});
  }
  {  // duplicates: every vector three times
    std::vector<float> u = uniform_vectors(3000, 3), v;
    for (size_t i = 0; i < 3000; ++i)
      for (int k = 0; k < 3; ++k) v.insert(v.end(), &u[3 * i], &u[3 * i] + 3);
    sets.push_back({"duplicates", v});
  }
  for (const auto& s : sets)
    for (double deg : {10.0, 1.0, 0.1, 0.01, 0.001, 0.0001}) round_trip(s.second, deg, s.first + " @ " + std::to_string(deg));
}

TEST(OrderFree, RingBordersAndCellCorners) {
  // Vectors exactly on ring and cell boundaries of the grid the encoder picks for 0.05 degrees,
  // and one ulp either side.
  uint32_t rings;
  double width;
  ASSERT_TRUE(choose_ring_grid(0.05 / kDegPerRad - 6e-8, rings, width).ok());
  RingGrid g;
  ASSERT_TRUE(g.build(rings, width).ok());
  std::vector<float> v;
  for (uint32_t i = 0; i < rings; i += 7) {
    const double th = i * kPi / rings;
    const uint64_t n = g.ring_cells(i);
    for (uint64_t j = 0; j < n; j += std::max<uint64_t>(1, n / 5)) {
      const double ph = -kPi + double(j) * kTwoPi / double(n);
      const dvec3 p = from_spherical(th, ph);
      for (float e : {-1.f, 0.f, 1.f}) v.insert(v.end(), {std::nextafter(float(p.x), e * 2), float(p.y), std::nextafter(float(p.z), e * 2)});
    }
  }
  round_trip(v, 0.05, "borders");
}

TEST(OrderFree, SizesAreNearTheMultisetBound) {
  // 10^5 uniform vectors within 1 degree: ~4e4 square cells of radius 1 degree hold ~2.4 vectors
  // each; coding the counts costs about 1.9 bits per vector.
  const Encoded e = round_trip(uniform_vectors(100000, 5), 1.0, "sizes");
  EXPECT_LT(e.info.bits_per_vector, 2.2);
  // and 1000 vectors within 0.1 degree stay under the 13.5 bits
  const Encoded s = round_trip(uniform_vectors(1000, 6), 0.1, "small");
  EXPECT_LT(s.info.bits_per_vector, 13.5);
}

TEST(OrderFree, RefusesBoundsItCannotMeet) {
  const Encoded e = encode(uniform_vectors(10, 1), bounded(1e-6));
  EXPECT_EQ(e.code, UVC_ERROR_BOUND);
  EXPECT_NE(e.message.find("cannot be met"), std::string::npos) << e.message;
  // the least bound it names is met
  round_trip(uniform_vectors(10, 1), 2.5e-5, "least bound");
  uvc_encode_params p = bounded(-1);
  size_t written;
  std::vector<uint8_t> out(1000);
  EXPECT_EQ(uvc_encode(nullptr, 0, 12, &p, out.data(), out.size(), &written, nullptr, nullptr), UVC_ERROR_ARGUMENT);
}

TEST(OrderFree, InvalidVectors) {
  std::vector<float> v = uniform_vectors(500, 7);
  v[3 * 10] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(encode(v, bounded(0.1)).code, UVC_ERROR_INPUT);
  uvc_encode_params p = bounded(0.1);
  p.invalid_policy = UVC_INVALID_KEEP;
  const Encoded e = encode(v, p);
  ASSERT_EQ(e.code, UVC_OK) << e.message;
  EXPECT_EQ(e.info.invalid_count, 1u);
  EXPECT_EQ(e.perm.back(), 10u);
  const std::vector<float> dec = decode(e.bytes);
  EXPECT_EQ(dec[3 * 499], 0.f);
  EXPECT_LE(max_error_deg(v, dec, e.perm), 0.1);
}

TEST(OrderFree, DeterministicAndReorderable) {
  const std::vector<float> src = uniform_vectors(200000, 8);
  uvc_encode_params p = bounded(0.05);
  p.threads = 1;
  const Encoded a = encode(src, p);
  for (uint32_t t : {2u, 5u}) {
    p.threads = t;
    const Encoded b = encode(src, p);
    EXPECT_EQ(a.bytes, b.bytes) << t;
    EXPECT_EQ(a.perm, b.perm) << t;
  }
  std::vector<uint64_t> perm(src.size() / 3);
  uvc_status st;
  ASSERT_EQ(uvc_file_order(a.bytes.data(), a.bytes.size(), src.data(), perm.size(), 12, perm.data(), &st), UVC_OK) << st.message;
  EXPECT_EQ(perm, a.perm);
}

TEST(OrderFree, EveryDamageIsRefused) {
  const Encoded e = encode(uniform_vectors(300, 9), bounded(0.5));
  ASSERT_EQ(e.code, UVC_OK);
  for (size_t len = 0; len < e.bytes.size(); ++len) {
    uvc_code c;
    decode(std::vector<uint8_t>(e.bytes.begin(), e.bytes.begin() + long(len)), &c);
    ASSERT_NE(c, UVC_OK) << "prefix " << len;
  }
  for (size_t bit = 0; bit < e.bytes.size() * 8; ++bit) {
    std::vector<uint8_t> b = e.bytes;
    b[bit / 8] ^= uint8_t(1u << (bit % 8));
    uvc_code c;
    decode(b, &c);
    ASSERT_NE(c, UVC_OK) << "bit " << bit;
  }
}

TEST(OrderFree, SmallSparseSetsUseGolombGaps) {
  // 1000 vectors in ~2e6 cells: geometric gaps, where Golomb coding is within 0.03 bits of their
  // entropy (block mode 2, read from the block's first byte after the directory).
  const Encoded e = round_trip(uniform_vectors(1000, 4), 0.1, "golomb");
  ASSERT_EQ(e.info.blocks, 1u);
  EXPECT_LT(e.info.bits_per_vector, 13.45);
  // the block's mode byte: after the header, the chunk frame, the block preamble and its one
  // check, the grid (varint rings, f64 width, varint blocks) and the directory (3 varints)
  size_t at = 68 + 12 + 4 + 4;
  auto skip_varint = [&] {
    while (e.bytes[at++] & 0x80) {
    }
  };
  skip_varint();
  at += 8;
  for (int v = 0; v < 4; ++v) skip_varint();
  EXPECT_EQ(e.bytes[at], 2) << "block mode";
}

TEST(OrderFree, EmptySet) {
  const Encoded e = encode({}, bounded(0.1));
  ASSERT_EQ(e.code, UVC_OK) << e.message;
  uvc_code c;
  EXPECT_TRUE(decode(e.bytes, &c).empty());
  EXPECT_EQ(c, UVC_OK);
}

TEST(RingGrid, EveryCellLiesWithinItsRadius) {
  // Random points of random cells are no farther from the representative than the ring's bound.
  for (double deg : {5.0, 0.3, 0.01}) {
    uint32_t rings;
    double width;
    const double radius = deg / kDegPerRad;
    ASSERT_TRUE(choose_ring_grid(radius, rings, width).ok());
    RingGrid g;
    ASSERT_TRUE(g.build(rings, width).ok());
    Rng r(uint64_t(deg * 1000));
    for (int k = 0; k < 20000; ++k) {
      const uint32_t i = uint32_t(r.next() % rings);
      EXPECT_LE(g.ring_error(i), radius * (1 + 1e-12));
      const uint64_t n = g.ring_cells(i);
      const uint64_t j = r.next() % n;
      // a random point of the cell (area-uniform in z), and the cell's corners
      const double t0 = i * kPi / rings, t1 = (i + 1) * kPi / rings;
      const double z = std::cos(t0) + r.uniform() * (std::cos(t1) - std::cos(t0));
      const double ph = -kPi + (double(j) + r.uniform()) * kTwoPi / double(n);
      const dvec3 p = from_spherical(std::acos(z), ph);
      float rep[3];
      g.representative(i, j, rep);
      ASSERT_LE(angle_between(p, dvec3(rep[0], rep[1], rep[2])), g.ring_error(i) + 1e-7) << deg << " ring " << i;
      uint32_t ri;
      uint64_t ji;
      g.cell_of(p.x, p.y, p.z, ri, ji);
      ASSERT_EQ(ri, i);
      ASSERT_EQ(ji, j);
    }
  }
}

TEST(RingGrid, IntegerStructureIsFixed) {
  // The cell counts follow from (R, W) through IEEE-exact arithmetic only: these values hold on
  // every conforming platform (format/SPEC.md). A change here breaks every codec-1 file.
  EXPECT_EQ(ring_cell_count(1000, 2000.0, 0), 7u);
  EXPECT_EQ(ring_cell_count(1000, 2000.0, 499), 2000u);
  EXPECT_EQ(ring_cell_count(1000, 2000.0, 500), 2000u);
  EXPECT_EQ(ring_cell_count(1000, 2000.0, 999), 7u);
  EXPECT_EQ(ring_cell_count(7, 0.0, 3), 1u);
  EXPECT_DOUBLE_EQ(sinpi_half(0.5), 1.0);
  EXPECT_EQ(sinpi_half(0.0), 0.0);
  for (double x = 0; x <= 0.5; x += 1.0 / 1024) EXPECT_NEAR(sinpi_half(x), std::sin(kPi * x), 2e-16);
  for (double t = -0.5; t <= 0.5; t += 1.0 / 997) {
    double s, c;
    sincos_turns(t, s, c);
    EXPECT_NEAR(s, std::sin(kTwoPi * t), 1e-15);  // the reference rounds 2 pi t itself
    EXPECT_NEAR(c, std::cos(kTwoPi * t), 1e-15);
  }
}

TEST(RingGrid, BatchMatchesScalar) {
  uint32_t rings;
  double width;
  ASSERT_TRUE(choose_ring_grid(0.01 / kDegPerRad, rings, width).ok());
  RingGrid g;
  ASSERT_TRUE(g.build(rings, width).ok());
  const std::vector<float> src = uniform_vectors(kBatch, 10);
  Normalized v;
  load_normalized(src.data(), 12, kBatch, v);
  uint32_t ring[kBatch];
  uint64_t j[kBatch];
  float rep[3 * kBatch];
  double num[kBatch], den[kBatch];
  g.cells_batch(v.x, v.y, v.z, kBatch, ring, j, rep, num, den);
  for (int i = 0; i < kBatch; ++i) {
    uint32_t r1;
    uint64_t j1;
    g.cell_of(v.x[i], v.y[i], v.z[i], r1, j1);
    ASSERT_EQ(r1, ring[i]);
    ASSERT_EQ(j1, j[i]);
    float one[3];
    g.representative(r1, j1, one);
    ASSERT_EQ(std::memcmp(one, rep + 3 * i, 12), 0);
  }
}

TEST(Entropy, RansRoundTripsAnyDistribution) {
  Rng r(11);
  for (int trial = 0; trial < 50; ++trial) {
    const int nsym = 1 + int(r.next() % kMaxSymbols);
    std::vector<uint64_t> counts(size_t(nsym), 0);
    std::vector<uint8_t> syms(size_t(1 + r.next() % 20000));
    const double skew = r.uniform() * 3;
    for (auto& s : syms) {
      s = uint8_t(std::min<double>(nsym - 1, std::floor(std::pow(r.uniform(), 1 + skew) * nsym)));
      ++counts[s];
    }
    const std::vector<uint32_t> f = normalize_frequencies(counts);
    uint32_t total = 0;
    for (size_t s = 0; s < f.size(); ++s) {
      total += f[s];
      EXPECT_EQ(f[s] > 0, counts[s] > 0);
    }
    ASSERT_EQ(total, kRansTotal);
    const std::vector<uint8_t> bytes = rans_encode(syms, f);
    RansDecoder d(f, bytes.data(), bytes.size());
    ASSERT_TRUE(d.ok());
    for (uint8_t s : syms) ASSERT_EQ(d.next(), s);
    EXPECT_TRUE(d.finished());
  }
}

TEST(Entropy, ReadersStopAtTheirEnd) {
  const uint8_t bytes[3] = {0xff, 0xff, 0xff};
  ByteReader br(bytes, 3);
  br.varint();
  EXPECT_FALSE(br.ok());
  BitReader bits(bytes, 1);
  bits.get(8);
  EXPECT_TRUE(bits.ok());
  bits.get(1);
  EXPECT_FALSE(bits.ok());
  const uint8_t zeros[2] = {0, 0};
  BitReader g(zeros, 2);
  g.get_gamma();
  EXPECT_FALSE(g.ok());
  BitWriter w;
  for (uint64_t v : {0ull, 1ull, 2ull, 1000ull, (1ull << 40) + 3}) w.put_gamma(v);
  const std::vector<uint8_t> out = w.finish();
  BitReader rd(out.data(), out.size());
  for (uint64_t v : {0ull, 1ull, 2ull, 1000ull, (1ull << 40) + 3}) EXPECT_EQ(rd.get_gamma(), v);
  EXPECT_TRUE(rd.at_end());
}
