// The image layout (format/SPEC.md section 23) through the C API: round trips of every pixel type
// and channel scheme (alpha, flip-y, windows), the bound at every written pixel, odd sizes, all
// background, all NaN, a single valid pixel, every prefix and bit flip rejected, the same bytes for
// 1, 2 and 7 threads, argument errors, unknown layout ids, and the golden files of tests/golden/1.1.
#include "image/half.hpp"
#include "internal/bytes.hpp"
#include "image/image_file.hpp"
#include "internal/container.hpp"
#include "splitmix.hpp"
#include "support/image_files.hpp"

#include <uvc/uvc.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using uvc::detail::image::float_to_half;
using uvc::detail::image::half_to_float;

namespace {

using uvc_test::decode;
using uvc_test::vsize;
using Dec = uvc_test::Decoded;

using uvc_test::Rand;

bool is_code(uint32_t t) { return t == UVC_PIXEL_U8 || t == UVC_PIXEL_U16; }
double top(uint32_t t) { return t == UVC_PIXEL_U8 ? 255.0 : 65535.0; }

void put(uint8_t* p, double v, uint32_t t) {  // v: a code for U8/U16, else the value
  if (t == UVC_PIXEL_U8) p[0] = uint8_t(v);
  else if (t == UVC_PIXEL_U16) uvc::detail::store_le(p, uint16_t(v), 2);
  else if (t == UVC_PIXEL_F16) uvc::detail::store_le(p, float_to_half(float(v)), 2);
  else {
    const float f = float(v);
    std::memcpy(p, &f, 4);
  }
}
double get(const uint8_t* p, uint32_t t) {
  if (t == UVC_PIXEL_U8) return p[0];
  if (t == UVC_PIXEL_U16) return double(uvc::detail::load_le(p, 2));
  if (t == UVC_PIXEL_F16) return half_to_float(uint16_t(uvc::detail::load_le(p, 2)));
  float f;
  std::memcpy(&f, p, 4);
  return f;
}
double comp(const uint8_t* p, uint32_t t) { return is_code(t) ? 2.0 * get(p, t) / top(t) - 1.0 : get(p, t); }

struct Img {
  uvc_image_desc d;
  std::vector<uint8_t> values, mask;
  int nb() const { return 3 + int(d.alpha); }
  uint8_t* at(size_t p) { return values.data() + p * size_t(nb()) * vsize(d.pixel_type); }
  const uint8_t* at(size_t p) const { return values.data() + p * size_t(nb()) * vsize(d.pixel_type); }
};

// A smooth field with some noise; background where `hole(x, y)`, holding `bg` (a value per channel).
Img make(uint32_t w, uint32_t h, uint32_t type, uint64_t seed, bool alpha = false, double hole_share = 0.3,
         double bg = 0.0) {
  Img m;
  uvc_image_desc_init(&m.d);
  m.d.width = w;
  m.d.height = h;
  m.d.pixel_type = type;
  m.d.alpha = alpha ? 1 : 0;
  m.values.assign(size_t(w) * h * size_t(m.nb()) * vsize(type), 0);
  m.mask.assign(size_t(w) * h, 1);
  Rand r{seed};
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const size_t p = size_t(y) * w + x;
      uint8_t* o = m.at(p);
      if (r.uniform() < hole_share) {
        m.mask[p] = 0;
        for (int c = 0; c < m.nb(); ++c) put(o + size_t(c) * vsize(type), bg, type);
        continue;
      }
      double n[3] = {0.4 * std::sin(0.11 * x + 0.3 * y) + 0.02 * (r.uniform() - 0.5), 0.4 * std::cos(0.07 * y - 0.2 * x), 1.0};
      const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (int c = 0; c < 3; ++c) {
        const double v = n[c] / l;
        put(o + size_t(c) * vsize(type), is_code(type) ? std::nearbyint((v + 1) * 0.5 * top(type)) : v, type);
      }
      if (alpha) put(o + 3 * vsize(type), is_code(type) ? top(type) : 1.0, type);
    }
  return m;
}

uvc_image_params params(double bound, bool lossless = false, uint32_t threads = 1) {
  uvc_image_params p;
  uvc_image_params_init(&p);
  p.max_error_deg = bound;
  p.lossless = lossless ? 1 : 0;
  p.threads = threads;
  return p;
}

std::vector<uint8_t> encode(const Img& m, const uvc_image_params& p, const std::vector<uint8_t>& meta = {}) {
  size_t need = 0;
  uvc_status st;
  const size_t stride = size_t(m.nb()) * vsize(m.d.pixel_type);
  uvc_code c = uvc_image_encode(&m.d, m.values.data(), stride, 0, m.mask.data(), &p, meta.empty() ? nullptr : meta.data(), meta.size(), nullptr, 0,
                                &need, &st);
  EXPECT_EQ(c, UVC_ERROR_BUFFER_TOO_SMALL) << st.message;
  std::vector<uint8_t> out(need);
  size_t written = 0;
  c = uvc_image_encode(&m.d, m.values.data(), stride, 0, m.mask.data(), &p, meta.empty() ? nullptr : meta.data(), meta.size(), out.data(), out.size(),
                       &written, &st);
  EXPECT_EQ(c, UVC_OK) << st.message;
  EXPECT_EQ(written, need);
  return out;
}


