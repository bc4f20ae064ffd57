// Fixed-rate tiles (codec 4, format 1.2, SPEC.md section 25) through the C API: round trips at odd
// sizes and every pixel type, a single valid pixel and all background, one tile decoded alone
// against the full decode, the declared maximum against every pixel, every prefix and bit flip
// rejected, crafted payloads with valid checksums refused, the same bytes for 1, 2 and 7 threads,
// arguments, what an older reader sees, and the golden files of tests/golden/1.2.
#include "image/half.hpp"
#include "internal/bytes.hpp"
#include "internal/container.hpp"
#include "splitmix.hpp"
#include "support/golden.hpp"
#include "support/image_files.hpp"

#include <uvc/uvc.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using uvc_test::decode;
using uvc_test::vsize;
using uvc_test::with_header_byte;
using uvc_test::Decoded;

using uvc_test::Rand;

double top(uint32_t t) { return t == UVC_PIXEL_U8 ? 255.0 : 65535.0; }
bool is_code(uint32_t t) { return t == UVC_PIXEL_U8 || t == UVC_PIXEL_U16; }

// A component as the file's pixel type holds it (codes for U8/U16), and its value as a normal's.
void put(uint8_t* p, double v, uint32_t t) {
  if (t == UVC_PIXEL_U8) p[0] = uint8_t(v);
  else if (t == UVC_PIXEL_U16) uvc::detail::store_le(p, uint16_t(v), 2);
  else if (t == UVC_PIXEL_F16) uvc::detail::store_le(p, uvc::detail::image::float_to_half(float(v)), 2);
  else {
    const float f = float(v);
    std::memcpy(p, &f, 4);
  }
}
double normal_component(const uint8_t* p, uint32_t t) {
  if (t == UVC_PIXEL_U8) return 2.0 * p[0] / 255.0 - 1.0;
  if (t == UVC_PIXEL_U16) return 2.0 * double(uvc::detail::load_le(p, 2)) / 65535.0 - 1.0;
  if (t == UVC_PIXEL_F16) return uvc::detail::image::half_to_float(uint16_t(uvc::detail::load_le(p, 2)));
  float f;
  std::memcpy(&f, p, 4);
  return f;
}

struct Image {
  uvc_image_desc d;
  std::vector<uint8_t> values, mask;
  size_t step() const { return (3 + d.alpha) * vsize(d.pixel_type); }
  uint8_t* at(size_t p) { return values.data() + p * step(); }
  const uint8_t* at(size_t p) const { return values.data() + p * step(); }
};

// Bumps over a tilted plane, a share of pixels without a normal holding `bg` in every channel.
Image bumps(uint32_t w, uint32_t h, uint32_t type, uint64_t seed, double holes, double bg = 0.0, bool alpha = false) {
  Image m;
  uvc_image_desc_init(&m.d);
  m.d.width = w, m.d.height = h, m.d.pixel_type = type, m.d.alpha = alpha ? 1 : 0;
  m.values.assign(size_t(w) * h * m.step(), 0);
  m.mask.assign(size_t(w) * h, 1);
  Rand r{seed};
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const size_t p = size_t(y) * w + x;
      uint8_t* o = m.at(p);
      const size_t vb = vsize(type);
      if (r.uniform() < holes) {
        m.mask[p] = 0;
        for (uint32_t c = 0; c < 3 + m.d.alpha; ++c) put(o + c * vb, bg, type);
        continue;
      }
      const double n[3] = {0.3 + 0.5 * std::sin(0.3 * x) * std::cos(0.2 * y), -0.2 + 0.4 * std::cos(0.25 * x + 0.1 * y) + 0.05 * r.uniform(), 0.8};
      const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (int c = 0; c < 3; ++c) put(o + size_t(c) * vb, is_code(type) ? std::nearbyint((n[c] / l + 1) * 0.5 * top(type)) : n[c] / l, type);
      if (alpha) put(o + 3 * vb, is_code(type) ? top(type) : 1.0, type);
    }
  return m;
}

