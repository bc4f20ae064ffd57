#include "error_stats.hpp"

#include <algorithm>
#include <cmath>

namespace uvc::tools {

namespace {
double angle_deg(const double a[3], const double b[3]) {
  const double cx = a[1] * b[2] - a[2] * b[1], cy = a[2] * b[0] - a[0] * b[2], cz = a[0] * b[1] - a[1] * b[0];
  const double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), d) * (180.0 / 3.14159265358979323846);
}
}  // namespace

ErrorStats angular_errors(const float* decoded, const float* reference, size_t count, const uint64_t* perm, std::vector<double>* errors_out) {
  std::vector<double> err(count, -1.0);
#pragma omp parallel for schedule(static)
  for (int64_t j = 0; j < int64_t(count); ++j) {
    const float* r = reference + 3 * (perm ? perm[j] : uint64_t(j));
    const double raw[3] = {r[0], r[1], r[2]};
    const double l2 = raw[0] * raw[0] + raw[1] * raw[1] + raw[2] * raw[2];
    if (!(l2 > 0.0) || !std::isfinite(l2)) continue;
    const double inv = 1.0 / std::sqrt(l2);  // normalized exactly as the encoder does, so errors match its check bit for bit
    const double a[3] = {raw[0] * inv, raw[1] * inv, raw[2] * inv};
    const float* d = decoded + 3 * j;
    const double b[3] = {d[0], d[1], d[2]};
    err[size_t(j)] = angle_deg(a, b);
  }
  ErrorStats s;
  double sum = 0, sum2 = 0;
  for (size_t j = 0; j < count; ++j) {
    const double e = err[j];
    if (e < 0) continue;
    ++s.count;
    sum += e;
    sum2 += e * e;
    if (e > s.max_deg) { s.max_deg = e; s.max_index = j; }
  }
  if (s.count) {
    s.mean_deg = sum / double(s.count);
    s.rms_deg = std::sqrt(sum2 / double(s.count));
    std::vector<double> v;
    v.reserve(size_t(s.count));
    for (double e : err)
      if (e >= 0) v.push_back(e);
    // p99: the smallest error that at least 99% of the vectors do not exceed (nearest rank)
    const size_t rank = size_t(std::ceil(0.99 * double(v.size()))) - 1;
    std::nth_element(v.begin(), v.begin() + long(rank), v.end());
    s.p99_deg = v[rank];
  }
  if (errors_out) *errors_out = std::move(err);
  return s;
}

}  // namespace uvc::tools
