// The converters (tools/convert): normal maps (EXR half/float, PNG/TIFF 8/16-bit) and point
// clouds (PLY ascii/binary, PCD) in and out, driven through the uvc subcommands in-process: the
// round trips put every vector back at its pixel or point, the integer quantization is exact, the
// error image holds the errors computed here, and bad input fails with a message naming the file
// and leaves no output behind. Inputs are made here, small (a 64x48 sphere), with OpenImageIO.
#include <gtest/gtest.h>

#if !__has_include("commands.hpp")

TEST(Convert, NotBuilt) { GTEST_SKIP() << "configure with UVC_BUILD_TOOLS=ON to test the converters"; }

#else

#include "commands.hpp"
#include "image_io.hpp"
#include "pointcloud_io.hpp"
#include "sources.hpp"
#include "vector_io.hpp"

#include <uvc/uvc.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using namespace uvc;
using io::PixelType;

constexpr double kPi = 3.14159265358979323846;
const float kNaN = std::numeric_limits<float>::quiet_NaN();

// A fresh folder per test.
class Convert : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) / (std::string("uvc_convert_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // Every file name in the folder (to catch partial or temporary outputs).
  std::vector<std::string> files() const {
    std::vector<std::string> r;
    for (const auto& e : fs::directory_iterator(dir_)) r.push_back(e.path().filename().string());
    std::sort(r.begin(), r.end());
    return r;
  }
  fs::path dir_;
};

// The sphere: a 64x48 normal map of a ball of radius 0.45 * height, background without normals.
struct Sphere {
  int w = 64, h = 48;
  std::vector<float> n;     // 3 per pixel, 0 outside
  std::vector<uint8_t> in;  // 1 inside
  Sphere() {
    n.assign(size_t(w * h) * 3, 0.0f);
    in.assign(size_t(w * h), 0);
    const double r = 0.45 * h;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double u = (x + 0.5 - w / 2.0) / r, v = -(y + 0.5 - h / 2.0) / r, r2 = u * u + v * v;
        if (r2 >= 1.0) continue;
        const size_t p = size_t(y * w + x);
        in[p] = 1;
        n[3 * p] = float(u);
        n[3 * p + 1] = float(v);
        n[3 * p + 2] = float(std::sqrt(1.0 - r2));
      }
  }
  size_t inside() const { return size_t(std::count(in.begin(), in.end(), 1)); }
};

io::ImageWrite image_request(const std::string& format, int w, int h, std::vector<std::string> channels, PixelType type, const std::vector<float>& px) {
  io::ImageWrite r;
  r.format = format;
  r.width = w;
  r.height = h;
  r.channels = std::move(channels);
  r.file_type = type;
  r.pixels = px.data();
  return r;
}

// The sphere as a float image whose channels are `names` (3) plus optional extra layers; the
// background holds `fill` (0 or NaN).
void write_sphere(const std::string& file, const Sphere& s, const std::vector<std::string>& names, PixelType type, float fill,
                  const std::vector<std::string>& extra = {}) {
  const size_t nc = names.size() + extra.size();
  std::vector<float> px(size_t(s.w * s.h) * nc, 0.25f);
  for (size_t p = 0; p < size_t(s.w * s.h); ++p)
    for (size_t c = 0; c < 3; ++c) px[p * nc + c] = s.in[p] ? s.n[3 * p + c] : fill;
  std::vector<std::string> all = names;
  all.insert(all.end(), extra.begin(), extra.end());
  const std::string ext = file.substr(file.rfind('.') + 1);
  io::write_raw_image(file, image_request(ext, s.w, s.h, all, type, px));
}

double angle_deg(const float* a, const float* b) {
  const double ax = a[0], ay = a[1], az = a[2], bx = b[0], by = b[1], bz = b[2];
  const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
  return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz) * (180.0 / kPi);
}

uvc_info inspect_file(const std::string& file) {
  const std::vector<uint8_t> b = io::read_file(file);
  uvc_info info;
  info.struct_size = sizeof info;
  EXPECT_EQ(uvc_inspect(b.data(), b.size(), &info, nullptr), UVC_OK);
  return info;
}

std::vector<float> decode_file(const std::string& file) {
  const std::vector<uint8_t> b = io::read_file(file);
  const uvc_info info = inspect_file(file);
  std::vector<float> xyz(size_t(info.count) * 3 + 3);
  EXPECT_EQ(uvc_decode(b.data(), b.size(), xyz.data(), 12, size_t(info.count), nullptr), UVC_OK);
  xyz.resize(size_t(info.count) * 3);
  return xyz;
}

int encode(const std::string& in, const std::string& out, const std::string& perm = "", io::ImageOptions o = {}, int bits = 16) {
  tools::EncodeArgs a;
  a.input = in;
  a.output = out;
  a.permutation = perm;
  a.quiet = true;
  a.bits = bits;
  a.image = o;
  a.as_set = true;  // a point cloud's normals as a set (whole clouds: test_cloud_file.cpp, cli/cloud.sh)
  return tools::run_encode(a);
}

int decode(const std::string& in, const std::string& out, const std::string& perm = "", const std::string& like = "", const std::string& type = "",
           io::ImageOptions o = {}) {
  tools::DecodeArgs a;
  a.input = in;
  a.output = out;
  a.permutation = perm;
  a.like = like;
  a.pixel_type = type;
  a.image = o;
  return tools::run_decode(a);
}

