// uvc bench: speed against accuracy, and where each method breaks.
//
//   uvc bench [input] [--out DIR]   the sweep (bench_sweep.cpp): uvc's quantizers x depths x window
//                                   bits, and the peers (bench_peers.cpp) on the same vectors
//   uvc bench --stability           the stability sweep (bench_stability.cpp)
//   uvc bench --paper               Table 1 of the paper, reproduced (bench.cpp)
//   uvc bench --images / --clouds   the image and cloud layouts against their peers (bench_layouts.cpp)
//
// This header holds what the three share: one configuration's measurement, timing, error
// statistics, the paper's reference rows, the report's files and charts, the progress bar.
#pragma once

#include <uvc/uvc.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace uvc::tools {

struct Timing {
  double seconds_1t = 0;  // medians over the runs, one thread
  double seconds_nt = 0;  // with every thread
};

struct Measurement {
  std::string method;     // "oct16", "sf22-w9", "oct16-nomap", "meshopt-oct12", "zstd-3", ...
  std::string family;     // "uvc", "uvc-nomap", or the peer: "meshopt", "draco", "zfp", "lz4", "zstd"
  std::string quantizer;  // "oct", "sf", or what the peer is ("octahedral", "lossless", ...)
  uint32_t bits = 0;      // nominal depth: uvc's code bits, the peer's matching depth
  int window_bits = -1;   // uvc only (-1: none)
  bool mapping = false;
  uint64_t count = 0;        // vectors measured for the error and the size
  uint64_t timed_count = 0;  // vectors of the timed runs (a prefix of the set)
  double bits_per_vector = 0;  // the whole file (headers, tables, framing) * 8 / count
  double mean_deg = 0, rms_deg = 0, p99_deg = 0, max_deg = 0;
  double declared_max_deg = -1;  // uvc: the file's declared bound (uvc_inspect), else -1
  uint64_t bad_outputs = 0;      // decoded vectors that are zero, NaN or Inf (counted as 180 degrees)
  Timing encode, decode;
  Timing memcpy;       // the memcpy of the timed input, measured just before this row's timings
  int threads_nt = 1;  // threads of the all-threads timings (1 where the peer is single-threaded)
  std::string note;
};

struct BenchOptions {
  int runs = 5;             // timed runs per configuration (the median is reported)
  int threads = 0;          // "all threads": 0 = OpenMP's default
  bool time_1t = true;      // also time with one thread
  uint64_t time_count = 0;  // time on the first time_count vectors (0: all)
  bool timing = true;       // false: errors and size only
};

// Median of runs of f(), in seconds.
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

// The threads "all threads" means for BenchOptions::threads (0: OpenMP's default).
int bench_threads(int threads);

// Encodes, decodes (timed), and measures the error against the source through the permutation.
Measurement measure_uvc(const std::vector<float>& xyz, const uvc_encode_params& p, const BenchOptions& o, const std::string& method);

// The median time of copying the set's bytes (the physical limit: memory bandwidth), with one
// thread and, split into one contiguous part per thread, with `threads` threads.
double memcpy_seconds(const std::vector<float>& xyz, int runs);
Timing memcpy_timing(const float* xyz, size_t count, int runs, int threads);

// Error statistics of decoded vectors against the originals (decoded[j] against
// reference[perm ? perm[j] : j]), as uvc stat measures them; a decoded vector bit-identical to its
// original has error 0 (lossless peers). Decoded vectors that are zero, NaN or Inf have no
// direction: they count as 180 degrees and in bad_outputs. Sets m's error fields.
void measure_errors(const float* decoded, const float* reference, size_t count, const uint64_t* perm, Measurement& m);

// Invalid vectors (NaN, Inf, zero) have no direction to compare against: the bench drops them
// (and says how many).
std::vector<float> drop_invalid_vectors(std::vector<float> xyz, uint64_t& dropped);

