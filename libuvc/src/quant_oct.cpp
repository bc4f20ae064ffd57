#include "internal/quantizer.hpp"

#include <algorithm>

namespace uvc::detail {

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
