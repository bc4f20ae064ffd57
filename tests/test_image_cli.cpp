// uvc encode / decode / stat on normal maps stored with the image layout (format/SPEC.md section
// 23), in-process: a PNG with alpha, a half EXR with a data window, attributes and NaN and zero
// background, 16-bit lossless, flip-y, tiles; each decoded alone to the source's size, window,
// channel names, pixel type and attributes, its background as held and every written pixel within
// the declared bound; stat --check, --json, --error-image and --heatmap; --as-set; refusals;
// multi-part EXR (--part), colour-encoded float maps, two-channel (--reconstruct-z) maps.
#include "commands.hpp"
#include "image_io.hpp"
#include "vector_io.hpp"

#include <uvc/uvc.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using namespace uvc;
using io::PixelType;

class ImageCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) / (std::string("uvc_image_cli_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// Runs f with stdout and stderr captured into text; returns f's exit code.
template <class F>
int captured(std::string& text, F&& f) {
  std::fflush(stdout);
  std::fflush(stderr);
  char tmpl[] = "/tmp/uvc_image_cli_XXXXXX";
  const int fd = ::mkstemp(tmpl);
  const int so = ::dup(1), se = ::dup(2);
  ::dup2(fd, 1);
  ::dup2(fd, 2);
  const int rc = f();
  std::fflush(stdout);
  std::fflush(stderr);
  ::dup2(so, 1);
  ::dup2(se, 2);
  ::close(so);
  ::close(se);
  ::close(fd);
  std::ifstream in(tmpl);
  text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  ::unlink(tmpl);
  return rc;
}

tools::EncodeArgs encode_args(const std::string& in, const std::string& out, double bound, const io::ImageOptions& o) {
  tools::EncodeArgs a;
  a.input = in;
  a.output = out;
  a.max_error_deg = bound;
  a.image = o;
  return a;
}

int encode(const std::string& in, const std::string& out, double bound, bool lossless = false, io::ImageOptions o = {}, bool as_set = false) {
  tools::EncodeArgs a = encode_args(in, out, bound, o);
  a.lossless = lossless;
  a.as_set = as_set;
  a.quiet = true;
  return tools::run_encode(a);
}

int decode(const std::string& in, const std::string& out) {
  tools::DecodeArgs a;
  a.input = in;
  a.output = out;
  return tools::run_decode(a);
}

// A smooth normal field over w x h: components in [-1, 1].
void normal_at(int x, int y, double n[3]) {
  n[0] = 0.5 * std::sin(0.21 * x + 0.1 * y);
  n[1] = 0.4 * std::cos(0.17 * y - 0.05 * x);
  n[2] = 1.0;
  const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  for (int c = 0; c < 3; ++c) n[c] /= l;
}

double angle_deg(const double a[3], const double b[3]) {
  const double la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), lb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
  const double cx = a[1] * b[2] - a[2] * b[1], cy = a[2] * b[0] - a[0] * b[2], cz = a[0] * b[1] - a[1] * b[0];
  return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz) / (la * lb), (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (la * lb)) * 180.0 / M_PI;
}

uvc_info inspect(const std::string& file) {
  const std::vector<uint8_t> b = io::read_file(file);
  uvc_info info;
  info.struct_size = sizeof info;
  EXPECT_EQ(uvc_inspect(b.data(), b.size(), &info, nullptr), UVC_OK);
  return info;
}

double code(float v, double m) { return std::nearbyint(double(v) * m); }

// A request for an image of the data window w x h at (0, 0).
io::ImageWrite request(const char* format, int w, int h, std::vector<std::string> channels, PixelType type, const std::vector<float>& px) {
  io::ImageWrite r;
  r.format = format;
  r.width = w;
  r.height = h;
  r.channels = std::move(channels);
  r.file_type = type;
  r.pixels = px.data();
  return r;
}

}  // namespace

