// The positions stream alone (docs/cloud-codec.md, "Positions stream"), reordered, at half Draco's
// qp step (its own max error) over the cloud's largest extent: Morton differences (mode 1) and the
// octree (mode 2) in turns, their bits per point and median encode / decode times, and the round
// trip checked (the bound on every coordinate, the stored order a permutation).
//   uvc_positions_bench POS.f32... [--qp 14] [--runs 5]
#include "cloud/streams.hpp"
#include "raw_arrays.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using namespace uvc::detail::cloud;

using uvc_experiments::now;
using uvc_experiments::read_floats;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int qp = 14, runs = 5, bad = 0;
  std::vector<const char*> files;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--qp") && i + 1 < argc) qp = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::atoi(argv[++i]);
    else files.push_back(argv[i]);
  }
  if (files.empty()) {
    std::fprintf(stderr, "usage: uvc_positions_bench POS.f32... [--qp 14] [--runs 5]\n");
    return 2;
  }
  for (const char* path : files) {
    const std::vector<float> pos = read_floats(path);
    const size_t n = pos.size() / 3;
    if (n == 0 || pos.size() % 3) {
      std::fprintf(stderr, "%s: bad input\n", path);
      return 1;
    }
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < pos.size(); ++i) lo[i % 3] = std::min(lo[i % 3], double(pos[i])), hi[i % 3] = std::max(hi[i % 3], double(pos[i]));
    const double bound = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]}) / double((1 << qp) - 1) / 2;
    Source src;
    src.count = n;
    src.positions = pos.data();
    Params p;
    p.position_error = bound;
    std::vector<double> enc[2], dec[2];
    size_t bytes[2] = {0, 0};
    for (int r = 0; r < runs; ++r) {
      for (int m = 0; m < 2; ++m) {  // in turns: the machine's load moves both alike
        p.position_coder = m == 0 ? 1 : -1;
        std::vector<uint32_t> order;
        std::vector<uint8_t> out, usable, usable2;
        std::vector<double> decoded, decoded2;
        double max_error = 0;
        const double t0 = now();
        encode_positions(src, p, order, out, decoded, usable, max_error);
        const double t1 = now();
        Decoded d;
        const uvc::detail::Status st = decode_positions(out.data(), out.size(), n, d, decoded2, usable2);
        const double t2 = now();
        enc[m].push_back(t1 - t0), dec[m].push_back(t2 - t1);
        bytes[m] = out.size();
        std::vector<uint8_t> seen(n, 0);
        bool ok = st.ok() && order.size() == n && decoded2 == decoded && max_error <= bound;
        for (size_t s = 0; ok && s < n; ++s) {
          ok = order[s] < n && !seen[order[s]];
          seen[order[s]] = 1;
          for (int c = 0; c < 3 && ok; ++c) {
            float f;
            std::memcpy(&f, d.positions.data() + 4 * (3 * s + size_t(c)), 4);
            ok = std::fabs(double(f) - double(pos[3 * order[s] + size_t(c)])) <= bound && double(f) == decoded[3 * s + size_t(c)];
          }
        }
        if (!ok) std::printf("%s mode %d: ROUND TRIP FAILED (%s)\n", path, m + 1, st.message.c_str()), ++bad;
      }
    }
    std::printf("%s: %zu points, bound %.6g (qp%d)\n", path, n, bound, qp);
    for (int m = 0; m < 2; ++m)
      std::printf("  mode %d (%s): %.3f bits/point, encode %.2f ms, decode %.2f ms (medians of %d)\n", m + 1,
                  m == 0 ? "Morton differences" : "octree", 8.0 * double(bytes[m]) / double(n), 1e3 * median(enc[m]),
                  1e3 * median(dec[m]), runs);
    std::printf("  octree / differences: bits %.4f, encode %.3f, decode %.3f\n", double(bytes[1]) / double(bytes[0]),
                median(enc[1]) / median(enc[0]), median(dec[1]) / median(dec[0]));
  }
  return bad ? 1 : 0;
}
