// The image codec (libuvc/src/image): its half conversion and range coder, round trips of every
// pixel type with the bound checked at every written pixel, masks, odd sizes, determinism across
// thread counts, and a decoder that fails cleanly on every prefix and bit flip of small payloads.
#include "image/half.hpp"
#include "image/image_codec.hpp"
#include "image/linear_u8.hpp"
#include "image/range_coder.hpp"
#include "image/token_coder.hpp"
#include "internal/entropy.hpp"
#include "internal/sphere.hpp"
#ifdef UVC_HAVE_DATAGEN
#include "normal_maps.hpp"
#endif
#include "splitmix.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

using namespace uvc::detail;
using namespace uvc::detail::image;

namespace {

using uvc_test::Rand;

// A world-space pass: spheres over a tilted floor, background where neither is hit, plus a little
// noise so that residuals are not all zero.
struct Scene {
  uint32_t w, h;
  std::vector<float> xyz;
  std::vector<uint8_t> mask;
};

Scene scene(uint32_t w, uint32_t h, uint64_t seed, double noise = 0.002) {
  Scene s{w, h, std::vector<float>(size_t(w) * h * 3, 0.0f), std::vector<uint8_t>(size_t(w) * h, 0)};
  Rand r{seed};
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const double u = (x + 0.5) / h * 2 - double(w) / h, v = 1 - (y + 0.5) / h * 2;
      dvec3 n(0, 0, 0);
      if (v < -0.3 + 0.1 * u) n = dvec3(-0.15, 1.0, 0.35);
      const double d2 = (u - 0.2) * (u - 0.2) + (v - 0.1) * (v - 0.1), rr = 0.5;
      if (d2 < rr * rr) n = dvec3((u - 0.2) / rr, (v - 0.1) / rr, std::sqrt(rr * rr - d2) / rr);
      if (n == dvec3(0, 0, 0)) continue;
      n += noise * dvec3(r.uniform() - 0.5, r.uniform() - 0.5, r.uniform() - 0.5);
      n = glm::normalize(n);
      const size_t i = size_t(y) * w + x;
      s.xyz[3 * i] = float(n.x), s.xyz[3 * i + 1] = float(n.y), s.xyz[3 * i + 2] = float(n.z);
      s.mask[i] = 1;
    }
  return s;
}

// A tangent-space map from a height field, as 8-bit values (with optional noise of ~1 step).
std::vector<uint16_t> tangent_map(uint32_t w, uint32_t h, uint64_t seed, double grain) {
  Rand r{seed};
  std::vector<uint16_t> out(size_t(w) * h * 3);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const double dx = 0.3 * std::cos(0.21 * x + 0.05 * y) + 0.1 * std::sin(0.9 * y);
      const double dy = 0.25 * std::sin(0.13 * y - 0.07 * x) + ((x / 7 + y / 5) % 9 == 0 ? 0.4 : 0.0);
      const dvec3 n = glm::normalize(dvec3(-dx, dy, 1.0));
      for (int k = 0; k < 3; ++k) {
        const double v = (n[k] + 1) * 0.5 * 255 + grain * (r.uniform() - 0.5) * 2;
        out[3 * (size_t(y) * w + x) + size_t(k)] = uint16_t(std::min(255.0, std::max(0.0, std::round(v))));
      }
    }
  return out;
}

// The written value of pixel i of a decoded image, from its typed bytes, as a vector.
dvec3 written(const Decoded& d, size_t i) {
  const uint8_t* p = &d.typed[3 * i * size_t(pixel_bytes(d.type))];
  dvec3 v;
  for (int k = 0; k < 3; ++k) {
    switch (d.type) {
      case PixelType::f32: {
        float f;
        std::memcpy(&f, p + 4 * k, 4);
        v[k] = f;
        break;
      }
      case PixelType::f16: v[k] = half_to_float(uint16_t(p[2 * k] | (p[2 * k + 1] << 8))); break;
      case PixelType::u8: v[k] = 2.0 * p[k] / 255.0 - 1.0; break;
      case PixelType::u16: v[k] = 2.0 * (p[2 * k] | (p[2 * k + 1] << 8)) / 65535.0 - 1.0; break;
    }
  }
  return v;
}

// Round trip: the mask comes back, invalid pixels are zero, every valid pixel as written is within
// the declared maximum, which is within the requested bound. Returns the measured maximum.
double round_trip(const Source& s, const Params& p, Encoded* keep = nullptr) {
  Encoded e;
  const Status st = encode(s, p, e);
  EXPECT_TRUE(st.ok()) << st.message;
  if (!st.ok()) return -1;
  if (!p.lossless) {
    EXPECT_LE(e.max_error_deg, p.max_error_deg);
  }
  Decoded d;
  const Status ds = decode(e.payload.data(), e.payload.size(), p.threads, d);
  EXPECT_TRUE(ds.ok()) << ds.message;
  if (!ds.ok()) return -1;
  EXPECT_EQ(d.width, s.width);
  EXPECT_EQ(d.height, s.height);
  EXPECT_EQ(d.max_error_deg, e.max_error_deg);
  double max_deg = 0;
  const double m = p.type == PixelType::u8 ? 255.0 : 65535.0;
  for (size_t i = 0; i < size_t(s.width) * s.height; ++i) {
    const bool valid = !s.mask || s.mask[i];
    EXPECT_EQ(bool(d.mask[i]), valid) << i;
    if (!valid) {
      for (int k = 0; k < 3; ++k) EXPECT_EQ(d.xyz[3 * i + size_t(k)], 0.0f) << i;
      continue;
    }
    dvec3 ref = s.ints ? dvec3(2 * s.ints[3 * i] / m - 1, 2 * s.ints[3 * i + 1] / m - 1, 2 * s.ints[3 * i + 2] / m - 1)
                       : dvec3(s.xyz[3 * i], s.xyz[3 * i + 1], s.xyz[3 * i + 2]);
    const dvec3 got = written(d, i);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(float(got[k]), d.xyz[3 * i + size_t(k)]) << i;
    const double deg = angle_between(ref, got) * kDegPerRad;
    max_deg = std::max(max_deg, deg);
    EXPECT_LE(deg, e.max_error_deg) << "pixel " << i;
    if (p.lossless) {
      for (int k = 0; k < 3; ++k) EXPECT_EQ(std::lround((got[k] + 1) * 0.5 * m), s.ints[3 * i + size_t(k)]) << i;
    }
  }
  if (keep) *keep = e;
  return max_deg;
}

Source source_of(const Scene& sc, bool with_mask = true) {
  Source s;
  s.width = sc.w;
  s.height = sc.h;
  s.xyz = sc.xyz.data();
  s.mask = with_mask ? sc.mask.data() : nullptr;
  return s;
}

}  // namespace