// Runs f with stderr captured; returns its exit code and puts the text in err.
template <class F>
int quietly(std::string& err, F&& f) {
  ::testing::internal::CaptureStderr();
  ::testing::internal::CaptureStdout();
  const int rc = f();
  err = ::testing::internal::GetCapturedStderr();
  (void)::testing::internal::GetCapturedStdout();
  return rc;
}

// ---- channel choice -------------------------------------------------------------------------

TEST(ConvertChannels, ChosenByName) {
  auto pick = [](std::vector<std::string> names, io::ImageOptions o = {}) {
    const io::ChannelChoice c = io::choose_channels(names, o, "t.exr");
    std::string r = names[size_t(c.x)] + "," + names[size_t(c.y)];
    if (c.z >= 0) r += "," + names[size_t(c.z)];
    if (c.alpha >= 0) r += "+" + names[size_t(c.alpha)];
    return r;
  };
  EXPECT_EQ(pick({"B", "G", "R"}), "R,G,B");
  EXPECT_EQ(pick({"R", "G", "B", "A"}), "R,G,B+A");
  EXPECT_EQ(pick({"N.x", "N.y", "N.z"}), "N.x,N.y,N.z");
  EXPECT_EQ(pick({"X", "Y", "Z"}), "X,Y,Z");
  EXPECT_EQ(pick({"R", "G", "B", "A", "normal.R", "normal.G", "normal.B"}), "normal.R,normal.G,normal.B");
  EXPECT_EQ(pick({"diffuse.R", "diffuse.G", "diffuse.B", "normal.B", "normal.G", "normal.R"}), "normal.R,normal.G,normal.B");
  EXPECT_EQ(pick({"ViewLayer.Combined.R", "ViewLayer.Combined.G", "ViewLayer.Combined.B", "ViewLayer.Normal.X", "ViewLayer.Normal.Y",
                  "ViewLayer.Normal.Z"}),
            "ViewLayer.Normal.X,ViewLayer.Normal.Y,ViewLayer.Normal.Z");
  EXPECT_EQ(pick({"R", "G", "B", "depth.Z"}), "R,G,B");
  EXPECT_EQ(pick({"n.r", "n.g", "n.b"}), "n.r,n.g,n.b");  // case folded when nothing matches exactly
  io::ImageOptions two;
  two.reconstruct_z = true;
  EXPECT_EQ(pick({"R", "G"}, two), "R,G");
  EXPECT_EQ(pick({"R", "G", "B"}, two), "R,G");
  io::ImageOptions named;
  named.channels = "diffuse.B, diffuse.G,diffuse.R";
  EXPECT_EQ(pick({"diffuse.R", "diffuse.G", "diffuse.B", "normal.R", "normal.G", "normal.B"}, named), "diffuse.B,diffuse.G,diffuse.R");

  auto fails = [](std::vector<std::string> names, const std::string& what, io::ImageOptions o = {}) {
    try {
      io::choose_channels(names, o, "t.exr");
    } catch (const io::Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << "no error, expected " << what;
  };
  fails({"a.R", "a.G", "a.B", "b.R", "b.G", "b.B"}, "several layers");
  fails({"Y"}, "no 3 channels");
  fails({"Y", "A"}, "its channels: Y, A");
  fails({"R", "G"}, "--reconstruct-z");
  named.channels = "R,G,W";
  fails({"R", "G", "B"}, "no channel 'W'", named);
  named.channels = "R,G";
  fails({"R", "G", "B"}, "add --reconstruct-z", named);
  named.channels = "R,R,G";
  fails({"R", "G", "B"}, "named twice", named);
}

// ---- normal maps ----------------------------------------------------------------------------

// The sphere through encode and decode, for several channel namings, float and half, zero or NaN
// background: every vector comes back at its pixel within the declared bound, the background as
// the source had it.
TEST_F(Convert, SphereRoundTrips) {
  const Sphere s;
  struct Case {
    std::vector<std::string> names;
    PixelType type;
    float fill;
    std::vector<std::string> extra;
  };
  const Case cases[] = {
      {{"R", "G", "B"}, PixelType::float32, 0.0f, {}},
      {{"R", "G", "B"}, PixelType::half, kNaN, {}},
      {{"N.x", "N.y", "N.z"}, PixelType::half, 0.0f, {}},
      {{"X", "Y", "Z"}, PixelType::float32, kNaN, {}},
      {{"normal.R", "normal.G", "normal.B"}, PixelType::float32, 0.0f, {"diffuse.R", "diffuse.G", "diffuse.B"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.names[0] + (c.type == PixelType::half ? " half" : " float") + (std::isnan(c.fill) ? " NaN" : " zero"));
    const std::string src = path("n.exr"), uvc = path("n.uvc"), perm = path("n.perm"), back = path("back.exr");
    write_sphere(src, s, c.names, c.type, c.fill, c.extra);
    const io::Source in = io::read_source(src);
    ASSERT_EQ(in.count(), s.inside());
    ASSERT_EQ(in.positions_count(), size_t(s.w * s.h));
    ASSERT_EQ(encode(src, uvc, perm), 0);
    const uvc_info info = inspect_file(uvc);
    EXPECT_EQ(info.count, s.inside());
    ASSERT_EQ(decode(uvc, back, perm, src), 0);
    const io::RawImage out = io::read_raw_image(back);
    ASSERT_EQ(out.width, s.w);
    ASSERT_EQ(out.height, s.h);
    ASSERT_EQ(out.channels, (std::vector<std::string>{"R", "G", "B"}));
    EXPECT_EQ(out.type, c.type);  // as the source
    double worst = 0;
    for (size_t p = 0; p < size_t(s.w * s.h); ++p) {
      const float* o = out.pixels.data() + 3 * p;
      if (!s.in[p]) {
        for (int k = 0; k < 3; ++k) {
          if (std::isnan(c.fill)) EXPECT_TRUE(std::isnan(o[k])) << p;
          else EXPECT_EQ(o[k], 0.0f) << p;
        }
        continue;
      }
      worst = std::max(worst, angle_deg(o, in.position_vectors() + 3 * p));
    }
    // float: the decoded vectors exactly; half adds its rounding (< 0.06 degrees)
    EXPECT_LE(worst, info.max_error_deg + (c.type == PixelType::half ? 0.1 : 1e-9));
    // Without the permutation the order is recomputed from --like: the same image.
    ASSERT_EQ(decode(uvc, path("back2.exr"), "", src), 0);
    const io::RawImage out2 = io::read_raw_image(path("back2.exr"));
    ASSERT_EQ(out2.pixels.size(), out.pixels.size());
    EXPECT_EQ(std::memcmp(out2.pixels.data(), out.pixels.data(), out.pixels.size() * 4), 0);
    // The permutation holds pixel indices, each a pixel with a normal.
    const std::vector<uint64_t> pv = io::read_indices(perm, info.count);
    for (uint64_t p : pv) EXPECT_TRUE(s.in[size_t(p)]);
  }
  EXPECT_EQ(files(), (std::vector<std::string>{"back.exr", "back2.exr", "n.exr", "n.perm", "n.uvc"}));
}

// --channels picks a layer the automatic choice would not; a float vector file and a .ply out of
// an image hold one vector per pixel.
TEST_F(Convert, ChannelsOptionAndOtherOutputs) {
  const Sphere s;
  const std::string src = path("n.exr");
  write_sphere(src, s, {"a.R", "a.G", "a.B"}, PixelType::float32, 0.0f, {"b.R", "b.G", "b.B"});
  std::string err;
  EXPECT_NE(quietly(err, [&] { return encode(src, path("n.uvc")); }), 0);
  EXPECT_NE(err.find("several layers"), std::string::npos) << err;
  io::ImageOptions o;
  o.channels = "a.R,a.G,a.B";
  ASSERT_EQ(encode(src, path("n.uvc"), path("n.perm"), o), 0);
  ASSERT_EQ(decode(path("n.uvc"), path("back.npy"), path("n.perm"), src, "", o), 0);
  const io::Vectors v = io::read_vectors(path("back.npy"));
  ASSERT_EQ(v.count(), size_t(s.w * s.h));
  const uvc_info info = inspect_file(path("n.uvc"));
  for (size_t p = 0; p < v.count(); ++p) {
    if (!s.in[p]) {
      EXPECT_EQ(v.xyz[3 * p] == 0.0f && v.xyz[3 * p + 1] == 0.0f && v.xyz[3 * p + 2] == 0.0f, true) << p;
      continue;
    }
    EXPECT_LE(angle_deg(&v.xyz[3 * p], &s.n[3 * p]), info.max_error_deg + 1e-6) << p;
  }
  // decode --like without --channels cannot read the image the way encode did
  EXPECT_NE(quietly(err, [&] { return decode(path("n.uvc"), path("out.exr"), path("n.perm"), src); }), 0);
  EXPECT_NE(err.find(src), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(path("out.exr")));
}

// 8- and 16-bit PNG: the stored integers decode as n = 2c - 1 exactly, are written back as
// round((n + 1) / 2 * max), and the alpha channel masks.
TEST_F(Convert, PngQuantization) {
  for (const PixelType t : {PixelType::uint8, PixelType::uint16}) {
    SCOPED_TRACE(io::pixel_type_name(t));
    const double top = t == PixelType::uint8 ? 255.0 : 65535.0;
    // four pixels, RGBA codes: mid-grey, extremes, a masked pixel (alpha 0), alpha 1 (not masked)
    const double h = t == PixelType::uint8 ? 128 : 32768;
    const double codes[4][4] = {{0, h, top, top}, {top, 0, h - 1, top}, {1, 2, 3, 0}, {top, top, top, 1}};
    std::vector<float> px;
    for (const auto& c : codes)
      for (int k = 0; k < 4; ++k) px.push_back(float(c[k] / top));
    const std::string src = path("n.png");
    io::write_raw_image(src, image_request("png", 4, 1, {"R", "G", "B", "A"}, t, px));
    const io::RawImage raw = io::read_raw_image(src);
    ASSERT_EQ(raw.type, t);
    const io::NormalImage img = io::read_normal_image(src, {});
    ASSERT_EQ(img.layout.alpha, "A");
    EXPECT_EQ(img.state, (std::vector<uint8_t>{io::kPixelNormal, io::kPixelNormal, io::kPixelAlpha, io::kPixelNormal}));
    for (int p : {0, 1, 3})
      for (int k = 0; k < 3; ++k) {
        const double code = std::nearbyint(double(px[size_t(4 * p + k)]) * top);
        EXPECT_EQ(img.xyz[size_t(3 * p + k)], float((2.0 * code - top) / top)) << p << " " << k;
      }
    EXPECT_EQ(img.xyz[6] == 0.0f && img.xyz[7] == 0.0f && img.xyz[8] == 0.0f, true);
    // writing: exact codes, alpha 0 on the masked pixel
    const std::vector<float> vec = {-1.0f, 0.0f, 1.0f, 0.5f, -0.5f, 0.25f, 0, 0, 0, 0.001f, -0.001f, 0.999f};
    const std::vector<uint8_t> state = {0, 0, io::kPixelAlpha, 0};
    io::write_normal_image(path("w.png"), img.layout, vec.data(), state.data(), t, false);
    const io::RawImage w = io::read_raw_image(path("w.png"));
    ASSERT_EQ(w.channels, (std::vector<std::string>{"R", "G", "B", "A"}));
    ASSERT_EQ(w.type, t);
    for (int p = 0; p < 4; ++p) {
      for (int k = 0; k < 3; ++k) {
        const double want = p == 2 ? 0.0 : std::nearbyint((double(vec[size_t(3 * p + k)]) + 1.0) * 0.5 * top);
        EXPECT_EQ(std::nearbyint(double(w.pixels[size_t(4 * p + k)]) * top), want) << p << " " << k;
      }
      EXPECT_EQ(w.pixels[size_t(4 * p + 3)], p == 2 ? 0.0f : 1.0f);
    }
    // without masked pixels: RGB only
    io::write_normal_image(path("rgb.png"), img.layout, vec.data(), nullptr, t, false);
    EXPECT_EQ(io::read_raw_image(path("rgb.png")).channels.size(), 3u);
  }
}

// The sphere as an 8- and 16-bit PNG (and a 16-bit TIFF) with an alpha mask, through the CLI:
// codes come back within one step, the alpha mask is kept.
TEST_F(Convert, IntegerRoundTrips) {
  const Sphere s;
  for (const char* ext : {"png", "tif"})
    for (const PixelType t : {PixelType::uint8, PixelType::uint16}) {
      if (std::string(ext) == "tif" && t == PixelType::uint8) continue;
      SCOPED_TRACE(std::string(ext) + " " + io::pixel_type_name(t));
      const double top = t == PixelType::uint8 ? 255.0 : 65535.0;
      std::vector<float> px(size_t(s.w * s.h) * 4, 0.0f);
      for (size_t p = 0; p < size_t(s.w * s.h); ++p) {
        if (!s.in[p]) continue;  // colour and alpha 0
        for (int k = 0; k < 3; ++k) px[4 * p + size_t(k)] = float(std::nearbyint((s.n[3 * p + size_t(k)] + 1.0) * 0.5 * top) / top);
        px[4 * p + 3] = 1.0f;
      }
      const std::string src = path(std::string("n.") + ext), back = path(std::string("back.") + ext);
      io::write_raw_image(src, image_request(ext, s.w, s.h, {"R", "G", "B", "A"}, t, px));
      ASSERT_EQ(encode(src, path("n.uvc"), path("n.perm"), {}, 20), 0);
      EXPECT_EQ(inspect_file(path("n.uvc")).count, s.inside());
      ASSERT_EQ(decode(path("n.uvc"), back, path("n.perm"), src), 0);
      const io::RawImage out = io::read_raw_image(back);
      ASSERT_EQ(out.type, t);
      ASSERT_EQ(out.channels.size(), 4u);
      // each pixel holds its decoded vector quantized: round((n + 1) / 2 * max), exactly
      const std::vector<float> dec = decode_file(path("n.uvc"));
      const std::vector<uint64_t> pv = io::read_indices(path("n.perm"), dec.size() / 3);
      std::vector<double> want(size_t(s.w * s.h) * 3, 0.0);
      for (size_t j = 0; j < pv.size(); ++j)
        for (int k = 0; k < 3; ++k) want[3 * size_t(pv[j]) + size_t(k)] = std::nearbyint((double(dec[3 * j + size_t(k)]) + 1.0) * 0.5 * top);
      double worst = 0;
      for (size_t p = 0; p < size_t(s.w * s.h); ++p) {
        EXPECT_EQ(out.pixels[4 * p + 3], s.in[p] ? 1.0f : 0.0f) << p;
        for (int k = 0; k < 3; ++k) {
          const double code = std::nearbyint(double(out.pixels[4 * p + size_t(k)]) * top);
          EXPECT_EQ(code, want[3 * p + size_t(k)]) << p << " " << k;
          worst = std::max(worst, std::abs(code - std::nearbyint(double(px[4 * p + size_t(k)]) * top)));
        }
      }
      // and, 20 bits per vector being finer than 8-bit codes, within a step of the source in 8 bits
      if (t == PixelType::uint8) {
        EXPECT_LE(worst, 1.0);
      }
      // an explicit pixel type, and a PNG written from an EXR source's vectors
      ASSERT_EQ(decode(path("n.uvc"), path("b16.png"), path("n.perm"), src, "uint16"), 0);
      EXPECT_EQ(io::read_raw_image(path("b16.png")).type, PixelType::uint16);
      fs::remove(path("b16.png"));
    }
}

// Tangent-space maps: two channels with z reconstructed, and --flip-y.
TEST_F(Convert, TwoChannelsAndFlipY) {
  const Sphere s;
  std::vector<float> rg(size_t(s.w * s.h) * 2);
  for (size_t p = 0; p < size_t(s.w * s.h); ++p) {
    rg[2 * p] = s.n[3 * p];
    rg[2 * p + 1] = s.n[3 * p + 1];
  }
  const std::string src = path("rg.exr");
  io::write_raw_image(src, image_request("exr", s.w, s.h, {"R", "G"}, PixelType::float32, rg));
  std::string err;
  EXPECT_NE(quietly(err, [&] { return encode(src, path("n.uvc")); }), 0);
  EXPECT_NE(err.find("--reconstruct-z"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(path("n.uvc")));
  io::ImageOptions o;
  o.reconstruct_z = true;
  const io::NormalImage img = io::read_normal_image(src, o);
  EXPECT_EQ(img.masked(), 0u);  // x = y = 0 is the flat normal, not a hole
  for (size_t p = 0; p < size_t(s.w * s.h); ++p) {
    const double x = rg[2 * p], y = rg[2 * p + 1];
    EXPECT_EQ(img.xyz[3 * p + 2], float(std::sqrt(std::max(0.0, 1.0 - x * x - y * y)))) << p;
  }
  ASSERT_EQ(encode(src, path("n.uvc"), path("n.perm"), o), 0);
  ASSERT_EQ(decode(path("n.uvc"), path("back.exr"), path("n.perm"), src, "", o), 0);
  const io::RawImage back = io::read_raw_image(path("back.exr"));
  const uvc_info info = inspect_file(path("n.uvc"));
  for (size_t p = 0; p < size_t(s.w * s.h); ++p) EXPECT_LE(angle_deg(&back.pixels[3 * p], &img.xyz[3 * p]), info.max_error_deg + 1e-9);

  // --flip-y: y read negated, and negated again when written
  io::ImageOptions f;
  f.flip_y = true;
  write_sphere(path("n.exr"), s, {"R", "G", "B"}, PixelType::float32, 0.0f);
  const io::NormalImage flipped = io::read_normal_image(path("n.exr"), f);
  for (size_t p = 0; p < size_t(s.w * s.h); ++p) EXPECT_EQ(flipped.xyz[3 * p + 1], -s.n[3 * p + 1]);
  ASSERT_EQ(encode(path("n.exr"), path("f.uvc"), path("f.perm"), f), 0);
  ASSERT_EQ(decode(path("f.uvc"), path("fback.exr"), path("f.perm"), path("n.exr"), "", f), 0);
  const io::RawImage fb = io::read_raw_image(path("fback.exr"));
  const uvc_info finfo = inspect_file(path("f.uvc"));
  for (size_t p = 0; p < size_t(s.w * s.h); ++p)
    if (s.in[p]) {
      EXPECT_LE(angle_deg(&fb.pixels[3 * p], &s.n[3 * p]), finfo.max_error_deg + 1e-9);
    }
}

// The error image: the EXR holds the angle between each decoded vector and its pixel's normal
// (NaN on the background), the PNG its heat colour on the declared bound's scale.
TEST_F(Convert, ErrorImage) {
  const Sphere s;
  const std::string src = path("n.exr"), uvc = path("n.uvc"), perm = path("n.perm");
  write_sphere(src, s, {"R", "G", "B"}, PixelType::float32, 0.0f);
  ASSERT_EQ(encode(src, uvc, perm, {}, 12), 0);
  const uvc_info info = inspect_file(uvc);
  const std::vector<float> dec = decode_file(uvc);
  const std::vector<uint64_t> pv = io::read_indices(perm, info.count);
  std::vector<double> want(size_t(s.w * s.h), -1.0);
  for (size_t j = 0; j < pv.size(); ++j) {
    const float* r = &s.n[3 * size_t(pv[j])];
    const double l = std::sqrt(double(r[0]) * r[0] + double(r[1]) * r[1] + double(r[2]) * r[2]);
    const float* d = &dec[3 * j];
    const double a[3] = {r[0] / l, r[1] / l, r[2] / l};
    const double cx = a[1] * d[2] - a[2] * d[1], cy = a[2] * d[0] - a[0] * d[2], cz = a[0] * d[1] - a[1] * d[0];
    want[size_t(pv[j])] = std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), a[0] * d[0] + a[1] * d[1] + a[2] * d[2]) * (180.0 / kPi);
  }
  for (const bool with_perm : {true, false}) {
    SCOPED_TRACE(with_perm ? "with --permutation" : "order recomputed");
    tools::StatArgs a;
    a.input = uvc;
    a.reference = src;
    a.permutation = with_perm ? perm : "";
    a.error_image = path("err.exr");
    std::string err;
    ASSERT_EQ(quietly(err, [&] { return tools::run_stat(a); }), 0) << err;
    const io::RawImage e = io::read_raw_image(path("err.exr"));
    ASSERT_EQ(e.channels, (std::vector<std::string>{"Y"}));
    ASSERT_EQ(e.type, PixelType::float32);
    ASSERT_EQ(e.width, s.w);
    double worst = 0;
    for (size_t p = 0; p < size_t(s.w * s.h); ++p) {
      if (want[p] < 0) {
        EXPECT_TRUE(std::isnan(e.pixels[p])) << p;
        continue;
      }
      EXPECT_NEAR(e.pixels[p], want[p], 1e-6 * std::max(1.0, want[p])) << p;
      worst = std::max(worst, want[p]);
    }
    EXPECT_GT(worst, 0.0);
    EXPECT_LE(worst, info.max_error_deg + 1e-9);

    a.error_image = path("err.png");
    ASSERT_EQ(quietly(err, [&] { return tools::run_stat(a); }), 0) << err;
    const io::RawImage h = io::read_raw_image(path("err.png"));
    ASSERT_EQ(h.channels, (std::vector<std::string>{"R", "G", "B", "A"}));
    ASSERT_EQ(h.type, PixelType::uint8);
    for (size_t p = 0; p < size_t(s.w * s.h); ++p) {
      const float* o = &h.pixels[4 * p];
      if (want[p] < 0) {
        EXPECT_EQ(o[3], 0.0f) << p;
        continue;
      }
      uint8_t rgb[3];
      io::heat_color(want[p] / info.max_error_deg, rgb);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::nearbyint(o[k] * 255.0), rgb[k], 1.0) << p << " " << k;
      EXPECT_EQ(o[3], 1.0f);
    }
  }
  // the scale of the heat map
  uint8_t c[3];
  io::heat_color(0.0, c);
  EXPECT_EQ((std::vector<int>{c[0], c[1], c[2]}), (std::vector<int>{0, 0, 0}));
  io::heat_color(1.0 / 3.0, c);
  EXPECT_EQ((std::vector<int>{c[0], c[1], c[2]}), (std::vector<int>{255, 0, 0}));
  io::heat_color(2.0 / 3.0, c);
  EXPECT_EQ((std::vector<int>{c[0], c[1], c[2]}), (std::vector<int>{255, 255, 0}));
  io::heat_color(7.0, c);
  EXPECT_EQ((std::vector<int>{c[0], c[1], c[2]}), (std::vector<int>{255, 255, 255}));
}

