#include "internal/windows.hpp"

#include "internal/morton.hpp"

#include <algorithm>

namespace uvc::detail {

namespace {
constexpr double kGrid = 65536.0;

uint32_t discretize(double t) {  // t in [0, 1] -> [0, 65535]
  const double s = t * kGrid;
  if (!(s > 0.0)) return 0;
  if (s >= kGrid - 1.0) return 65535u;
  return static_cast<uint32_t>(s);
}
}  // namespace

uint32_t window_key(const dvec3& v, int window_bits) {
  if (window_bits <= 0) return 0;
  const uint32_t u = discretize(polar_angle(v) / kPi);
  const uint32_t w = discretize((azimuth(v) + kPi) / kTwoPi);
  return morton_encode(u, w) >> (32 - window_bits);
}

WindowRect window_rect(uint32_t key, int window_bits) {
  if (window_bits <= 0) return {0.0, kPi, -kPi, kPi};
  uint32_t u0 = 0, v0 = 0;
  morton_decode(key << (32 - window_bits), u0, v0);
  const int u_bits = window_bits / 2;           // even positions among the top N bits
  const int v_bits = window_bits - u_bits;      // odd positions
  const double du = double(1u << (16 - u_bits));
  const double dv = double(1u << (16 - v_bits));
  WindowRect r;
  r.theta0 = u0 / kGrid * kPi;
  r.theta1 = (u0 + du) / kGrid * kPi;
  r.phi0 = v0 / kGrid * kTwoPi - kPi;
  r.phi1 = (v0 + dv) / kGrid * kTwoPi - kPi;
  return r;
}

WindowCap window_cap(const WindowRect& r) {
  const double phi_c = 0.5 * (r.phi0 + r.phi1);
  const double half = 0.5 * (r.phi1 - r.phi0);
  const double mid = 0.5 * (r.theta0 + r.theta1);
  // Equal distance to the corners at theta0 and theta1 (derivation in format/SPEC.md).
  const double theta_c = std::atan2(std::sin(mid), std::cos(mid) * std::cos(half));
  WindowCap cap;
  cap.centre = from_spherical(theta_c, phi_c);
  double k = 0.0;
  for (double th : {r.theta0, r.theta1})
    for (double ph : {r.phi0, r.phi1}) k = std::max(k, 0.25 * squared_length(from_spherical(th, ph) - cap.centre));
  cap.k_geom = std::min(k, 1.0);
  return cap;
}

}  // namespace uvc::detail
