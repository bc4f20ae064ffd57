// uvc bench: what the sweep, the stability sweep and --paper share (bench.hpp), and --paper.
#include "bench.hpp"

#include "bench_report.hpp"
#include "generators.hpp"
#include "vector_io.hpp"

#include <nlohmann/json.hpp>
#include <omp.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>

extern char** environ;

namespace uvc::tools {

int bench_threads(int threads) { return threads > 0 ? threads : omp_get_max_threads(); }

// ---- timing ----------------------------------------------------------------------------------

double memcpy_seconds(const std::vector<float>& xyz, int runs) { return memcpy_timing(xyz.data(), xyz.size() / 3, runs, 1).seconds_1t; }

Timing memcpy_timing(const float* xyz, size_t count, int runs, int threads) {
  const size_t bytes = count * 12;
  std::unique_ptr<char[]> dst(new char[bytes + 16]);
  const char* src = reinterpret_cast<const char*>(xyz);
  std::memcpy(dst.get(), src, bytes);  // fault the pages in first
  Timing t;
  t.seconds_1t = median_seconds(runs, [&] { std::memcpy(dst.get(), src, bytes); });
  const int nt = bench_threads(threads);
  t.seconds_nt = median_seconds(runs, [&] {
#pragma omp parallel num_threads(nt)
    {
      const size_t parts = size_t(omp_get_num_threads()), i = size_t(omp_get_thread_num());
      const size_t a = bytes * i / parts, b = bytes * (i + 1) / parts;
      std::memcpy(dst.get() + a, src + a, b - a);
    }
  });
  return t;
}

// ---- errors ----------------------------------------------------------------------------------

void measure_errors(const float* decoded, const float* reference, size_t count, const uint64_t* perm, Measurement& m) {
  std::vector<double> err(count);
  const uvc_code c = uvc_angular_errors(decoded, 12, reference, 12, count, perm, 0, err.data(), nullptr, nullptr);
  if (c != UVC_OK) throw std::runtime_error(std::string("measuring the errors: ") + uvc_code_string(c));
  uint64_t bad = 0;
  // (small sets run on one thread: a parallel region costs a scheduler slice when cores are busy)
#pragma omp parallel for reduction(+ : bad) schedule(static) if (count >= 16384)
  for (int64_t j = 0; j < int64_t(count); ++j) {
    const float* d = decoded + 3 * j;
    const double l2 = double(d[0]) * d[0] + double(d[1]) * d[1] + double(d[2]) * d[2];
    const bool reference_valid = err[size_t(j)] != -1.0;  // uvc_angular_errors marks NaN, Inf and zero originals -1
    if (reference_valid && !(l2 > 0 && std::isfinite(l2))) {
      err[size_t(j)] = 180.0;  // no direction at all: as wrong as can be
      ++bad;
    } else if (err[size_t(j)] > 0 && std::memcmp(d, reference + 3 * (perm ? perm[j] : uint64_t(j)), 12) == 0) {
      err[size_t(j)] = 0.0;  // the very same floats (not the ~1e-15 of rounding the angle)
    }
  }
  double sum = 0, sum2 = 0, mx = 0;
  uint64_t n = 0;
#pragma omp parallel for reduction(+ : sum, sum2, n) reduction(max : mx) schedule(static) if (count >= 16384)
  for (int64_t j = 0; j < int64_t(count); ++j) {
    const double e = err[size_t(j)];
    if (!(e >= 0)) continue;
    ++n;
    sum += e;
    sum2 += e * e;
    mx = std::max(mx, e);
  }
  m.bad_outputs = bad;
  m.mean_deg = n ? sum / double(n) : 0;
  m.rms_deg = n ? std::sqrt(sum2 / double(n)) : 0;
  m.max_deg = mx;
  m.p99_deg = 0;
  if (n) {
    std::vector<double> v;
    v.reserve(size_t(n));
    for (double e : err)
      if (e >= 0) v.push_back(e);
    // p99: the smallest error that at least 99% of the vectors do not exceed (nearest rank), as uvc stat
    const size_t rank = size_t(std::ceil(0.99 * double(v.size()))) - 1;
    std::nth_element(v.begin(), v.begin() + long(rank), v.end());
    m.p99_deg = v[rank];
  }
}

std::vector<float> drop_invalid_vectors(std::vector<float> xyz, uint64_t& dropped) {
  size_t w = 0;
  dropped = 0;
  for (size_t i = 0; i < xyz.size() / 3; ++i) {
    const double x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2], l2 = x * x + y * y + z * z;
    if (!(l2 > 0) || !std::isfinite(l2)) {
      ++dropped;
      continue;
    }
    for (size_t c = 0; c < 3; ++c) xyz[3 * w + c] = xyz[3 * i + c];
    ++w;
  }
  xyz.resize(3 * w);
  return xyz;
}

