// uvc bench --images / --clouds (tools/bench/bench_layouts.cpp): on tiny generated inputs, the
// report has the rows and columns it should, uvc's rows keep their bounds, a bad argument or
// input fails cleanly with nothing written. Structure only: no timing is checked.
#include "bench.hpp"
#include "bench_peers.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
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

TEST(BenchImages, WritesItsTables) {
  const std::string out = temp_dir("images");
  tools::BenchArgs a = tiny(out);
  a.images = true;
  ASSERT_EQ(tools::run_bench(a), 0);
  const nlohmann::json j = nlohmann::json::parse(read_text(out + "/images.json"));
  ASSERT_TRUE(j.contains("rows") && j.contains("machine") && j.contains("left_out"));
  const bool png = j["left_out"].dump().find("libpng not found") == std::string::npos;
  const bool exr = j["left_out"].dump().find("OpenEXR not found") == std::string::npos;
  std::vector<std::string> inputs;
  size_t uvc_rows = 0, png_rows = 0, exr_rows = 0;
  for (const auto& r : j["rows"]) {
    for (const char* k : {"input", "method", "bits_per_pixel", "max_error_deg", "encode_mpx_s_1t", "encode_mpx_s_nt", "decode_mpx_s_1t", "decode_mpx_s_nt"})
      EXPECT_TRUE(r.contains(k)) << k;
    if (std::find(inputs.begin(), inputs.end(), r["input"]) == inputs.end()) inputs.push_back(r["input"]);
    EXPECT_GT(r["bits_per_pixel"].get<double>(), 0.0);
    EXPECT_EQ(r["count"].get<uint64_t>() > 0, true);
    if (r["family"] == "uvc") {
      ++uvc_rows;
      EXPECT_LE(r["max_error_deg"].get<double>(), r["bound_deg"].get<double>()) << r.dump();
    } else if (r["family"] == "png") {
      ++png_rows;
      EXPECT_TRUE(r["method"] == "oct8-png" || r["method"] == "oct12-png") << r.dump();
    } else {
      ++exr_rows;
      EXPECT_EQ(r["family"], "openexr") << r.dump();
      EXPECT_EQ(r["method"].get<std::string>().rfind("exr-half-", 0), 0u) << r.dump();
    }
  }
  EXPECT_EQ(inputs.size(), 2u);  // the tangent map and the render pass
  EXPECT_EQ(uvc_rows, 2u * 2u);
  EXPECT_EQ(png_rows, png ? 2u * 2u : 0u);
  EXPECT_EQ(exr_rows, exr ? 2u * 3u : 0u);  // ZIP, PXR24, DWAA
  // CSV and markdown: a header and one line per row
  EXPECT_EQ(lines(read_text(out + "/images.csv")), 1 + j["rows"].size());
  EXPECT_EQ(lines(read_text(out + "/images.md")), 2 + j["rows"].size());
  EXPECT_EQ(read_text(out + "/images.csv").rfind("input,method,family,bound_deg,count,bits_per_pixel,max_error_deg,", 0), 0u);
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
    if (r["family"] == "meshopt") {  // the filter on the normals alone
      ++meshopt_rows;
      EXPECT_EQ(r["bits_per_position"].get<double>(), 0.0);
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
    } else {
      ++draco_rows;
      EXPECT_EQ(r["family"], "draco");
    }
  }
  const size_t draco = built("draco") ? 6 : 0;  // -cl 0 and 7 at qn 8, 10, 12
  EXPECT_EQ(draco_rows, draco);
  EXPECT_EQ(meshopt_rows, built("meshopt") ? 3u : 0u);  // 8, 12 and 16 bits a component
  // both orders x positions lossless and within Draco's step, at each bound and at each -cl 0 row's error
  EXPECT_EQ(uvc_rows, 4u * (2 + draco / 2));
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
  EXPECT_FALSE(std::filesystem::exists(out));
}