uvc_image_params tiled(uint32_t tile, uint32_t bits, uint32_t quantizer = UVC_QUANTIZER_OCT, uint32_t threads = 1) {
  uvc_image_params p;
  uvc_image_params_init(&p);
  p.tile_size = tile, p.bits = bits, p.quantizer = quantizer, p.threads = threads;
  return p;
}

uvc_code try_encode(const Image& m, const uvc_image_params& p, std::vector<uint8_t>& out, std::string* message = nullptr) {
  out.assign(m.values.size() * 3 + 65536, 0);
  size_t written = 0;
  uvc_status st;
  const uvc_code c = uvc_image_encode(&m.d, m.values.data(), m.step(), 0, m.mask.data(), &p, nullptr, 0, out.data(), out.size(), &written, &st);
  out.resize(c == UVC_OK ? written : 0);
  if (message) *message = st.message;
  return c;
}
std::vector<uint8_t> encode(const Image& m, const uvc_image_params& p) {
  std::vector<uint8_t> f;
  std::string msg;
  EXPECT_EQ(try_encode(m, p, f, &msg), UVC_OK) << msg;
  return f;
}


// The largest error over the pixels with a normal (degrees, as the encoder measures: the source
// normalized in double against the written value), or -1 when the mask, a background value, alpha
// or xyz did not come back as they should.
double largest_error(const Image& m, const Decoded& d) {
  const uint32_t t = m.d.pixel_type;
  const size_t vb = vsize(t), step = m.step();
  double mx = 0;
  for (size_t p = 0; p < m.mask.size(); ++p) {
    const uint8_t* s = m.at(p);
    const uint8_t* g = d.values.data() + p * step;
    if ((m.mask[p] != 0) != (d.mask[p] != 0)) return -1;
    if (!m.mask[p]) {
      if (std::memcmp(s, g, step) != 0 || d.xyz[3 * p] != 0.0f || d.xyz[3 * p + 1] != 0.0f || d.xyz[3 * p + 2] != 0.0f) return -1;
      continue;
    }
    if (m.d.alpha && std::memcmp(s + 3 * vb, g + 3 * vb, vb) != 0) return -1;
    double a[3], b[3];
    for (int c = 0; c < 3; ++c) a[c] = normal_component(s + size_t(c) * vb, t), b[c] = normal_component(g + size_t(c) * vb, t);
    for (int c = 0; c < 3; ++c)
      if (float(b[c]) != d.xyz[3 * p + size_t(c)]) return -1;
    const double l = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (double& c : a) c /= l;
    const double cx = a[1] * b[2] - a[2] * b[1], cy = a[2] * b[0] - a[0] * b[2], cz = a[0] * b[1] - a[1] * b[0];
    mx = std::max(mx, std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) * (180.0 / M_PI));
  }
  return mx;
}

size_t payload_size(const std::vector<uint8_t>& f);

uvc_info inspect(const std::vector<uint8_t>& f) {
  uvc_info info;
  info.struct_size = sizeof info;
  uvc_status st;
  EXPECT_EQ(uvc_inspect(f.data(), f.size(), &info, &st), UVC_OK) << st.message;
  return info;
}