// ---- uvc -------------------------------------------------------------------------------------

namespace {

struct Encoded {
  std::vector<uint8_t> file;
  size_t written = 0;
};

Encoded encode_or_throw(const float* xyz, size_t n, const uvc_encode_params& p, uint64_t* perm, const std::string& method) {
  Encoded e;
  e.file.resize(uvc_encode_bound(n, &p));
  if (e.file.empty()) throw io::Error(method + ": invalid parameters");
  uvc_status st;
  if (uvc_encode(xyz, n, 12, &p, e.file.data(), e.file.size(), &e.written, perm, &st) != UVC_OK)
    throw io::Error(method + ": encode failed: " + st.message);
  return e;
}

}  // namespace

Measurement measure_uvc(const std::vector<float>& xyz, const uvc_encode_params& p0, const BenchOptions& o, const std::string& method) {
  const size_t n = xyz.size() / 3;
  Measurement m;
  m.method = method;
  m.family = p0.max_error_deg > 0 ? "uvc-orderfree" : p0.mapping && p0.window_bits != 0 ? "uvc" : "uvc-nomap";
  m.quantizer = p0.max_error_deg > 0 ? "rings" : p0.quantizer == UVC_QUANTIZER_SF ? "sf" : "oct";
  m.bits = p0.bits;
  m.mapping = p0.mapping != 0;
  m.count = n;
  uvc_encode_params p = p0;
  p.threads = uint32_t(o.threads);
  std::vector<uint64_t> perm(n);
  Encoded e = encode_or_throw(xyz.data(), n, p, perm.data(), method);
  uvc_info info;
  info.struct_size = sizeof info;
  uvc_status st;
  if (uvc_inspect(e.file.data(), e.written, &info, &st) != UVC_OK) throw io::Error(method + ": inspect failed: " + st.message);
  m.window_bits = int(info.window_bits);
  m.mapping = info.mapping != 0;
  m.bits_per_vector = info.bits_per_vector;
  m.declared_max_deg = info.max_error_deg;
  {
    std::unique_ptr<float[]> dec(new float[3 * n + 3]);
    if (uvc_decode(e.file.data(), e.written, dec.get(), 12, n, &st) != UVC_OK) throw io::Error(method + ": decode failed: " + st.message);
    measure_errors(dec.get(), xyz.data(), n, perm.data(), m);
  }
  perm = {};
  m.threads_nt = bench_threads(o.threads);
  if (!o.timing) return m;
  // the timed runs: on a prefix of the set when time_count is smaller
  const size_t tn = o.time_count > 0 && o.time_count < n ? size_t(o.time_count) : n;
  m.timed_count = tn;
  if (tn != n) {
    uvc_encode_params q = p;
    q.window_bits = int32_t(info.window_bits);  // the same configuration on the prefix
    e = encode_or_throw(xyz.data(), tn, q, nullptr, method);
    p = q;
  }
  std::unique_ptr<float[]> dec(new float[3 * tn + 3]);
  size_t written = 0;
  auto time_with = [&](int threads, double& enc_s, double& dec_s) {
    uvc_encode_params q = p;
    q.threads = uint32_t(threads);
    enc_s = median_seconds(o.runs, [&] { uvc_encode(xyz.data(), tn, 12, &q, e.file.data(), e.file.size(), &written, nullptr, nullptr); });
    const int saved = omp_get_max_threads();
    omp_set_num_threads(threads);  // uvc_decode takes OpenMP's default
    dec_s = median_seconds(o.runs, [&] { uvc_decode(e.file.data(), e.written, dec.get(), 12, tn, nullptr); });
    omp_set_num_threads(saved);
  };
  m.memcpy = memcpy_timing(xyz.data(), tn, std::max(o.runs, 5), m.threads_nt);
  if (o.time_1t) time_with(1, m.encode.seconds_1t, m.decode.seconds_1t);
  time_with(m.threads_nt, m.encode.seconds_nt, m.decode.seconds_nt);
  return m;
}

