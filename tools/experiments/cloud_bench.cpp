// Measures the cloud codec (libuvc/src/cloud) on raw arrays: positions (float32 xyz) and normals
// (float32 xyz) dumped by a script, at the given bounds, both orders. Prints bits per normal and
// per position, the measured max errors, encode and decode times, and checks the round trip.
//   uvc_cloud_bench POS.f32 NRM.f32 [--threads N] [--position-error D] [--k K] [--predictor 0|1] [--keep 0|1] BOUND_DEG...
#include "cloud/cloud_codec.hpp"
#include "raw_arrays.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

using namespace uvc::detail::cloud;
using uvc::detail::Status;

using uvc_experiments::now;
using uvc_experiments::read_floats;

namespace {

double cpu() { return double(std::clock()) / CLOCKS_PER_SEC; }  // the process's CPU time, all threads

double angle_deg(const float* a, const float* b) {
  double u[3], v[3], lu = 0, lv = 0;
  for (int c = 0; c < 3; ++c) u[c] = a[c], v[c] = b[c], lu += u[c] * u[c], lv += v[c] * v[c];
  for (int c = 0; c < 3; ++c) u[c] /= std::sqrt(lu), v[c] /= std::sqrt(lv);
  const double x[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  return std::atan2(std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]), u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) * 180 / M_PI;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: uvc_cloud_bench POS.f32 NRM.f32 [--threads N] [--position-error D] [--k K] [--predictor 0|1] [--keep 0|1] BOUND_DEG...\n");
    return 2;
  }
  const std::vector<float> pos = read_floats(argv[1]), nrm = read_floats(argv[2]);
  if (pos.empty() || pos.size() != nrm.size() || pos.size() % 3) {
    std::fprintf(stderr, "bad inputs\n");
    return 1;
  }
  const size_t n = pos.size() / 3;
  int threads = 1, k = 0, pred = -1, only = -1;
  double perr = 0;
  std::vector<double> bounds;
  for (int i = 3; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--position-error") && i + 1 < argc) perr = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--k") && i + 1 < argc) k = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--predictor") && i + 1 < argc) pred = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--keep") && i + 1 < argc) only = std::atoi(argv[++i]);
    else bounds.push_back(std::atof(argv[i]));
  }
  std::printf("points %zu threads %d position_error %g\n", n, threads, perr);
  int bad = 0;
  for (double bound : bounds) {
    for (int keep = 0; keep < 2; ++keep) {
      if (only >= 0 && keep != only) continue;
      Source src;
      src.count = n;
      src.positions = pos.data();
      src.normals = nrm.data();
      Params p;
      p.max_error_deg = bound;
      p.keep_order = keep;
      p.threads = threads;
      p.position_error = perr;
      p.neighbours = k;
      p.predictor = pred;
      Encoded e;
      const double t0 = now(), c0 = cpu();
      Status st = encode(src, p, e);
      const double t1 = now(), c1 = cpu();
      if (!st.ok()) {
        std::printf("encode failed: %s\n", st.message.c_str());
        return 1;
      }
      Decoded d;
      st = decode(e.positions.data(), e.positions.size(), e.normals.data(), e.normals.size(), n, threads, d);
      const double t2 = now(), c2 = cpu();
      if (!st.ok()) {
        std::printf("decode failed: %s\n", st.message.c_str());
        return 1;
      }
      double maxe = 0, maxp = 0;
      size_t pos_diff = 0;
      for (size_t s = 0; s < n; ++s) {
        const size_t i = e.order[s];
        maxe = std::max(maxe, angle_deg(&nrm[3 * i], &d.normals[3 * s]));
        for (int c = 0; c < 3; ++c) {
          float f;
          std::memcpy(&f, &d.positions[4 * (3 * s + size_t(c))], 4);
          maxp = std::max(maxp, double(std::fabs(f - pos[3 * i + size_t(c)])));
          pos_diff += std::memcmp(&f, &pos[3 * i + size_t(c)], 4) != 0;
        }
      }
      const bool ok = maxe <= bound && maxe <= e.max_error_deg + 1e-9 && (perr > 0 ? maxp <= perr : pos_diff == 0);
      bad += !ok;
      std::printf("bound %.4f %-9s normals %.3f b/pt (max %.4f, declared %.4f) positions %.3f b/pt (max %.3g) enc %.3f s dec %.3f s (cpu %.3f %.3f) %s\n",
                  bound, keep ? "keep" : "reordered", 8.0 * double(e.normals.size()) / double(n), maxe, e.max_error_deg,
                  8.0 * double(e.positions.size()) / double(n), maxp, t1 - t0, t2 - t1, c1 - c0, c2 - c1, ok ? "ok" : "MISMATCH");
    }
  }
  return bad ? 1 : 0;
}
