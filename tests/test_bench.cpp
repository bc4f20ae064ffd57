// uvc bench (tools/bench/bench*.cpp): every configuration uvc ships stays within the bound its file
// declares on every stability set; the peers measure what they should; the sweep and the stability
// sweep write their tables.
#include "bench.hpp"
#include "bench_peers.hpp"
#include "bench_stability.hpp"
#include "support/vectors.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using namespace uvc::test;
namespace tools = uvc::tools;

namespace {

const std::vector<tools::StabilitySet>& sets() {
  static const std::vector<tools::StabilitySet> s = tools::stability_sets(1, 2000);
  return s;
}

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string temp_dir(const char* name) {
  const std::string d = std::string(UVC_BINARY_DIR) + "/test_bench_" + name;
  std::filesystem::remove_all(d);
  return d;
}

}  // namespace

TEST(BenchStabilitySets, HaveEveryKind) {
  std::vector<std::string> names;
  for (const auto& s : sets()) {
    names.push_back(s.name);
    EXPECT_GT(s.count(), 0u) << s.name;
    for (const auto& p : s.parts) EXPECT_EQ(p.size() % 3, 0u) << s.name;
  }
  for (const char* want : {"uniform", "poles", "seams", "window-borders", "tiny-cap", "cap-1e-6deg", "identical", "near-unit", "sets-of-1", "sets-of-2",
                           "sets-of-3"})
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
  for (const auto& s : sets()) {
    if (s.name.rfind("sets-of-", 0) != 0) continue;
    for (const auto& p : s.parts) EXPECT_EQ(p.size() / 3, size_t(s.name.back() - '0')) << s.name;
  }
  // the same sets every time
  const auto again = tools::stability_sets(1, 2000);
  ASSERT_EQ(again.size(), sets().size());
  for (size_t i = 0; i < again.size(); ++i) EXPECT_EQ(again[i].parts, sets()[i].parts) << again[i].name;
}

// The guarantee: oct and sf, 8..32 bits, mapping on, default window bits (and the paper's
// 13): the file's declared max_error_deg (uvc_inspect) holds for every decoded vector of every set.
// Sets of at most 2000 vectors: one thread (the files do not depend on it), so that a busy
// machine does not charge a scheduler slice for each of the thousands of parallel regions. A
// fixture, so that the caller's thread count comes back even when an assertion ends the test.
class BenchStabilityOneThread : public ::testing::Test {
 protected:
  void SetUp() override {
    saved_threads_ = omp_get_max_threads();
    omp_set_num_threads(1);
  }
  void TearDown() override { omp_set_num_threads(saved_threads_); }

 private:
  int saved_threads_ = 1;
};

TEST_F(BenchStabilityOneThread, EveryShippedConfigurationStaysWithinItsDeclaredBound) {
  for (uint32_t q : {uint32_t(UVC_QUANTIZER_OCT), uint32_t(UVC_QUANTIZER_SF)})
    for (uint32_t bits = 8; bits <= 32; ++bits)
      for (int32_t wb : {-1, 13}) {
        const uvc_encode_params p = params(q, bits, wb);
        for (const auto& s : sets()) {
          const std::string what = std::string(q == UVC_QUANTIZER_OCT ? "oct" : "sf") + std::to_string(bits) + " w" + std::to_string(wb) + " " + s.name;
          for (const auto& part : s.parts) {
            const Encoded e = encode(part, p);
            ASSERT_EQ(e.code, UVC_OK) << what << ": " << e.message;
            ASSERT_GT(e.info.max_error_deg, 0.0) << what;
            uvc_code c;
            const std::vector<float> dec = decode(e.bytes, &c);
            ASSERT_EQ(c, UVC_OK) << what;
            ASSERT_EQ(dec.size(), part.size()) << what;
            for (size_t j = 0; j < e.perm.size(); ++j) {
              const double err = error_deg(&part[3 * e.perm[j]], &dec[3 * j]);
              ASSERT_LE(err, e.info.max_error_deg) << what << ": vector " << e.perm[j];
            }
          }
          if (wb != -1) continue;
          // and the bench's own check agrees
          const tools::BoundCheck b = tools::check_uvc(s, p);
          EXPECT_TRUE(b.error.empty()) << what << ": " << b.error;
          EXPECT_TRUE(b.within_bound) << what << ": " << b.max_deg << " > " << b.declared_max_deg;
          EXPECT_EQ(b.bad_outputs, 0u) << what;
        }
      }
}