// round_to_half is the decoder's shortcut for half_to_float(float_to_half(f)): the same bits on
// every 61st float pattern (all exponents, both signs, NaN and Inf), every half and the midpoints
// around each (checked on all 2^32 patterns when written).
TEST(ImageHalf, RoundToHalfIsFloatToHalfAndBack) {
  auto same = [](float f) {
    uint16_t h = 0;
    const float r = round_to_half(f, h);
    const float want = half_to_float(float_to_half(f));
    return h == float_to_half(f) && std::memcmp(&r, &want, 4) == 0;
  };
  for (uint64_t x = 0; x < (uint64_t(1) << 32); x += 61) {
    float f;
    const uint32_t b = uint32_t(x);
    std::memcpy(&f, &b, 4);
    ASSERT_TRUE(same(f)) << std::hex << b;
  }
  for (uint32_t h = 0; h < 0x7c00; ++h)
    for (uint32_t s : {0u, 0x8000u}) {
      const float f = half_to_float(uint16_t(h | s));
      uint32_t b;
      std::memcpy(&b, &f, 4);
      for (uint32_t d : {b, b + 0xfffu, b + 0x1000u, b + 0x1001u, b - 1}) {
        float g;
        std::memcpy(&g, &d, 4);
        ASSERT_TRUE(same(g)) << std::hex << d;
      }
    }
}

TEST(ImageHalf, EveryHalfRoundTripsAndTiesGoToEven) {
  for (uint32_t h = 0; h < 65536; ++h) {
    const float f = half_to_float(uint16_t(h));
    if (std::isnan(f)) {
      EXPECT_TRUE(std::isnan(half_to_float(float_to_half(f))));
      continue;
    }
    EXPECT_EQ(float_to_half(f), uint16_t(h)) << h;
  }
  // Between two neighbouring positive finite halves: the midpoint goes to the even one, a float
  // either side of it to the nearer one.
  for (uint32_t h = 0; h < 0x7bff; ++h) {
    const float a = half_to_float(uint16_t(h)), b = half_to_float(uint16_t(h + 1));
    const float mid = 0.5f * (a + b);  // exact: halves have 11 significant bits
    EXPECT_EQ(float_to_half(mid), uint16_t((h & 1) ? h + 1 : h)) << h;
    EXPECT_EQ(float_to_half(std::nextafter(mid, 0.0f)), uint16_t(h)) << h;
    EXPECT_EQ(float_to_half(std::nextafter(mid, 1e9f)), uint16_t(h + 1)) << h;
    EXPECT_EQ(float_to_half(-mid), uint16_t(0x8000 | ((h & 1) ? h + 1 : h))) << h;
  }
  EXPECT_EQ(float_to_half(65520.0f), 0x7c00);  // past the largest half: infinity
  EXPECT_EQ(float_to_half(65519.0f), 0x7bff);
  EXPECT_EQ(float_to_half(1e-30f), 0);
}

TEST(ImageRangeCoder, BitsDirectBitsAndIntegersRoundTrip) {
  Rand r{7};
  std::vector<int> bits;
  std::vector<uint32_t> direct;
  std::vector<int64_t> ints;
  RangeEncoder rc;
  Bit ctx[4];
  IntModel im;
  const int64_t extremes[] = {0, 1, -1, 2, -2, (int64_t(1) << 31) - 1, -((int64_t(1) << 31) - 1), 1 << 20};
  for (int i = 0; i < 20000; ++i) {
    const int c = i % 4;
    const int b = r.uniform() < 0.05 * (c + 1) * (c + 1) ? 1 : 0;  // skewed, then even
    bits.push_back(b);
    rc.encode(ctx[c], b);
    if (i % 7 == 0) {
      const uint32_t v = uint32_t(r.next() & 0xffffff);
      direct.push_back(v);
      rc.encode_direct(v, 24);
    }
    if (i % 5 == 0) {
      const int64_t v = i < 40 ? extremes[i / 5] : int64_t(r.next() % 200) - 100;
      ints.push_back(v);
      encode_int(rc, im, v);
    }
  }
  const std::vector<uint8_t> bytes = rc.finish();
  RangeDecoder rd(bytes.data(), bytes.size());
  Bit dctx[4];
  IntModel dim;
  size_t di = 0, ii = 0;
  for (int i = 0; i < 20000; ++i) {
    ASSERT_EQ(rd.decode(dctx[i % 4]), bits[size_t(i)]) << i;
    if (i % 7 == 0) {
      ASSERT_EQ(rd.decode_direct(24), direct[di++]) << i;
    }
    if (i % 5 == 0) {
      int64_t v;
      ASSERT_TRUE(decode_int(rd, dim, v));
      ASSERT_EQ(v, ints[ii++]) << i;
    }
  }
  EXPECT_TRUE(rd.ok());
}

// ---- token stripes (payload version 3): the token coder alone ---------------------------------

TEST(ImageTokens, IntegersMapToTokensAndBackAtTheirExtremes) {
  const TokenMeaning& tm = token_meaning();
  const int64_t mags[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 11, 12, 1000, (int64_t(1) << 30) - 1, int64_t(1) << 30, (int64_t(1) << 31) - 1};
  for (int64_t a : mags)
    for (int64_t r : {a, -a}) {
      uint32_t raw;
      int n;
      const int t = int_token(r, raw, n);
      ASSERT_GE(t, 0);
      ASSERT_LT(t, kTokens) << r;
      EXPECT_EQ(n, tm.nraw[t]) << r;
      EXPECT_LT(uint64_t(raw), uint64_t(1) << n) << r;
      EXPECT_EQ((int64_t(tm.base[t]) + raw) * (tm.neg[t] ? -1 : 1), r) << r;
    }
  // 0, +1, -1, then 3 + 4 (class - 1) + 2 top bit + sign, class 30 the last
  uint32_t raw;
  int n;
  EXPECT_EQ(int_token(0, raw, n), 0);
  EXPECT_EQ(int_token(-1, raw, n), 2);
  EXPECT_EQ(int_token(2, raw, n), 3);
  EXPECT_EQ(int_token(-2, raw, n), 4);
  EXPECT_EQ(int_token(3, raw, n), 5);
  EXPECT_EQ(int_token(4, raw, n), 7);
  EXPECT_EQ(int_token(-((int64_t(1) << 31) - 1), raw, n), kTokens - 1);
  EXPECT_EQ(n, 29);
}

// The encoder's division by a frequency as a multiply: exact for every f and the x that stress it
// (around multiples of f, the largest x), against the hardware division.
TEST(ImageTokens, DivisionByAReciprocalIsExact) {
  Rand r{3};
  for (uint32_t f = 1; f <= kTokenTotal; ++f) {
    const uint64_t m = token_reciprocal(f);
    const uint32_t top = 0xFFFFFFFFu, q = top / f;
    for (uint32_t x : {0u, 1u, f - 1, f, f + 1, q * f - 1, q * f, top - 1, top, uint32_t(r.next()), uint32_t(r.next()) | 0x80000000u})
      ASSERT_EQ(divide_by_reciprocal(x, m), x / f) << x << " / " << f;
  }
}

