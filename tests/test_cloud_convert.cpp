// The exact PLY reader and writer of whole clouds (tools/convert/cloud_data.hpp): every scalar
// type bit for bit in ascii and both binary byte orders, written back binary or ascii, faces,
// comments (in their places), and damaged files refused with a message (never a crash).
#include "cloud_data.hpp"
#include "vector_bytes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace uvc::io;

const char* kNames[8] = {"char", "uchar", "short", "ushort", "int", "uint", "float", "double"};

// A PLY with one column of every type (and x y z float first), 5 points, 2 faces.
std::string make_ply(const std::string& format, std::vector<std::vector<uint8_t>>& values) {
  std::string h = "ply\nformat " + format + " 1.0\ncomment one\nobj_info two\nelement vertex 5\n";
  h += "property float x\nproperty float y\nproperty float z\n";
  for (int t = 0; t < 8; ++t) h += std::string("property ") + kNames[t] + " c" + std::to_string(t) + "\n";
  h += "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
  std::mt19937 g(3);
  values.assign(11, {});
  std::string body;
  for (int i = 0; i < 5; ++i) {
    std::string line;
    for (int c = 0; c < 11; ++c) {
      const int t = c < 3 ? 6 : c - 3;
      const size_t n = scalar_bytes(uint8_t(t));
      uint8_t le[8];
      for (size_t b = 0; b < n; ++b) le[b] = uint8_t(g());
      if (t == 6 || t == 7) {  // finite floats, some special: -0, the largest, a denormal
        if (t == 6) {
          float f = (i == 1) ? -0.0f : (i == 2) ? std::numeric_limits<float>::max() : (i == 3) ? 1e-40f : float(int(g() % 2000) - 1000) / 7.0f;
          std::memcpy(le, &f, 4);
        } else {
          double d = (i == 1) ? -0.0 : (i == 2) ? 1e300 : double(int(g() % 2000) - 1000) / 7.0;
          std::memcpy(le, &d, 8);
        }
      }
      values[size_t(c)].insert(values[size_t(c)].end(), le, le + n);
      if (format == "ascii") {
        char buf[64];
        int64_t v = 0;
        switch (t) {
          case 0: v = int8_t(le[0]); break;
          case 1: v = le[0]; break;
          case 2: v = int16_t(uint16_t(le[0] | le[1] << 8)); break;
          case 3: v = uint16_t(le[0] | le[1] << 8); break;
          case 4: { int32_t x; std::memcpy(&x, le, 4); v = x; break; }
          case 5: { uint32_t x; std::memcpy(&x, le, 4); v = x; break; }
        }
        if (t == 6) { float f; std::memcpy(&f, le, 4); std::snprintf(buf, sizeof buf, "%.9g", double(f)); }
        else if (t == 7) { double d; std::memcpy(&d, le, 8); std::snprintf(buf, sizeof buf, "%.17g", d); }
        else std::snprintf(buf, sizeof buf, "%lld", (long long)v);
        line += std::string(buf) + " ";
      } else {
        for (size_t b = 0; b < n; ++b) body += char(format == "binary_big_endian" ? le[n - 1 - b] : le[b]);
      }
    }
    if (format == "ascii") body += line + "\n";
  }
  const int faces[2][4] = {{3, 0, 1, 2}, {3, 2, 3, 4}};
  for (const auto& f : faces) {
    if (format == "ascii") {
      body += std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + " " + std::to_string(f[3]) + "\n";
      continue;
    }
    body += char(f[0]);
    for (int k = 1; k < 4; ++k)
      for (int b = 0; b < 4; ++b) body += char(format == "binary_big_endian" ? (f[k] >> (8 * (3 - b))) & 0xff : (f[k] >> (8 * b)) & 0xff);
  }
  return h + body;
}

CloudData parse(const std::string& s) { return parse_ply_cloud(reinterpret_cast<const uint8_t*>(s.data()), s.size(), "t.ply"); }

TEST(CloudConvert, EveryTypeBitForBitInEveryFormat) {
  for (const char* format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    SCOPED_TRACE(format);
    std::vector<std::vector<uint8_t>> values;
    const CloudData c = parse(make_ply(format, values));
    ASSERT_EQ(c.count, 5u);
    ASSERT_EQ(c.columns.size(), 11u);
    for (size_t k = 0; k < 11; ++k) {
      EXPECT_EQ(c.columns[k].type, uint8_t(k < 3 ? 6 : k - 3));
      EXPECT_EQ(c.columns[k].values, values[k]) << c.columns[k].name;
    }
    EXPECT_EQ(c.face_sizes, (std::vector<uint32_t>{3, 3}));
    EXPECT_EQ(c.face_indices, (std::vector<uint32_t>{0, 1, 2, 2, 3, 4}));
    EXPECT_EQ(c.comments, "comment one\nobj_info two\n");
    // Written back (binary little-endian) and read again: the same cloud.
    const std::vector<uint8_t> out = ply_cloud_bytes(c);
    const CloudData again = parse_ply_cloud(out.data(), out.size(), "back.ply");
    for (size_t k = 0; k < 11; ++k) {
      EXPECT_EQ(again.columns[k].name, c.columns[k].name);
      EXPECT_EQ(again.columns[k].values, c.columns[k].values);
    }
    EXPECT_EQ(again.face_indices, c.face_indices);
    EXPECT_EQ(again.comments, c.comments);
  }
}