// ---- the paper -------------------------------------------------------------------------------

const std::vector<PaperRow>& paper_rows() {
  static const std::vector<PaperRow> rows = {
      {"oct16", 0.3370, 0.9510, 0.0256, 0.1066, 5.99019, 0.42, 0.26},
      {"sf16", 0.3030, 0.5895, 0.0229, 0.0696, 5.99019, 1.39, 0.48},
      {"oct22", 0.0418, 0.1180, 0.0031, 0.0112, 4.35893, 0.42, 0.26},
      {"sf22", 0.0378, 0.0700, 0.0028, 0.0074, 4.35893, 1.39, 0.48},
      {"Lin30", 0.0575, 1.04, -1, -1, 2.4, 5.249, 4.483},
  };
  return rows;
}

nlohmann::ordered_json paper_json() {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const PaperRow& r : paper_rows()) {
    const bool lin = r.mean_map < 0;
    a.push_back({{"method", r.method},
                 {"mapping", !lin},
                 {"bits_per_vector", 96.0 / r.ratio},
                 {"compression_ratio", r.ratio},
                 {"mean_error_deg", lin ? r.mean_nomap : r.mean_map},
                 {"max_error_deg", lin ? r.max_nomap : r.max_map},
                 {"mean_error_nomap_deg", r.mean_nomap},
                 {"max_error_nomap_deg", r.max_nomap},
                 {"encode_s", r.enc_s},
                 {"decode_s", r.dec_s},
                 {"count", 10000000},
                 {"encode_mvps", 10.0 / r.enc_s},
                 {"decode_mvps", 10.0 / r.dec_s},
                 {"machine", "Intel i5 6300HQ, 4 cores (the paper's)"}});
  }
  return a;
}

// ---- the report ------------------------------------------------------------------------------

namespace {
double mvps(uint64_t count, double s) { return s > 0 ? double(count) / s / 1e6 : 0.0; }
}  // namespace

nlohmann::ordered_json to_json(const Measurement& m, double memcpy_1t, double memcpy_nt) {
  if (!(memcpy_1t > 0)) memcpy_1t = m.memcpy.seconds_1t;
  if (!(memcpy_nt > 0)) memcpy_nt = m.memcpy.seconds_nt;
  nlohmann::ordered_json j = {{"method", m.method},
                              {"family", m.family},
                              {"quantizer", m.quantizer},
                              {"bits", m.bits},
                              {"window_bits", m.window_bits},
                              {"mapping", m.mapping},
                              {"count", m.count},
                              {"timed_count", m.timed_count},
                              {"bits_per_vector", m.bits_per_vector},
                              {"compression_ratio", m.bits_per_vector > 0 ? 96.0 / m.bits_per_vector : 0.0},
                              {"mean_error_deg", m.mean_deg},
                              {"rms_error_deg", m.rms_deg},
                              {"p99_error_deg", m.p99_deg},
                              {"max_error_deg", m.max_deg}};
  if (m.declared_max_deg >= 0) j["declared_max_error_deg"] = m.declared_max_deg;
  j["bad_outputs"] = m.bad_outputs;
  if (m.timed_count > 0) {
    j["threads_nt"] = m.threads_nt;
    j["encode_s_1t"] = m.encode.seconds_1t;
    j["encode_s_nt"] = m.encode.seconds_nt;
    j["decode_s_1t"] = m.decode.seconds_1t;
    j["decode_s_nt"] = m.decode.seconds_nt;
    j["encode_mvps_1t"] = mvps(m.timed_count, m.encode.seconds_1t);
    j["encode_mvps_nt"] = mvps(m.timed_count, m.encode.seconds_nt);
    j["decode_mvps_1t"] = mvps(m.timed_count, m.decode.seconds_1t);
    j["decode_mvps_nt"] = mvps(m.timed_count, m.decode.seconds_nt);
    // as multiples of the same run's memcpy of the same (timed) input: 1 is the physical limit
    // the physical limit: the run's memcpy of the same input (the median of the copies timed
    // before each row); the copy timed just before this row shows how noisy the machine was then
    j["memcpy_mvps_1t"] = mvps(m.timed_count, memcpy_1t);
    j["memcpy_mvps_nt"] = mvps(m.timed_count, memcpy_nt);
    j["memcpy_mvps_1t_row"] = mvps(m.timed_count, m.memcpy.seconds_1t);
    j["memcpy_mvps_nt_row"] = mvps(m.timed_count, m.memcpy.seconds_nt);
    if (memcpy_1t > 0 && memcpy_nt > 0) {
      j["encode_x_memcpy_1t"] = m.encode.seconds_1t / memcpy_1t;
      j["encode_x_memcpy_nt"] = m.encode.seconds_nt / memcpy_nt;
      j["decode_x_memcpy_1t"] = m.decode.seconds_1t / memcpy_1t;
      j["decode_x_memcpy_nt"] = m.decode.seconds_nt / memcpy_nt;
    }
  }
  if (!m.note.empty()) j["note"] = m.note;
  return j;
}