TEST(BenchMeasure, UvcRowMatchesTheFile) {
  const std::vector<float> v = uniform_vectors(5000, 3);
  tools::BenchOptions o;
  o.runs = 1;
  o.time_count = 1000;
  const tools::Measurement m = tools::measure_uvc(v, params(UVC_QUANTIZER_SF, 16), o, "sf16");
  EXPECT_EQ(m.count, 5000u);
  EXPECT_EQ(m.timed_count, 1000u);
  EXPECT_GT(m.bits_per_vector, 16.0);
  EXPECT_LT(m.bits_per_vector, 17.0);
  EXPECT_EQ(m.max_deg, m.declared_max_deg);  // the declared bound is the measured max
  EXPECT_LE(m.mean_deg, m.rms_deg);
  EXPECT_LE(m.rms_deg, m.max_deg);
  EXPECT_LE(m.p99_deg, m.max_deg);
  EXPECT_GT(m.encode.seconds_1t, 0.0);
  EXPECT_GT(m.decode.seconds_nt, 0.0);
  EXPECT_GT(m.memcpy.seconds_1t, 0.0);
}

TEST(BenchMeasure, ErrorsCountVectorsWithoutDirectionAs180) {
  const std::vector<float> ref = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const std::vector<float> dec = {1, 0, 0, 0, 0, 0, NAN, 0, 1};
  tools::Measurement m;
  tools::measure_errors(dec.data(), ref.data(), 3, nullptr, m);
  EXPECT_EQ(m.bad_outputs, 2u);
  EXPECT_EQ(m.max_deg, 180.0);
  EXPECT_EQ(m.p99_deg, 180.0);
  tools::measure_errors(ref.data(), ref.data(), 3, nullptr, m);  // identical floats: exactly 0
  EXPECT_EQ(m.max_deg, 0.0);
  EXPECT_EQ(m.bad_outputs, 0u);
}

TEST(BenchPeers, MeasureWhatTheyShould) {
  const std::vector<float> v = uniform_vectors(20000, 5);
  tools::BenchOptions o;
  o.timing = false;
  const std::vector<std::string> built = tools::peer_families();
  auto has = [&](const char* f) { return std::find(built.begin(), built.end(), f) != built.end(); };
  for (const tools::PeerConfig& c : tools::peer_configs({16, 22}, true)) {
    const tools::Measurement m = tools::measure_peer(c, v, o);
    EXPECT_EQ(m.count, 20000u) << c.method;
    EXPECT_EQ(m.bad_outputs, 0u) << c.method;
    if (c.quantizer == "lossless") {
      EXPECT_EQ(m.max_deg, 0.0) << c.method;
      EXPECT_GT(m.bits_per_vector, 60.0) << c.method;  // random floats hardly compress
    }
    if (c.method == "meshopt-oct16") {
      EXPECT_NEAR(m.bits_per_vector, 64.0, 0.1);  // 4 int16 per vector, and the chunk table
      EXPECT_LT(m.max_deg, 0.01);
    }
    if (c.method == "meshopt-oct8") {
      EXPECT_NEAR(m.bits_per_vector, 32.0, 0.1);
    }
    if (c.method == "draco-q8") {
      EXPECT_LT(m.bits_per_vector, 17.0);
      EXPECT_LT(m.max_deg, 1.5);  // octahedral at 8 bits per coordinate: about oct16 without windows
      EXPECT_GT(m.max_deg, 0.3);
    }
    if (c.family == "zfp") {
      EXPECT_NEAR(m.bits_per_vector, 3 * c.rate, 0.5) << c.method;
    }
    if (c.method == "zfp-r16") {
      EXPECT_LT(m.max_deg, 0.2);
    }
  }
  if (has("lz4") && has("zstd") && has("meshopt") && has("draco") && has("zfp")) {
    EXPECT_TRUE(tools::missing_peer_families().empty());
  }
  // a sorted zfp run returns the permutation it applied
  for (const tools::PeerConfig& c : tools::peer_configs({16}, true))
    if (c.sorted) {
      const tools::PeerRoundTrip rt = tools::peer_round_trip(c, v.data(), v.size() / 3);
      ASSERT_EQ(rt.perm.size(), v.size() / 3);
      std::vector<uint64_t> s = rt.perm;
      std::sort(s.begin(), s.end());
      for (size_t i = 0; i < s.size(); ++i) ASSERT_EQ(s[i], i);
    }
}