namespace {

// A token stripe's symbol layer by itself: the head bits, the tables of F flag contexts and I
// integer contexts in order, then the symbols; false if the bytes do not decode to `flags`/`ints`
// exactly (each symbol is {context, value}).
struct Sym {
  bool is_flag;
  uint32_t ctx;
  int64_t v;
};
bool decode_symbols(const std::vector<uint8_t>& b, int F, int I, uint32_t head, const std::vector<Sym>& want) {
  if (b.empty() || b[0] != kTokenStripeMarker) return false;
  ByteReader br(b.data() + 1, b.size() - 1);
  const uint64_t len = br.varint();
  if (!br.ok() || len > br.left()) return false;
  TokenStream ts;
  if (!ts.assign(br.pos(), size_t(len))) return false;
  RawBits bits(br.pos() + len, br.left() - size_t(len));
  if (bits.get(20) != head) return false;
  std::vector<FlagTable> ft(static_cast<size_t>(F));
  std::vector<IntTable> it(static_cast<size_t>(I));
  const FlagTable* pf = nullptr;
  const IntTable* pi = nullptr;
  for (auto& t : ft) {
    if (!read_flag_table(bits, t, pf)) return false;
    if (!t.absent) pf = &t;
  }
  for (auto& t : it) {
    if (!read_int_table(bits, t, pi)) return false;
    if (!t.absent) pi = &t;
  }
  TokenDecoder td(ts, bits);
  for (const Sym& s : want) {
    const int64_t v = s.is_flag ? td.flag(ft[s.ctx]) : td.integer(it[s.ctx - uint32_t(F)]);
    if (v != s.v) return false;
  }
  return td.finished();
}

}  // namespace

// Flags and integers under contexts of every shape the tables meet: certain flags (the 4088 cap),
// even ones, an integer context that saw one value (its table needs a second token), peaked and
// wide ones, extremes, unused contexts, one reusing its predecessor's table; then every prefix of
// the bytes and every flipped bit of the first 64 bytes fails or decodes something else.
TEST(ImageTokens, FlagsAndIntegersRoundTripUnderEveryTableShape) {
  constexpr int F = 5, I = 8;  // integer contexts 4 (a copy of 3's shape) and 7 (never used)
  auto make = [&](bool certain, std::vector<Sym>& syms) {
    Rand r{31};
    TokenWriter tw(F, I);
    tw.head().put(0xABCDE, 20);
    auto flag = [&](uint32_t c, int b) { tw.flag(c, b), syms.push_back({true, c, b}); };
    auto integer = [&](uint32_t c, int64_t v) { tw.integer(F + c, v), syms.push_back({false, F + c, v}); };
    const int64_t extremes[] = {(int64_t(1) << 31) - 1, -((int64_t(1) << 31) - 1), int64_t(1) << 30, -2, 2, 3};
    for (int i = 0; i < 30000; ++i) {
      if (certain) flag(0, 0);                       // always 0
      flag(1, r.uniform() < 0.5);                    // even
      if (i % 3 == 0) flag(3, r.uniform() < 0.002);  // rare ones
      if (certain) integer(0, -3);                   // one value only (no raw bits)
      integer(1, r.uniform() < 0.9 ? 0 : int64_t(r.next() % 5) - 2);
      if (i % 4 == 0) integer(2, int64_t(r.next() % 20001) - 10000);
      if (i % 4 == 0) integer(3, int64_t(r.next() % 5) - 2);
      if (i % 4 == 2) integer(4, int64_t(r.next() % 5) - 2);  // as 3: coded with 3's table
      if (i % 5000 == 0) integer(5, extremes[(i / 5000) % 6]);
      if (i % 2 == 0) integer(6, int64_t(r.next() % 3) - 1);
    }
    return tw.finish();
  };
  std::vector<Sym> syms, fewer;
  const std::vector<uint8_t> b = make(true, syms), without = make(false, fewer);
  ASSERT_TRUE(decode_symbols(b, F, I, 0xABCDE, syms));
  ASSERT_TRUE(decode_symbols(without, F, I, 0xABCDE, fewer));
  // The certain flag and the one-value context cost the floor, 30000 x 0.00282 bits each (21
  // bytes for both), and their tables.
  EXPECT_LE(b.size(), without.size() + 21 + 8);
  for (size_t n = 0; n < b.size(); n += (n < 200 ? 1 : 97)) {
    std::vector<uint8_t> c(b.begin(), b.begin() + ptrdiff_t(n));
    EXPECT_FALSE(decode_symbols(c, F, I, 0xABCDE, syms)) << "prefix " << n;
  }
  for (size_t bit = 0; bit < 64 * 8; ++bit) {
    std::vector<uint8_t> c = b;
    c[bit / 8] ^= uint8_t(1u << (bit % 8));
    EXPECT_FALSE(decode_symbols(c, F, I, 0xABCDE, syms)) << "bit " << bit;
  }
}

// The end state is checked: a stream whose every symbol still decodes, its initial state raised by
// a multiple of 4096 that the first symbols' frequencies carry through, is refused.
TEST(ImageTokens, AStreamThatDoesNotEndInTheEncodersStartStateFails) {
  TokenWriter tw(1, 0);
  tw.head().put(0, 20);
  const int bits[] = {0, 1, 1, 0};
  for (int b : bits) tw.flag(0, b);  // f0 = 2048
  const std::vector<uint8_t> b = tw.finish();
  const std::vector<Sym> want = {{true, 0, 0}, {true, 0, 1}, {true, 0, 1}, {true, 0, 0}};
  ASSERT_TRUE(decode_symbols(b, 1, 0, 0, want));
  int same_symbols = 0;
  for (uint32_t d = 1; d <= 64; ++d) {
    std::vector<uint8_t> c = b;
    uint32_t x = uint32_t(c[2]) | uint32_t(c[3]) << 8 | uint32_t(c[4]) << 16 | uint32_t(c[5]) << 24;  // after marker, varint
    if (x > 0xFFFFFFFFu - 4096 * d) break;
    x += 4096 * d;
    for (int k = 0; k < 4; ++k) c[2 + size_t(k)] = uint8_t(x >> (8 * k));
    TokenStream ts;
    ASSERT_TRUE(ts.assign(c.data() + 2, c[1]));
    RawBits bits_in(c.data() + 2 + c[1], c.size() - 2 - c[1]);
    bits_in.get(20);
    FlagTable t;
    ASSERT_TRUE(read_flag_table(bits_in, t, nullptr));
    TokenDecoder td(ts, bits_in);
    bool same = true;
    for (const Sym& w : want) same = td.flag(t) == w.v && same;
    if (!same) continue;
    ++same_symbols;
    EXPECT_FALSE(td.finished()) << d;
  }
  EXPECT_GT(same_symbols, 0);
}