// The largest angle, over the pixels with a normal, between the source (normalized in double) and
// what decode wrote in the pixel type; -1 when a pixel without a normal did not come back as held.
double check_round_trip(const Img& m, const Dec& d) {
  const uint32_t t = m.d.pixel_type;
  const size_t n = m.mask.size(), vb = vsize(t), step = size_t(m.nb()) * vb;
  double mx = 0;
  for (size_t p = 0; p < n; ++p) {
    const uint8_t* s = m.at(p);
    const uint8_t* g = d.values.data() + p * step;
    if ((m.mask[p] != 0) != (d.mask[p] != 0)) return -1;
    if (!m.mask[p]) {
      if (std::memcmp(s, g, step) != 0) return -1;  // as held, bit for bit
      for (int c = 0; c < 3; ++c)
        if (d.xyz[3 * p + size_t(c)] != 0.0f) return -1;
      continue;
    }
    if (m.d.alpha && std::memcmp(s + 3 * vb, g + 3 * vb, vb) != 0) return -1;
    double a[3], b[3];
    for (int c = 0; c < 3; ++c) a[c] = comp(s + size_t(c) * vb, t), b[c] = comp(g + size_t(c) * vb, t);
    for (int c = 0; c < 3; ++c)
      if (float(b[c]) != d.xyz[3 * p + size_t(c)]) return -1;  // xyz is the written value as float
    // As the encoder measures (atan of |a x b| / <a, b>, a normalized in double): the largest
    // equals the declared maximum but for its headroom.
    const double l = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (double& c : a) c /= l;
    const double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    if (!(dot > 0)) return 180.0;
    const double cx = a[1] * b[2] - b[1] * a[2], cy = a[2] * b[0] - b[2] * a[0], cz = a[0] * b[1] - b[0] * a[1];
    mx = std::max(mx, std::atan(std::sqrt(cx * cx + cy * cy + cz * cz) / dot) * (180.0 / M_PI));
  }
  return mx;
}

void expect_round_trip(const Img& m, double bound, bool lossless = false) {
  const std::vector<uint8_t> f = encode(m, params(bound, lossless));
  Dec d;
  ASSERT_EQ(decode(f, d), UVC_OK);
  const double e = check_round_trip(m, d);
  ASSERT_GE(e, 0.0) << "a pixel without a normal, the mask, xyz or alpha did not come back";
  EXPECT_LE(e, d.d.max_error_deg);
  if (!lossless) {
    EXPECT_LE(d.d.max_error_deg, bound);
  }
  if (lossless) {
    EXPECT_EQ(d.values, m.values);
    EXPECT_EQ(d.d.lossless, 1u);
  }
  uvc_info info;
  info.struct_size = sizeof info;
  uvc_status st;
  ASSERT_EQ(uvc_inspect(f.data(), f.size(), &info, &st), UVC_OK) << st.message;
  EXPECT_EQ(info.layout, uint32_t(UVC_LAYOUT_IMAGE));
  EXPECT_EQ(info.codec, uint32_t(UVC_CODEC_IMAGE));
  EXPECT_EQ(info.quantizer, uint32_t(UVC_QUANTIZER_IMAGE_GRID));
  EXPECT_EQ(info.format_minor, 1u);
  EXPECT_EQ(info.count, uint64_t(m.d.width) * m.d.height);
  EXPECT_EQ(info.image_width, m.d.width);
  EXPECT_EQ(info.image_height, m.d.height);
  uint64_t invalid = 0;
  for (uint8_t v : m.mask) invalid += v ? 0 : 1;
  EXPECT_EQ(info.invalid_count, invalid);
  EXPECT_EQ(info.max_error_deg, d.d.max_error_deg);
}

const uint32_t kTypes[4] = {UVC_PIXEL_F32, UVC_PIXEL_F16, UVC_PIXEL_U8, UVC_PIXEL_U16};

}  // namespace

TEST(ImageFile, EveryPixelTypeRoundTrips) {
  for (uint32_t t : kTypes)
    for (bool alpha : {false, true}) {
      SCOPED_TRACE("type " + std::to_string(t) + (alpha ? " with alpha" : ""));
      expect_round_trip(make(37, 23, t, 10 + t, alpha), t == UVC_PIXEL_U8 ? 0.5 : 0.06);
    }
}

TEST(ImageFile, LosslessCodesComeBackBitForBit) {
  expect_round_trip(make(31, 17, UVC_PIXEL_U8, 3, true), 0.0, true);
  expect_round_trip(make(31, 17, UVC_PIXEL_U16, 4), 0.0, true);
}

TEST(ImageFile, BackgroundAsHeld) {
  // One value for all (NaN, a colour), or per pixel (mixed): restored bit for bit.
  expect_round_trip(make(20, 10, UVC_PIXEL_F32, 5, false, 0.4, std::numeric_limits<double>::quiet_NaN()), 0.1);
  expect_round_trip(make(20, 10, UVC_PIXEL_U8, 6, true, 0.4, 77), 0.5);
  Img m = make(20, 10, UVC_PIXEL_F16, 7, false, 0.4, 0.0);
  int k = 0;
  for (size_t p = 0; p < m.mask.size(); ++p)
    if (!m.mask[p]) {
      put(m.at(p) + 2 * (k % 3), k % 2 ? std::numeric_limits<double>::quiet_NaN() : -0.25, UVC_PIXEL_F16);
      ++k;
    }
  expect_round_trip(m, 0.1);
  Dec d;
  ASSERT_EQ(decode(encode(m, params(0.1)), d), UVC_OK);
  EXPECT_EQ(d.d.background, 1u);
}

