// Shared helpers of the tests: a fixed, portable PRNG (no std:: distributions, whose results
// differ between standard libraries), test sets, and round trips through the public API.
#pragma once

#include <uvc/uvc.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace uvc::test {

// SplitMix64: tiny and fully specified.
struct Rng {
  uint64_t s;
  explicit Rng(uint64_t seed) : s(seed) {}
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1)
};

// One uniform unit vector in double (z uniform in [-1, 1], azimuth uniform), as three doubles.
inline void random_unit(Rng& r, double v[3]) {
  const double z = 2.0 * r.uniform() - 1.0, phi = 6.283185307179586 * r.uniform();
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  v[0] = s * std::cos(phi);
  v[1] = s * std::sin(phi);
  v[2] = z;
}

// n uniform unit vectors (z uniform in [-1, 1], azimuth uniform), as float triplets.
inline std::vector<float> uniform_vectors(size_t n, uint64_t seed) {
  Rng r(seed);
  std::vector<float> v(3 * n);
  for (size_t i = 0; i < n; ++i) {
    double u[3];
    random_unit(r, u);
    for (int c = 0; c < 3; ++c) v[3 * i + size_t(c)] = float(u[c]);
  }
  return v;
}

struct Encoded {
  uvc_code code = UVC_OK;
  std::string message;
  std::vector<uint8_t> bytes;
  std::vector<uint64_t> perm;
  uvc_info info{};
};

inline uvc_encode_params params(uint32_t quantizer, uint32_t bits, int32_t window_bits = -1) {
  uvc_encode_params p;
  uvc_encode_params_init(&p);
  p.quantizer = quantizer;
  p.bits = bits;
  p.window_bits = window_bits;
  return p;
}

inline Encoded encode(const std::vector<float>& xyz, const uvc_encode_params& p) {
  Encoded e;
  const size_t n = xyz.size() / 3;
  e.bytes.resize(uvc_encode_bound(n, &p));
  e.perm.resize(n);
  size_t written = 0;
  uvc_status st{};
  e.code = uvc_encode(xyz.data(), n, 12, &p, e.bytes.data(), e.bytes.size(), &written, e.perm.data(), &st);
  e.message = st.message;
  if (e.code != UVC_OK) return e;
  e.bytes.resize(written);
  e.info.struct_size = sizeof e.info;
  uvc_inspect(e.bytes.data(), e.bytes.size(), &e.info, &st);
  return e;
}

inline std::vector<float> decode(const std::vector<uint8_t>& bytes, uvc_code* code = nullptr) {
  uvc_info info{};
  info.struct_size = sizeof info;
  uvc_status st{};
  uvc_code c = uvc_inspect(bytes.data(), bytes.size(), &info, &st);
  std::vector<float> out;
  if (c == UVC_OK) {
    out.resize(3 * size_t(info.count));
    c = uvc_decode(bytes.data(), bytes.size(), out.data(), 12, size_t(info.count), &st);
  }
  if (code) *code = c;
  return out;
}

// The angle in degrees between original i (normalized in double) and decoded j, as uvc stat does.
inline double error_deg(const float* a, const float* b) {
  const double l = 1.0 / std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2]);
  const double x[3] = {a[0] * l, a[1] * l, a[2] * l};
  const double y[3] = {b[0], b[1], b[2]};
  const double c[3] = {x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]};
  return std::atan2(std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), x[0] * y[0] + x[1] * y[1] + x[2] * y[2]) * (180.0 / 3.14159265358979323846);
}

// The largest error of a decoded file against its source, through the encoder's permutation.
inline double max_error_deg(const std::vector<float>& src, const std::vector<float>& dec, const std::vector<uint64_t>& perm) {
  double m = 0;
  for (size_t j = 0; j < perm.size(); ++j) {
    const float* a = &src[3 * perm[j]];
    if (!(std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2])) || (a[0] == 0 && a[1] == 0 && a[2] == 0)) continue;
    m = std::max(m, error_deg(a, &dec[3 * j]));
  }
  return m;
}

}  // namespace uvc::test