TEST(ImageTokens, TablesHoldTheCapAndEveryCountShape) {
  // choose_int_table: frequencies sum to 4096, each used token has one, none above 4088, and the
  // sent table (its kept bits) is exactly those frequencies.
  Rand r{5};
  for (int trial = 0; trial < 400; ++trial) {
    uint32_t counts[kTokens] = {};
    const int kind = trial % 4;
    if (kind == 0) counts[int(r.next() % kTokens)] = uint32_t(1 + r.next() % 100000);  // one token
    if (kind == 1) counts[0] = 1000000, counts[1] = 1;                                   // past the cap
    if (kind >= 2)
      for (int t = 0; t < kTokens; ++t)
        if (r.uniform() < (kind == 2 ? 0.2 : 1.0)) counts[t] = uint32_t(r.next() % (kind == 2 ? 50 : 100000));
    uint64_t n = 0;
    for (uint32_t c : counts) n += c;
    if (!n) continue;
    const IntTableChoice c = choose_int_table(counts);
    uint32_t sum = 0;
    for (int t = 0; t < kTokens; ++t) {
      sum += c.f[t];
      if (counts[t]) {
        EXPECT_GE(c.f[t], 1u) << trial << " token " << t;
      }
      EXPECT_LE(c.f[t], kTokenMaxFreq) << trial;
    }
    EXPECT_EQ(sum, kTokenTotal) << trial;
    // through a writer: one context holding these counts' symbols, decoded back
    TokenWriter tw(0, 1);
    tw.head().put(0, 20);
    std::vector<Sym> syms;
    for (int t = 0; t < kTokens; ++t)
      for (uint32_t k = 0; k < std::min<uint32_t>(counts[t], 50); ++k) {
        const int64_t v = token_meaning().neg[t] ? -int64_t(token_meaning().base[t]) : int64_t(token_meaning().base[t]);
        tw.integer(0, v), syms.push_back({false, 0, v});
      }
    EXPECT_TRUE(decode_symbols(tw.finish(), 0, 1, 0, syms)) << trial;
  }
}

TEST(ImageRangeCoder, CertainBitsCostAlmostNothingAndReadingPastTheEndIsCaught) {
  RangeEncoder rc;
  Bit b;
  for (int i = 0; i < 1000000; ++i) rc.encode(b, 0);
  const std::vector<uint8_t> bytes = rc.finish();
  // The probability floor: at least 1 / kMaxDecisionsPerByte bytes per decision, at most ~3x that.
  EXPECT_GE(bytes.size() + kSlack, 1000000 / kMaxDecisionsPerByte);
  EXPECT_LE(bytes.size(), 3 * 1000000 / kMaxDecisionsPerByte + 16);
  RangeDecoder rd(bytes.data(), bytes.size() / 2);
  Bit db;
  for (int i = 0; i < 1000000; ++i) rd.decode(db);
  EXPECT_FALSE(rd.ok());
}

TEST(ImageRangeCoder, AdaptationScheduleAndActivityBucketsAreTheDocumentedOnes) {
  // docs/image-codec.md: the shift grows with the count of coded bits (1, 2, 3, 3, 4, 4, 4, then
  // 5 up to 40 bits, 6 after), probabilities clamped to [kPMin, kOne - kPMin].
  Rand r{11};
  Bit b;
  int p = int(kOne / 2);
  for (int i = 0; i < 400; ++i) {
    const int bit = r.uniform() < (i < 200 ? 0.02 : 0.9) ? 1 : 0;
    static constexpr int kFirst[7] = {1, 2, 3, 3, 4, 4, 4};
    const int s = i < 7 ? kFirst[i] : i < 40 ? 5 : 6;
    p = bit ? p - (p >> s) : p + ((int(kOne) - p) >> s);
    p = std::min(int(kOne - kPMin), std::max(int(kPMin), p));
    b.update(bit);
    ASSERT_EQ(int(b.p), p) << i;
  }
  // Bucket b holds the activities from the b-th edge on.
  const uint32_t edges[kBuckets - 1] = {1, 2, 3, 5, 7, 10, 14, 20, 30, 48, 80};
  for (uint32_t a = 0; a < 1000; ++a) {
    int want = 0;
    for (uint32_t e : edges) want += a >= e;
    ASSERT_EQ(bucket(a), want) << a;
  }
  EXPECT_EQ(bucket(0xffffffffu), kBuckets - 1);
}

TEST(ImageCodec, FloatAndHalfWithMaskHoldTheBoundAtEveryWrittenPixel) {
  const Scene sc = scene(96, 64, 3);
  for (PixelType t : {PixelType::f32, PixelType::f16})
    for (double bound : {0.03, 0.06, 0.5, 2.0}) {
      Params p;
      p.type = t;
      p.max_error_deg = bound;
      const double got = round_trip(source_of(sc), p);
      EXPECT_GT(got, 0.2 * bound) << "the bound is used, not wasted";
    }
}

TEST(ImageCodec, HalfBelowItsOwnPrecisionStillDeclaresWhatItWrites) {
  // 0.005 degrees is below half's rounding of unit vectors: the encoder falls back to the nearest
  // half values, and declares the maximum it measured (which can exceed the request).
  const Scene sc = scene(40, 30, 4);
  Params p;
  p.type = PixelType::f16;
  p.max_error_deg = 0.005;
  Encoded e;
  ASSERT_TRUE(encode(source_of(sc), p, e).ok());
  Decoded d;
  ASSERT_TRUE(decode(e.payload.data(), e.payload.size(), 1, d).ok());
  for (size_t i = 0; i < sc.mask.size(); ++i)
    if (sc.mask[i]) {
      const dvec3 ref(sc.xyz[3 * i], sc.xyz[3 * i + 1], sc.xyz[3 * i + 2]);
      EXPECT_LE(angle_between(ref, written(d, i)) * kDegPerRad, e.max_error_deg);
    }
}

TEST(ImageCodec, EightBitTangentMapsNearLosslessAndLossless) {
  for (double grain : {0.0, 1.0}) {
    const uint32_t w = 64, h = 48;
    const std::vector<uint16_t> ints = tangent_map(w, h, 5, grain);
    Source s;
    s.width = w;
    s.height = h;
    s.ints = ints.data();
    Params p;
    p.type = PixelType::u8;
    for (double bound : {0.06, 0.5, 0.94, 3.0}) {
      p.max_error_deg = bound;
      round_trip(s, p);
    }
    p.lossless = true;
    Encoded lossless;
    EXPECT_EQ(round_trip(s, p, &lossless), 0.0);
    // A bound below the lattice's spacing leaves little but the source values: never more bytes
    // than lossless (plus the per-stripe choices).
    p.lossless = false;
    p.max_error_deg = 0.01;
    Encoded tight;
    round_trip(s, p, &tight);
    EXPECT_LE(tight.payload.size(), lossless.payload.size() + 8);
  }
}