TEST(CloudConvert, DamageIsRefusedWithAMessage) {
  std::vector<std::vector<uint8_t>> values;
  for (const char* format : {"ascii", "binary_little_endian"}) {
    const std::string good = make_ply(format, values);
    size_t refused = 0;
    for (size_t len = 0; len < good.size(); ++len) {  // every prefix: refused, or (ascii) a shorter valid file
      try {
        parse(good.substr(0, len));
      } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("t.ply"), std::string::npos);
        ++refused;
      }
    }
    // A cut binary file never parses; a cut ascii one may still be one (a number cut short, or
    // only the last line feed gone), and then it parses or is refused, never crashes.
    if (std::string(format) != "ascii") EXPECT_EQ(refused, good.size());
    else EXPECT_GT(refused, good.size() / 2);
    std::mt19937 g(5);
    for (int k = 0; k < 3000; ++k) {  // random byte damage: an error or a cloud, never a crash
      std::string bad = good;
      bad[g() % bad.size()] = char(g());
      try {
        parse(bad);
      } catch (const Error&) {
      }
    }
  }
  EXPECT_THROW(parse("ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nend_header\n"), Error);
  EXPECT_THROW(parse("ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar int x\nend_header\n1 2\n"), Error);
  EXPECT_THROW(parse("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nelement edge 1\nproperty int a\nend_header\n1\n2\n"), Error);
  EXPECT_THROW(parse("ply\nformat ascii 1.0\nelement vertex 1\nproperty uchar x\nend_header\n300\n"), Error);
  EXPECT_THROW(parse("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nelement face 1\nproperty list uchar int v\nend_header\n1\n2\n3 0 1 2\n"), Error);
}


TEST(CloudConvert, AsciiWrittenBackReadsTheSameValues) {
  for (const char* format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    SCOPED_TRACE(format);
    std::vector<std::vector<uint8_t>> values;
    CloudData c = parse(make_ply(format, values));
    // the edges of the text: negative zero, the largest and smallest values, NaN of either sign
    const float fl[3] = {-std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::denorm_min(), -std::numeric_limits<float>::max()};
    for (int i = 0; i < 3; ++i) std::memcpy(c.columns[9].values.data() + 4 * i, &fl[i], 4);
    const double dl[2] = {std::numeric_limits<double>::denorm_min(), -std::numeric_limits<double>::max()};
    for (int i = 0; i < 2; ++i) std::memcpy(c.columns[10].values.data() + 8 * i, &dl[i], 8);
    const std::vector<uint8_t> out = ply_cloud_bytes(c, true);
    ASSERT_EQ(std::string(out.begin(), out.begin() + 21), "ply\nformat ascii 1.0\n");
    const CloudData again = parse_ply_cloud(out.data(), out.size(), "back.ply");
    ASSERT_EQ(again.columns.size(), c.columns.size());
    for (size_t k = 0; k < c.columns.size(); ++k) {
      if (k == 9) {  // the NaN comes back a NaN of its sign (its payload is not text)
        float f;
        std::memcpy(&f, again.columns[k].values.data(), 4);
        EXPECT_TRUE(std::isnan(f) && std::signbit(f));
        EXPECT_EQ(std::vector<uint8_t>(again.columns[k].values.begin() + 4, again.columns[k].values.end()),
                  std::vector<uint8_t>(c.columns[k].values.begin() + 4, c.columns[k].values.end()));
        continue;
      }
      EXPECT_EQ(again.columns[k].values, c.columns[k].values) << c.columns[k].name;
    }
    EXPECT_EQ(again.face_sizes, c.face_sizes);
    EXPECT_EQ(again.face_indices, c.face_indices);
  }
}

TEST(CloudConvert, CommentsStayWhereTheyWere) {
  const std::string src =
      "ply\nformat ascii 1.0\ncomment top\nelement vertex 1\nproperty float x\ncomment after x\nproperty float y\nproperty float z\n"
      "element face 0\ncomment in face\nproperty list uchar int vertex_indices\nobj_info last\nend_header\n1 2 3\n";
  const CloudData c = parse(src);
  EXPECT_EQ(c.comment_places, (std::vector<uint32_t>{0, 2, 5, 6}));
  const std::vector<uint8_t> out = ply_cloud_bytes(c, true);
  EXPECT_EQ(std::string(out.begin(), out.end()), src);  // ascii from ascii: the very same file
  // Without places (a decoded .uvc stores the comments only): all before the first element.
  CloudData d = c;
  d.comment_places.clear();
  const std::vector<uint8_t> top = ply_cloud_bytes(d);
  const std::string h(top.begin(), top.end());
  EXPECT_EQ(h.substr(0, h.find("element")), "ply\nformat binary_little_endian 1.0\ncomment top\ncomment after x\ncomment in face\nobj_info last\n");
}

}  // namespace
