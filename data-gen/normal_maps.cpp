#include "normal_maps.hpp"

#include "generators.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace uvc::datagen {
namespace {

constexpr uint32_t kMaxSide = 1u << 15;

void check_size(uint32_t w, uint32_t h, const char* what) {
  if (w == 0 || h == 0 || w > kMaxSide || h > kMaxSide)
    throw std::invalid_argument(std::string(what) + ": width and height must be 1.." + std::to_string(kMaxSide));
}

double uniform_in(Rng& r, double lo, double hi) { return lo + (hi - lo) * r.uniform(); }

}  // namespace

std::vector<uint8_t> tangent_map(uint64_t seed, const TangentMap& p) {
  check_size(p.width, p.height, "tangent map");
  if (!(p.strength >= 0) || !(p.grain_steps >= 0) || p.strength > 100 || p.grain_steps > 255)
    throw std::invalid_argument("tangent map: strength must be in [0, 100] and grain in [0, 255]");
  Rng rng(seed);
  const double S = double(p.width > p.height ? p.width : p.height);
  // Waves: slopes along random directions, 3 per octave, amplitude 0.6^octave.
  struct Wave {
    double c, s, f, phase, slope;
  };
  std::vector<Wave> waves;
  for (int octave = 0; octave < 6; ++octave)
    for (int k = 0; k < 3; ++k) {
      Wave w;
      sincos_turns(rng.uniform(), w.s, w.c);
      w.f = 3.0 * double(1 << octave) / S;  // cycles per pixel
      w.phase = rng.uniform();
      w.slope = 0.12 * p.strength;
      for (int i = 0; i < octave; ++i) w.slope *= 0.6;
      waves.push_back(w);
    }
  struct Bump {
    double x, y, r, h;
  };
  std::vector<Bump> bumps;
  for (uint32_t i = 0; i < p.bumps; ++i) {
    Bump b;
    b.x = uniform_in(rng, 0, p.width);
    b.y = uniform_in(rng, 0, p.height);
    b.r = uniform_in(rng, 0.006, 0.03) * S + 2.0;
    b.h = 0.5 * b.r * p.strength;
    bumps.push_back(b);
  }
  struct Crack {
    double x, y, c, s, half_length, width, depth;
  };
  std::vector<Crack> cracks;
  for (uint32_t i = 0; i < p.cracks; ++i) {
    Crack k;
    k.x = uniform_in(rng, 0, p.width);
    k.y = uniform_in(rng, 0, p.height);
    sincos_turns(0.5 * rng.uniform(), k.s, k.c);
    k.half_length = uniform_in(rng, 0.2, 0.6) * S;
    k.width = uniform_in(rng, 1.0, 3.0);
    k.depth = 1.5 * p.strength;
    cracks.push_back(k);
  }
  std::vector<uint8_t> out(size_t(p.width) * p.height * 3);
  for (uint32_t y = 0; y < p.height; ++y)
    for (uint32_t x = 0; x < p.width; ++x) {
      const double px = x + 0.5, py = y + 0.5;
      double gx = 0, gy = 0;  // height per pixel along columns and rows
      for (const Wave& w : waves) {
        double s, c;
        sincos_turns(w.f * (px * w.c + py * w.s) + w.phase, s, c);
        gx += w.slope * w.c * c;
        gy += w.slope * w.s * c;
      }
      for (const Bump& b : bumps) {  // h (1 - q)^2 with q = r^2 / R^2: smooth at the rim
        const double dx = px - b.x, dy = py - b.y, q = (dx * dx + dy * dy) / (b.r * b.r);
        if (q >= 1) continue;
        const double k = -4.0 * b.h * (1 - q) / (b.r * b.r);
        gx += k * dx;
        gy += k * dy;
      }
      for (const Crack& k : cracks) {  // a groove -D (1 - s^2)^2 across the line, s = distance / width
        const double dx = px - k.x, dy = py - k.y;
        const double along = dx * k.c + dy * k.s, across = -dx * k.s + dy * k.c;
        const double s = across / k.width;
        if (s <= -1 || s >= 1 || along < -k.half_length || along > k.half_length) continue;
        const double slope = 4.0 * k.depth * s * (1 - s * s) / k.width;
        gx += slope * -k.s;
        gy += slope * k.c;
      }
      // Rows go down: the tangent-space y (up) sees the row slope with the opposite sign.
      const double nx = -gx, ny = gy, len = std::sqrt(nx * nx + ny * ny + 1.0);
      const double n[3] = {nx / len, ny / len, 1.0 / len};
      for (int c = 0; c < 3; ++c) {
        double v = (n[c] + 1.0) * 0.5 * 255.0;
        if (p.grain_steps > 0) {
          const double g = rng.uniform() + rng.uniform() + rng.uniform() + rng.uniform() - 2.0;  // variance 1/3
          v += g * p.grain_steps * 1.7320508075688772;
        }
        v = std::floor(v + 0.5);
        out[3 * (size_t(y) * p.width + x) + size_t(c)] = uint8_t(v < 0 ? 0 : v > 255 ? 255 : v);
      }
    }
  return out;
}