// The lattice path's linear predictor (payload version 2): lossless bit for bit and the bound held
// in 8 and 16 bits, with a mask, at widths where its 9 neighbours never or rarely exist, and on a
// constant image (its fit's system is then zero but for the ridge).
// The 8-bit stripes' linear sums in 16-bit lanes (linear_u8.hpp) against the scalar 64-bit sum of
// the format's definition, at the edges of their range: taps of -32768 and 32767 on values of 0 and
// 255, where a 16-bit product or a 32-bit sum of 18 would overflow if the bounds were wrong.
TEST(ImageCodec, EightBitLinearSumsMatchTheScalarSumsAtTheirExtremes) {
  const uint32_t w = 9;
  Rand rng{17};
  for (int round = 0; round < 400; ++round) {
    LinearCoefs lc;
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < LinearCoefs::taps(c); ++k) {
        const uint64_t r = rng.next();
        lc.tap[c][k] = round < 4 ? (round % 2 ? 32767 : -32768) : (r % 3 == 0 ? (r & 8 ? 32767 : -32768) : int32_t(r % 65536) - 32768);
      }
      lc.bias[c] = round % 3 == 0 ? (c % 2 ? 2147483647 : -2147483647 - 1) : int32_t(uint32_t(rng.next()));
    }
    LinearLanes lanes;
    make_lanes(lc, lanes);
    U8Planes planes(w);
    int32_t v[3][3][9];  // [row: cur, prev, prev2][channel][x]
    for (uint32_t row = 0; row < 3; ++row) {  // rows 0, 1, 2: prev2, prev, cur at row 2
      const U8Planes::View pv = planes.at(row);
      for (int c = 0; c < 3; ++c)
        for (uint32_t x = 0; x < w; ++x) {
          const uint64_t r = rng.next();
          const int32_t val = round < 8 ? (round % 4 < 2 ? 255 : 0) : (r % 4 == 0 ? 255 : r % 4 == 1 ? 0 : int32_t(r % 256));
          pv.cur[c][x] = int16_t(val);
          v[2 - row][c][x] = val;
        }
    }
    const U8Planes::View pv = planes.at(2);
    for (uint32_t x = 2; x + 2 < w; ++x) {
      // W, N, NW, NE, WW, NN, NEE, NNW, NNE as (row, dx)
      static constexpr int kAt[9][2] = {{0, -1}, {1, 0}, {1, -1}, {1, 1}, {0, -2}, {2, 0}, {1, 2}, {2, -1}, {2, 1}};
      int64_t got[3], portable[3];
      linear_sums_u8(lanes, pv, x, got);
      linear_sums_u8_portable(lanes, pv, x, portable);
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(portable[c], got[c]) << "round " << round << " x " << x << " channel " << c;
        int64_t want = lc.bias[c];
        for (int k = 0; k < 9; ++k) want += int64_t(lc.tap[c][k]) * v[kAt[k][0]][c][x + kAt[k][1]];
        if (c < 2)
          for (int k = 0; k < 9; ++k) want += int64_t(lc.tap[c][9 + k]) * v[kAt[k][0]][1 - c][x + kAt[k][1]];
        ASSERT_EQ(got[c], want) << "round " << round << " x " << x << " channel " << c;
      }
    }
  }
}

// The 8-bit fit's Gram sums in integer lanes (PairGram) against the plain sums of products, for
// offsets at -255 and 255 (the largest products), an odd count (the last sample paired with
// zeros) and more pairs than its 32-bit sums take before a flush.
TEST(ImageCodec, PairGramSumsMatchTheProductSums) {
  constexpr int N = 10;
  Rand rng{23};
  // The last: 20000 pairs at the largest products, past what 32 bits hold without a flush.
  for (int count : {0, 1, 2, 7, 2 * 8192 + 3, 40000}) {
    SCOPED_TRACE(count);
    PairGram<N> pg;
    int64_t want[N][N] = {};
    for (int k = 0; k < count; ++k) {
      int16_t u[N];
      for (int j = 0; j < N; ++j) {
        const uint64_t r = rng.next();
        u[j] = int16_t(k % 5 == 0 ? (r & 1 ? 255 : -255) : int32_t(r % 511) - 255);
      }
      if (k % 7 == 3 || count == 40000)
        for (int j = 0; j < N; ++j) u[j] = j % 2 ? 255 : -255;  // every entry at its largest product
      pg.add(u);
      for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) want[i][j] += int64_t(u[i]) * u[j];
    }
    double got[N][N];
    pg.finish(got);
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) ASSERT_EQ(got[i][j], double(want[i][j])) << i << "," << j;
  }
}

TEST(ImageCodec, LinearPredictorRoundTripsAtEveryEdge) {
  for (uint32_t w : {1u, 4u, 5u, 37u}) {
    const uint32_t h = 23;
    const std::vector<uint16_t> ints = tangent_map(w, h, 40 + w, 1.0);
    std::vector<uint8_t> mask(size_t(w) * h, 1);
    for (size_t i = 0; i < mask.size(); i += 7) mask[i] = 0;
    for (bool masked : {false, true}) {
      SCOPED_TRACE(std::to_string(w) + (masked ? " masked" : ""));
      Source s;
      s.width = w, s.height = h, s.ints = ints.data();
      if (masked) s.mask = mask.data();
      Params p;
      p.type = PixelType::u8;
      p.predictor = int(Predictor::linear);
      p.stripe_rows = 11;
      p.lossless = true;
      Encoded e;
      EXPECT_EQ(round_trip(s, p, &e), 0.0);
      ASSERT_FALSE(e.payload.empty());
      EXPECT_EQ(e.payload[0], 2) << "a stream with the linear predictor is version 2";
      p.lossless = false;
      for (double bound : {0.06, 0.94, 4.0}) p.max_error_deg = bound, round_trip(s, p);
    }
  }
  std::vector<uint16_t> flat(size_t(40) * 30 * 3);
  for (size_t i = 0; i < flat.size(); ++i) flat[i] = i % 3 == 2 ? 65535 : 32768;
  Source s;
  s.width = 40, s.height = 30, s.ints = flat.data();
  Params p;
  p.type = PixelType::u16;
  p.predictor = int(Predictor::linear);
  p.lossless = true;
  Encoded e;
  EXPECT_EQ(round_trip(s, p, &e), 0.0);
  EXPECT_LT(e.payload.size(), 200u) << "a constant image costs its taps and little else";
  // 16-bit from floats, at a bound a few lattice steps wide.
  const Scene sc = scene(33, 21, 41);
  Source f = source_of(sc);
  p = Params();
  p.type = PixelType::u16;
  p.predictor = int(Predictor::linear);
  p.max_error_deg = 0.01;
  round_trip(f, p);
}

// A version-1 payload may not use the linear predictor (an older writer never did), a later
// version is refused as unsupported, and the float paths refuse the predictor as an argument.
TEST(ImageCodec, LinearPredictorNeedsVersionTwo) {
  const std::vector<uint16_t> ints = tangent_map(30, 20, 42, 1.0);
  Source s;
  s.width = 30, s.height = 20, s.ints = ints.data();
  Params p;
  p.type = PixelType::u8;
  p.predictor = int(Predictor::linear);
  p.max_error_deg = 0.5;
  Encoded e;
  ASSERT_TRUE(encode(s, p, e).ok());
  ASSERT_EQ(e.payload[0], 2);
  Decoded d;
  std::vector<uint8_t> v1 = e.payload;
  v1[0] = 1;
  EXPECT_EQ(decode(v1.data(), v1.size(), 1, d).code, UVC_ERROR_CORRUPT);
  v1[0] = 4;
  EXPECT_EQ(decode(v1.data(), v1.size(), 1, d).code, UVC_ERROR_UNSUPPORTED);
  // Without the linear predictor (and token stripes) the payload stays version 1, byte for byte
  // what 1.2 wrote.
  p.predictor = int(Predictor::wide);
  p.token_stripes = 0;
  ASSERT_TRUE(encode(s, p, e).ok());
  EXPECT_EQ(e.payload[0], 1);
  const Scene sc = scene(8, 8, 43);
  Source f = source_of(sc);
  p.type = PixelType::f16;
  p.predictor = int(Predictor::linear);
  EXPECT_EQ(encode(f, p, e).code, UVC_ERROR_ARGUMENT);
}

