#include "internal/quantizer.hpp"

#include <algorithm>

namespace uvc::detail {

OctQuantizer::OctQuantizer(int bits)
    : nx_(1u << ((bits + 1) / 2)), ny_(1u << (bits / 2)), sx_(0.5 * nx_), sy_(0.5 * ny_) {}

namespace {
inline double sign_not_zero(double v) { return v < 0.0 ? -1.0 : 1.0; }

inline uint32_t cell(double p, double half, uint32_t n) {  // p in [-1, 1] -> [0, n)
  const double s = (p + 1.0) * half;
  if (!(s > 0.0)) return 0;
  const uint32_t i = static_cast<uint32_t>(s);
  return i < n ? i : n - 1;
}
}  // namespace

uint32_t OctQuantizer::encode(const dvec3& v) const {
  const double l1 = std::abs(v.x) + std::abs(v.y) + std::abs(v.z);
  double px = v.x / l1, py = v.y / l1;
  if (v.z < 0.0) {
    const double fx = (1.0 - std::abs(py)) * sign_not_zero(px);
    const double fy = (1.0 - std::abs(px)) * sign_not_zero(py);
    px = fx;
    py = fy;
  }
  return cell(py, sy_, ny_) * nx_ + cell(px, sx_, nx_);
}

dvec3 OctQuantizer::decode(uint32_t code) const {
  const uint32_t ix = code % nx_, iy = code / nx_;
  double px = (ix + 0.5) / sx_ - 1.0;
  double py = (iy + 0.5) / sy_ - 1.0;
  const double z = 1.0 - std::abs(px) - std::abs(py);
  if (z < 0.0) {
    const double fx = (1.0 - std::abs(py)) * sign_not_zero(px);
    const double fy = (1.0 - std::abs(px)) * sign_not_zero(py);
    px = fx;
    py = fy;
  }
  return glm::normalize(dvec3(px, py, z));
}

int OctQuantizer::neighbours(uint32_t code, uint32_t* out) const {
  // The 3x3 block of cells around the code's cell. Across an edge of the square the map folds:
  // the point (1, y) is the point (1, -y), so column nx is column nx-1 mirrored in y (likewise for
  // rows), and both folds at once give the mirrored corner.
  const int ix = int(code % nx_), iy = int(code / nx_);
  const int nx = int(nx_), ny = int(ny_);
  int n = 0;
  out[n++] = code;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      int x = ix + dx, y = iy + dy;
      if (x < 0 || x >= nx) { x = x < 0 ? 0 : nx - 1; y = ny - 1 - y; }
      if (y < 0 || y >= ny) { y = y < 0 ? 0 : ny - 1; x = nx - 1 - x; }
      const uint32_t c = uint32_t(y) * nx_ + uint32_t(x);
      if (std::find(out, out + n, c) == out + n) out[n++] = c;
    }
  return n;
}

}  // namespace uvc::detail
