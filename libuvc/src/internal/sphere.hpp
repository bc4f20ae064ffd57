// Double-precision sphere math shared by the windows, the mapping, the quantizers and the ring grid.
// Everything that could cancel is written through chord lengths: for unit a and b,
// 1 - <a,b> = |a - b|^2 / 2 exactly in real arithmetic and without cancellation in floating point.
#pragma once

#include <glm/vec3.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace uvc::detail {

using glm::dvec3;

constexpr double kPi = 3.14159265358979323846264338327950288;
constexpr double kTwoPi = 6.28318530717958647692528676655900577;
constexpr double kDegPerRad = 180.0 / kPi;

inline double squared_length(const dvec3& v) { return glm::dot(v, v); }

// 1 - <a,b> for unit a, b, in [0, 2].
inline double one_minus_dot(const dvec3& a, const dvec3& b) { return 0.5 * squared_length(a - b); }

// The angle between two vectors of any non-zero length, accurate at 0 and at pi (unlike acos).
inline double angle_between(const dvec3& a, const dvec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// Polar angle from +z in [0, pi] and azimuth in [-pi, pi], both accurate near the poles.
inline double polar_angle(const dvec3& v) { return std::atan2(std::hypot(v.x, v.y), v.z); }
inline double azimuth(const dvec3& v) { return std::atan2(v.y, v.x); }

inline dvec3 from_spherical(double theta, double phi) {
  const double s = std::sin(theta);
  return dvec3(s * std::cos(phi), s * std::sin(phi), std::cos(theta));
}

// c ? a : b without a branch (the choice is data-dependent and unpredictable on real sets), and
// exact: the bits of a or b, never a blend computed in floating point.
inline double select(bool c, double a, double b) {
  uint64_t ua, ub;
  std::memcpy(&ua, &a, 8);
  std::memcpy(&ub, &b, 8);
  const uint64_t m = uint64_t(0) - uint64_t(c);
  const uint64_t r = (ua & m) | (ub & ~m);
  double d;
  std::memcpy(&d, &r, 8);
  return d;
}

// atan2(a, b) for a, b >= 0 (not both 0), within 2e-14 rad, branch-free and table-free so that
// batch loops over it vectorize: atan of t = min/max on [0, 1], reduced to |t| <= tan(pi/8) by
// atan(t) = pi/4 + atan((t-1)/(t+1)), then t + t^3 P(t^2). It works on ratios, so the vector
// need not be normalized.
inline double atan2_positive(double a, double b) {
  const bool swap = a > b;
  const double hi = std::max(std::max(a, b), 1e-300), lo = std::min(a, b);
  const bool big = lo > 0.41421356237309504880 * hi;
  const double t = select(big, lo - hi, lo) / select(big, lo + hi, hi);
  const double s = t * t;
  const double p = -0.33333333332366744 + s * (0.19999999754937542 + s * (-0.14285695880886667 + s * (0.11110481168723599 +
                   s * (-0.09079288555110329 + s * (0.0756813771521207 + s * (-0.058850576144577255 + s * 0.030748607171787425))))));
  const double r = select(big, 0.25 * kPi, 0.0) + (t + t * s * p);
  return select(swap, 0.5 * kPi - r, r);
}

// atan2(rho, z) in [0, pi] for rho >= 0 (the polar angle from +z) and atan2(y, x) in [-pi, pi]
// (the azimuth), by atan2_positive: the fast forms the windows and the ring grid share.
inline double polar_angle_fast(double rho, double z) {
  const double t0 = atan2_positive(rho, std::abs(z));
  return select(z < 0.0, kPi - t0, t0);
}
inline double azimuth_fast(double x, double y) {
  const double p0 = atan2_positive(std::abs(y), std::abs(x));
  const double p1 = select(x < 0.0, kPi - p0, p0);
  return select(y < 0.0, -p1, p1);
}

// A unit vector orthogonal to unit n, chosen deterministically (Duff et al. 2017, branchless basis).
inline dvec3 any_orthogonal(const dvec3& n) {
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z);
  const double b = n.x * n.y * a;
  return dvec3(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
}

}  // namespace uvc::detail
