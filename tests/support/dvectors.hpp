// Random unit vectors as the library's double vectors, for tests of the internal math.
#pragma once

#include "internal/sphere.hpp"
#include "support/vectors.hpp"

namespace uvc::test {

inline detail::dvec3 random_dvec(Rng& r) {
  double v[3];
  random_unit(r, v);
  return detail::dvec3(v[0], v[1], v[2]);
}

}  // namespace uvc::test