// Token stripes code the encoder's same decisions: forced on, every shape of 8 and 16-bit image
// decodes to exactly the pixels the adaptive coder's stripes give, within the bound; the payload
// is version 3, and a version-2 payload holding a token stripe is CORRUPT.
TEST(ImageCodec, TokenStripesDecodeToTheAdaptiveCodersPixels) {
  struct Case {
    uint32_t w, h;
    PixelType t;
    double bound;  // 0: lossless
    int mask;      // 0 none, 1 random, 2 all invalid, 3 one valid, 4 all valid (given, not coded)
    int predictor;
  };
  const Case cases[] = {{40, 30, PixelType::u8, 0.5, 0, -1},    {40, 30, PixelType::u8, 0.06, 1, -1},
                        {40, 30, PixelType::u8, 0, 1, -1},      {17, 9, PixelType::u8, 3.0, 0, int(Predictor::linear)},
                        {1, 1, PixelType::u8, 0.5, 0, -1},      {4097, 3, PixelType::u8, 0.3, 1, -1},
                        {20, 20, PixelType::u8, 0.5, 2, -1},    {20, 20, PixelType::u8, 0.5, 3, -1},
                        {30, 20, PixelType::u16, 0.01, 1, -1},  {30, 20, PixelType::u16, 0, 0, -1},
                        {30, 20, PixelType::u16, 0.5, 4, int(Predictor::linear)}, {24, 40, PixelType::u8, 1.0, 4, -1}};
  Rand r{77};
  for (const Case& c : cases) {
    SCOPED_TRACE(std::to_string(c.w) + "x" + std::to_string(c.h) + " type " + std::to_string(int(c.t)) + " bound " + std::to_string(c.bound));
    const Scene sc = scene(c.w, c.h, 900 + c.w, 0.02);
    std::vector<uint16_t> ints = tangent_map(c.w, c.h, 901 + c.h, 1.0);
    if (c.t == PixelType::u16)
      for (auto& v : ints) v = uint16_t(std::min(65535, v * 257 + int(r.next() % 200)));
    std::vector<uint8_t> mask(size_t(c.w) * c.h, 1);
    for (auto& m : mask) m = c.mask == 1 ? r.uniform() < 0.8 : c.mask == 2 ? 0 : c.mask == 3 ? 0 : 1;
    if (c.mask == 3) mask[mask.size() / 2] = 1;
    Source s;
    s.width = c.w, s.height = c.h, s.ints = ints.data(), s.mask = c.mask ? mask.data() : nullptr;
    Params p;
    p.type = c.t;
    p.lossless = c.bound == 0;
    p.max_error_deg = c.bound == 0 ? 0.5 : c.bound;
    p.predictor = c.predictor;
    p.stripe_rows = c.h > 16 ? 16 : 0;
    p.token_stripes = 1;
    Encoded tok, ada;
    round_trip(s, p, &tok);
    ASSERT_FALSE(tok.payload.empty());
    EXPECT_EQ(tok.payload[0], kPayloadVersionTokens);
    EXPECT_EQ(tok.payload[3] & 1, c.mask == 1 || c.mask == 2 || c.mask == 3 ? 1 : 0) << "an all-valid mask is not coded";
    p.token_stripes = 0;
    ASSERT_TRUE(encode(s, p, ada).ok());
    EXPECT_EQ(tok.max_error_deg, ada.max_error_deg);
    Decoded dt, da;
    ASSERT_TRUE(decode(tok.payload.data(), tok.payload.size(), 2, dt).ok());
    ASSERT_TRUE(decode(ada.payload.data(), ada.payload.size(), 2, da).ok());
    EXPECT_EQ(dt.typed, da.typed);
    EXPECT_EQ(dt.mask, da.mask);
    std::vector<uint8_t> v2 = tok.payload;
    v2[0] = kPayloadVersionLinear;
    EXPECT_EQ(decode(v2.data(), v2.size(), 1, dt).code, UVC_ERROR_CORRUPT);
  }
  // Asked for a payload a 1.3 reader knows (version 2 at most), the encoder writes no token stripe.
  const std::vector<uint16_t> ints = tangent_map(40, 30, 3, 1.0);
  Source s;
  s.width = 40, s.height = 30, s.ints = ints.data();
  Params p;
  p.type = PixelType::u8;
  p.token_stripes = 1;
  p.max_version = kPayloadVersionLinear;
  Encoded e;
  ASSERT_TRUE(encode(s, p, e).ok());
  EXPECT_LE(e.payload[0], kPayloadVersionLinear);
  p.max_version = kPayloadVersion;
  p.predictor = int(Predictor::linear);
  EXPECT_EQ(encode(s, p, e).code, UVC_ERROR_ARGUMENT);
  p.predictor = -1;
  ASSERT_TRUE(encode(s, p, e).ok());
  EXPECT_EQ(e.payload[0], kPayloadVersion);
}

TEST(ImageCodec, SixteenBitFromFloats) {
  const Scene sc = scene(50, 40, 6);
  Params p;
  p.type = PixelType::u16;
  for (double bound : {0.01, 0.1, 1.0}) {
    p.max_error_deg = bound;
    round_trip(source_of(sc), p);
  }
}

TEST(ImageCodec, OddSizesAndDegenerateMasks) {
  for (auto wh : {std::pair<uint32_t, uint32_t>{1, 1}, {17, 9}, {4097, 3}, {3, 200}}) {
    const Scene sc = scene(wh.first, wh.second, 8, 0.05);
    const std::vector<uint16_t> ints = tangent_map(wh.first, wh.second, 8, 1.0);
    for (PixelType t : {PixelType::f16, PixelType::u8}) {
      Params p;
      p.type = t;
      p.max_error_deg = 0.9;
      round_trip(source_of(sc), p);
      Source s;  // no mask: every pixel valid
      s.width = wh.first;
      s.height = wh.second;
      s.ints = ints.data();
      if (t == PixelType::u8) round_trip(s, p);
    }
  }
}

