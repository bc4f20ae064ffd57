// uvc bench --images / --clouds (tools/bench/bench_layouts.cpp): on tiny generated inputs, the
// report has the rows and columns it should, uvc's rows keep their bounds, a bad argument or
// input fails cleanly with nothing written. Structure only: no timing is checked.
#include "bench.hpp"
#include "bench_image_peers.hpp"
#include "bench_peers.hpp"
#include "image_io.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace tools = uvc::tools;

namespace {

std::string temp_dir(const char* name) {
  const std::string d = std::string(UVC_BINARY_DIR) + "/test_bench_layouts_" + name;
  std::filesystem::remove_all(d);
  return d;
}

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

size_t lines(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

tools::BenchArgs tiny(const std::string& out) {
  tools::BenchArgs a;
  a.out = out;
  a.runs = 1;
  a.threads = 2;
  a.no_charts = true;
  a.no_progress = true;
  a.image_size = 24;
  a.count = 400;
  a.bounds = "0.94,0.06";
  return a;
}

bool built(const std::string& family) {
  const auto f = tools::peer_families();
  return std::find(f.begin(), f.end(), family) != f.end();
}

}  // namespace

// Which of the image peers' libraries the report says were not built.
bool image_peer_built(const nlohmann::json& j, const char* library) {
  return j["left_out"].dump().find(std::string("not built: ") + library) == std::string::npos;
}

const nlohmann::json* find_row(const nlohmann::json& j, const std::string& input, const std::string& method) {
  for (const auto& r : j["rows"])
    if (r["input"] == input && r["method"] == method) return &r;
  return nullptr;
}

TEST(BenchImages, WritesItsTables) {
  const std::string out = temp_dir("images");
  tools::BenchArgs a = tiny(out);
  a.images = true;
  ASSERT_EQ(tools::run_bench(a), 0);
  const nlohmann::json j = nlohmann::json::parse(read_text(out + "/images.json"));
  ASSERT_TRUE(j.contains("rows") && j.contains("machine") && j.contains("left_out"));
  const bool png = image_peer_built(j, "libpng"), jxl = image_peer_built(j, "libjxl");
  const bool exr = image_peer_built(j, "OpenEXR"), bc5 = image_peer_built(j, "nvtt");
  std::vector<std::string> inputs;
  size_t uvc_rows = 0, png_rows = 0, jxl_rows = 0, exr_rows = 0, bc5_rows = 0, not_built_rows = 0;
  for (const auto& r : j["rows"]) {
    for (const char* k : {"input", "method", "bits_per_pixel", "max_error_deg", "mean_error_deg", "encode_mpx_s_1t", "encode_mpx_s_nt", "decode_mpx_s_1t",
                          "decode_mpx_s_nt", "goal_peer", "bits_x_goal", "encode_x_goal", "decode_x_goal"})
      EXPECT_TRUE(r.contains(k)) << k;
    if (std::find(inputs.begin(), inputs.end(), r["input"]) == inputs.end()) inputs.push_back(r["input"]);
    if (r.value("note", std::string()).rfind("not built: ", 0) == 0) {  // a peer whose library is missing: a row saying so
      ++not_built_rows;
      EXPECT_EQ(r["bits_per_pixel"].get<double>(), 0.0);
      EXPECT_EQ(r["max_error_deg"].get<double>(), -1.0);
      continue;
    }
    EXPECT_GT(r["bits_per_pixel"].get<double>(), 0.0);
    EXPECT_EQ(r["count"].get<uint64_t>() > 0, true);
    EXPECT_LE(r["mean_error_deg"].get<double>(), r["max_error_deg"].get<double>()) << r.dump();
    const std::string method = r["method"];
    if (r["family"] == "uvc") {
      ++uvc_rows;
      EXPECT_LE(r["max_error_deg"].get<double>(), r["bound_deg"].get<double>()) << r.dump();
      // the goal's peer: oct8 in PNG within 0.94 degrees, oct12 in JPEG XL within 0.06 (speeds: only that they were measured)
      if (png) {
        EXPECT_EQ(r["goal_peer"], r["bound_deg"].get<double>() > 0.5 ? "oct8-png" : jxl ? "oct12-jxl" : "oct12-png") << r.dump();
        const nlohmann::json* peer = find_row(j, r["input"], r["goal_peer"]);
        ASSERT_NE(peer, nullptr);
        EXPECT_DOUBLE_EQ(r["bits_x_goal"].get<double>(), r["bits_per_pixel"].get<double>() / (*peer)["bits_per_pixel"].get<double>());
        EXPECT_GT(r["decode_x_goal"].get<double>(), 0.0);
        EXPECT_GT(r["encode_x_goal"].get<double>(), 0.0);
      }
      continue;
    }
    EXPECT_EQ(r["goal_peer"], "") << r.dump();
    if (method.rfind("source-", 0) == 0) {  // lossless
      EXPECT_LT(r["max_error_deg"].get<double>(), 1e-6) << r.dump();
    }
    if (r["family"] == "png") {
      ++png_rows;
      EXPECT_TRUE(method == "oct8-png" || method == "oct12-png" || method == "source-rgb8-png") << r.dump();
    } else if (r["family"] == "jxl") {
      ++jxl_rows;
      EXPECT_TRUE(method == "oct12-jxl" || method == "source-rgb8-jxl" || method == "source-f32-jxl") << r.dump();
      if (method == "oct12-jxl" && png) {  // the same codes, losslessly: the same errors as in PNG
        const nlohmann::json* p12 = find_row(j, r["input"], "oct12-png");
        ASSERT_NE(p12, nullptr);
        EXPECT_EQ(r["max_error_deg"].get<double>(), (*p12)["max_error_deg"].get<double>());
        EXPECT_EQ(r["mean_error_deg"].get<double>(), (*p12)["mean_error_deg"].get<double>());
      }
    } else if (r["family"] == "bc5") {
      ++bc5_rows;
      // 16 bytes a 4x4 block: 8 bits a pixel on the 24 x 24 map, more where the last blocks are cut (24 x 13)
      if (r["input"].get<std::string>().rfind("tangent-", 0) == 0) EXPECT_EQ(r["bits_per_pixel"].get<double>(), 8.0) << r.dump();
      else EXPECT_GT(r["bits_per_pixel"].get<double>(), 8.0) << r.dump();
    } else {
      ++exr_rows;
      EXPECT_EQ(r["family"], "openexr") << r.dump();
      EXPECT_EQ(method.rfind("exr-half-", 0), 0u) << r.dump();
    }
  }
  EXPECT_EQ(inputs.size(), 2u);  // the tangent map and the render pass
  EXPECT_EQ(uvc_rows, 2u * 2u);
  EXPECT_EQ(png_rows, png ? 2u * 2u + 1u : 0u);  // oct8, oct12; the source's RGB of the 8-bit tangent map
  EXPECT_EQ(jxl_rows, jxl ? 2u * 2u : 0u);       // oct12, the source
  EXPECT_EQ(exr_rows, exr ? 2u * 5u : 0u);       // ZIP, PXR24, B44, B44A, DWAA
  EXPECT_EQ(bc5_rows, bc5 ? 2u : 0u);
  EXPECT_EQ(not_built_rows, (png ? 0u : 5u) + (jxl ? 0u : 4u) + (exr ? 0u : 10u) + (bc5 ? 0u : 2u));
  // CSV and markdown: a header and one line per row
  EXPECT_EQ(lines(read_text(out + "/images.csv")), 1 + j["rows"].size());
  EXPECT_EQ(lines(read_text(out + "/images.md")), 2 + j["rows"].size());
  EXPECT_EQ(read_text(out + "/images.csv").rfind("input,method,family,bound_deg,count,bits_per_pixel,max_error_deg,mean_error_deg,", 0), 0u);
}

// A folder given as --file stands for the normal maps in it; an 8-bit PNG is measured on its codes.
TEST(BenchImages, ReadsAFolder) {
  const std::string out = temp_dir("folder"), dir = out + "-in";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  uvc::io::ImageLayout L;
  L.width = 8, L.height = 4;
  std::vector<float> xyz(3 * L.pixels());
  for (size_t i = 0; i < L.pixels(); ++i) xyz[3 * i] = float(i % 8) / 16.0f, xyz[3 * i + 1] = -0.25f, xyz[3 * i + 2] = 0.9f;
  uvc::io::write_normal_image(dir + "/map.png", L, xyz.data(), nullptr, uvc::io::PixelType::uint8, false);
  std::ofstream(dir + "/notes.txt") << "not an input\n";  // neither kind: not taken
  tools::BenchArgs a = tiny(out);
  a.images = true;
  a.files = {dir};
  ASSERT_EQ(tools::run_bench(a), 0);
  const nlohmann::json j = nlohmann::json::parse(read_text(out + "/images.json"));
  const nlohmann::json* u = find_row(j, "map.png", "uvc");
  ASSERT_NE(u, nullptr);
  EXPECT_EQ((*u)["note"], "U8 codes");
  EXPECT_EQ((*u)["count"].get<uint64_t>(), 32u);
  if (image_peer_built(j, "libpng")) {
    EXPECT_NE(find_row(j, "map.png", "source-rgb8-png"), nullptr);
  }
  std::filesystem::remove_all(dir);
}

// Every image peer writes the same file with one thread and with three, and decodes it alike (the
// report's sizes and errors do not depend on the thread count).
TEST(BenchImages, PeersAreDeterministic) {
  tools::ImageInput im;
  im.name = "pattern";
  im.width = 19, im.height = 7;  // not a multiple of 4 (BC5's blocks) or of 8
  for (size_t i = 0; i < im.pixels(); ++i) {
    const double a = 0.37 * double(i), x = 0.6 * std::cos(a), y = 0.6 * std::sin(a), z = std::sqrt(1 - x * x - y * y);
    for (double v : {x, y, z}) im.codes.push_back(uint8_t(std::nearbyint((v + 1) * 127.5)));
  }
  for (uint8_t c : im.codes) im.xyz.push_back(float(2.0 * c / 255.0 - 1.0));
  for (auto& p : tools::image_peers(im)) {
    p->encode(im, 1);
    const size_t one = p->bytes();
    std::vector<float> a, b;
    p->decode(im, a, 1);
    p->encode(im, 3);
    p->decode(im, b, 3);
    EXPECT_EQ(p->bytes(), one) << p->method;
    EXPECT_EQ(a, b) << p->method;
    EXPECT_EQ(a.size(), 3 * im.pixels()) << p->method;
  }
}

TEST(BenchClouds, WritesItsTables) {
  const std::string out = temp_dir("clouds");
  tools::BenchArgs a = tiny(out);
  a.clouds = true;
  ASSERT_EQ(tools::run_bench(a), 0);
  const nlohmann::json j = nlohmann::json::parse(read_text(out + "/clouds.json"));
  size_t uvc_rows = 0, draco_rows = 0, meshopt_rows = 0;
  for (const auto& r : j["rows"]) {
    for (const char* k : {"bits_per_point", "bits_per_normal", "bits_per_position", "max_error_deg", "max_position_error", "encode_mpts_s_1t",
                          "decode_mpts_s_nt"})
      EXPECT_TRUE(r.contains(k)) << k;
    EXPECT_EQ(r["count"].get<uint64_t>(), 400u);
    EXPECT_GT(r["bits_per_normal"].get<double>(), 0.0);
    EXPECT_LE(r["mean_error_deg"].get<double>(), r["max_error_deg"].get<double>()) << r.dump();
    if (r["family"] == "meshopt") {
      ++meshopt_rows;
      if (r["method"].get<std::string>().rfind("meshopt-vtx-", 0) == 0) {  // the vertex codec: float32 positions, kept
        EXPECT_GT(r["bits_per_position"].get<double>(), 0.0);
        EXPECT_EQ(r["max_position_error"].get<double>(), 0.0);
      } else {  // the filter on the normals alone
        EXPECT_EQ(r["bits_per_position"].get<double>(), 0.0);
      }
      continue;
    }
    EXPECT_GT(r["bits_per_position"].get<double>(), 0.0);
    if (r["family"] == "uvc") {
      ++uvc_rows;
      EXPECT_LE(r["max_error_deg"].get<double>(), r["bound_deg"].get<double>()) << r.dump();
      // the file holds more than its two streams (header, chunks)
      EXPECT_LT(r["bits_per_normal"].get<double>() + r["bits_per_position"].get<double>(), r["bits_per_point"].get<double>());
      if (r["method"].get<std::string>().find("lossless") != std::string::npos) EXPECT_EQ(r["max_position_error"].get<double>(), 0.0);
      else EXPECT_GT(r["max_position_error"].get<double>(), 0.0);
      if (r.value("note", std::string()).rfind("at draco-", 0) == 0) {  // the goal: Draco -cl 0 at qp 14, at its max error
        EXPECT_EQ(r["goal_peer"].get<std::string>().rfind("draco-cl0-", 0), 0u) << r.dump();
        EXPECT_GT(r["bits_x_goal"].get<double>(), 0.0);
      } else {
        EXPECT_EQ(r["goal_peer"], "");
      }
    } else {
      ++draco_rows;
      EXPECT_EQ(r["family"], "draco");
    }
  }
  const size_t draco = built("draco") ? 12 : 0;  // -cl 0 and 7 at qp 11 and 14 and qn 8, 10, 12
  EXPECT_EQ(draco_rows, draco);
  // 8, 12 and 16 bits a component: the filter alone, and the vertex codec with and without zstd
  EXPECT_EQ(meshopt_rows, built("meshopt") ? (built("zstd") ? 9u : 6u) : 0u);
  // both orders x positions lossless and within Draco's step, at each bound and at each -cl 0 qp 14 row's error
  EXPECT_EQ(uvc_rows, 4u * (2 + draco / 4));
  EXPECT_EQ(lines(read_text(out + "/clouds.csv")), 1 + j["rows"].size());
}

TEST(BenchLayouts, BadArgumentsWriteNothing) {
  const std::string out = temp_dir("bad");
  tools::BenchArgs a = tiny(out);
  a.images = true;
  a.bounds = "0.5,abc";
  EXPECT_EQ(tools::run_bench(a), 1);
  a.bounds = "90";
  EXPECT_EQ(tools::run_bench(a), 1);
  a.bounds = "0.5";
  a.files = {out + "-missing.png"};
  EXPECT_EQ(tools::run_bench(a), 1);
  a.images = false;
  a.clouds = true;
  a.files = {out + "-missing.ply"};
  EXPECT_EQ(tools::run_bench(a), 1);
  a.files = {out + "-vectors.f32"};  // neither a normal map nor a cloud: refused, not skipped
  EXPECT_EQ(tools::run_bench(a), 1);
  const std::string empty = out + "-empty";
  std::filesystem::create_directories(empty);
  a.files = {empty};  // a folder with nothing to measure
  EXPECT_EQ(tools::run_bench(a), 1);
  std::filesystem::remove_all(empty);
  EXPECT_FALSE(std::filesystem::exists(out));
}