TEST(ImageFile, WindowsConventionsAndNamesAreKept) {
  Img m = make(9, 7, UVC_PIXEL_F16, 8);
  m.d.x = -3;
  m.d.y = 5;
  m.d.full_x = 0;
  m.d.full_y = 0;
  m.d.full_width = 32;
  m.d.full_height = 20;
  m.d.space = UVC_SPACE_WORLD;
  m.d.flags = UVC_IMAGE_FLIP_Y;
  m.d.part = 2;
  std::snprintf(m.d.layer, sizeof m.d.layer, "N");
  const char* names[3] = {"N.x", "N.y", "N.z"};
  for (int c = 0; c < 3; ++c) std::snprintf(m.d.channels[c], UVC_IMAGE_NAME_MAX, "%s", names[c]);
  const std::vector<uint8_t> meta = {1, 2, 3, 4, 5};
  const std::vector<uint8_t> f = encode(m, params(0.05), meta);
  Dec d;
  ASSERT_EQ(decode(f, d), UVC_OK);
  EXPECT_EQ(d.d.x, -3);
  EXPECT_EQ(d.d.y, 5);
  EXPECT_EQ(d.d.full_width, 32u);
  EXPECT_EQ(d.d.full_height, 20u);
  EXPECT_EQ(d.d.space, uint32_t(UVC_SPACE_WORLD));
  EXPECT_EQ(d.d.flags, uint32_t(UVC_IMAGE_FLIP_Y));
  EXPECT_EQ(d.d.part, 2u);
  EXPECT_STREQ(d.d.layer, "N");
  for (int c = 0; c < 3; ++c) EXPECT_STREQ(d.d.channels[c], names[c]);
  std::vector<uint8_t> got(16);
  size_t size = 0;
  uvc_status st;
  ASSERT_EQ(uvc_image_inspect(f.data(), f.size(), &d.d, got.data(), got.size(), &size, &st), UVC_OK);
  got.resize(size);
  EXPECT_EQ(got, meta);
  ASSERT_EQ(uvc_image_inspect(f.data(), f.size(), &d.d, got.data(), 2, &size, &st), UVC_ERROR_BUFFER_TOO_SMALL);
  // An image without a display window given takes its data window.
  Img plain = make(5, 4, UVC_PIXEL_F32, 9);
  plain.d.x = 7;
  ASSERT_EQ(decode(encode(plain, params(0.1)), d), UVC_OK);
  EXPECT_EQ(d.d.full_x, 7);
  EXPECT_EQ(d.d.full_width, 5u);
}

TEST(ImageFile, OddSizesAndEdgeMasks) {
  for (auto wh : {std::pair<uint32_t, uint32_t>{1, 1}, {17, 9}, {4097, 3}})
    for (uint32_t t : kTypes) {
      SCOPED_TRACE(std::to_string(wh.first) + "x" + std::to_string(wh.second) + " type " + std::to_string(t));
      expect_round_trip(make(wh.first, wh.second, t, 20 + t, false, 0.2), t == UVC_PIXEL_U8 ? 0.5 : 0.06);
    }
  // All background (0), all NaN, a single valid pixel.
  expect_round_trip(make(13, 5, UVC_PIXEL_F32, 1, false, 1.0, 0.0), 0.1);
  expect_round_trip(make(13, 5, UVC_PIXEL_F16, 2, false, 1.0, std::numeric_limits<double>::quiet_NaN()), 0.1);
  Img one = make(13, 5, UVC_PIXEL_U8, 3, false, 1.0, 0.0);
  put(one.at(40), 128, UVC_PIXEL_U8), put(one.at(40) + 1, 100, UVC_PIXEL_U8), put(one.at(40) + 2, 250, UVC_PIXEL_U8);
  one.mask[40] = 1;
  expect_round_trip(one, 0.5);
  Dec d;
  ASSERT_EQ(decode(encode(make(13, 5, UVC_PIXEL_F32, 1, false, 1.0, 0.0), params(0.1)), d), UVC_OK);
  EXPECT_EQ(d.d.valid_count, 0u);
  EXPECT_EQ(d.d.max_error_deg, 0.0);
}

TEST(ImageFile, SameBytesForAnyThreadCount) {
  const Img m = make(600, 480, UVC_PIXEL_F16, 30);  // about 2^18 pixels: several stripes
  const std::vector<uint8_t> one = encode(m, params(0.06, false, 1));
  EXPECT_EQ(encode(m, params(0.06, false, 2)), one);
  EXPECT_EQ(encode(m, params(0.06, false, 7)), one);
  Dec d1, d7;
  ASSERT_EQ(decode(one, d1, 1), UVC_OK);
  ASSERT_EQ(decode(one, d7, 7), UVC_OK);
  EXPECT_EQ(d1.values, d7.values);
}

