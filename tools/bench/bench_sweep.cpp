// uvc bench [input]: the sweep of uvc's configurations and the peers on the same vectors.
//
// Default sweep (a few minutes for 10^7 vectors on a laptop; --quick for ~a minute at 10^6):
//   quantizer oct, sf x depth 8, 12, 16, 20, 22, 24, 28, 32 x {no windows (the per-vector
//   quantizer), default window bits with the mapping}, and window bits 5, 9, 15 at depths 16 and 22;
//   the peers (bench_peers.cpp) at matching depths.
// Errors and sizes come from every vector; speeds from the first --time-count vectors (default
// 2*10^6; 0: all), medians of --runs runs, one thread and all threads, next to the same run's memcpy.
#include "bench.hpp"
#include "bench_peers.hpp"
#include "bench_report.hpp"
#include "generators.hpp"
#include "vector_io.hpp"

#include <nlohmann/json.hpp>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>

namespace uvc::tools {

namespace {

struct UvcConfig {
  uint32_t quantizer, bits;
  int window_bits;  // -1: the library's default; 0: none (the per-vector quantizer)
  bool mapping;
  std::string method;
  double cost;
  double max_error_deg = 0;  // > 0: the order-free, error-bounded codec at this bound
};

std::vector<UvcConfig> uvc_configs(const BenchArgs& a, const std::vector<int>& depths) {
  std::vector<uint32_t> quantizers;
  for (const std::string& q : {std::string("oct"), std::string("sf")})
    if (("," + a.quantizers + ",").find("," + q + ",") != std::string::npos) quantizers.push_back(q == "oct" ? UVC_QUANTIZER_OCT : UVC_QUANTIZER_SF);
  if (quantizers.empty()) throw std::invalid_argument("--quantizers: give oct, sf or oct,sf");
  const bool map_on = a.mapping == "on" || a.mapping == "both", map_off = a.mapping == "off" || a.mapping == "both";
  if (!map_on && !map_off) throw std::invalid_argument("--mapping: on, off or both");
  std::vector<UvcConfig> out;
  for (uint32_t q : quantizers)
    for (int d : depths) {
      std::vector<int> windows;
      if (!a.window_bits.empty()) {
        windows = parse_int_list(a.window_bits, 0, 20, "--window-bits");
      } else {
        windows = {0, -1};  // no windows, and the default
        if (!a.quick && (d == 16 || d == 22)) windows = {0, 5, 9, -1, 15};
      }
      const std::string base = std::string(q == UVC_QUANTIZER_OCT ? "oct" : "sf") + std::to_string(d);
      const double cost = q == UVC_QUANTIZER_SF ? 4.0 : 1.0;
      for (int w : windows) {
        if (w == 0) {
          out.push_back({q, uint32_t(d), 0, false, base + "-nomap", cost});
          continue;
        }
        const std::string wname = w < 0 ? "" : "-w" + std::to_string(w);
        if (map_on) out.push_back({q, uint32_t(d), w, true, base + wname, cost * 1.2});
        if (map_off) out.push_back({q, uint32_t(d), w, false, base + (w < 0 ? "-wdefault" : wname) + "-nomap", cost});
      }
    }
  // The order-free codec at the max errors of the paper's rows and around them; its bits follow.
  if (!a.no_orderfree) {
    const std::vector<double> bounds = a.quick ? std::vector<double>{1.0, 0.1066, 0.0074} : std::vector<double>{1.0, 0.3, 0.1066, 0.03, 0.0112, 0.0074, 0.003, 0.001};
    for (double b : bounds) {
      char name[32];
      std::snprintf(name, sizeof name, "free-%g", b);
      out.push_back({0, 0, 0, false, name, 2.0, b});
    }
  }
  return out;
}

double mvps(uint64_t n, double s) { return s > 0 ? double(n) / s / 1e6 : 0; }

void print_row(const Measurement& m, double memcpy_nt) {
  std::printf("%-16s %7.3f  %10.3g %10.3g %10.3g  %7.1f %7.1f  %7.1f %7.1f  %6.1fx\n", m.method.c_str(), m.bits_per_vector, m.mean_deg, m.p99_deg, m.max_deg,
              mvps(m.timed_count, m.encode.seconds_1t), mvps(m.timed_count, m.encode.seconds_nt), mvps(m.timed_count, m.decode.seconds_1t),
              mvps(m.timed_count, m.decode.seconds_nt), memcpy_nt > 0 && m.decode.seconds_nt > 0 ? m.decode.seconds_nt / memcpy_nt : 0.0);
}

}  // namespace

int run_bench_sweep(const BenchArgs& a) {
  try {
    const std::vector<int> depths = a.depths.empty() ? (a.quick ? std::vector<int>{8, 16, 22, 32} : std::vector<int>{8, 12, 16, 20, 22, 24, 28, 32})
                                                     : parse_int_list(a.depths, 8, 32, "--depths");
    const std::vector<UvcConfig> uvc = uvc_configs(a, depths);
    const std::vector<PeerConfig> peers = a.no_peers ? std::vector<PeerConfig>{} : peer_configs(depths, a.quick);

    // the vectors
    std::vector<float> xyz;
    std::string source;
    uint64_t dropped = 0;
    if (!a.input.empty()) {
      xyz = drop_invalid_vectors(io::read_vectors(a.input).xyz, dropped);
      source = a.input;
      if (xyz.empty()) throw io::Error(a.input + ": no valid vectors");
    } else {
      const uint64_t count = a.count ? a.count : a.quick ? 1000000 : 10000000;
      if (!a.no_progress) std::fprintf(stderr, "uvc bench: generating %llu uniform unit vectors (uvc-datagen uniform --seed %llu)\n", (unsigned long long)count,
                                       (unsigned long long)a.seed);
      xyz = datagen::uniform(a.seed, count);
      source = "uniform";
    }
    const size_t n = xyz.size() / 3;
    BenchOptions o;
    o.runs = a.runs;
    o.threads = a.threads;
    o.time_count = a.time_count;
    const size_t tn = o.time_count > 0 && o.time_count < n ? size_t(o.time_count) : n;
    const int nt = bench_threads(a.threads);

    std::filesystem::create_directories(a.out);

    double total = 0;
    for (const UvcConfig& c : uvc) total += c.cost;
    for (const PeerConfig& c : peers) total += c.cost;
    Progress progress(total, !a.no_progress);
    std::vector<Measurement> rows;
    std::vector<std::string> failures;
    for (const UvcConfig& c : uvc) {
      progress.step(c.method, c.cost);
      uvc_encode_params p;
      uvc_encode_params_init(&p);
      p.quantizer = c.quantizer;
      p.bits = c.bits;
      p.window_bits = c.window_bits;
      p.mapping = c.mapping ? 1 : 0;
      p.max_error_deg = c.max_error_deg;
      try {
        rows.push_back(measure_uvc(xyz, p, o, c.method));
      } catch (const std::exception& e) {
        failures.push_back(c.method + ": " + e.what());
      }
    }
    for (const PeerConfig& c : peers) {
      progress.step(c.method, c.cost);
      try {
        rows.push_back(measure_peer(c, xyz, o));
      } catch (const std::exception& e) {
        failures.push_back(c.method + ": " + e.what());
      }
    }
    progress.done();
    // the physical limit: the median of the memcpy measured before each configuration's timings
    Timing copy;
    {
      std::vector<double> c1, cn;
      for (const Measurement& m : rows) {
        c1.push_back(m.memcpy.seconds_1t);
        cn.push_back(m.memcpy.seconds_nt);
      }
      if (c1.empty()) {
        copy = memcpy_timing(xyz.data(), tn, std::max(a.runs, 5), nt);
      } else {
        std::sort(c1.begin(), c1.end());
        std::sort(cn.begin(), cn.end());
        copy.seconds_1t = c1[c1.size() / 2];
        copy.seconds_nt = cn[cn.size() / 2];
      }
    }

    // the tables
    nlohmann::ordered_json j;
    char date[32];
    const std::time_t now = std::time(nullptr);
    std::strftime(date, sizeof date, "%Y-%m-%d %H:%M", std::localtime(&now));
    j["meta"] = {{"kind", "sweep"},
                 {"source", source},
                 {"seed", a.input.empty() ? nlohmann::ordered_json(a.seed) : nlohmann::ordered_json(nullptr)},
                 {"count", n},
                 {"dropped_invalid", dropped},
                 {"timed_count", tn},
                 {"runs", a.runs},
                 {"threads_nt", nt},
                 {"machine", machine_description()},
                 {"date", date},
                 {"uvc_version", std::to_string(UVC_VERSION_MAJOR) + "." + std::to_string(UVC_VERSION_MINOR) + "." + std::to_string(UVC_VERSION_PATCH)},
                 {"memcpy_s_1t", copy.seconds_1t},
                 {"memcpy_s_nt", copy.seconds_nt},
                 {"memcpy_mvps_1t", mvps(tn, copy.seconds_1t)},
                 {"memcpy_mvps_nt", mvps(tn, copy.seconds_nt)},
                 {"missing_peers", missing_peer_families()},
                 {"failures", failures}};
    j["rows"] = nlohmann::ordered_json::array();
    for (const Measurement& m : rows) j["rows"].push_back(to_json(m, copy.seconds_1t, copy.seconds_nt));
    j["paper"] = paper_json();
    write_text(a.out + "/bench.json", j.dump(1) + "\n");
    write_text(a.out + "/bench.csv", measurements_csv(rows, copy.seconds_1t, copy.seconds_nt));

    // the summary
    std::printf("uvc bench: %zu %s vectors%s; errors in degrees over all of them; speeds in M vectors/s on the first %zu, medians of %d runs, 1 and %d threads\n",
                n, a.input.empty() ? "uniform random" : "input", dropped ? (" (" + std::to_string(dropped) + " invalid dropped)").c_str() : "", tn, a.runs, nt);
    std::printf("machine: %s (shared machines give noisy speeds: compare ratios within one run)\n", machine_description().c_str());
    std::printf("memcpy of the timed input (median of the copies timed before each row): %.0f / %.0f M vectors/s (%.1f / %.1f GB/s) with 1 / %d threads\n\n", mvps(tn, copy.seconds_1t),
                mvps(tn, copy.seconds_nt), double(tn) * 12 / copy.seconds_1t / 1e9, double(tn) * 12 / copy.seconds_nt / 1e9, nt);
    std::printf("%-16s %7s  %10s %10s %10s  %15s  %15s  %7s\n", "method", "bits/v", "mean", "p99", "max", "encode 1t/nt", "decode 1t/nt", "dec/cpy");
    std::printf("%-16s %7s  %10s %10s %10s  %15s  %15s  %7s\n", "", "", "deg", "deg", "deg", "M vectors/s", "M vectors/s", "nt");
    for (const Measurement& m : rows)
      if (m.family == "uvc" && m.method.find("-w") == std::string::npos) print_row(m, copy.seconds_nt);
    // the best peer within each depth's budget of bits, and the cheapest peer reaching uvc's error
    std::printf("(dec/cpy: decode time with all threads over the run's memcpy of the same input; 1 would be the physical limit)\n");
    std::printf("\nthe peers against uvc at each depth (uvc: the better of oct and sf with default windows):\n");
    for (int d : depths) {
      const Measurement* u = nullptr;
      for (const Measurement& m : rows)
        if (m.family == "uvc" && m.bits == uint32_t(d) && m.method.find("-w") == std::string::npos && (!u || m.max_deg < u->max_deg)) u = &m;
      const Measurement *within = nullptr, *reach = nullptr;
      for (const Measurement& m : rows) {
        if (m.family.rfind("uvc", 0) == 0) continue;
        if (m.bits_per_vector <= d + 0.5 && (!within || m.max_deg < within->max_deg)) within = &m;
        if (u && m.max_deg <= u->max_deg && (!reach || m.bits_per_vector < reach->bits_per_vector)) reach = &m;
      }
      std::printf("  %2d bits: %-8s max %-9.3g | best peer at <= %4.1f bits/v: ", d, u ? u->method.c_str() : "-", u ? u->max_deg : 0.0, d + 0.5);
      if (within)
        std::printf("%-14s %6.2f bits/v, max %-9.3g", within->method.c_str(), within->bits_per_vector, within->max_deg);
      else
        std::printf("%-40s", "none");
      if (reach)
        std::printf(" | cheapest peer as accurate: %s (%.1f bits/v)\n", reach->method.c_str(), reach->bits_per_vector);
      else
        std::printf(" | no peer as accurate\n");
    }
    if (!failures.empty()) {
      std::printf("\nfailed configurations:\n");
      for (const std::string& f : failures) std::printf("  %s\n", f.c_str());
    }
    for (const std::string& m : missing_peer_families()) std::printf("note: peer %s was not built (its package was not found when configuring)\n", m.c_str());
    bool charts = false;
    if (!a.no_charts) charts = run_charts(a.out, a.python, true);
    std::printf("\nwrote %s/bench.csv, %s/bench.json%s\n", a.out.c_str(), a.out.c_str(),
                charts ? (", " + a.out + "/{decode_speed_vs_error,encode_speed_vs_error,rate_vs_max_error}.png").c_str() : " (no charts)");
    return failures.empty() ? 0 : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uvc: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace uvc::tools