TEST(ImageCodec, AllInvalidSingleValidAndConstantImages) {
  const uint32_t w = 33, h = 21;
  std::vector<float> xyz(size_t(w) * h * 3, std::numeric_limits<float>::quiet_NaN());
  std::vector<uint8_t> mask(size_t(w) * h, 0);
  Source s;
  s.width = w;
  s.height = h;
  s.xyz = xyz.data();
  s.mask = mask.data();
  Params p;
  p.type = PixelType::f16;
  p.max_error_deg = 0.1;
  round_trip(s, p);  // NaN where the mask says "no normal" is fine
  mask[5 * w + 7] = 1;
  xyz[3 * (5 * w + 7)] = 0.6f, xyz[3 * (5 * w + 7) + 1] = 0.0f, xyz[3 * (5 * w + 7) + 2] = -0.8f;
  round_trip(s, p);
  // A constant image costs almost nothing: well below 0.02 bits per pixel.
  const uint32_t cw = 512, ch = 512;
  std::vector<float> c(size_t(cw) * ch * 3);
  for (size_t i = 0; i < size_t(cw) * ch; ++i) c[3 * i] = 0.28f, c[3 * i + 1] = -0.96f, c[3 * i + 2] = 0.0f;
  Source cs;
  cs.width = cw;
  cs.height = ch;
  cs.xyz = c.data();
  for (PixelType t : {PixelType::f32, PixelType::f16, PixelType::u8}) {
    p.type = t;
    p.max_error_deg = t == PixelType::u8 ? 1.0 : 0.1;  // 8 bits cannot hold this vector within 0.1 degrees
    Encoded e;
    round_trip(cs, p, &e);
    EXPECT_LT(e.payload.size() * 8.0 / (cw * ch), 0.02) << int(t);
  }
}

TEST(ImageCodec, AntipodalNeighboursEscapeAndStillHoldTheBound) {
  // A checkerboard of +z and -z: each prediction is opposite its target (the stereographic
  // residual's 1 + z is 0), so pixels escape to their raw output values: exact for float types,
  // the lattice's own rounding for integer ones (it has no exact 0: 127.5 is not a code).
  const uint32_t w = 16, h = 16;
  std::vector<float> xyz(size_t(w) * h * 3, 0.0f);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) xyz[3 * (size_t(y) * w + x) + 2] = ((x + y) & 1) ? -1.0f : 1.0f;
  Source s;
  s.width = w;
  s.height = h;
  s.xyz = xyz.data();
  for (PixelType t : {PixelType::f32, PixelType::f16, PixelType::u8, PixelType::u16}) {
    Params p;
    p.type = t;
    p.max_error_deg = 0.5;
    const double got = round_trip(s, p);
    if (t == PixelType::f32 || t == PixelType::f16) {
      EXPECT_EQ(got, 0.0) << int(t);
    } else {
      const double m = t == PixelType::u8 ? 255.0 : 65535.0;  // x = y = 2 * 128 / 255 - 1
      EXPECT_NEAR(got, std::atan(std::sqrt(2.0) * (1 / m)) * kDegPerRad, 1e-9) << int(t);
    }
  }
}

TEST(ImageCodec, StridedInputIsReadAsDense) {
  const Scene sc = scene(20, 10, 9);
  std::vector<float> wide(size_t(sc.w) * sc.h * 5 + 40, 7.0f);
  for (uint32_t y = 0; y < sc.h; ++y)
    for (uint32_t x = 0; x < sc.w; ++x)
      for (int k = 0; k < 3; ++k) wide[y * (sc.w * 4 + 8) + x * 4 + size_t(k)] = sc.xyz[3 * (y * sc.w + x) + size_t(k)];
  Source s = source_of(sc);
  Source t = s;
  t.xyz = wide.data();
  t.pixel_stride = 4;
  t.row_stride = sc.w * 4 + 8;
  Params p;
  p.type = PixelType::f16;
  p.max_error_deg = 0.3;
  Encoded a, b;
  ASSERT_TRUE(encode(s, p, a).ok());
  ASSERT_TRUE(encode(t, p, b).ok());
  EXPECT_EQ(a.payload, b.payload);
}

TEST(ImageCodec, SameBytesForAnyThreadCount) {
  const Scene sc = scene(300, 200, 10);
  const std::vector<uint16_t> ints = tangent_map(300, 200, 11, 1.0);
  for (PixelType t : {PixelType::f16, PixelType::u8}) {
    Source s = source_of(sc);
    if (t == PixelType::u8) s.ints = ints.data(), s.mask = nullptr;
    Params p;
    p.type = t;
    p.max_error_deg = 0.5;
    p.stripe_rows = 16;
    std::vector<uint8_t> first;
    Decoded d1;
    for (int threads : {1, 2, 7}) {
      p.threads = threads;
      Encoded e;
      ASSERT_TRUE(encode(s, p, e).ok());
      if (first.empty()) {
        first = e.payload;
        ASSERT_TRUE(decode(e.payload.data(), e.payload.size(), 1, d1).ok());
      }
      EXPECT_EQ(e.payload, first) << threads;
      Decoded d;
      ASSERT_TRUE(decode(first.data(), first.size(), threads, d).ok());
      EXPECT_EQ(d.typed, d1.typed) << threads;
    }
  }
}

TEST(ImageCodec, BadInputAndArguments) {
  Scene sc = scene(10, 10, 12);
  Params p;
  p.type = PixelType::f16;
  p.max_error_deg = 0.5;
  Encoded e;
  size_t bad = 0;
  while (!sc.mask[bad]) ++bad;
  sc.xyz[3 * bad + 1] = std::numeric_limits<float>::infinity();
  Status st = encode(source_of(sc), p, e);
  EXPECT_EQ(st.code, UVC_ERROR_INPUT);
  EXPECT_NE(st.message.find(std::to_string(bad % 10) + "," + std::to_string(bad / 10)), std::string::npos) << st.message;
  sc.xyz[3 * bad] = sc.xyz[3 * bad + 1] = sc.xyz[3 * bad + 2] = 0.0f;  // zero length
  EXPECT_EQ(encode(source_of(sc), p, e).code, UVC_ERROR_INPUT);
  sc = scene(10, 10, 12);
  Source s = source_of(sc);
  for (double b : {0.0, -1.0, 90.0, std::nan("")}) {
    p.max_error_deg = b;
    EXPECT_EQ(encode(s, p, e).code, UVC_ERROR_ARGUMENT) << b;
  }
  p.max_error_deg = 0.5;
  p.lossless = true;  // lossless needs an integer type
  EXPECT_EQ(encode(s, p, e).code, UVC_ERROR_ARGUMENT);
  p.lossless = false;
  Source z = s;
  z.width = 0;
  EXPECT_EQ(encode(z, p, e).code, UVC_ERROR_ARGUMENT);
  z = s;
  z.pixel_stride = 2;
  EXPECT_EQ(encode(z, p, e).code, UVC_ERROR_ARGUMENT);
  p.threads = 0;
  EXPECT_EQ(encode(s, p, e).code, UVC_ERROR_ARGUMENT);
}