TEST(ImageFile, EveryPrefixAndBitFlipIsRejected) {
  Img m = make(6, 5, UVC_PIXEL_U8, 40, true, 0.3, 9);
  const std::vector<uint8_t> f = encode(m, params(0.5), {'m', 'e', 't', 'a'});
  Dec d;
  for (size_t n = 0; n < f.size(); ++n) {
    const std::vector<uint8_t> cut(f.begin(), f.begin() + long(n));
    ASSERT_NE(decode(cut, d), UVC_OK) << "prefix of " << n << " bytes";
  }
  for (size_t i = 0; i < f.size(); ++i)
    for (int b = 0; b < 8; ++b) {
      std::vector<uint8_t> g = f;
      g[i] ^= uint8_t(1 << b);
      const uvc_code c = decode(g, d);
      ASSERT_NE(c, UVC_OK) << "bit " << b << " of byte " << i;
      uvc_info info;
      info.struct_size = sizeof info;
      ASSERT_NE(uvc_inspect(g.data(), g.size(), &info, nullptr), UVC_OK) << "bit " << b << " of byte " << i;
    }
}

TEST(ImageFile, VectorsThroughTheSetFunctions) {
  const Img m = make(11, 6, UVC_PIXEL_F32, 50);
  const std::vector<uint8_t> f = encode(m, params(0.1));
  Dec d;
  ASSERT_EQ(decode(f, d), UVC_OK);
  std::vector<float> v(11 * 6 * 4, 5.0f);
  uvc_status st;
  ASSERT_EQ(uvc_decode(f.data(), f.size(), v.data(), 16, 66, &st), UVC_OK) << st.message;
  for (size_t p = 0; p < 66; ++p)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(v[4 * p + size_t(c)], d.xyz[3 * p + size_t(c)]);
  EXPECT_EQ(uvc_decode(f.data(), f.size(), v.data(), 16, 65, &st), UVC_ERROR_BUFFER_TOO_SMALL);
  std::vector<uint64_t> perm(66, 99);
  ASSERT_EQ(uvc_file_order(f.data(), f.size(), d.xyz.data(), 66, 12, perm.data(), &st), UVC_OK);
  for (size_t i = 0; i < 66; ++i) EXPECT_EQ(perm[i], i);
  // A caller built before the 1.1 fields: accepted, the new fields left alone.
  uvc_info info;
  std::memset(&info, 0x5A, sizeof info);
  info.struct_size = UVC_INFO_SIZE_1_0;
  ASSERT_EQ(uvc_inspect(f.data(), f.size(), &info, &st), UVC_OK) << st.message;
  EXPECT_EQ(info.count, 66u);
  EXPECT_EQ(info.image_width, 0x5A5A5A5Au);
}

