// uvc bench: speed against accuracy. Measurement of one configuration on one set of vectors, and
// the reports built from such measurements.
#pragma once

#include <uvc/uvc.h>

#include <cstdint>
#include <string>
#include <vector>

namespace uvc::tools {

struct Timing {
  double seconds_1t = 0;  // medians over the runs
  double seconds_nt = 0;  // with every thread
};

struct Measurement {
  std::string method;    // "oct16", "sf22", "meshopt-oct12", ...
  std::string family;    // "uvc", "uvc-nomap", or the peer's name
  uint32_t bits = 0;
  int window_bits = -1;
  bool mapping = false;
  uint64_t count = 0;
  double bits_per_vector = 0;
  double mean_deg = 0, rms_deg = 0, p99_deg = 0, max_deg = 0;
  Timing encode, decode;
};

struct BenchOptions {
  int runs = 5;          // timed runs per configuration (the median is reported)
  int threads = 0;       // "all threads": 0 = OpenMP's default
  bool time_1t = true;   // also time with one thread
};

// Encodes, decodes (timed), and measures the error against the source through the permutation.
Measurement measure_uvc(const std::vector<float>& xyz, const uvc_encode_params& p, const BenchOptions& o, const std::string& method);

// The median time of copying the set's bytes (the physical limit: memory bandwidth).
double memcpy_seconds(const std::vector<float>& xyz, int runs);

// Median of runs of f(), in seconds.
template <class F>
double median_seconds(int runs, F&& f);

struct PaperArgs {
  uint64_t count = 10000000;
  uint64_t seed = 1;
  int runs = 5;
  int threads = 0;
  std::string out;  // folder for table.csv / table.json (optional)
};
int run_bench_paper(const PaperArgs& a);

}  // namespace uvc::tools