// Table 1 of Rousseau & Boubekeur 2017 (10^7 uniform vectors, 13 window bits; times on a quad-core
// i5 6300HQ). Lin30 is zfp at 10 bits per scalar on Morton-sorted vectors (no mapping).
struct PaperRow {
  const char* method;
  double mean_nomap, max_nomap, mean_map, max_map, ratio, enc_s, dec_s;
};
const std::vector<PaperRow>& paper_rows();

// ---- the report ------------------------------------------------------------------------------

// Writes rows as CSV (one line per measurement, the columns of docs/bench.md). The memcpy
// arguments are the run's physical limit (0: each row's own memcpy).
std::string measurements_csv(const std::vector<Measurement>& rows, double memcpy_1t, double memcpy_nt);

// Runs tools/bench/bench_charts.py on a report folder. Returns false (and says why on stderr) when
// Python or matplotlib is missing; the tables are written either way.
bool run_charts(const std::string& out_dir, const std::string& python, bool quiet);

// A progress bar on stderr: redrawn in place on a terminal, one line per step otherwise.
class Progress {
 public:
  Progress(double total_weight, bool enabled);
  void step(const std::string& label, double weight);  // starts a step (the previous one is done)
  void done();

 private:
  void draw(bool final);
  double total_, done_ = 0, current_ = 0;
  bool enabled_, tty_;
  std::string label_;
  std::chrono::steady_clock::time_point start_;
  int steps_ = 0;
};

// ---- the subcommand --------------------------------------------------------------------------

struct PaperArgs {
  uint64_t count = 10000000;
  uint64_t seed = 1;
  int runs = 5;
  int threads = 0;
  std::string out;  // folder for table.csv / table.json (optional)
};
int run_bench_paper(const PaperArgs& a);

struct BenchArgs {
  std::string input;          // a vector file (io::read_vectors); empty: generated uniform vectors
  std::string out = "uvc-bench";
  uint64_t count = 0;         // generated vectors; 0: 10^7 (10^6 with --quick)
  uint64_t seed = 1;
  int runs = 5;
  int threads = 0;
  uint64_t time_count = 2000000;  // time on the first N vectors; 0: all
  bool quick = false;
  std::string depths;         // "8,12,16" or "8-32" or "8-32:2"; empty: the default list
  std::string window_bits;    // "0,13"; empty: the default (see bench_sweep.cpp)
  std::string quantizers = "oct,sf";
  std::string mapping = "on"; // with window bits > 0: "on", "off" or "both"
  bool no_peers = false;
  bool no_orderfree = false;  // skip the order-free codec's rows
  bool no_charts = false;
  bool no_progress = false;
  std::string python = "/usr/bin/python3";
  bool stability = false;     // the stability sweep instead of the speed sweep
  bool all = false;           // both, into the same folder
  uint64_t stability_count = 0;  // vectors per stability set; 0: 10^5 (10^4 with --quick)
  bool images = false;        // the image layout against its peers (bench_layouts.cpp)
  bool clouds = false;        // the cloud layout against its peers
  std::vector<std::string> files;  // --images / --clouds: normal maps and clouds besides the generated ones
  std::string bounds = "0.94,0.06";  // --images / --clouds: the bounds, degrees
  uint32_t image_size = 0;    // the generated images' width; 0: 1024 (512 with --quick)
};

// A list of depths: "8,12,16", ranges "8-32" and steps "8-32:4", combined with commas.
std::vector<int> parse_int_list(const std::string& s, int lo, int hi, const char* what);

int run_bench(const BenchArgs& a);
int run_bench_sweep(const BenchArgs& a);      // bench_sweep.cpp
int run_bench_stability(const BenchArgs& a);  // bench_stability.cpp
int run_bench_images(const BenchArgs& a);     // bench_layouts.cpp
int run_bench_clouds(const BenchArgs& a);     // bench_layouts.cpp

}  // namespace uvc::tools