std::string measurements_csv(const std::vector<Measurement>& rows, double memcpy_1t, double memcpy_nt) {
  std::string csv =
      "method,family,quantizer,bits,window_bits,mapping,count,timed_count,bits_per_vector,compression_ratio,mean_error_deg,rms_error_deg,"
      "p99_error_deg,max_error_deg,declared_max_error_deg,bad_outputs,threads_nt,encode_mvps_1t,encode_mvps_nt,decode_mvps_1t,decode_mvps_nt,"
      "memcpy_mvps_1t,memcpy_mvps_nt,encode_x_memcpy_1t,encode_x_memcpy_nt,decode_x_memcpy_1t,decode_x_memcpy_nt,note\n";
  auto ratio = [](double a, double b) { return a > 0 && b > 0 ? a / b : 0.0; };
  for (const Measurement& m : rows) {
    const double c1 = memcpy_1t > 0 ? memcpy_1t : m.memcpy.seconds_1t, cn = memcpy_nt > 0 ? memcpy_nt : m.memcpy.seconds_nt;
    std::string note = m.note;
    for (char& c : note)
      if (c == ',' || c == '"' || c == '\n') c = ';';
    char line[1024];
    std::snprintf(line, sizeof line,
                  "%s,%s,%s,%u,%d,%d,%llu,%llu,%.6f,%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%llu,%d,%.4f,%.4f,%.4f,%.4f,%.2f,%.2f,%.3f,%.3f,%.3f,%.3f,%s\n",
                  m.method.c_str(), m.family.c_str(), m.quantizer.c_str(), m.bits, m.window_bits, int(m.mapping), (unsigned long long)m.count,
                  (unsigned long long)m.timed_count, m.bits_per_vector, m.bits_per_vector > 0 ? 96.0 / m.bits_per_vector : 0.0, m.mean_deg, m.rms_deg,
                  m.p99_deg, m.max_deg, m.declared_max_deg, (unsigned long long)m.bad_outputs, m.threads_nt,
                  mvps(m.timed_count, m.encode.seconds_1t), mvps(m.timed_count, m.encode.seconds_nt), mvps(m.timed_count, m.decode.seconds_1t),
                  mvps(m.timed_count, m.decode.seconds_nt), mvps(m.timed_count, c1), mvps(m.timed_count, cn), ratio(m.encode.seconds_1t, c1),
                  ratio(m.encode.seconds_nt, cn), ratio(m.decode.seconds_1t, c1), ratio(m.decode.seconds_nt, cn), note.c_str());
    csv += line;
  }
  return csv;
}

void write_text(const std::string& path, const std::string& s) { io::write_file_atomic(path, s.data(), s.size()); }

std::string machine_description() {
  std::string model;
  if (FILE* f = std::fopen("/proc/cpuinfo", "r")) {
    char line[512];
    while (std::fgets(line, sizeof line, f))
      if (std::strncmp(line, "model name", 10) == 0) {
        const char* c = std::strchr(line, ':');
        model = c ? c + 2 : line;
        while (!model.empty() && (model.back() == '\n' || model.back() == ' ')) model.pop_back();
        break;
      }
    std::fclose(f);
  }
  return (model.empty() ? std::string("unknown CPU") : model) + ", " + std::to_string(omp_get_num_procs()) + " logical cores";
}