// ---- point clouds ---------------------------------------------------------------------------

struct Cloud {
  std::vector<double> pos;
  std::vector<float> n;
  explicit Cloud(size_t count) {
    for (size_t i = 0; i < count; ++i) {
      const double t = double(i) * 0.7, z = 1.0 - 2.0 * (double(i) + 0.5) / double(count), r = std::sqrt(1 - z * z);
      pos.insert(pos.end(), {double(i), 0.5 * double(i), -0.25 * double(i)});
      n.insert(n.end(), {float(r * std::cos(t)), float(r * std::sin(t)), float(z)});
    }
  }
  size_t count() const { return n.size() / 3; }
};

void write_ply_file(const std::string& file, const Cloud& c, bool ascii, bool normals = true) {
  std::string h = std::string("ply\nformat ") + (ascii ? "ascii" : "binary_little_endian") + " 1.0\nelement vertex " + std::to_string(c.count()) +
                  "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) h += "property float nx\nproperty float ny\nproperty float nz\n";
  h += "property uchar red\nend_header\n";
  std::ofstream f(file, std::ios::binary);
  f << h;
  for (size_t i = 0; i < c.count(); ++i) {
    float v[7] = {float(c.pos[3 * i]), float(c.pos[3 * i + 1]), float(c.pos[3 * i + 2]), c.n[3 * i], c.n[3 * i + 1], c.n[3 * i + 2], 0};
    const int nv = normals ? 6 : 3;
    if (ascii) {
      char line[256];
      for (int k = 0; k < nv; ++k) {
        std::snprintf(line, sizeof line, "%.9g ", double(v[k]));
        f << line;
      }
      f << "7\n";
    } else {
      f.write(reinterpret_cast<const char*>(v), std::streamsize(4 * nv));
      const unsigned char red = 7;
      f.write(reinterpret_cast<const char*>(&red), 1);
    }
  }
}

