// Double-precision sphere math shared by the windows, the mapping and the quantizers.
// Everything that could cancel is written through chord lengths: for unit a and b,
// 1 - <a,b> = |a - b|^2 / 2 exactly in real arithmetic and without cancellation in floating point.
#pragma once

#include <glm/vec3.hpp>
#include <glm/geometric.hpp>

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

// A unit vector orthogonal to unit n, chosen deterministically (Duff et al. 2017, branchless basis).
inline dvec3 any_orthogonal(const dvec3& n) {
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z);
  const double b = n.x * n.y * a;
  return dvec3(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
}

}  // namespace uvc::detail