// Every prefix fails cleanly, so does a trailing byte, and every single bit flip either fails or
// decodes to an image of the declared size; nothing reads out of bounds (run under ASan in CI).
TEST(ImageCodec, DecoderSurvivesEveryPrefixAndBitFlip) {
  const Scene sc = scene(12, 10, 13, 0.05);
  const std::vector<uint16_t> ints = tangent_map(12, 10, 14, 1.0);
  for (int k = 0; k < 4; ++k) {
    const PixelType t = k == 0 ? PixelType::f32 : k == 1 ? PixelType::f16 : PixelType::u8;
    Source s = source_of(sc);
    if (t == PixelType::u8) s.ints = ints.data();
    Params p;
    p.type = t;
    p.max_error_deg = 0.4;
    p.stripe_rows = 4;
    if (t == PixelType::u8) p.predictor = int(Predictor::linear);  // its taps are the stripes' first bytes
    p.token_stripes = k == 3 ? 1 : 0;                                // and as token stripes
    Encoded e;
    ASSERT_TRUE(encode(s, p, e).ok());
    Decoded d;
    for (size_t n = 0; n < e.payload.size(); ++n) {
      const Status st = decode(e.payload.data(), n, 1, d);
      EXPECT_FALSE(st.ok()) << "prefix " << n;
      EXPECT_TRUE(st.code == UVC_ERROR_TRUNCATED || st.code == UVC_ERROR_CORRUPT || st.code == UVC_ERROR_UNSUPPORTED) << n;
      EXPECT_TRUE(d.xyz.empty()) << "no partial output";
    }
    std::vector<uint8_t> longer = e.payload;
    longer.push_back(0);
    EXPECT_EQ(decode(longer.data(), longer.size(), 1, d).code, UVC_ERROR_CORRUPT);
    for (size_t bit = 0; bit < e.payload.size() * 8; ++bit) {
      std::vector<uint8_t> f = e.payload;
      f[bit / 8] ^= uint8_t(1u << (bit % 8));
      const Status st = decode(f.data(), f.size(), 2, d);
      if (st.ok()) {
        EXPECT_EQ(d.xyz.size(), size_t(d.width) * d.height * 3);
        EXPECT_LE(size_t(d.width) * d.height, size_t(kMaxDecisionsPerByte) * (f.size() + kSlack));
      }
    }
  }
}

TEST(ImageCodec, RandomStripeBytesAfterAValidHeaderNeverCrash) {
  // A valid payload of each mode and coder (one stripe) with its last 40 bytes but one random:
  // decode fails cleanly or gives an image of the declared size.
  const Scene sc = scene(24, 20, 15, 0.05);
  const std::vector<uint16_t> ints = tangent_map(24, 20, 16, 1.0);
  Rand r{99};
  for (int k = 0; k < 3; ++k) {  // f16, u8 as a range-coder stream, u8 as a token stripe
    const PixelType t = k == 0 ? PixelType::f16 : PixelType::u8;
    Source s = source_of(sc);
    if (t == PixelType::u8) s.ints = ints.data();
    Params p;
    p.type = t;
    p.max_error_deg = 0.3;
    p.token_stripes = k == 2 ? 1 : 0;
    Encoded e;
    ASSERT_TRUE(encode(s, p, e).ok());
    Decoded d;
    ASSERT_TRUE(decode(e.payload.data(), e.payload.size(), 1, d).ok());
    for (int trial = 0; trial < 300; ++trial) {
      std::vector<uint8_t> f = e.payload;
      const size_t from = f.size() > 40 ? f.size() - 40 : 0;
      for (size_t i = from + 1; i < f.size(); ++i) f[i] = uint8_t(r.next());
      const Status st = decode(f.data(), f.size(), 1, d);
      if (st.ok()) {
        EXPECT_EQ(d.typed.size(), size_t(24) * 20 * 3 * size_t(pixel_bytes(t)));
      }
    }
  }
}

TEST(ImageCodec, HugeDeclaredSizesAreRejectedBeforeAllocation) {
  // version 1, f16, tangent mode, mask, 2^24 x 2^24, one stripe of 2^24 rows, max error 0: a few
  // bytes that declare 2^48 pixels.
  std::vector<uint8_t> b = {1, 1, 0, 1, 0x80, 0x80, 0x80, 0x08, 0x80, 0x80, 0x80, 0x08, 0x80, 0x80, 0x80, 0x08};
  for (int i = 0; i < 8; ++i) b.push_back(0);
  b.push_back(6);
  for (int i = 0; i < 6; ++i) b.push_back(0);
  Decoded d;
  const Status st = decode(b.data(), b.size(), 1, d);
  EXPECT_EQ(st.code, UVC_ERROR_CORRUPT) << st.message;
  EXPECT_NE(st.message.find("more pixels than its bytes can hold"), std::string::npos) << st.message;
}

#ifdef UVC_HAVE_DATAGEN

TEST(ImageDatagen, TangentMapsAreSeededAndCodeWithinTheBound) {
  uvc::datagen::TangentMap tp;
  tp.width = 80;
  tp.height = 60;
  tp.grain_steps = 0.8;
  const std::vector<uint8_t> a = uvc::datagen::tangent_map(3, tp), b = uvc::datagen::tangent_map(3, tp), c = uvc::datagen::tangent_map(4, tp);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  ASSERT_EQ(a.size(), size_t(80) * 60 * 3);
  tp.width = 0;
  EXPECT_THROW(uvc::datagen::tangent_map(3, tp), std::invalid_argument);
  tp.width = 80;
  tp.grain_steps = -1;
  EXPECT_THROW(uvc::datagen::tangent_map(3, tp), std::invalid_argument);
  std::vector<uint16_t> ints(a.begin(), a.end());
  Source s;
  s.width = 80;
  s.height = 60;
  s.ints = ints.data();
  Params p;
  p.type = PixelType::u8;
  p.max_error_deg = 0.94;
  round_trip(s, p);
  p.lossless = true;
  EXPECT_EQ(round_trip(s, p), 0.0);
}

TEST(ImageDatagen, RenderPassHasBackgroundAndViewerFacingUnitNormals) {
  uvc::datagen::RenderPass rp;
  rp.width = 96;
  rp.height = 54;
  const uvc::datagen::RenderPassImage img = uvc::datagen::render_pass(5, rp);
  ASSERT_EQ(img.xyz.size(), size_t(96) * 54 * 3);
  size_t valid = 0;
  for (size_t i = 0; i < img.mask.size(); ++i) {
    const dvec3 n(img.xyz[3 * i], img.xyz[3 * i + 1], img.xyz[3 * i + 2]);
    if (!img.mask[i]) {
      EXPECT_EQ(n, dvec3(0, 0, 0)) << i;
      continue;
    }
    ++valid;
    EXPECT_NEAR(glm::length(n), 1.0, 1e-6) << i;
    EXPECT_GE(n.z, 0.0) << i;
  }
  EXPECT_GT(valid, img.mask.size() / 5);
  EXPECT_LT(valid, img.mask.size() * 9 / 10);
  EXPECT_EQ(uvc::datagen::render_pass(5, rp).xyz, img.xyz);
  Source s;
  s.width = rp.width;
  s.height = rp.height;
  s.xyz = img.xyz.data();
  s.mask = img.mask.data();
  Params p;
  p.type = PixelType::f16;
  p.max_error_deg = 0.06;
  round_trip(s, p);
}
#endif