TEST(ImageFile, BadArgumentsHaveClearCodes) {
  Img m = make(4, 3, UVC_PIXEL_F32, 60);
  const uvc_image_params p = params(0.1);
  std::vector<uint8_t> out(1 << 16);
  size_t w = 0;
  uvc_status st;
  auto enc = [&](const uvc_image_desc* d, const void* px, size_t ps, const uvc_image_params* pp) {
    return uvc_image_encode(d, px, ps, 0, m.mask.data(), pp, nullptr, 0, out.data(), out.size(), &w, &st);
  };
  EXPECT_EQ(enc(nullptr, m.values.data(), 12, &p), UVC_ERROR_ARGUMENT);
  EXPECT_EQ(enc(&m.d, nullptr, 12, &p), UVC_ERROR_ARGUMENT);
  EXPECT_EQ(enc(&m.d, m.values.data(), 11, &p), UVC_ERROR_ARGUMENT);
  EXPECT_EQ(enc(&m.d, m.values.data(), 12, nullptr), UVC_ERROR_ARGUMENT);
  EXPECT_EQ(uvc_image_encode(&m.d, m.values.data(), 12, 0, nullptr, &p, nullptr, 0, out.data(), out.size(), nullptr, &st), UVC_ERROR_ARGUMENT);
  EXPECT_EQ(uvc_image_encode(&m.d, m.values.data(), 12, 0, nullptr, &p, nullptr, 3, out.data(), out.size(), &w, &st), UVC_ERROR_ARGUMENT);
  EXPECT_EQ(uvc_image_encode(&m.d, m.values.data(), 12, 20, nullptr, &p, nullptr, 0, out.data(), out.size(), &w, &st), UVC_ERROR_ARGUMENT);
  uvc_image_desc d = m.d;
  d.struct_size = 8;
  EXPECT_EQ(enc(&d, m.values.data(), 12, &p), UVC_ERROR_ARGUMENT);
  for (auto change : {+[](uvc_image_desc& x) { x.width = 0; }, +[](uvc_image_desc& x) { x.height = (1u << 24) + 1; },
                      +[](uvc_image_desc& x) { x.pixel_type = 4; }, +[](uvc_image_desc& x) { x.space = 3; },
                      +[](uvc_image_desc& x) { x.flags = 8; }, +[](uvc_image_desc& x) { x.alpha = 2; },
                      +[](uvc_image_desc& x) { x.channels[1][0] = 0; }, +[](uvc_image_desc& x) { std::memset(x.channels[2], 'a', UVC_IMAGE_NAME_MAX); },
                      +[](uvc_image_desc& x) { x.full_width = 3; }}) {
    d = m.d;
    change(d);
    EXPECT_EQ(enc(&d, m.values.data(), 12, &p), UVC_ERROR_ARGUMENT) << st.message;
  }
  for (double bound : {0.0, -1.0, 90.0, std::numeric_limits<double>::quiet_NaN()}) {
    const uvc_image_params q = params(bound);
    EXPECT_EQ(enc(&m.d, m.values.data(), 12, &q), UVC_ERROR_ARGUMENT) << bound;
  }
  const uvc_image_params lossless = params(0.1, true);
  EXPECT_EQ(enc(&m.d, m.values.data(), 12, &lossless), UVC_ERROR_ARGUMENT);  // floats have no lossless mode
  Img bad = m;
  bad.mask[0] = 1;
  put(bad.at(0), std::numeric_limits<double>::quiet_NaN(), UVC_PIXEL_F32);
  EXPECT_EQ(enc(&bad.d, bad.values.data(), 12, &p), UVC_ERROR_INPUT);
  Img alpha = make(4, 3, UVC_PIXEL_U8, 61, true, 0.0);
  put(alpha.at(5) + 3, 10, UVC_PIXEL_U8);
  EXPECT_EQ(uvc_image_encode(&alpha.d, alpha.values.data(), 4, 0, nullptr, &p, nullptr, 0, out.data(), out.size(), &w, &st), UVC_ERROR_INPUT);
  EXPECT_NE(std::string(st.message).find("alpha"), std::string::npos) << st.message;
  ASSERT_EQ(enc(&m.d, m.values.data(), 12, &p), UVC_OK) << st.message;
  const size_t need = w;
  EXPECT_EQ(uvc_image_encode(&m.d, m.values.data(), 12, 0, m.mask.data(), &p, nullptr, 0, out.data(), need - 1, &w, &st), UVC_ERROR_BUFFER_TOO_SMALL);
  EXPECT_EQ(w, need);
  // Decoding: buffers, non-image files, struct sizes.
  const std::vector<uint8_t> f(out.begin(), out.begin() + long(need));
  std::vector<float> xyz(12 * 3);
  EXPECT_EQ(uvc_image_decode(f.data(), f.size(), xyz.data(), nullptr, nullptr, 11, 1, &st), UVC_ERROR_BUFFER_TOO_SMALL);
  EXPECT_EQ(uvc_image_decode(f.data(), f.size(), xyz.data(), nullptr, nullptr, 12, 1, &st), UVC_OK);
  EXPECT_EQ(uvc_image_decode(nullptr, 5, xyz.data(), nullptr, nullptr, 12, 1, &st), UVC_ERROR_ARGUMENT);
  uvc_image_desc got;
  uvc_image_desc_init(&got);
  got.struct_size = 4;
  EXPECT_EQ(uvc_image_inspect(f.data(), f.size(), &got, nullptr, 0, nullptr, &st), UVC_ERROR_ARGUMENT);
  uvc_image_desc_init(&got);
  const float v[6] = {0, 0, 1, 1, 0, 0};
  uvc_encode_params sp;
  uvc_encode_params_init(&sp);
  std::vector<uint8_t> set(uvc_encode_bound(2, &sp));
  ASSERT_EQ(uvc_encode(v, 2, 12, &sp, set.data(), set.size(), &w, nullptr, &st), UVC_OK);
  EXPECT_EQ(uvc_image_inspect(set.data(), w, &got, nullptr, 0, nullptr, &st), UVC_ERROR_UNSUPPORTED);
  EXPECT_NE(std::string(st.message).find("not an image"), std::string::npos) << st.message;
}

using uvc_test::with_header_byte;

TEST(ImageFile, UnknownLayoutsAndPairingsAreUnsupported) {
  const std::vector<uint8_t> img = encode(make(5, 4, UVC_PIXEL_F32, 70), params(0.1));
  const float v[6] = {0, 0, 1, 1, 0, 0};
  uvc_encode_params sp;
  uvc_encode_params_init(&sp);
  std::vector<uint8_t> set(uvc_encode_bound(2, &sp));
  size_t w = 0;
  ASSERT_EQ(uvc_encode(v, 2, 12, &sp, set.data(), set.size(), &w, nullptr, nullptr), UVC_OK);
  set.resize(w);
  uvc_info info;
  info.struct_size = sizeof info;
  uvc_status st;
  for (uint8_t layout : {uint8_t(1), uint8_t(2), uint8_t(3), uint8_t(255)})  // a set codec with another layout
    EXPECT_EQ(uvc_inspect(with_header_byte(set, 12, layout).data(), set.size(), &info, &st), UVC_ERROR_UNSUPPORTED) << int(layout);
  for (uint8_t layout : {uint8_t(0), uint8_t(2), uint8_t(3)})  // the image codec with another layout (I1)
    EXPECT_EQ(uvc_inspect(with_header_byte(img, 12, layout).data(), img.size(), &info, &st), UVC_ERROR_UNSUPPORTED) << int(layout);
  for (uint8_t codec : {uint8_t(3), uint8_t(4), uint8_t(200)})
    EXPECT_EQ(uvc_inspect(with_header_byte(img, 13, codec).data(), img.size(), &info, &st), UVC_ERROR_UNSUPPORTED) << int(codec);
  EXPECT_EQ(uvc_inspect(with_header_byte(img, 14, 4).data(), img.size(), &info, &st), UVC_ERROR_UNSUPPORTED);  // I2
  EXPECT_EQ(uvc_inspect(with_header_byte(img, 15, 8).data(), img.size(), &info, &st), UVC_ERROR_CORRUPT);      // I3
  EXPECT_EQ(uvc_inspect(img.data(), img.size(), &info, &st), UVC_OK);
}