TEST_F(ImageCli, PngWithAlphaDecodesAloneWithinTheBound) {
  const int w = 23, h = 17;
  std::vector<float> px(size_t(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* o = px.data() + (size_t(y) * w + x) * 4;
      double n[3];
      normal_at(x, y, n);
      for (int c = 0; c < 3; ++c) o[c] = float(std::nearbyint((n[c] + 1) * 0.5 * 255) / 255.0);
      o[3] = 1.0f;
      if ((x * 7 + y * 3) % 11 == 0) o[0] = float(13 / 255.0), o[1] = float(200 / 255.0), o[2] = 0.0f, o[3] = 0.0f;  // no normal, a colour kept
    }
  io::ImageWrite req = request("png", w, h, {"R", "G", "B", "A"}, PixelType::uint8, px);
  io::write_raw_image(path("n.png"), req);
  ASSERT_EQ(encode(path("n.png"), path("n.uvc"), 0.5), 0);
  const uvc_info info = inspect(path("n.uvc"));
  EXPECT_EQ(info.layout, uint32_t(UVC_LAYOUT_IMAGE));
  EXPECT_EQ(info.count, uint64_t(w) * h);
  EXPECT_LE(info.max_error_deg, 0.5);
  fs::create_directories(path("alone"));
  fs::rename(path("n.uvc"), path("alone/n.uvc"));
  ASSERT_EQ(decode(path("alone/n.uvc"), path("back.png")), 0);
  const io::RawImage src = io::read_raw_image(path("n.png")), back = io::read_raw_image(path("back.png"));
  ASSERT_EQ(back.width, w);
  ASSERT_EQ(back.height, h);
  ASSERT_EQ(back.channels.size(), 4u);
  EXPECT_EQ(back.type, PixelType::uint8);
  double worst = 0;
  for (size_t p = 0; p < size_t(w) * h; ++p) {
    const float* s = src.pixels.data() + 4 * p;
    const float* b = back.pixels.data() + 4 * p;
    if (s[3] == 0.0f) {
      for (int c = 0; c < 4; ++c) EXPECT_EQ(code(b[c], 255), code(s[c], 255)) << "background pixel " << p;
      continue;
    }
    EXPECT_EQ(b[3], 1.0f);
    double a[3], g[3];
    for (int c = 0; c < 3; ++c) a[c] = 2 * code(s[c], 255) / 255 - 1, g[c] = 2 * code(b[c], 255) / 255 - 1;
    worst = std::max(worst, angle_deg(a, g));
  }
  EXPECT_LE(worst, info.max_error_deg + 1e-9);
  EXPECT_GT(worst, 0.0);  // lossy: a test that could not fail on a lossless path otherwise
  // stat --check --json, the error image and the heat map.
  tools::StatArgs s;
  s.input = path("alone/n.uvc");
  s.reference = path("n.png");
  s.check = true;
  s.json = true;
  s.error_image = path("err.exr");
  s.heatmap = path("heat.png");
  std::string out;
  ASSERT_EQ(captured(out, [&] { return tools::run_stat(s); }), 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j["check"], "pass");
  EXPECT_EQ(j["count"], uint64_t(w) * h);
  EXPECT_EQ(j["width"], w);
  EXPECT_EQ(j["height"], h);
  EXPECT_NEAR(j["max_error_deg"].get<double>(), worst, 1e-9);
  EXPECT_DOUBLE_EQ(j["bits_per_vector"].get<double>(), info.bits_per_vector);
  const io::RawImage err = io::read_raw_image(path("err.exr")), heat = io::read_raw_image(path("heat.png"));
  ASSERT_EQ(err.width, w);
  EXPECT_TRUE(std::isnan(err.pixels[0]));  // pixel 0 has no normal
  EXPECT_EQ(heat.height, h + 4 + 10 + 4 + 10 + 4);  // the scale band below the map
  EXPECT_GE(heat.width, 96);
}

TEST_F(ImageCli, HalfExrKeepsWindowNamesTypeAttributesAndBackground) {
  const int w = 19, h = 11;
  std::vector<float> px(size_t(w) * h * 4);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* o = px.data() + (size_t(y) * w + x) * 4;
      double n[3];
      normal_at(x, y, n);
      for (int c = 0; c < 3; ++c) o[c] = float(n[c]);
      o[3] = float(x + y);  // another channel: not carried
      if (x < 3) o[0] = o[1] = o[2] = 0.0f;
      if (y == 5 && x > 10) o[0] = o[1] = o[2] = nan;
    }
  io::ImageWrite req = request("exr", w, h, {"N.x", "N.y", "N.z", "depth.Z"}, PixelType::half, px);
  req.x = 4;
  req.y = -2;
  req.full_x = 0;
  req.full_y = 0;
  req.full_width = 40;
  req.full_height = 30;
  req.attributes = {{"uvcTest", "string", "uvc tests"}, {"compression", "string", "piz"}};
  io::write_raw_image(path("r.exr"), req);
  ASSERT_EQ(encode(path("r.exr"), path("r.uvc"), 0.06), 0);
  ASSERT_EQ(decode(path("r.uvc"), path("back.exr")), 0);
  const io::RawImage src = io::read_raw_image(path("r.exr")), back = io::read_raw_image(path("back.exr"));
  EXPECT_EQ(back.width, w);
  EXPECT_EQ(back.x, 4);
  EXPECT_EQ(back.y, -2);
  EXPECT_EQ(back.full_width, 40);
  EXPECT_EQ(back.full_height, 30);
  ASSERT_EQ(back.channels.size(), 3u);
  int ix[3];
  for (int c = 0; c < 3; ++c) {
    const auto it = std::find(back.channels.begin(), back.channels.end(), std::string("N.") + "xyz"[c]);
    ASSERT_NE(it, back.channels.end());
    ix[c] = int(it - back.channels.begin());
    EXPECT_EQ(back.channel_types[size_t(ix[c])], PixelType::half);
  }
  auto attr = [](const io::RawImage& r, const std::string& name) {
    for (const io::ImageAttribute& a : r.attributes)
      if (a.name == name) return a.value;
    return std::string("(none)");
  };
  EXPECT_EQ(attr(back, "uvcTest"), "uvc tests");
  EXPECT_EQ(attr(back, "compression"), "piz");
  const uvc_info info = inspect(path("r.uvc"));
  double worst = 0;
  for (size_t p = 0; p < size_t(w) * h; ++p) {
    const float* s = src.pixels.data() + 4 * p;  // N.x N.y N.z depth.Z in the source's order
    double a[3], g[3];
    bool hole = false;
    for (int c = 0; c < 3; ++c) a[c] = s[c], g[c] = back.pixels[3 * p + size_t(ix[c])], hole = hole || !std::isfinite(a[c]);
    hole = hole || (a[0] == 0 && a[1] == 0 && a[2] == 0);
    if (hole) {
      for (int c = 0; c < 3; ++c) {
        if (std::isnan(a[c])) EXPECT_TRUE(std::isnan(g[c])) << p;
        else EXPECT_EQ(std::memcmp(&s[c], &back.pixels[3 * p + size_t(ix[c])], 4), 0) << p;
      }
      continue;
    }
    worst = std::max(worst, angle_deg(a, g));
  }
  EXPECT_LE(worst, info.max_error_deg + 1e-9);
  EXPECT_LE(info.max_error_deg, 0.06);
  EXPECT_GT(info.invalid_count, 0u);
}