TEST_F(Convert, PointClouds) {
  const Cloud c(300);
  for (const bool ascii : {true, false}) {
    SCOPED_TRACE(ascii ? "ascii" : "binary");
    const std::string src = path("c.ply");
    write_ply_file(src, c, ascii);
    const io::Source in = io::read_source(src);
    ASSERT_EQ(in.kind, io::FileKind::pointcloud);
    ASSERT_EQ(in.count(), c.count());
    for (size_t i = 0; i < 3 * c.count(); ++i) {
      ASSERT_EQ(in.vectors()[i], c.n[i]) << i;  // float in, float out: exact
      ASSERT_EQ(in.positions[i], double(float(c.pos[i]))) << i;
    }
    ASSERT_EQ(encode(src, path("c.uvc"), path("c.perm")), 0);
    const uvc_info info = inspect_file(path("c.uvc"));
    // back to their points, with the source's positions
    ASSERT_EQ(decode(path("c.uvc"), path("back.ply"), path("c.perm"), src), 0);
    const io::CloudNormals back = io::read_cloud_normals(path("back.ply"));
    ASSERT_EQ(back.count(), c.count());
    for (size_t i = 0; i < c.count(); ++i) {
      for (int k = 0; k < 3; ++k) EXPECT_EQ(back.positions[3 * i + size_t(k)], in.positions[3 * i + size_t(k)]);
      EXPECT_LE(angle_deg(&back.normals[3 * i], &c.n[3 * i]), info.max_error_deg + 1e-9) << i;
    }
    // without --permutation: the order recomputed from --like gives the same file
    ASSERT_EQ(decode(path("c.uvc"), path("back2.ply"), "", src), 0);
    EXPECT_EQ(io::read_file(path("back2.ply")), io::read_file(path("back.ply")));
    // without --like: file order, positions 0
    ASSERT_EQ(decode(path("c.uvc"), path("plain.ply"), "", ""), 0);
    const io::CloudNormals plain = io::read_cloud_normals(path("plain.ply"));
    const std::vector<float> dec = decode_file(path("c.uvc"));
    ASSERT_EQ(plain.count(), c.count());
    for (size_t i = 0; i < 3 * c.count(); ++i) {
      EXPECT_EQ(plain.positions[i], 0.0);
      EXPECT_EQ(plain.normals[i], dec[i]);
    }
    // --permutation without --like into a vector file: input order
    ASSERT_EQ(decode(path("c.uvc"), path("ordered.f32"), path("c.perm")), 0);
    const io::Vectors ordered = io::read_vectors(path("ordered.f32"));
    for (size_t i = 0; i < 3 * c.count(); ++i) EXPECT_EQ(ordered.xyz[i], back.normals[i]);
  }
  // PCD (ascii), through Open3D's reader too
  {
    std::ofstream f(path("c.pcd"));
    f << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z normal_x normal_y normal_z\nSIZE 4 4 4 4 4 4\nTYPE F F F F F F\nCOUNT 1 1 1 1 1 1\nWIDTH "
      << c.count() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << c.count() << "\nDATA ascii\n";
    for (size_t i = 0; i < c.count(); ++i) {
      char line[256];
      std::snprintf(line, sizeof line, "%.9g %.9g %.9g %.9g %.9g %.9g\n", c.pos[3 * i], c.pos[3 * i + 1], c.pos[3 * i + 2], double(c.n[3 * i]),
                    double(c.n[3 * i + 1]), double(c.n[3 * i + 2]));
      f << line;
    }
  }
  const io::Source pcd = io::read_source(path("c.pcd"));
  ASSERT_EQ(pcd.count(), c.count());
  for (size_t i = 0; i < 3 * c.count(); ++i) EXPECT_EQ(pcd.vectors()[i], c.n[i]) << i;
  ASSERT_EQ(encode(path("c.pcd"), path("pcd.uvc")), 0);
}

