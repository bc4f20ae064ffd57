// Windows of an unordered set (paper Sec. 2.2): a vector's window is given by the N most significant
// bits of the 32-bit Morton code of its spherical coordinates discretized to 16 bits each:
//     u = floor(theta / pi * 2^16),  v = floor((phi + pi) / (2 pi) * 2^16)   (each clamped to 65535)
//     key = morton(u, v) >> (32 - N)   (u in the even bits, v in the odd bits)
// so v (azimuth) gets ceil(N/2) bits and u (polar angle) floor(N/2) bits: at N = 13, windows are
// 2.8125 x 2.8125 degree cells at the equator. A key names a rectangle in (theta, phi); its cap
// (centre and ratio) is derived from the key alone, so it costs nothing in the file.
#pragma once

#include "sphere.hpp"

#include <cstdint>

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

// The window key of a unit vector for N window bits (N = 0: key 0).
uint32_t window_key(const dvec3& v, int window_bits);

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