TEST_F(ImageCli, LosslessSixteenBitFlipYAndTiles) {
  const int w = 16, h = 9;
  std::vector<float> px(size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double n[3];
      normal_at(x, y, n);
      for (int c = 0; c < 3; ++c) px[(size_t(y) * w + x) * 3 + size_t(c)] = float(std::nearbyint((n[c] + 1) * 0.5 * 65535) / 65535.0);
    }
  io::ImageWrite req = request("tif", w, h, {"R", "G", "B"}, PixelType::uint16, px);
  req.tile_width = req.tile_height = 16;
  io::write_raw_image(path("m.tif"), req);
  io::ImageOptions flip;
  flip.flip_y = true;
  ASSERT_EQ(encode(path("m.tif"), path("m.uvc"), 0, true, flip), 0);
  ASSERT_EQ(decode(path("m.uvc"), path("back.tif")), 0);
  const io::RawImage src = io::read_raw_image(path("m.tif")), back = io::read_raw_image(path("back.tif"));
  EXPECT_EQ(back.type, PixelType::uint16);
  EXPECT_EQ(back.tile_width, 16);
  ASSERT_EQ(back.pixels.size(), src.pixels.size());
  for (size_t i = 0; i < src.pixels.size(); ++i) ASSERT_EQ(code(back.pixels[i], 65535), code(src.pixels[i], 65535)) << i;
  // The flip is in the file: the vectors uvc_decode gives are y-up, the negated green.
  std::vector<float> v(size_t(w) * h * 3);
  const std::vector<uint8_t> b = io::read_file(path("m.uvc"));
  ASSERT_EQ(uvc_decode(b.data(), b.size(), v.data(), 12, v.size() / 3, nullptr), UVC_OK);
  EXPECT_NEAR(v[1], -(2 * code(src.pixels[1], 65535) / 65535 - 1), 1e-6);
  // --lossless needs codes; a failed encode leaves nothing behind.
  std::vector<float> f(size_t(w) * h * 3, 0.5f);
  req.format = "exr";
  req.file_type = PixelType::float32;
  req.tile_width = req.tile_height = 0;
  req.pixels = f.data();
  io::write_raw_image(path("f.exr"), req);
  std::string err;
  EXPECT_NE(captured(err, [&] { return encode(path("f.exr"), path("f.uvc"), 0, true); }), 0);
  EXPECT_NE(err.find("--lossless is for 8- and 16-bit sources"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(path("f.uvc")));
}

TEST_F(ImageCli, AsSetVectorsAndRefusals) {
  const int w = 8, h = 8;
  std::vector<float> px(size_t(w) * h * 3);
  for (size_t p = 0; p < px.size() / 3; ++p) {
    double n[3];
    normal_at(int(p % w), int(p / w), n);
    for (int c = 0; c < 3; ++c) px[3 * p + size_t(c)] = float(n[c]);
  }
  const io::ImageWrite req = request("exr", w, h, {"R", "G", "B"}, PixelType::float32, px);
  io::write_raw_image(path("s.exr"), req);
  ASSERT_EQ(encode(path("s.exr"), path("set.uvc"), 0.1, false, {}, true), 0);
  EXPECT_EQ(inspect(path("set.uvc")).layout, uint32_t(UVC_LAYOUT_SET));
  ASSERT_EQ(encode(path("s.exr"), path("img.uvc"), 0.1), 0);
  ASSERT_EQ(decode(path("img.uvc"), path("v.npy")), 0);  // one vector per pixel
  EXPECT_EQ(io::read_vectors(path("v.npy")).count(), size_t(w) * h);
  std::string err;
  tools::DecodeArgs a;
  a.input = path("img.uvc");
  a.output = path("img.uvc");
  EXPECT_NE(captured(err, [&] { return tools::run_decode(a); }), 0);  // never onto its input
  EXPECT_GT(fs::file_size(path("img.uvc")), 0u);
  a.output = path("x.exr");
  a.like = path("s.exr");
  EXPECT_NE(captured(err, [&] { return tools::run_decode(a); }), 0);
  EXPECT_NE(err.find("decodes alone"), std::string::npos) << err;
  tools::StatArgs s;
  s.input = path("img.uvc");
  s.heatmap = path("h.png");
  EXPECT_NE(captured(err, [&] { return tools::run_stat(s); }), 0);
  EXPECT_NE(err.find("need --reference"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(path("h.png")));
}

namespace {

// The image description of a .uvc file.
uvc_image_desc describe(const std::string& file) {
  const std::vector<uint8_t> b = io::read_file(file);
  uvc_image_desc d;
  uvc_image_desc_init(&d);
  EXPECT_EQ(uvc_image_inspect(b.data(), b.size(), &d, nullptr, 0, nullptr, nullptr), UVC_OK);
  return d;
}

// An encode's exit code, with -v's lines (or the error) in text.
int encode_verbose(std::string& text, const std::string& in, const std::string& out, double bound, const io::ImageOptions& o) {
  tools::EncodeArgs a = encode_args(in, out, bound, o);
  a.verbose = true;
  return captured(text, [&] { return tools::run_encode(a); });
}

// An encode that must fail: its message names the file and says `says`, and nothing is written.
std::string expect_refused(const std::string& in, const std::string& out, double bound, const io::ImageOptions& o, const std::string& says) {
  std::string text;
  EXPECT_NE(encode_verbose(text, in, out, bound, o), 0);
  EXPECT_NE(text.find(in), std::string::npos) << text;
  EXPECT_NE(text.find(says), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
  return text;
}

// The normals of normal_at as float channels: (n + 1) / 2 when colour, else n; pixels with
// x % 5 == 0 hold 0 (no normal).
std::vector<float> normal_pixels(int w, int h, bool colour) {
  std::vector<float> px(size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double n[3];
      normal_at(x, y, n);
      for (int c = 0; c < 3; ++c) px[(size_t(y) * w + x) * 3 + size_t(c)] = x % 5 == 0 ? 0.0f : float(colour ? (n[c] + 1) * 0.5 : n[c]);
    }
  return px;
}

}  // namespace

TEST_F(ImageCli, MultiPartExrPicksThePartWithNormalsAndWritesItBack) {
  const int w = 21, h = 13;
  std::vector<float> beauty(size_t(w) * h * 4, 0.25f), depth(size_t(w) * h, 7.0f);
  const std::vector<float> normals = normal_pixels(w, h, false);
  io::ImageWrite req = request("exr", w, h, {"R", "G", "B", "A"}, PixelType::half, beauty);
  req.part_name = "beauty";
  req.more_parts.push_back(request("exr", w, h, {"Z"}, PixelType::float32, depth));
  req.more_parts.back().part_name = "depth";
  req.more_parts.push_back(request("exr", w, h, {"N.x", "N.y", "N.z"}, PixelType::half, normals));
  req.more_parts.back().part_name = "normals";
  io::write_raw_image(path("mp.exr"), req);
  ASSERT_EQ(io::read_raw_image(path("mp.exr")).parts.size(), 3u);

  // Parts 0 (R, G, B) and 2 could hold normals: the one named for them is picked, and -v says so.
  std::string text;
  ASSERT_EQ(encode_verbose(text, path("mp.exr"), path("mp.uvc"), 0.1, {}), 0) << text;
  EXPECT_NE(text.find("part 2 'normals' of 3 (the only one named for normals)"), std::string::npos) << text;
  const uvc_image_desc d = describe(path("mp.uvc"));
  EXPECT_EQ(d.part, 2u);
  EXPECT_STREQ(d.layer, "normals");
  EXPECT_STREQ(d.channels[0], "N.x");
  // --part by index and by name pick the same part: the same bytes.
  io::ImageOptions by_index, by_name;
  by_index.part = "2";
  by_name.part = "normals";
  ASSERT_EQ(encode(path("mp.exr"), path("i.uvc"), 0.1, false, by_index), 0);
  ASSERT_EQ(encode(path("mp.exr"), path("n.uvc"), 0.1, false, by_name), 0);
  EXPECT_EQ(io::read_file(path("i.uvc")), io::read_file(path("mp.uvc")));
  EXPECT_EQ(io::read_file(path("n.uvc")), io::read_file(path("mp.uvc")));

  // Decoded: a single-part EXR named as the part, its channels and type, within the bound.
  ASSERT_EQ(decode(path("mp.uvc"), path("back.exr")), 0);
  const io::RawImage back = io::read_raw_image(path("back.exr"));
  ASSERT_EQ(back.parts.size(), 1u);
  EXPECT_EQ(back.parts[0].name, "normals");
  ASSERT_EQ(back.channels, (std::vector<std::string>{"N.x", "N.y", "N.z"}));
  EXPECT_EQ(back.type, PixelType::half);
  const io::RawImage src = io::read_raw_image(path("mp.exr"), 2);
  double worst = 0;
  size_t holes = 0;
  for (size_t p = 0; p < size_t(w) * h; ++p) {
    double a[3], g[3];
    for (int c = 0; c < 3; ++c) a[c] = src.pixels[3 * p + size_t(c)], g[c] = back.pixels[3 * p + size_t(c)];
    if (a[0] == 0 && a[1] == 0 && a[2] == 0) {
      ++holes;
      EXPECT_TRUE(g[0] == 0 && g[1] == 0 && g[2] == 0) << p;
      continue;
    }
    worst = std::max(worst, angle_deg(a, g));
  }
  EXPECT_EQ(holes, inspect(path("mp.uvc")).invalid_count);
  EXPECT_GT(worst, 0.0);
  EXPECT_LE(worst, d.max_error_deg + 1e-9);
  // stat reads the reference's part from the file.
  tools::StatArgs s;
  s.input = path("mp.uvc");
  s.reference = path("mp.exr");
  s.check = true;
  ASSERT_EQ(captured(text, [&] { return tools::run_stat(s); }), 0) << text;

  // Refusals name the file and list its parts; nothing is written.
  struct Bad {
    std::string part, says;
  };
  for (const Bad& b : {Bad{"3", "has no part '3'"}, Bad{"depth", "part 1 'depth': no 3 channels"}, Bad{"-1", "has no part '-1'"}}) {
    io::ImageOptions o;
    o.part = b.part;
    text = expect_refused(path("mp.exr"), path("bad.uvc"), 0.1, o, b.says);
    if (b.part != "depth") {
      EXPECT_NE(text.find("0 'beauty': R, G, B, A; 1 'depth': Z; 2 'normals': N.x, N.y, N.z"), std::string::npos) << text;
    }
  }
  // Two parts named for normals: no guess.
  io::ImageWrite two = request("exr", w, h, {"R", "G", "B"}, PixelType::half, normals);
  two.part_name = "normals_a";
  two.more_parts.push_back(request("exr", w, h, {"R", "G", "B"}, PixelType::half, normals));
  two.more_parts.back().part_name = "normals_b";
  io::write_raw_image(path("two.exr"), two);
  expect_refused(path("two.exr"), path("bad.uvc"), 0.1, {},
                 "several of its 2 parts (0 'normals_a': R, G, B; 1 'normals_b': R, G, B) could hold the normals: choose one with --part");
}

// (n + 1) / 2 in half and float channels: read as n = 2c - 1, written back as colour, and every
// pixel as written within the bound asked for.
TEST_F(ImageCli, ColourEncodedFloatMapsRoundTripWithinTheBound) {
  const int w = 25, h = 14;
  const std::vector<float> px = normal_pixels(w, h, true);
  for (PixelType type : {PixelType::half, PixelType::float32}) {
    SCOPED_TRACE(io::pixel_type_name(type));
    const std::string src = path(std::string("c-") + io::pixel_type_name(type) + ".exr");
    io::write_raw_image(src, request("exr", w, h, {"R", "G", "B"}, type, px));
    // Read as they are, the values look like colour: a warning says so, and nothing is guessed.
    std::string text;
    ASSERT_EQ(encode_verbose(text, src, path("plain.uvc"), 0.5, {}), 0);
    EXPECT_NE(text.find("add --color-encoded"), std::string::npos) << text;
    EXPECT_EQ(describe(path("plain.uvc")).flags & UVC_IMAGE_COLOR_ENCODED, 0u);
    io::ImageOptions o;
    o.color_encoded = true;
    for (double bound : {0.5, 0.08}) {
      SCOPED_TRACE(bound);
      fs::remove(path("c.uvc"));
      fs::remove(path("back.exr"));
      ASSERT_EQ(encode_verbose(text, src, path("c.uvc"), bound, o), 0) << text;
      EXPECT_EQ(text.find("add --color-encoded"), std::string::npos) << text;
      EXPECT_NE(text.find("what decode writes (colour) checked"), std::string::npos) << text;
      const uvc_image_desc d = describe(path("c.uvc"));
      EXPECT_NE(d.flags & UVC_IMAGE_COLOR_ENCODED, 0u);
      ASSERT_EQ(decode(path("c.uvc"), path("back.exr")), 0);
      const io::RawImage s = io::read_raw_image(src), b = io::read_raw_image(path("back.exr"));
      ASSERT_EQ(b.channel_types, (std::vector<PixelType>{type, type, type}));
      double worst = 0;
      for (size_t p = 0; p < size_t(w) * h; ++p) {
        const float* sc = s.pixels.data() + 3 * p;
        const float* bc = b.pixels.data() + 3 * p;
        if (sc[0] == 0 && sc[1] == 0 && sc[2] == 0) {  // no normal: the colour as held
          EXPECT_TRUE(bc[0] == 0 && bc[1] == 0 && bc[2] == 0) << p;
          continue;
        }
        double a[3], g[3];
        for (int c = 0; c < 3; ++c) a[c] = 2.0 * sc[c] - 1.0, g[c] = 2.0 * bc[c] - 1.0;
        worst = std::max(worst, angle_deg(a, g));
      }
      EXPECT_GT(worst, 0.0);
      EXPECT_LE(worst, bound);
      // The vectors are the normals, not the colours.
      std::vector<float> v(size_t(w) * h * 3);
      const std::vector<uint8_t> bytes = io::read_file(path("c.uvc"));
      ASSERT_EQ(uvc_decode(bytes.data(), bytes.size(), v.data(), 12, v.size() / 3, nullptr), UVC_OK);
      EXPECT_NEAR(v[3 * 1 + 2], 2.0 * s.pixels[3 * 1 + 2] - 1.0, 0.01);
    }
  }
  // Half colour below 0.25 (n below -0.5) is finer than half n there: c = 1639 / 2^13 gives
  // n = 2c - 1 between two halves, 2^-12 from either, so no stored half writes it back within
  // 0.003 degrees (0.011 at best): refused, and nothing is written.
  const float c0 = float(1639.0 / 8192.0), z = float(std::sqrt(1.0 - (2.0 * c0 - 1) * (2.0 * c0 - 1)));
  std::vector<float> odd(size_t(8) * 8 * 3);
  for (size_t p = 0; p < odd.size() / 3; ++p) odd[3 * p] = c0, odd[3 * p + 1] = 0.5f, odd[3 * p + 2] = (z + 1) * 0.5f;
  io::write_raw_image(path("odd.exr"), request("exr", 8, 8, {"R", "G", "B"}, PixelType::half, odd));
  io::ImageOptions ce;
  ce.color_encoded = true;
  expect_refused(path("odd.exr"), path("bad.uvc"), 0.003, ce, path("odd.exr") + ": what uvc decode writes (colour in half) is still");
  std::string msg;
  ASSERT_EQ(encode_verbose(msg, path("odd.exr"), path("odd.uvc"), 0.02, ce), 0) << msg;
  // 8-bit codes are colour already.
  std::vector<float> codes(px.size());
  for (size_t i = 0; i < px.size(); ++i) codes[i] = float(std::nearbyint(px[i] * 255) / 255);
  io::write_raw_image(path("c8.png"), request("png", w, h, {"R", "G", "B"}, PixelType::uint8, codes));
  expect_refused(path("c8.png"), path("bad.uvc"), 0.5, ce, path("c8.png") + ": --color-encoded is for float and half channels");
}

// Two-channel maps: stored with the image layout, decoded to their two channels (EXR), every
// pixel's x, y with z reconstructed within the bound; 8-bit: lossless restores the codes.
TEST_F(ImageCli, ReconstructZMapsRoundTripInTheImageLayout) {
  const int w = 22, h = 15;
  std::vector<float> rg(size_t(w) * h * 2);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {  // out to 18 degrees from the horizon, where z's reconstruction magnifies x and y's errors
      const double r = 0.3 + 0.65 * x / (w - 1), t = 0.3 * x + 0.2 * y;
      rg[(size_t(y) * w + x) * 2] = float(r * std::cos(t));
      rg[(size_t(y) * w + x) * 2 + 1] = float(r * std::sin(t));
    }
  io::write_raw_image(path("rg.exr"), request("exr", w, h, {"R", "G"}, PixelType::float32, rg));
  io::ImageOptions o;
  o.reconstruct_z = true;
  std::string text;
  ASSERT_EQ(encode_verbose(text, path("rg.exr"), path("rg.uvc"), 0.2, o), 0) << text;
  EXPECT_NE(text.find("what decode writes (x and y; z reconstructed) checked"), std::string::npos) << text;
  EXPECT_EQ(inspect(path("rg.uvc")).layout, uint32_t(UVC_LAYOUT_IMAGE));
  EXPECT_EQ(describe(path("rg.uvc")).space, uint32_t(UVC_SPACE_TANGENT));
  ASSERT_EQ(decode(path("rg.uvc"), path("back.exr")), 0);
  const io::RawImage b = io::read_raw_image(path("back.exr"));
  ASSERT_EQ(b.channels, (std::vector<std::string>{"R", "G"}));
  auto with_z = [](double x, double y, double n[3]) { n[0] = x, n[1] = y, n[2] = std::sqrt(std::max(0.0, 1.0 - x * x - y * y)); };
  double worst = 0;
  for (size_t p = 0; p < size_t(w) * h; ++p) {
    double a[3], g[3];
    with_z(rg[2 * p], rg[2 * p + 1], a);
    with_z(b.pixels[2 * p], b.pixels[2 * p + 1], g);
    worst = std::max(worst, angle_deg(a, g));
  }
  EXPECT_GT(worst, 0.0);
  EXPECT_LE(worst, 0.2);
  tools::StatArgs s;
  s.input = path("rg.uvc");
  s.reference = path("rg.exr");
  s.check = true;
  ASSERT_EQ(captured(text, [&] { return tools::run_stat(s); }), 0) << text;

  // 8 bits, x and y from the red and green of an RGB PNG. The codes' z differs from the one
  // reconstructed from them, so the encoder's check of x and y alone is what holds the bound;
  // lossless restores the codes. The PNG written has three channels (two would read as grey and
  // alpha), blue the stored z.
  std::vector<float> rgb(size_t(w) * h * 3);
  for (size_t p = 0; p < size_t(w) * h; ++p)
    for (int c = 0; c < 3; ++c) rgb[3 * p + size_t(c)] = c == 2 ? 0.0f : float(std::nearbyint((rg[2 * p + size_t(c)] + 1) * 0.5 * 255) / 255);
  io::write_raw_image(path("rg.png"), request("png", w, h, {"R", "G", "B"}, PixelType::uint8, rgb));
  o.channels = "R,G";
  auto from_codes = [&](const float* px, double n[3]) { with_z(2 * code(px[0], 255) / 255 - 1, 2 * code(px[1], 255) / 255 - 1, n); };
  for (bool lossless : {false, true}) {
    SCOPED_TRACE(lossless);
    fs::remove(path("back.png"));
    ASSERT_EQ(encode(path("rg.png"), path("rg8.uvc"), 3.0, lossless, o), 0);
    ASSERT_EQ(decode(path("rg8.uvc"), path("back.png")), 0);
    const io::RawImage b8 = io::read_raw_image(path("back.png"));
    ASSERT_EQ(b8.channels.size(), 3u);
    worst = 0;
    for (size_t p = 0; p < size_t(w) * h; ++p) {
      double a[3], g[3];
      from_codes(&rgb[3 * p], a);
      from_codes(&b8.pixels[3 * p], g);
      worst = std::max(worst, angle_deg(a, g));
    }
    if (lossless) EXPECT_EQ(worst, 0.0);
    else EXPECT_GT(worst, 0.0);
    EXPECT_LE(worst, 3.0);
  }
}