// Round trip: the mask and the background as held, every pixel within the declared maximum, which
// is the measured one (but for its headroom); returns the measured maximum.
double expect_round_trip(const Image& m, const uvc_image_params& p) {
  const std::vector<uint8_t> f = encode(m, p);
  Decoded d;
  EXPECT_EQ(decode(f, d), UVC_OK);
  if (d.mask.empty()) return -1;
  const double e = largest_error(m, d);
  EXPECT_GE(e, 0.0) << "the mask, a background value, alpha or xyz did not come back";
  EXPECT_LE(e, d.d.max_error_deg);
  EXPECT_GE(e, d.d.max_error_deg * (1 - 1e-9)) << "the declared maximum is the measured one";
  const uvc_info info = inspect(f);
  EXPECT_EQ(info.format_minor, 2u);
  EXPECT_EQ(info.layout, uint32_t(UVC_LAYOUT_IMAGE));
  EXPECT_EQ(info.codec, uint32_t(UVC_CODEC_IMAGE_TILES));
  EXPECT_STREQ(uvc_codec_name(info.codec), "fixed-rate-tiles");
  EXPECT_EQ(info.quantizer, p.quantizer);
  EXPECT_EQ(info.bits, p.bits);
  EXPECT_EQ(1u << info.window_bits, p.tile_size);
  EXPECT_EQ(info.max_error_deg, d.d.max_error_deg);
  uint64_t invalid = 0;
  for (uint8_t v : m.mask) invalid += v ? 0 : 1;
  EXPECT_EQ(info.invalid_count, invalid);
  // Every pixel takes one code slot: the size follows from the geometry alone (SPEC.md 25.3).
  const uint64_t t = p.tile_size, w = m.d.width, h = m.d.height;
  uint64_t payload = 24;
  for (uint64_t y = 0; y < h; y += t)
    for (uint64_t x = 0; x < w; x += t) payload += 6 + (std::min(t, w - x) * std::min(t, h - y) * p.bits + 7) / 8;
  EXPECT_EQ(payload_size(f), payload);
  return e;
}

const uint32_t kTypes[4] = {UVC_PIXEL_F32, UVC_PIXEL_F16, UVC_PIXEL_U8, UVC_PIXEL_U16};

// Rewrites payload byte `at` of a file's DATA chunk, with its block and chunk checksums made valid
// again: what a reader must refuse on the payload's own checks.
std::vector<uint8_t> with_payload_byte(std::vector<uint8_t> f, size_t at, uint8_t value) {
  uvc::detail::ParsedFile pf;
  EXPECT_TRUE(uvc::detail::parse_file(f.data(), f.size(), pf).ok());
  const uvc::detail::Chunk* data = pf.find(uvc::detail::kTagData);
  const size_t chunk = size_t(data->offset), payload = size_t(data->payload - f.data());
  const uint64_t body = data->size, psize = data->payload_size;
  f[payload + at] = value;
  uvc::detail::write_blocked_body(f.data() + chunk + 12, psize, data->block_log2);
  uvc::detail::finish_blocked_chunk(f.data() + chunk, uvc::detail::kTagData, body);
  return f;
}
uint8_t payload_byte(const std::vector<uint8_t>& f, size_t at) {
  uvc::detail::ParsedFile pf;
  EXPECT_TRUE(uvc::detail::parse_file(f.data(), f.size(), pf).ok());
  return pf.find(uvc::detail::kTagData)->payload[at];
}
size_t payload_size(const std::vector<uint8_t>& f) {
  uvc::detail::ParsedFile pf;
  EXPECT_TRUE(uvc::detail::parse_file(f.data(), f.size(), pf).ok());
  return size_t(pf.find(uvc::detail::kTagData)->payload_size);
}

}  // namespace

TEST(ImageTiles, OddSizesEveryTypeBothQuantizers) {
  for (auto wh : {std::pair<uint32_t, uint32_t>{1, 1}, {17, 9}, {33, 65}})
    for (uint32_t t : kTypes)
      for (uint32_t q : {uint32_t(UVC_QUANTIZER_OCT), uint32_t(UVC_QUANTIZER_SF)}) {
        SCOPED_TRACE(std::to_string(wh.first) + "x" + std::to_string(wh.second) + " type " + std::to_string(t) + " quantizer " + std::to_string(q));
        expect_round_trip(bumps(wh.first, wh.second, t, 10 + t, 0.2, 0.0, t == UVC_PIXEL_U8), tiled(32, 16, q));
      }
}