// ---- golden files (tests/golden/1.1): tiny images, their bytes and their expected decodes ------

namespace {

const fs::path kGolden = fs::path(UVC_SOURCE_DIR) / "tests" / "golden" / "1.1";

struct Golden {
  std::string name;
  Img img;
  uvc_image_params p;
  std::vector<uint8_t> meta;
};

// The sources of the golden files; make_golden.sh writes them with UVC_WRITE_GOLDEN=1.
std::vector<Golden> golden_sources() {
  std::vector<Golden> g;
  {  // 8-bit with alpha: one pixel without a normal keeps its colour
    Golden x{"image-u8-alpha", make(3, 2, UVC_PIXEL_U8, 101, true, 0.0), params(0.5), {}};
    uint8_t* px = x.img.at(4);
    px[0] = 7, px[1] = 8, px[2] = 9, px[3] = 0;
    x.img.mask[4] = 0;
    g.push_back(x);
  }
  {  // half, data window inside a larger display window, flip-y, N.x/N.y/N.z, attributes
    Golden x{"image-f16-window", make(4, 3, UVC_PIXEL_F16, 102, false, 0.25), params(0.06), {}};
    x.img.d.x = 2, x.img.d.y = 1, x.img.d.full_width = 8, x.img.d.full_height = 6;
    x.img.d.flags = UVC_IMAGE_FLIP_Y;
    x.img.d.space = UVC_SPACE_WORLD;
    std::snprintf(x.img.d.layer, sizeof x.img.d.layer, "N");
    const char* names[3] = {"N.x", "N.y", "N.z"};
    for (int c = 0; c < 3; ++c) std::snprintf(x.img.d.channels[c], UVC_IMAGE_NAME_MAX, "%s", names[c]);
    const std::string blob = std::string("\1\0\0\0\x0a\0\0\0uvc:format\6\0\0\0string\7\0\0\0openexr", 37);
    x.meta.assign(blob.begin(), blob.end());
    g.push_back(x);
  }
  {  // float, per-pixel background (NaN and 0)
    Golden x{"image-f32-background", make(2, 2, UVC_PIXEL_F32, 103, false, 0.0), params(0.1), {}};
    x.img.mask[1] = x.img.mask[2] = 0;
    for (int c = 0; c < 3; ++c) put(x.img.at(1) + 4 * c, std::numeric_limits<double>::quiet_NaN(), UVC_PIXEL_F32), put(x.img.at(2) + 4 * c, 0.0, UVC_PIXEL_F32);
    g.push_back(x);
  }
  g.push_back(Golden{"image-u16-lossless", make(3, 1, UVC_PIXEL_U16, 104, false, 0.0), params(0.0, true), {}});
  return g;
}

// The expected decode as text: a header line, then per pixel its mask and its values (hex bytes).
std::string expected_text(const uvc_image_desc& d, const std::vector<uint8_t>& mask, const std::vector<uint8_t>& values) {
  std::ostringstream o;
  o << "image " << d.width << "x" << d.height << " type " << d.pixel_type << " alpha " << d.alpha << " window " << d.x << "," << d.y << " display "
    << d.full_x << "," << d.full_y << "," << d.full_width << "x" << d.full_height << " flags " << d.flags << " space " << d.space << " channels";
  for (uint32_t c = 0; c < 3 + d.alpha; ++c) o << " " << d.channels[c];
  o << "\n";
  uvc_test::write_pixels(o, mask, values, (3 + d.alpha) * vsize(d.pixel_type));
  return o.str();
}

std::vector<uint8_t> read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

// Writes (UVC_WRITE_GOLDEN) or checks the golden files in `dir`: each decodes as its expected text,
// the writer still makes its bytes, its header says minor version `minor`, and a large image's
// inspection (its payload's header alone) accepts it.
static void check_goldens(const fs::path& dir, const std::vector<Golden>& sources, uint32_t minor) {
  const bool write = std::getenv("UVC_WRITE_GOLDEN") != nullptr;
  for (const Golden& g : sources) {
    SCOPED_TRACE(g.name);
    // Asked for a file of the golden's minor version, the writer writes what it wrote then.
    uvc_image_params gp = g.p;
    gp.format_minor = minor;
    const std::vector<uint8_t> bytes = encode(g.img, gp, g.meta);
    Dec d;
    ASSERT_EQ(decode(bytes, d), UVC_OK);
    const std::string text = expected_text(d.d, d.mask, d.values);
    if (write) {
      fs::create_directories(dir);
      std::ofstream(dir / (g.name + ".uvc"), std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), long(bytes.size()));
      std::ofstream(dir / (g.name + ".expect")) << text;
      continue;
    }
    const std::vector<uint8_t> stored = read_all(dir / (g.name + ".uvc"));
    ASSERT_FALSE(stored.empty()) << "missing " << (dir / (g.name + ".uvc"));
    Dec s;
    ASSERT_EQ(decode(stored, s), UVC_OK);
    const std::vector<uint8_t> expect = read_all(dir / (g.name + ".expect"));
    EXPECT_EQ(expected_text(s.d, s.mask, s.values), std::string(expect.begin(), expect.end()));
    EXPECT_EQ(bytes, stored) << "the writer's bytes changed: a change to bytes written needs a new minor version";
    EXPECT_GE(check_round_trip(g.img, s), 0.0);
    uvc_info info{};
    info.struct_size = sizeof info;
    uvc_status st;
    ASSERT_EQ(uvc_inspect(stored.data(), stored.size(), &info, &st), UVC_OK);
    EXPECT_EQ(info.format_minor, minor);
    uvc::detail::ParsedFile pf;
    ASSERT_TRUE(uvc::detail::parse_file(stored.data(), stored.size(), pf).ok());
    uvc::detail::image::FileDesc fd;
    const uvc::detail::Chunk* meta = nullptr;
    EXPECT_TRUE(uvc::detail::image::inspect_file(pf, 1, fd, meta, 0).ok());
  }
}

