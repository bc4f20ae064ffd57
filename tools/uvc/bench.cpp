#include "bench.hpp"

#include "error_stats.hpp"
#include "generators.hpp"
#include "vector_io.hpp"

#include <nlohmann/json.hpp>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>

namespace uvc::tools {

template <class F>
double median_seconds(int runs, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < std::max(1, runs); ++r) {
    const auto a = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

double memcpy_seconds(const std::vector<float>& xyz, int runs) {
  std::unique_ptr<float[]> dst(new float[xyz.size() + 1]);
  std::memcpy(dst.get(), xyz.data(), xyz.size() * 4);  // fault the pages in first
  return median_seconds(runs, [&] { std::memcpy(dst.get(), xyz.data(), xyz.size() * 4); });
}

Measurement measure_uvc(const std::vector<float>& xyz, const uvc_encode_params& p0, const BenchOptions& o, const std::string& method) {
  const size_t n = xyz.size() / 3;
  Measurement m;
  m.method = method;
  m.family = p0.mapping ? "uvc" : "uvc-nomap";
  m.bits = p0.bits;
  m.mapping = p0.mapping != 0;
  m.count = n;
  uvc_encode_params p = p0;
  std::vector<uint8_t> file(uvc_encode_bound(n, &p));
  std::vector<uint64_t> perm(n);
  size_t written = 0;
  uvc_status st;
  p.threads = uint32_t(o.threads);
  if (uvc_encode(xyz.data(), n, 12, &p, file.data(), file.size(), &written, perm.data(), &st) != UVC_OK)
    throw io::Error(method + ": encode failed: " + st.message);
  uvc_info info;
  info.struct_size = sizeof info;
  uvc_inspect(file.data(), written, &info, &st);
  m.window_bits = int(info.window_bits);
  m.bits_per_vector = info.bits_per_vector;
  std::unique_ptr<float[]> dec(new float[3 * n + 3]);
  if (uvc_decode(file.data(), written, dec.get(), 12, n, &st) != UVC_OK) throw io::Error(method + ": decode failed: " + st.message);
  const ErrorStats e = angular_errors(dec.get(), xyz.data(), n, perm.data());
  m.mean_deg = e.mean_deg;
  m.rms_deg = e.rms_deg;
  m.p99_deg = e.p99_deg;
  m.max_deg = e.max_deg;
  auto time_with = [&](int threads, Timing& enc, Timing& dec_t, bool one) {
    uvc_encode_params q = p;
    q.threads = uint32_t(threads);
    const double te = median_seconds(o.runs, [&] { uvc_encode(xyz.data(), n, 12, &q, file.data(), file.size(), &written, nullptr, nullptr); });
    const int saved = omp_get_max_threads();
    if (threads > 0) omp_set_num_threads(threads);
    const double td = median_seconds(o.runs, [&] { uvc_decode(file.data(), written, dec.get(), 12, n, nullptr); });
    omp_set_num_threads(saved);
    (one ? enc.seconds_1t : enc.seconds_nt) = te;
    (one ? dec_t.seconds_1t : dec_t.seconds_nt) = td;
  };
  if (o.time_1t) time_with(1, m.encode, m.decode, true);
  time_with(o.threads, m.encode, m.decode, false);
  return m;
}

namespace {

struct PaperRow {
  const char* method;
  double mean_nomap, max_nomap, mean_map, max_map, ratio, enc_s, dec_s;
};
// The paper's Table 1 (10^7 uniform vectors, 13 window bits; times on a quad-core i5 6300HQ).
const PaperRow kPaper[] = {
    {"oct16", 0.3370, 0.9510, 0.0256, 0.1066, 5.99019, 0.42, 0.26},
    {"sf16", 0.3030, 0.5895, 0.0229, 0.0696, 5.99019, 1.39, 0.48},
    {"oct22", 0.0418, 0.1180, 0.0031, 0.0112, 4.35893, 0.42, 0.26},
    {"sf22", 0.0378, 0.0700, 0.0028, 0.0074, 4.35893, 1.39, 0.48},
};

nlohmann::ordered_json to_json(const Measurement& m) {
  return {{"method", m.method}, {"family", m.family}, {"bits", m.bits}, {"window_bits", m.window_bits}, {"mapping", m.mapping},
          {"count", m.count}, {"bits_per_vector", m.bits_per_vector}, {"compression_ratio", 96.0 / m.bits_per_vector},
          {"mean_error_deg", m.mean_deg}, {"rms_error_deg", m.rms_deg}, {"p99_error_deg", m.p99_deg}, {"max_error_deg", m.max_deg},
          {"encode_s_1t", m.encode.seconds_1t}, {"encode_s_nt", m.encode.seconds_nt}, {"decode_s_1t", m.decode.seconds_1t},
          {"decode_s_nt", m.decode.seconds_nt}};
}

}  // namespace

int run_bench_paper(const PaperArgs& a) {
  try {
    std::printf("generating %llu uniform unit vectors (uvc-datagen uniform --seed %llu)...\n", (unsigned long long)a.count, (unsigned long long)a.seed);
    const std::vector<float> xyz = datagen::uniform(a.seed, a.count);
    BenchOptions o;
    o.runs = a.runs;
    o.threads = a.threads;
    const int nt = a.threads > 0 ? a.threads : omp_get_max_threads();
    const double copy = memcpy_seconds(xyz, a.runs);
    std::vector<Measurement> rows;
    nlohmann::ordered_json j;
    j["count"] = a.count;
    j["seed"] = a.seed;
    j["threads"] = nt;
    j["runs"] = a.runs;
    j["memcpy_s"] = copy;
    std::printf("\nTable 1 of Rousseau & Boubekeur 2017, reproduced: %llu vectors, 13 window bits, errors in degrees\n", (unsigned long long)a.count);
    const std::string enc_h = "encode s 1t/" + std::to_string(nt) + "t", dec_h = "decode s 1t/" + std::to_string(nt) + "t";
    std::printf("%-6s | %-19s | %-19s | %-21s | %-9s | %-6s | %-15s | %-15s\n", "", "no mapping", "mapping (paper)", "mapping (uvc)", "p99 (uvc)", "bits/v",
                enc_h.c_str(), dec_h.c_str());
    for (const PaperRow& row : kPaper) {
      const uint32_t q = row.method[0] == 'o' ? UVC_QUANTIZER_OCT : UVC_QUANTIZER_SF;
      const uint32_t bits = uint32_t(std::atoi(row.method + (q == UVC_QUANTIZER_OCT ? 3 : 2)));
      uvc_encode_params p;
      uvc_encode_params_init(&p);
      p.quantizer = q;
      p.bits = bits;
      p.window_bits = 13;
      p.mapping = 0;
      BenchOptions quick = o;
      quick.runs = 1;
      quick.time_1t = false;
      const Measurement nomap = measure_uvc(xyz, p, quick, row.method);
      p.mapping = 1;
      const Measurement m = measure_uvc(xyz, p, o, row.method);
      std::printf("%-6s | %.4f / %.4f     | %.4f / %.4f     | %.5f / %.5f     | %.5f   | %.3f | %.3f / %.3f   | %.3f / %.3f\n", row.method, nomap.mean_deg,
                  nomap.max_deg, row.mean_map, row.max_map, m.mean_deg, m.max_deg, m.p99_deg, m.bits_per_vector, m.encode.seconds_1t, m.encode.seconds_nt,
                  m.decode.seconds_1t, m.decode.seconds_nt);
      std::printf("%-6s   paper: %.4f / %.4f   ratio %.2f (uvc %.2f), paper's times %.2f s / %.2f s on 4 cores\n", "", row.mean_nomap, row.max_nomap, row.ratio,
                  96.0 / m.bits_per_vector, row.enc_s, row.dec_s);
      auto jm = to_json(m);
      jm["paper"] = {{"mean_nomap_deg", row.mean_nomap}, {"max_nomap_deg", row.max_nomap}, {"mean_deg", row.mean_map}, {"max_deg", row.max_map},
                     {"compression_ratio", row.ratio}, {"encode_s_4cores", row.enc_s}, {"decode_s_4cores", row.dec_s}};
      jm["no_mapping"] = {{"mean_error_deg", nomap.mean_deg}, {"max_error_deg", nomap.max_deg}, {"bits_per_vector", nomap.bits_per_vector}};
      j["rows"].push_back(jm);
      rows.push_back(m);
    }
    std::printf("\nmemcpy of the input (%.0f MB): %.4f s; encode/decode with %d threads as multiples of it:", double(xyz.size()) * 4 / 1e6, copy, nt);
    for (const Measurement& m : rows) std::printf(" %s %.1fx/%.1fx", m.method.c_str(), m.encode.seconds_nt / copy, m.decode.seconds_nt / copy);
    std::printf("\n(library calls from memory, medians of %d runs; file I/O excluded)\n", a.runs);
    if (!a.out.empty()) {
      std::filesystem::create_directories(a.out);
      const std::string s = j.dump(2) + "\n";
      io::write_file_atomic(a.out + "/paper.json", s.data(), s.size());
      std::string csv = "method,bits,mapping,bits_per_vector,mean_error_deg,rms_error_deg,p99_error_deg,max_error_deg,encode_s_1t,encode_s_nt,decode_s_1t,decode_s_nt\n";
      for (const Measurement& m : rows) {
        char line[512];
        std::snprintf(line, sizeof line, "%s,%u,%d,%.6f,%.8g,%.8g,%.8g,%.8g,%.6f,%.6f,%.6f,%.6f\n", m.method.c_str(), m.bits, int(m.mapping), m.bits_per_vector,
                      m.mean_deg, m.rms_deg, m.p99_deg, m.max_deg, m.encode.seconds_1t, m.encode.seconds_nt, m.decode.seconds_1t, m.decode.seconds_nt);
        csv += line;
      }
      io::write_file_atomic(a.out + "/paper.csv", csv.data(), csv.size());
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uvc: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace uvc::tools