TEST(ImageTiles, MoreBitsOrSmallerTilesLessError) {
  const Image m = bumps(64, 64, UVC_PIXEL_F32, 3, 0.0);
  double last = 180;
  for (uint32_t b : {8u, 12u, 16u, 20u, 24u}) {
    const double e = expect_round_trip(m, tiled(16, b));
    EXPECT_LT(e, last) << b << " bits";
    last = e;
  }
  // The caps work: on a smooth map a smaller tile has a smaller cap, stretched more.
  Image smooth = bumps(256, 256, UVC_PIXEL_F32, 3, 0.0);
  for (uint32_t y = 0; y < 256; ++y)
    for (uint32_t x = 0; x < 256; ++x) {
      const double n[3] = {0.5 * std::sin(0.01 * x), 0.4 * std::cos(0.013 * y), 1.0};
      for (int c = 0; c < 3; ++c) put(smooth.at(size_t(y) * 256 + x) + 4 * c, n[c], UVC_PIXEL_F32);
    }
  last = 180;
  for (uint32_t t : {256u, 64u, 8u}) {
    const double e = expect_round_trip(smooth, tiled(t, 16));
    EXPECT_LT(e, last / 2) << "tiles of " << t;
    last = e;
  }
}

TEST(ImageTiles, SinglePixelAndAllBackground) {
  Image one = bumps(13, 5, UVC_PIXEL_U8, 4, 1.0);
  put(one.at(40), 128, UVC_PIXEL_U8), put(one.at(40) + 1, 100, UVC_PIXEL_U8), put(one.at(40) + 2, 250, UVC_PIXEL_U8);
  one.mask[40] = 1;
  expect_round_trip(one, tiled(8, 12));
  for (double bg : {0.0, std::numeric_limits<double>::quiet_NaN()}) {
    const Image none = bumps(13, 5, UVC_PIXEL_F32, 5, 1.0, bg);
    EXPECT_EQ(expect_round_trip(none, tiled(8, 12)), 0.0);
    Decoded d;
    ASSERT_EQ(decode(encode(none, tiled(8, 12)), d), UVC_OK);
    EXPECT_EQ(d.d.valid_count, 0u);
    EXPECT_EQ(d.d.max_error_deg, 0.0);
  }
  // Per-pixel background values (several colours) come back too.
  Image mixed = bumps(19, 11, UVC_PIXEL_U16, 6, 0.3, 7.0);
  put(mixed.at(0), 9, UVC_PIXEL_U16), mixed.mask[0] = 0;
  expect_round_trip(mixed, tiled(8, 20, UVC_QUANTIZER_SF));
}

TEST(ImageTiles, ValidPixelsOnTheMarkerCodeStayValid) {
  // Random directions over the whole sphere (every cap is the sphere) at 8 bits: about one valid
  // pixel in 256 lands on code 255, the marker of a flagged tile, and must be given its neighbour.
  for (uint32_t q : {uint32_t(UVC_QUANTIZER_OCT), uint32_t(UVC_QUANTIZER_SF)}) {
    Image m = bumps(96, 96, UVC_PIXEL_F32, 17, 0.1);
    Rand r{18};
    for (size_t p = 0; p < m.mask.size(); ++p)
      if (m.mask[p])
        for (int c = 0; c < 3; ++c) put(m.at(p) + 4 * c, r.normal(), UVC_PIXEL_F32);
    expect_round_trip(m, tiled(8, 8, q));
  }
}