TEST(ImageFileGolden, DecodeAsStoredAndWriterUnchanged) { check_goldens(kGolden, golden_sources(), 1); }

// ---- golden files (tests/golden/1.3): 8 and 16-bit images whose stripes use the linear predictor

namespace {

const fs::path kGolden13 = fs::path(UVC_SOURCE_DIR) / "tests" / "golden" / "1.3";

// Brushed metal in small: per-pixel noise in x that y follows (their residuals correlate), which
// the linear predictor's tap on x codes for a fraction of what the fixed predictors pay.
Img brushed(uint32_t w, uint32_t h, uint32_t type, uint64_t seed) {
  Img m = make(w, h, type, seed, false, 0.0);
  Rand r{seed};
  for (size_t p = 0; p < size_t(w) * h; ++p) {
    const double e = 0.1 * (r.uniform() - 0.5), n[3] = {e, 0.7 * e + 0.05 * std::sin(0.2 * double(p % w)), 1.0};
    const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int c = 0; c < 3; ++c) put(m.at(p) + size_t(c) * vsize(type), std::nearbyint((n[c] / l + 1) * 0.5 * top(type)), type);
  }
  return m;
}

// make_golden.sh in tests/golden/1.3 writes them with UVC_WRITE_GOLDEN=1.
std::vector<Golden> golden13_sources() {
  std::vector<Golden> g;
  g.push_back(Golden{"image-u8-linear", brushed(40, 24, UVC_PIXEL_U8, 301), params(0.06), {}});
  Golden x{"image-u16-linear-lossless", brushed(32, 16, UVC_PIXEL_U16, 302), params(0.0, true), {}};
  x.img.mask[5] = x.img.mask[40] = 0;  // two pixels without a normal (their values kept)
  g.push_back(x);
  return g;
}

}  // namespace

// They cover what 1.3 adds: minor version 3, a version-2 payload (the linear predictor).
TEST(ImageFileGolden13, DecodeAsStoredAndWriterUnchanged) { check_goldens(kGolden13, golden13_sources(), 3); }

// ---- golden files (tests/golden/1.4): 8 and 16-bit images as token stripes (payload version 3)

namespace {

const fs::path kGolden14 = fs::path(UVC_SOURCE_DIR) / "tests" / "golden" / "1.4";

// make_golden.sh in tests/golden/1.4 writes them with UVC_WRITE_GOLDEN=1. Large enough that the
// writer's own choice is token stripes (their tables paid for; at 128 x 64 the u8 one is not).
std::vector<Golden> golden14_sources() {
  std::vector<Golden> g;
  Golden a{"image-u8-tokens", brushed(128, 128, UVC_PIXEL_U8, 401), params(0.5), {}};
  a.img.mask[7] = a.img.mask[9000] = 0;  // two pixels without a normal: a coded mask
  g.push_back(a);
  g.push_back(Golden{"image-u16-tokens-lossless", brushed(96, 32, UVC_PIXEL_U16, 402), params(0.0, true), {}});
  return g;
}

}  // namespace

// They cover what 1.4 adds: minor version 4, a version-3 payload (token stripes, one with a mask
// and the linear predictor's taps in its bit stream).
TEST(ImageFileGolden14, DecodeAsStoredAndWriterUnchanged) { check_goldens(kGolden14, golden14_sources(), 4); }