RenderPassImage render_pass(uint64_t seed, const RenderPass& p) {
  check_size(p.width, p.height, "render pass");
  if (p.spheres > 1000) throw std::invalid_argument("render pass: at most 1000 spheres");
  Rng rng(seed);
  struct Sphere {
    double x, y, z, r;
  };
  std::vector<Sphere> spheres;
  for (uint32_t i = 0; i < p.spheres; ++i) {
    Sphere s;
    s.x = uniform_in(rng, -1.4, 1.4);
    s.y = uniform_in(rng, -0.6, 0.7);
    s.r = uniform_in(rng, 0.12, 0.38);
    s.z = uniform_in(rng, -1.0, 0.0);
    spheres.push_back(s);
  }
  const double cyl_x = uniform_in(rng, -1.0, 1.0), cyl_r = 0.15, cyl_top = 0.5, cyl_z = -2.0;
  const double fl = std::sqrt(0.15 * 0.15 + 1.0 + 0.35 * 0.35);
  RenderPassImage img;
  img.xyz.assign(size_t(p.width) * p.height * 3, 0.0f);
  img.mask.assign(size_t(p.width) * p.height, 0);
  const double h = p.height, w = p.width;
  for (uint32_t y = 0; y < p.height; ++y)
    for (uint32_t x = 0; x < p.width; ++x) {
      const double u = (x + 0.5) / h * 2 - w / h, v = 1 - (y + 0.5) / h * 2;
      double depth = -1e300, n[3] = {0, 0, 0};
      if (v < -0.2 + 0.15 * u) {  // the tilted floor, farthest of all
        depth = -10;
        n[0] = -0.15 / fl, n[1] = 1.0 / fl, n[2] = 0.35 / fl;
      }
      const double cu = (u - cyl_x) / cyl_r;
      if (cu > -1 && cu < 1 && v < cyl_top && v > -0.2 + 0.15 * u - 0.3) {
        const double cz = std::sqrt(1 - cu * cu);
        if (cyl_z + cyl_r * cz > depth) depth = cyl_z + cyl_r * cz, n[0] = cu, n[1] = 0, n[2] = cz;
      }
      for (const Sphere& s : spheres) {
        const double du = (u - s.x) / s.r, dv = (v - s.y) / s.r, q = du * du + dv * dv;
        if (q >= 1) continue;
        const double dz = std::sqrt(1 - q);
        if (s.z + s.r * dz > depth) depth = s.z + s.r * dz, n[0] = du, n[1] = dv, n[2] = dz;
      }
      if (depth == -1e300) continue;
      const size_t i = size_t(y) * p.width + x;
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (int c = 0; c < 3; ++c) img.xyz[3 * i + size_t(c)] = float(n[c] / len);
      img.mask[i] = 1;
    }
  return img;
}

}  // namespace uvc::datagen