TEST(ImageTiles, OneTileAloneEqualsTheFullDecode) {
  for (uint32_t type : {uint32_t(UVC_PIXEL_F16), uint32_t(UVC_PIXEL_U8)}) {
    const Image m = bumps(70, 45, type, 7, 0.15, 0.0, type == UVC_PIXEL_U8);
    const std::vector<uint8_t> f = encode(m, tiled(16, 14));
    Decoded full;
    ASSERT_EQ(decode(f, full), UVC_OK);
    const size_t step = m.step();
    for (uint32_t ty = 0; ty < 3; ++ty)
      for (uint32_t tx = 0; tx < 5; ++tx) {
        const uint32_t w = std::min(16u, 70 - 16 * tx), h = std::min(16u, 45 - 16 * ty);
        std::vector<float> xyz(3 * w * h);
        std::vector<uint8_t> values(w * h * step), mask(w * h);
        uvc_status st;
        ASSERT_EQ(uvc_image_decode_tile(f.data(), f.size(), tx, ty, xyz.data(), values.data(), mask.data(), w * h, &st), UVC_OK) << st.message;
        for (uint32_t y = 0; y < h; ++y)
          for (uint32_t x = 0; x < w; ++x) {
            const size_t p = size_t(16 * ty + y) * 70 + 16 * tx + x, q = size_t(y) * w + x;
            ASSERT_EQ(mask[q], full.mask[p]);
            ASSERT_EQ(std::memcmp(&xyz[3 * q], &full.xyz[3 * p], 12), 0);
            ASSERT_EQ(std::memcmp(&values[q * step], &full.values[p * step], step), 0) << "tile " << tx << "," << ty << " pixel " << x << "," << y;
          }
      }
    uvc_status st;
    std::vector<float> xyz(3 * 256);
    EXPECT_EQ(uvc_image_decode_tile(f.data(), f.size(), 5, 0, xyz.data(), nullptr, nullptr, 256, &st), UVC_ERROR_ARGUMENT);
    EXPECT_EQ(uvc_image_decode_tile(f.data(), f.size(), 0, 3, xyz.data(), nullptr, nullptr, 256, &st), UVC_ERROR_ARGUMENT);
    EXPECT_EQ(uvc_image_decode_tile(f.data(), f.size(), 0, 0, xyz.data(), nullptr, nullptr, 255, &st), UVC_ERROR_BUFFER_TOO_SMALL);
    EXPECT_EQ(uvc_image_decode_tile(f.data(), f.size(), 4, 2, xyz.data(), nullptr, nullptr, 6 * 13, &st), UVC_OK) << "the corner tile is 6 x 13";
  }
}

TEST(ImageTiles, TileAloneReadsOnlyItsBlocks) {
  // 512 x 512 at 16 bits: 8 MiB... 512 KiB of payload in 64 KiB blocks. Damage in the last block
  // fails the full decode and that tile, not the first tile.
  const Image m = bumps(512, 512, UVC_PIXEL_F32, 8, 0.0);
  const std::vector<uint8_t> f = encode(m, tiled(32, 16));
  std::vector<uint8_t> g = f;
  g[g.size() - 10] ^= 1;  // inside the last tile's codes
  std::vector<float> xyz(3 * 32 * 32);
  EXPECT_EQ(uvc_image_decode_tile(g.data(), g.size(), 0, 0, xyz.data(), nullptr, nullptr, 1024, nullptr), UVC_OK);
  EXPECT_EQ(uvc_image_decode_tile(g.data(), g.size(), 15, 15, xyz.data(), nullptr, nullptr, 1024, nullptr), UVC_ERROR_CORRUPT);
  Decoded d;
  EXPECT_EQ(decode(g, d), UVC_ERROR_CORRUPT);
}

TEST(ImageTiles, SameBytesForAnyThreadCount) {
  const Image m = bumps(300, 200, UVC_PIXEL_F16, 9, 0.1);
  for (uint32_t q : {uint32_t(UVC_QUANTIZER_OCT), uint32_t(UVC_QUANTIZER_SF)}) {
    const std::vector<uint8_t> one = encode(m, tiled(16, 16, q, 1));
    EXPECT_EQ(encode(m, tiled(16, 16, q, 2)), one);
    EXPECT_EQ(encode(m, tiled(16, 16, q, 7)), one);
    Decoded d1, d7;
    ASSERT_EQ(decode(one, d1, 1), UVC_OK);
    ASSERT_EQ(decode(one, d7, 7), UVC_OK);
    EXPECT_EQ(d1.values, d7.values);
    EXPECT_EQ(d1.mask, d7.mask);
  }
}