TEST(ImageFile, LargeImagesAreInspectedFromThePayloadHeader) {
  // Above kInspectDecodeMax pixels inspect checks the payload's header, not its stripes (a small
  // file may declare a huge image); here the limit is lowered to 0 on a small file whose last
  // stripe size is damaged and every checksum resealed: inspect passes, decode refuses.
  const std::vector<uint8_t> f = encode(make(40, 30, UVC_PIXEL_F16, 80), params(0.06));
  uvc::detail::ParsedFile pf;
  ASSERT_TRUE(uvc::detail::parse_file(f.data(), f.size(), pf).ok());
  const uvc::detail::Chunk* data = pf.find(uvc::detail::kTagData);
  ASSERT_NE(data, nullptr);
  std::vector<uint8_t> g = f;
  const size_t payload = size_t(data->payload - f.data()), end = payload + size_t(data->payload_size);
  ASSERT_EQ(g[payload + 15] & 0x80, 0x80);  // the first stripe's size: a varint of two bytes or more (after 4 + 3 + 8 header bytes)
  g[payload + 15] = 0x01;                    // now 1 byte, and bytes left over
  const size_t block_end = std::min(end, payload + (size_t(1) << data->block_log2));
  uvc::detail::store_le(g.data() + (data->block_checks - f.data()), uvc::detail::check32(g.data() + payload, block_end - payload), 4);
  const size_t chunk = size_t(data->offset), table = size_t(data->payload - data->body);
  uvc::detail::store_le(g.data() + chunk + 12 + data->size, uvc::detail::check32(g.data() + chunk, 12 + table), 4);
  uvc::detail::ParsedFile pg;
  ASSERT_TRUE(uvc::detail::parse_file(g.data(), g.size(), pg).ok());
  ASSERT_TRUE(uvc::detail::image::check_file(pg).ok());
  uvc::detail::image::FileDesc fd;
  const uvc::detail::Chunk* meta = nullptr;
  EXPECT_TRUE(uvc::detail::image::inspect_file(pg, 1, fd, meta, 0).ok());
  EXPECT_EQ(fd.d.width, 40u);
  EXPECT_FALSE(uvc::detail::image::inspect_file(pg, 1, fd, meta).ok());  // below the limit: decoded, refused
  Dec d;
  EXPECT_EQ(decode(g, d), UVC_ERROR_CORRUPT);
}

// uvc_image_describe: what uvc_image_inspect fills, without decoding a stripe (the damaged file
// above passes it; its decode refuses it), and the output limit on width * height.
TEST(ImageFile, DescribeReadsTheDescriptionOnly) {
  Img m = make(9, 7, UVC_PIXEL_U8, 8, true);
  const std::vector<uint8_t> meta = {7, 8, 9};
  for (bool lossless : {false, true}) {
    const std::vector<uint8_t> f = encode(m, params(0.5, lossless), meta);
    uvc_image_desc a, b;
    uvc_image_desc_init(&a);
    uvc_image_desc_init(&b);
    std::vector<uint8_t> ma(8), mb(8);
    size_t sa = 0, sb = 0;
    uvc_status st;
    ASSERT_EQ(uvc_image_inspect(f.data(), f.size(), &a, ma.data(), ma.size(), &sa, &st), UVC_OK) << st.message;
    ASSERT_EQ(uvc_image_describe(f.data(), f.size(), nullptr, &b, mb.data(), mb.size(), &sb, &st), UVC_OK) << st.message;
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << "the same description, lossless " << lossless;
    EXPECT_EQ(sa, sb);
    EXPECT_EQ(ma, mb);
    EXPECT_EQ(b.lossless, lossless ? 1u : 0u);
    uvc_decode_params p;
    uvc_decode_params_init(&p);
    p.max_count = 63;  // exactly 9 x 7: accepted
    EXPECT_EQ(uvc_image_describe(f.data(), f.size(), &p, &b, nullptr, 0, nullptr, &st), UVC_OK);
    std::vector<float> xyz(63 * 3);
    EXPECT_EQ(uvc_image_decode_with_params(f.data(), f.size(), xyz.data(), nullptr, nullptr, 63, &p, &st), UVC_OK) << st.message;
    p.max_count = 62;
    EXPECT_EQ(uvc_image_describe(f.data(), f.size(), &p, &b, nullptr, 0, nullptr, &st), UVC_ERROR_LIMIT);
    EXPECT_NE(std::strstr(st.message, "63"), nullptr) << st.message;
    const std::vector<float> before = xyz;
    EXPECT_EQ(uvc_image_decode_with_params(f.data(), f.size(), xyz.data(), nullptr, nullptr, 63, &p, &st), UVC_ERROR_LIMIT);
    EXPECT_EQ(xyz, before) << "nothing written";
    p.struct_size = sizeof p - 1;
    EXPECT_EQ(uvc_image_describe(f.data(), f.size(), &p, &b, nullptr, 0, nullptr, &st), UVC_ERROR_ARGUMENT);
    EXPECT_EQ(uvc_image_decode_with_params(f.data(), f.size(), xyz.data(), nullptr, nullptr, 63, &p, &st), UVC_ERROR_ARGUMENT);
  }
  // A file of another layout, and a damaged header, as uvc_image_inspect.
  const std::vector<float> v = {0, 0, 1, 0, 1, 0};
  uvc_encode_params ep;
  uvc_encode_params_init(&ep);
  std::vector<uint8_t> set(uvc_encode_bound(2, &ep));
  size_t w = 0;
  ASSERT_EQ(uvc_encode(v.data(), 2, 12, &ep, set.data(), set.size(), &w, nullptr, nullptr), UVC_OK);
  uvc_image_desc d;
  uvc_image_desc_init(&d);
  EXPECT_EQ(uvc_image_describe(set.data(), w, nullptr, &d, nullptr, 0, nullptr, nullptr), UVC_ERROR_UNSUPPORTED);
  std::vector<uint8_t> f = encode(m, params(0.5));
  f[20] ^= 1;
  EXPECT_EQ(uvc_image_describe(f.data(), f.size(), nullptr, &d, nullptr, 0, nullptr, nullptr), UVC_ERROR_CORRUPT);
}