// ---- bad input ------------------------------------------------------------------------------

// Each fails with a message naming the file and the problem, a non-zero exit and no output.
TEST_F(Convert, BadInput) {
  const Sphere s;
  write_sphere(path("n.exr"), s, {"R", "G", "B"}, PixelType::half, 0.0f);
  ASSERT_EQ(encode(path("n.exr"), path("n.uvc"), path("n.perm")), 0);
  {
    std::ofstream(path("text.exr")) << "not an image\n";
    std::ofstream(path("text.png")) << "not an image\n";
    std::ofstream(path("text.ply")) << "not a cloud\n";
    std::vector<float> gray(64, 0.5f);
    io::write_raw_image(path("gray.png"), image_request("png", 8, 8, {"R"}, PixelType::uint8, gray));  // one channel
    // (a truncated PNG is refused too, but OpenImageIO 2.4 leaks its message doing so, which
    // fails sanitizer builds: the truncated file here is an EXR)
    const std::vector<uint8_t> exr = [&] {
      std::vector<float> px(3 * 64, 0.5f);
      io::write_raw_image(path("t.exr"), image_request("exr", 8, 8, {"R", "G", "B"}, PixelType::float32, px));
      std::vector<uint8_t> b = io::read_file(path("t.exr"));
      fs::remove(path("t.exr"));
      return b;
    }();
    std::ofstream(path("trunc.exr"), std::ios::binary).write(reinterpret_cast<const char*>(exr.data()), std::streamsize(exr.size() - 40));
    std::vector<float> ya(2 * 64, 0.5f);
    io::write_raw_image(path("ya.png"), image_request("png", 8, 8, {"Y", "A"}, PixelType::uint8, ya));
    std::vector<float> rg(2 * 64, 0.5f);
    io::write_raw_image(path("rg.exr"), image_request("exr", 8, 8, {"R", "G"}, PixelType::half, rg));
    write_ply_file(path("nonormals.ply"), Cloud(10), true, false);
    write_ply_file(path("shortply.ply"), Cloud(10), false);
    fs::resize_file(path("shortply.ply"), fs::file_size(path("shortply.ply")) - 40);
    std::vector<float> small(size_t(32 * 24) * 3, 0.5f);
    io::write_raw_image(path("small.exr"), image_request("exr", 32, 24, {"R", "G", "B"}, PixelType::half, small));
    fs::create_directory(path("dir.exr"));
  }
  const std::vector<std::string> before = files();
  struct Case {
    const char* name;
    std::function<int()> run;
    std::string file, what;
  };
  auto enc = [&](const std::string& in) { return [&, in] { return encode(path(in), path("out.uvc"), path("out.perm")); }; };
  const std::vector<Case> cases = {
      {"missing", enc("nope.exr"), "nope.exr", "No such file"},
      {"missing png", enc("nope.png"), "nope.png", "No such file"},
      {"directory", enc("dir.exr"), "dir.exr", "directory"},
      {"text as exr", enc("text.exr"), "text.exr", "cannot read the image"},
      {"text as png", enc("text.png"), "text.png", "cannot read the image"},
      {"truncated exr", enc("trunc.exr"), "trunc.exr", "cannot read the image"},
      {"one channel", enc("gray.png"), "gray.png", "no 3 channels"},
      {"gray alpha", enc("ya.png"), "ya.png", "its channels: Y, A"},
      {"two channels", enc("rg.exr"), "rg.exr", "--reconstruct-z"},
      {"ply without normals", enc("nonormals.ply"), "nonormals.ply", "no normals"},
      {"not a ply", enc("text.ply"), "text.ply", "not a PLY file"},
      {"truncated ply", enc("shortply.ply"), "shortply.ply", "cannot read the point cloud"},
      {"missing ply", enc("nope.ply"), "nope.ply", "No such file"},
      {"like of another size", [&] { return decode(path("n.uvc"), path("out.exr"), path("n.perm"), path("small.exr")); }, "small.exr",
       "32x24 image"},
      {"like without perm of another size", [&] { return decode(path("n.uvc"), path("out.exr"), "", path("small.exr")); }, "small.exr",
       "must be the file that was encoded"},
      {"image without like", [&] { return decode(path("n.uvc"), path("out.exr"), path("n.perm")); }, "out.exr", "needs --like"},
      {"missing like", [&] { return decode(path("n.uvc"), path("out.exr"), path("n.perm"), path("nope.exr")); }, "nope.exr", "No such file"},
      {"perm without like", [&] { return decode(path("n.uvc"), path("out.f32"), path("n.perm")); }, "n.perm", "needs --like"},
      {"png as half", [&] { return decode(path("n.uvc"), path("out.png"), path("n.perm"), path("n.exr"), "half"); }, "out.png", "uint8 or uint16"},
      {"ply out from image like", [&] { return decode(path("n.uvc"), path("out.pcd"), path("n.perm"), path("n.exr")); }, "out.pcd", ".ply only"},
      {"error image without image",
       [&] {
         tools::StatArgs a;
         a.input = path("n.uvc");
         a.error_image = path("out.exr");
         return tools::run_stat(a);
       },
       "--error-image", "--reference"},
      {"error image kind",
       [&] {
         tools::StatArgs a;
         a.input = path("n.uvc");
         a.reference = path("n.exr");
         a.error_image = path("out.tif");
         return tools::run_stat(a);
       },
       "out.tif", ".exr (degrees) or .png"},
      {"stat reference of another size",
       [&] {
         tools::StatArgs a;
         a.input = path("n.uvc");
         a.reference = path("small.exr");
         a.permutation = path("n.perm");
         a.error_image = path("out.exr");
         return tools::run_stat(a);
       },
       "small.exr", "holds"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    std::string err;
    const int rc = quietly(err, c.run);
    EXPECT_NE(rc, 0);
    EXPECT_NE(err.find(c.file), std::string::npos) << err;
    EXPECT_NE(err.find(c.what), std::string::npos) << err;
    EXPECT_EQ(files(), before);  // no output, no temporary file
  }
}

// Outputs never replace an input, and a permutation naming a masked pixel is refused.
TEST_F(Convert, NoClobberAndPermutationChecks) {
  const Sphere s;
  write_sphere(path("n.exr"), s, {"R", "G", "B"}, PixelType::float32, 0.0f);
  ASSERT_EQ(encode(path("n.exr"), path("n.uvc"), path("n.perm")), 0);
  const std::vector<uint8_t> src = io::read_file(path("n.exr"));
  std::string err;
  EXPECT_NE(quietly(err, [&] { return decode(path("n.uvc"), path("n.exr"), path("n.perm"), path("n.exr")); }), 0);
  EXPECT_NE(err.find("refusing to overwrite"), std::string::npos) << err;
  EXPECT_EQ(io::read_file(path("n.exr")), src);
  // a permutation onto a background pixel
  std::vector<uint64_t> pv = io::read_indices(path("n.perm"), inspect_file(path("n.uvc")).count);
  pv[0] = 0;  // the corner: background
  io::write_indices(path("bad.perm"), pv.data(), pv.size(), 32);
  EXPECT_NE(quietly(err, [&] { return decode(path("n.uvc"), path("out.exr"), path("bad.perm"), path("n.exr")); }), 0);
  EXPECT_NE(err.find("no normal"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(path("out.exr")));
  // read_vectors and VectorSource read images and clouds too (default options)
  EXPECT_EQ(io::read_vectors(path("n.exr")).count(), s.inside());
  EXPECT_EQ(io::VectorSource(path("n.exr")).count(), s.inside());
}

}  // namespace

#endif