TEST(ImageTiles, EveryPrefixAndBitFlipIsRejected) {
  const Image m = bumps(11, 9, UVC_PIXEL_U8, 11, 0.3, 9.0, true);
  const std::vector<uint8_t> f = encode(m, tiled(8, 12));
  Decoded d;
  std::vector<float> xyz(3 * 64);
  for (size_t n = 0; n < f.size(); ++n) {
    const std::vector<uint8_t> cut(f.begin(), f.begin() + long(n));
    ASSERT_NE(decode(cut, d), UVC_OK) << "prefix of " << n << " bytes";
    ASSERT_NE(uvc_image_decode_tile(cut.data(), cut.size(), 0, 0, xyz.data(), nullptr, nullptr, 64, nullptr), UVC_OK) << "prefix of " << n << " bytes";
  }
  for (size_t i = 0; i < f.size(); ++i)
    for (int b = 0; b < 8; ++b) {
      std::vector<uint8_t> g = f;
      g[i] ^= uint8_t(1 << b);
      ASSERT_NE(decode(g, d), UVC_OK) << "bit " << b << " of byte " << i;
      uvc_info info;
      info.struct_size = sizeof info;
      ASSERT_NE(uvc_inspect(g.data(), g.size(), &info, nullptr), UVC_OK) << "bit " << b << " of byte " << i;
      ASSERT_NE(uvc_image_decode_tile(g.data(), g.size(), 1, 1, xyz.data(), nullptr, nullptr, 64, nullptr), UVC_OK) << "bit " << b << " of byte " << i;
    }
}

TEST(ImageTiles, CraftedPayloadsWithValidChecksumsAreRefused) {
  // 16 x 8 in tiles of 8 at 12 bits: records of 6 + 96 bytes after the 24-byte header; tile 0 has
  // pixels without a normal, tile 1 none.
  Image m = bumps(16, 8, UVC_PIXEL_F32, 12, 0.0);
  m.mask[3] = 0;
  const std::vector<uint8_t> f = encode(m, tiled(8, 12));
  ASSERT_EQ(payload_size(f), 24u + 2 * 102);
  Decoded d;
  ASSERT_EQ(decode(f, d), UVC_OK);
  auto refused = [&](const std::vector<uint8_t>& g, uvc_code want, const char* what) {
    Decoded x;
    EXPECT_EQ(decode(g, x), want) << what;
    uvc_info info;
    info.struct_size = sizeof info;
    EXPECT_EQ(uvc_inspect(g.data(), g.size(), &info, nullptr), want) << what;
  };
  refused(with_payload_byte(f, 0, 2), UVC_ERROR_UNSUPPORTED, "payload version 2");
  refused(with_payload_byte(f, 1, 3), UVC_ERROR_CORRUPT, "pixel type differs from IMAG's");
  refused(with_payload_byte(f, 2, 1), UVC_ERROR_CORRUPT, "quantizer differs from the header's");
  refused(with_payload_byte(f, 3, 13), UVC_ERROR_CORRUPT, "bits differ (and the size no longer fits)");
  refused(with_payload_byte(f, 5, 1), UVC_ERROR_CORRUPT, "reserved byte");
  refused(with_payload_byte(f, 8, 17), UVC_ERROR_CORRUPT, "width");
  refused(with_payload_byte(f, 23, 0x7f), UVC_ERROR_CORRUPT, "declared max (NaN or differs from the header's)");
  const size_t t1 = 24 + 102;  // tile 1's record
  refused(with_payload_byte(with_payload_byte(f, t1 + 4, 0), t1 + 5, 0), UVC_ERROR_CORRUPT, "ratio 0");
  refused(with_payload_byte(f, t1 + 5, 0x40), UVC_ERROR_CORRUPT, "ratio above 1");
  refused(with_payload_byte(f, t1 + 5, uint8_t(payload_byte(f, t1 + 5) | 0x80)), UVC_ERROR_CORRUPT, "flagged: nothing marked, or the count differs");
  refused(with_payload_byte(f, 24 + 5, uint8_t(payload_byte(f, 24 + 5) & 0x7f)), UVC_ERROR_CORRUPT, "the mark unflagged: the count differs");
  // Padding bits: 9 x 1 in tiles of 8 at 12 bits, the second tile's one code leaves 4 of them.
  const std::vector<uint8_t> g = encode(bumps(9, 1, UVC_PIXEL_F32, 16, 0.0), tiled(8, 12));
  ASSERT_EQ(payload_size(g), 24u + 6 + 12 + 6 + 2);
  refused(with_payload_byte(g, payload_size(g) - 1, uint8_t(payload_byte(g, payload_size(g) - 1) | 0x80)), UVC_ERROR_CORRUPT, "padding bits");
}