namespace {

std::string charts_script() {
  if (const char* e = std::getenv("UVC_BENCH_CHARTS")) return e;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "uvc" / "bench_charts.py";
    if (fs::exists(installed, ec)) return installed.string();
  }
#ifdef UVC_BENCH_CHARTS_SOURCE
  if (fs::exists(UVC_BENCH_CHARTS_SOURCE, ec)) return UVC_BENCH_CHARTS_SOURCE;
#endif
#ifdef UVC_BENCH_CHARTS_INSTALLED
  if (fs::exists(UVC_BENCH_CHARTS_INSTALLED, ec)) return UVC_BENCH_CHARTS_INSTALLED;
#endif
  return "";
}

}  // namespace

bool run_charts(const std::string& out_dir, const std::string& python, bool quiet) {
  const std::string script = charts_script();
  if (script.empty()) {
    std::fprintf(stderr, "uvc bench: no charts: bench_charts.py not found (set UVC_BENCH_CHARTS to its path); the tables are written\n");
    return false;
  }
  std::vector<std::string> args = {python, script, out_dir};
  if (quiet) args.push_back("--quiet");
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid;
  if (posix_spawnp(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
    std::fprintf(stderr, "uvc bench: no charts: cannot run %s (%s); install python3-matplotlib or pass --python; the tables are written\n", python.c_str(),
                 std::strerror(errno));
    return false;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return true;
  if (WIFEXITED(status) && WEXITSTATUS(status) == 3)
    std::fprintf(stderr, "uvc bench: no charts: matplotlib is missing for %s (Debian: apt install python3-matplotlib); the tables are written\n",
                 python.c_str());
  else
    std::fprintf(stderr, "uvc bench: no charts: %s %s failed (status %d); the tables are written\n", python.c_str(), script.c_str(), status);
  return false;
}

// ---- progress --------------------------------------------------------------------------------

Progress::Progress(double total_weight, bool enabled)
    : total_(total_weight > 0 ? total_weight : 1), enabled_(enabled), tty_(isatty(2) != 0), start_(std::chrono::steady_clock::now()) {}

void Progress::step(const std::string& label, double weight) {
  done_ += current_;
  current_ = weight;
  label_ = label;
  ++steps_;
  draw(false);
}

void Progress::done() {
  done_ += current_;
  current_ = 0;
  label_ = "done";
  draw(true);
}

void Progress::draw(bool final) {
  if (!enabled_) return;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double frac = std::min(1.0, done_ / total_);
  char eta[32] = "";
  if (frac > 0.02 && !final) std::snprintf(eta, sizeof eta, ", ~%.0f s left", el / frac * (1 - frac));
  if (tty_) {
    const int width = 30, filled = int(frac * width + 0.5);
    std::string bar(size_t(filled), '#');
    bar += std::string(size_t(width - filled), '.');
    std::fprintf(stderr, "\r\033[K[%s] %3.0f%% %6.1f s%s  %s", bar.c_str(), frac * 100, el, eta, label_.c_str());
    if (final) std::fputc('\n', stderr);
  } else {
    std::fprintf(stderr, "[%3.0f%% %6.1f s%s] %s\n", frac * 100, el, eta, label_.c_str());
  }
  std::fflush(stderr);
}

// ---- arguments -------------------------------------------------------------------------------

std::vector<int> parse_int_list(const std::string& s, int lo, int hi, const char* what) {
  std::vector<int> out;
  size_t pos = 0;
  auto bad = [&](const std::string& part) {
    return std::invalid_argument(std::string(what) + ": '" + part + "' is not a number, a range a-b or a range with a step a-b:s, within " +
                                 std::to_string(lo) + ".." + std::to_string(hi));
  };
  while (pos <= s.size()) {
    const size_t comma = s.find(',', pos);
    const std::string part = s.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    pos = comma == std::string::npos ? s.size() + 1 : comma + 1;
    if (part.empty()) continue;
    int a = 0, b = 0, step = 1;
    char tail = 0;
    if (std::sscanf(part.c_str(), "%d-%d:%d%c", &a, &b, &step, &tail) == 3) {
    } else if (std::sscanf(part.c_str(), "%d-%d%c", &a, &b, &tail) == 2) {
      step = 1;
    } else if (std::sscanf(part.c_str(), "%d%c", &a, &tail) == 1) {
      b = a;
    } else {
      throw bad(part);
    }
    if (a < lo || b > hi || a > b || step < 1) throw bad(part);
    for (int v = a; v <= b; v += step) out.push_back(v);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  if (out.empty()) throw std::invalid_argument(std::string(what) + ": empty list");
  return out;
}

int run_bench(const BenchArgs& a) {
  if (a.images || a.clouds) {
    const int r = a.images ? run_bench_images(a) : 0;
    return r != 0 || !a.clouds ? r : run_bench_clouds(a);
  }
  if (a.all) {
    const int r = run_bench_sweep(a);
    if (r != 0) return r;
    return run_bench_stability(a);
  }
  return a.stability ? run_bench_stability(a) : run_bench_sweep(a);
}

// ---- uvc bench --paper -----------------------------------------------------------------------

int run_bench_paper(const PaperArgs& a) {
  try {
    std::printf("generating %llu uniform unit vectors (uvc-datagen uniform --seed %llu)...\n", (unsigned long long)a.count, (unsigned long long)a.seed);
    const std::vector<float> xyz = datagen::uniform(a.seed, a.count);
    BenchOptions o;
    o.runs = a.runs;
    o.threads = a.threads;
    const int nt = bench_threads(a.threads);
    const double copy = memcpy_seconds(xyz, a.runs);
    std::vector<Measurement> rows;
    nlohmann::ordered_json j;
    j["count"] = a.count;
    j["seed"] = a.seed;
    j["threads"] = nt;
    j["runs"] = a.runs;
    j["memcpy_s"] = copy;
    j["machine"] = machine_description();
    std::printf("\nTable 1 of Rousseau & Boubekeur 2017, reproduced: %llu vectors, 13 window bits, errors in degrees\n", (unsigned long long)a.count);
    const std::string enc_h = "encode s 1t/" + std::to_string(nt) + "t", dec_h = "decode s 1t/" + std::to_string(nt) + "t";
    std::printf("%-6s | %-19s | %-19s | %-21s | %-9s | %-6s | %-15s | %-15s\n", "", "no mapping", "mapping (paper)", "mapping (uvc)", "p99 (uvc)", "bits/v",
                enc_h.c_str(), dec_h.c_str());
    for (const PaperRow& row : paper_rows()) {
      if (row.mean_map < 0) continue;  // Lin30: zfp, see uvc bench
      const uint32_t q = row.method[0] == 'o' ? UVC_QUANTIZER_OCT : UVC_QUANTIZER_SF;
      const uint32_t bits = uint32_t(std::atoi(row.method + (q == UVC_QUANTIZER_OCT ? 3 : 2)));
      uvc_encode_params p;
      uvc_encode_params_init(&p);
      p.quantizer = q;
      p.bits = bits;
      p.window_bits = 13;
      p.mapping = 0;
      BenchOptions quick = o;
      quick.timing = false;
      const Measurement nomap = measure_uvc(xyz, p, quick, row.method);
      p.mapping = 1;
      const Measurement m = measure_uvc(xyz, p, o, row.method);
      std::printf("%-6s | %.4f / %.4f     | %.4f / %.4f     | %.5f / %.5f     | %.5f   | %.3f | %.3f / %.3f   | %.3f / %.3f\n", row.method, nomap.mean_deg,
                  nomap.max_deg, row.mean_map, row.max_map, m.mean_deg, m.max_deg, m.p99_deg, m.bits_per_vector, m.encode.seconds_1t, m.encode.seconds_nt,
                  m.decode.seconds_1t, m.decode.seconds_nt);
      std::printf("%-6s   paper: %.4f / %.4f   ratio %.2f (uvc %.2f), paper's times %.2f s / %.2f s on 4 cores\n", "", row.mean_nomap, row.max_nomap, row.ratio,
                  96.0 / m.bits_per_vector, row.enc_s, row.dec_s);
      auto jm = to_json(m, copy, 0);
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
      write_text(a.out + "/paper.json", j.dump(2) + "\n");
      write_text(a.out + "/paper.csv", measurements_csv(rows, copy, 0));
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uvc: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace uvc::tools
