// The uniform mapping of the paper (Rousseau & Boubekeur 2017, Eq. 19) and its inverse.
//
// A cap of ratio k around the unit centre p0 (the cap holds the x with (1 - <x,p0>) / 2 <= k) is
// stretched onto the whole sphere, uniform density to uniform density:
//     x' = c p0 + sqrt(1 - c^2) p1,   c = 1 - (1 - <x,p0>) / k,   p1 = unit part of x orthogonal to p0.
// The inverse is the same function with 1/k in place of k, so both directions call stretch().
//
// Written for double precision without cancellation:
//  - 1 - <x,p0> is |x - p0|^2 / 2, so vectors near the centre keep their full relative precision;
//  - 1 - c^2 is q (2 - q) with q = 1 - c, and 2 - q is computed from 1 + <x,p0> on the far side;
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

// The centre of a mapping with what the element form needs precomputed.
struct MapCentre {
  double px, py, pz;  // p0, unit
  double ox, oy, oz;  // any_orthogonal(p0): the direction used when x is p0 or -p0
  explicit MapCentre(const dvec3& p0) : px(p0.x), py(p0.y), pz(p0.z) {
    const dvec3 o = any_orthogonal(p0);
    ox = o.x;
    oy = o.y;
    oz = o.z;
  }
};

// Moves unit x along its great circle through p0 so that 1 - <x',p0> = scale * (1 - <x,p0>).
// scale = 1/k maps a cap onto the sphere (encode); scale = k maps it back (decode).
// Branch-free on plain doubles so batch loops vectorize; every path (vector or scalar) rounds
// identically. format/SPEC.md gives the same steps as pseudo-code.
inline void stretch_xyz(double x, double y, double z, double cpx, double cpy, double cpz, double cox, double coy, double coz, double scale,
                        double& rx, double& ry, double& rz) {
  const double ex = x - cpx, ey = y - cpy, ez = z - cpz;
  const double omd = 0.5 * (ex * ex + ey * ey + ez * ez);  // 1 - <x,p0>, in [0, 2]
  const double fx = x + cpx, fy = y + cpy, fz = z + cpz;
  const double opd = 0.5 * (fx * fx + fy * fy + fz * fz);  // 1 + <x,p0>
  const bool near = omd <= 1.0;
  // x - <x,p0> p0, the part of x orthogonal to p0, from whichever side has no cancellation
  const double tx = select(near, ex + omd * cpx, fx - opd * cpx);
  const double ty = select(near, ey + omd * cpy, fy - opd * cpy);
  const double tz = select(near, ez + omd * cpz, fz - opd * cpz);
  const double tl2 = tx * tx + ty * ty + tz * tz;
  const double q = omd * scale;  // 1 - <x',p0>
  // 2 - q = 1 + <x',p0>, on the far side as 2 (1 - scale) + scale (1 + <x,p0>): exact at -p0
  const double two_minus_q = select(near, 2.0 - q, 2.0 * (1.0 - scale) + scale * opd);
  const double s2 = std::max(q * two_minus_q, 0.0);    // sin^2 of the new angle
  const bool has_t = tl2 > 0.0;
  const double f = select(has_t, std::sqrt(s2 / select(has_t, tl2, 1.0)), 0.0);  // sin / |t|
  const double g = select(has_t, 0.0, std::sqrt(s2));    // x is +-p0: any direction is exact
  const double cq = 1.0 - q;
  const bool beyond = !(two_minus_q > 0.0);              // at or past the antipode: the image of the rim
  rx = select(beyond, -cpx, cq * cpx + f * tx + g * cox);
  ry = select(beyond, -cpy, cq * cpy + f * ty + g * coy);
  rz = select(beyond, -cpz, cq * cpz + f * tz + g * coz);
}

inline void stretch_xyz(double x, double y, double z, const MapCentre& c, double scale, double& rx, double& ry, double& rz) {
  stretch_xyz(x, y, z, c.px, c.py, c.pz, c.ox, c.oy, c.oz, scale, rx, ry, rz);
}

inline dvec3 stretch(const dvec3& x, const dvec3& p0, double scale) {
  dvec3 r;
  stretch_xyz(x.x, x.y, x.z, MapCentre(p0), scale, r.x, r.y, r.z);
  return r;
}

}  // namespace uvc::detail