TEST(ImageTiles, ArgumentsHaveClearCodes) {
  const Image m = bumps(9, 9, UVC_PIXEL_F32, 13, 0.0);
  std::vector<uint8_t> f;
  std::string msg;
  for (uint32_t t : {1u, 4u, 12u, 512u}) EXPECT_EQ(try_encode(m, tiled(t, 16), f, &msg), UVC_ERROR_ARGUMENT) << t;
  EXPECT_NE(msg.find("tile size"), std::string::npos) << msg;
  for (uint32_t b : {0u, 7u, 33u, 300u}) EXPECT_EQ(try_encode(m, tiled(8, b), f), UVC_ERROR_ARGUMENT) << b;
  EXPECT_EQ(try_encode(m, tiled(8, 16, 2), f), UVC_ERROR_ARGUMENT);
  uvc_image_params p = tiled(8, 16);
  p.lossless = 1;
  Image codes = bumps(9, 9, UVC_PIXEL_U8, 14, 0.0);
  EXPECT_EQ(try_encode(codes, p, f), UVC_ERROR_ARGUMENT);
  Image bad = m;
  put(bad.at(20), std::numeric_limits<double>::quiet_NaN(), UVC_PIXEL_F32);
  EXPECT_EQ(try_encode(bad, tiled(8, 16), f, &msg), UVC_ERROR_INPUT);
  EXPECT_NE(msg.find("pixel 2,2"), std::string::npos) << msg;
  // A caller built before format 1.2 passes the old struct size: the predictive codec, whatever
  // lies past it.
  p = tiled(8, 16);
  p.struct_size = 24;
  p.max_error_deg = 0.5;
  ASSERT_EQ(try_encode(m, p, f), UVC_OK);
  EXPECT_EQ(inspect(f).codec, uint32_t(UVC_CODEC_IMAGE));
  EXPECT_EQ(inspect(f).format_minor, 1u) << "files other than tiled ones stay 1.1";
  std::vector<float> xyz(3 * 81);
  EXPECT_EQ(uvc_image_decode_tile(f.data(), f.size(), 0, 0, xyz.data(), nullptr, nullptr, 81, nullptr), UVC_ERROR_UNSUPPORTED);
  p.struct_size = 19;
  EXPECT_EQ(try_encode(m, p, f), UVC_ERROR_ARGUMENT);
}

