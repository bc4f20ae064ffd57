// Windows of an unordered set (paper Sec. 2.2): a vector's window is given by the N most significant
// bits of the 32-bit Morton code of its spherical coordinates discretized to 16 bits each:
//     u = floor(theta / pi * 2^16),  v = floor((phi + pi) / (2 pi) * 2^16)   (each clamped to 65535)
//     key = morton(u, v) >> (32 - N)   (u in the even bits, v in the odd bits)
// so v (azimuth) gets ceil(N/2) bits and u (polar angle) floor(N/2) bits: at N = 13, windows are
// 2.8125 x 2.8125 degree cells at the equator. A key names a rectangle in (theta, phi); its cap
// (centre and ratio) is derived from the key alone, so it costs nothing in the file.
#pragma once

#include "morton.hpp"
#include "sphere.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace uvc::detail {

constexpr int kMaxWindowBits = 20;

struct WindowRect {
  double theta0, theta1;  // polar angle range, 0 <= theta0 < theta1 <= pi
  double phi0, phi1;      // azimuth range, -pi <= phi0 < phi1 <= pi
};

struct WindowCap {
  dvec3 centre;    // unit
  double k_geom;   // (1 - cos(radius)) / 2 of the smallest cap around the rectangle's corners
};

// The window key of a unit vector for N window bits (N = 0: key 0), by the definition above in
// double (atan2, floor): the reference that WindowKeyer must agree with.
uint32_t window_key(const dvec3& v, int window_bits);

// The same key, fast: branch-free and table-free so batches vectorize. atan2 is replaced by
// atan2_positive (sphere.hpp), a range-reduced polynomial accurate to 2e-14 rad, so a bin differs
// from window_key()'s only for vectors within ~1e-14 rad of a boundary, which both neighbouring
// caps contain anyway (decoders never compute keys: any window whose cap holds the vector is a
// valid choice). The polynomial works on ratios, so the vector need not be normalized.
class WindowKeyer {
 public:
  explicit WindowKeyer(int window_bits)
      : bits_(window_bits), u_bits_(window_bits / 2), v_bits_(window_bits - window_bits / 2),
        u_scale_(double(1 << (window_bits / 2)) / kPi), v_scale_(double(1 << (window_bits - window_bits / 2)) / kTwoPi) {}
  int bits() const { return bits_; }

  // The polar bin u (floor(N/2) bits) and azimuth bin w (ceil(N/2) bits) of a non-zero vector.
  void bins(double x, double y, double z, int& u, int& w) const {
    const double theta = polar_angle_fast(std::sqrt(x * x + y * y), z);
    u = std::min((1 << u_bits_) - 1, std::max(0, int(theta * u_scale_)));
    const double phi = azimuth_fast(x, y);
    w = std::min((1 << v_bits_) - 1, std::max(0, int((phi + kPi) * v_scale_)));
  }
  // The key of the bins: spread to the top of 16-bit coordinates and interleaved, as window_key().
  uint32_t key(int u, int w) const { return morton_encode_portable(uint32_t(u) << (16 - u_bits_), uint32_t(w) << (16 - v_bits_)); }
  uint32_t operator()(const dvec3& v) const {
    if (bits_ <= 0) return 0;
    int u, w;
    bins(v.x, v.y, v.z, u, w);
    return key(u, w) >> (32 - bits_);
  }

 private:
  int bits_, u_bits_, v_bits_;
  double u_scale_, v_scale_;  // bins per radian
};

WindowRect window_rect(uint32_t key, int window_bits);

// The smallest cap containing the rectangle: centred on the middle azimuth, at the polar angle
// that puts the four corners at one distance (tan(theta_c) = tan(theta_mid) / cos(half width)).
WindowCap window_cap(const WindowRect& rect);

// The ratio the mapping uses: k_geom * (1 + margin), at most 1 (1 means no stretching).
inline double window_ratio(double k_geom, double margin) {
  const double k = k_geom * (1.0 + margin);
  return k < 1.0 ? k : 1.0;
}

}  // namespace uvc::detail