TEST(BenchArgs, IntLists) {
  EXPECT_EQ(tools::parse_int_list("8-12:2,16", 8, 32, "d"), (std::vector<int>{8, 10, 12, 16}));
  EXPECT_EQ(tools::parse_int_list("22,16,16", 8, 32, "d"), (std::vector<int>{16, 22}));
  EXPECT_EQ(tools::parse_int_list("8-32", 8, 32, "d").size(), 25u);
  EXPECT_THROW(tools::parse_int_list("7", 8, 32, "d"), std::invalid_argument);
  EXPECT_THROW(tools::parse_int_list("16-8", 8, 32, "d"), std::invalid_argument);
  EXPECT_THROW(tools::parse_int_list("x", 8, 32, "d"), std::invalid_argument);
  EXPECT_THROW(tools::parse_int_list("", 8, 32, "d"), std::invalid_argument);
}

TEST(BenchSweep, WritesItsTables) {
  tools::BenchArgs a;
  a.out = temp_dir("sweep");
  a.count = 3000;
  a.runs = 1;
  a.depths = "16";
  a.quick = true;
  a.no_charts = true;
  a.no_progress = true;
  ASSERT_EQ(tools::run_bench_sweep(a), 0);
  const std::string csv = read_text(a.out + "/bench.csv");
  EXPECT_EQ(csv.rfind("method,family,quantizer,bits,window_bits,mapping,count", 0), 0u);
  const auto j = nlohmann::json::parse(read_text(a.out + "/bench.json"));
  std::vector<std::string> methods;
  for (const auto& r : j["rows"]) {
    methods.push_back(r["method"]);
    EXPECT_GT(r["bits_per_vector"].get<double>(), 0.0) << r["method"];
    EXPECT_GT(r["decode_mvps_1t"].get<double>(), 0.0) << r["method"];
    EXPECT_GT(r["memcpy_mvps_nt"].get<double>(), 0.0) << r["method"];
  }
  for (const char* m : {"oct16", "sf16", "oct16-nomap", "sf16-nomap"}) EXPECT_NE(std::find(methods.begin(), methods.end(), m), methods.end()) << m;
  EXPECT_EQ(j["paper"].size(), tools::paper_rows().size());
  EXPECT_EQ(j["meta"]["count"], 3000);
}

TEST(BenchStability, WritesItsTablesAndFindings) {
  tools::BenchArgs a;
  a.out = temp_dir("stability");
  a.quick = true;
  a.stability_count = 300;
  a.depths = "16";
  a.no_charts = true;
  a.no_progress = true;
  ASSERT_EQ(tools::run_bench_stability(a), 0);
  const auto j = nlohmann::json::parse(read_text(a.out + "/stability.json"));
  EXPECT_FALSE(j["findings"].empty());
  EXPECT_FALSE(j["sf_closed_form"].empty());
  for (const auto& r : j["sf_closed_form"]) EXPECT_EQ(r["brute_force_agree"], r["brute_force_checked"]) << r["bits"];
  bool uvc_rows = false;
  for (const auto& r : j["rows"])
    if (r.contains("within_bound")) {
      uvc_rows = true;
      EXPECT_TRUE(r["within_bound"].get<bool>()) << r["method"] << " " << r["set"];
    }
  EXPECT_TRUE(uvc_rows);
}