TEST(ImageTiles, SetFunctionsAndOlderReaders) {
  const Image m = bumps(10, 7, UVC_PIXEL_F32, 15, 0.2);
  const std::vector<uint8_t> f = encode(m, tiled(8, 16, UVC_QUANTIZER_SF));
  Decoded d;
  ASSERT_EQ(decode(f, d), UVC_OK);
  std::vector<float> v(3 * 70);
  uvc_status st;
  ASSERT_EQ(uvc_decode(f.data(), f.size(), v.data(), 12, 70, &st), UVC_OK) << st.message;
  EXPECT_EQ(v, d.xyz);
  // A 1.1 reader knows codecs 0..3 only: it refuses codec 4 at C24 as it refuses any codec it does
  // not know, which this reader does for 5.
  uvc_info info;
  info.struct_size = sizeof info;
  EXPECT_EQ(uvc_inspect(with_header_byte(f, 13, 5).data(), f.size(), &info, &st), UVC_ERROR_UNSUPPORTED);
  EXPECT_NE(std::string(st.message).find("codec 5 is unknown"), std::string::npos) << st.message;
  // Codec 4's header fields (T1), and the pairing with the other layouts.
  EXPECT_EQ(uvc_inspect(with_header_byte(f, 12, 0).data(), f.size(), &info, &st), UVC_ERROR_UNSUPPORTED);
  EXPECT_EQ(uvc_inspect(with_header_byte(f, 14, 3).data(), f.size(), &info, &st), UVC_ERROR_UNSUPPORTED);
  EXPECT_EQ(uvc_inspect(with_header_byte(f, 15, 7).data(), f.size(), &info, &st), UVC_ERROR_CORRUPT);
  EXPECT_EQ(uvc_inspect(with_header_byte(f, 16, 9).data(), f.size(), &info, &st), UVC_ERROR_CORRUPT);
  EXPECT_EQ(uvc_inspect(with_header_byte(f, 16, 4).data(), f.size(), &info, &st), UVC_ERROR_CORRUPT) << "tile size differs from the payload's";
  EXPECT_EQ(uvc_inspect(with_header_byte(f, 17, 1).data(), f.size(), &info, &st), UVC_ERROR_CORRUPT);
}

// ---- golden files (tests/golden/1.2) --------------------------------------------------------

namespace {

const fs::path kGolden = fs::path(UVC_SOURCE_DIR) / "tests" / "golden" / "1.2";

struct Golden {
  std::string name;
  Image img;
  uvc_image_params p;
};

// The sources of the golden files; tests/golden/1.2/make_golden.sh writes them (UVC_WRITE_GOLDEN=1).
std::vector<Golden> golden_sources() {
  std::vector<Golden> g;
  g.push_back(Golden{"tiles-f32-oct12-t8", bumps(11, 9, UVC_PIXEL_F32, 201, 0.2, 0.0), tiled(8, 12)});
  g.push_back(Golden{"tiles-u8-sf16-t16-alpha", bumps(17, 5, UVC_PIXEL_U8, 202, 0.1, 3.0, true), tiled(16, 16, UVC_QUANTIZER_SF)});
  return g;
}

std::string expected_text(const uvc_image_desc& d, const std::vector<uint8_t>& mask, const std::vector<uint8_t>& values) {
  std::ostringstream o;
  o << "image " << d.width << "x" << d.height << " type " << d.pixel_type << " alpha " << d.alpha << " max_error_deg ";
  char m[32];
  std::snprintf(m, sizeof m, "%.17g", d.max_error_deg);
  o << m << "\n";
  uvc_test::write_pixels(o, mask, values, (3 + d.alpha) * vsize(d.pixel_type));
  return o.str();
}

}  // namespace

TEST(ImageTilesGolden, DecodeAsStoredAndWriterUnchanged) {
  for (const Golden& g : golden_sources()) {
    SCOPED_TRACE(g.name);
    const std::vector<uint8_t> bytes = encode(g.img, g.p);
    Decoded d;
    ASSERT_EQ(decode(bytes, d), UVC_OK);
    if (uvc_test::writing_golden()) {
      uvc_test::write_golden(kGolden, g.name, "expect", bytes, expected_text(d.d, d.mask, d.values));
      continue;
    }
    const std::vector<uint8_t> stored = uvc_test::read_bytes(kGolden / (g.name + ".uvc"));
    ASSERT_FALSE(stored.empty()) << "missing " << (kGolden / (g.name + ".uvc"));
    Decoded s;
    ASSERT_EQ(decode(stored, s), UVC_OK);
    const std::vector<uint8_t> expect = uvc_test::read_bytes(kGolden / (g.name + ".expect"));
    EXPECT_EQ(expected_text(s.d, s.mask, s.values), std::string(expect.begin(), expect.end()));
    EXPECT_EQ(bytes, stored) << "the writer's bytes changed: a change to bytes written needs a new minor version";
    EXPECT_GE(largest_error(g.img, s), 0.0);
    EXPECT_EQ(inspect(stored).format_minor, 2u);
  }
}
