// The uniform mapping of the paper (Rousseau & Boubekeur 2017, Eq. 19) and its inverse.
//
// A cap of ratio k around the unit centre p0 (the cap holds the x with (1 - <x,p0>) / 2 <= k) is
// stretched onto the whole sphere, uniform density to uniform density:
//     x' = c p0 + sqrt(1 - c^2) p1,   c = 1 - (1 - <x,p0>) / k,   p1 = unit part of x orthogonal to p0.
// The inverse is the same function with 1/k in place of k, so both directions call stretch().
//
// Written for double precision without cancellation:
//  - 1 - <x,p0> is |x - p0|^2 / 2, so vectors near the centre keep their full relative precision;
//  - 1 - c^2 is q (2 - q) with q = 1 - c;
//  - the orthogonal part x - <x,p0> p0 is (x - p0) + (1 - <x,p0>) p0 near the centre and
//    (x + p0) - (1 + <x,p0>) p0 near the antipode, each free of cancellation on its side.
// Edges (each has a test): x == p0 maps to p0 (the direction p1 is 0/0 but its weight is 0);
// x == -p0 with scale 1 maps to -p0; q >= 2 (x beyond the cap: only from rounding, or a cap that
// was too small) maps to -p0, the image of the cap's boundary, so the error stays bounded by how
// far x lies outside; and -p0 expanded (scale < 1) maps onto the cap's boundary circle, at the
// deterministic direction any_orthogonal(p0), since every direction there is equally right.
#pragma once

#include "sphere.hpp"

namespace uvc::detail {

// Moves unit x along its great circle through p0 so that 1 - <x',p0> = scale * (1 - <x,p0>).
// scale = 1/k maps a cap onto the sphere (encode); scale = k maps it back (decode).
inline dvec3 stretch(const dvec3& x, const dvec3& p0, double scale) {
  const dvec3 e = x - p0;
  const double omd = 0.5 * glm::dot(e, e);  // 1 - <x,p0>, in [0, 2]
  const double q = omd * scale;             // 1 - <x',p0>
  if (!(q < 2.0)) return -p0;
  dvec3 t;  // x - <x,p0> p0, the part of x orthogonal to p0
  if (omd <= 1.0) {
    t = e + omd * p0;
  } else {
    const dvec3 f = x + p0;
    t = f - (0.5 * glm::dot(f, f)) * p0;
  }
  const double tl = glm::length(t);
  const double sin_l1 = std::sqrt(q * (2.0 - q));
  if (!(tl > 0.0)) {
    // x is p0 or -p0: at p0, sin_l1 = 0 and any direction is fine; at -p0 with scale < 1 the image
    // is a whole circle, and any point of it is exact.
    return (1.0 - q) * p0 + sin_l1 * any_orthogonal(p0);
  }
  return (1.0 - q) * p0 + (sin_l1 / tl) * t;
}

}  // namespace uvc::detail
