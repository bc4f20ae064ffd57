// Scanned clouds from analytic shapes (clouds.hpp).
#include "clouds.hpp"

#include "generators.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace uvc::datagen {

namespace {

struct Point {
  double p[3], n[3];
};

void unit(double v[3]) {
  const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  for (int c = 0; c < 3; ++c) v[c] /= l;
}

// A zero-mean, unit-variance noise: (sum of 4 uniforms - 2) * sqrt(3).
double noise(Rng& g) { return (g.uniform() + g.uniform() + g.uniform() + g.uniform() - 2.0) * std::sqrt(3.0); }

Point sample(Shape s, Rng& g) {
  Point q{};
  double sn, cs, sv, cv;
  switch (s) {
    case Shape::sphere: {
      const double z = 2 * g.uniform() - 1, r = std::sqrt(std::max(0.0, 1 - z * z));
      sincos_turns(g.uniform(), sn, cs);
      const double n[3] = {r * cs, r * sn, z};
      for (int c = 0; c < 3; ++c) q.n[c] = n[c];
      q.p[0] = 1.2 + 0.35 * n[0], q.p[1] = 0.3 + 0.35 * n[1], q.p[2] = 0.35 + 0.35 * n[2];
      return q;
    }
    case Shape::torus: {
      const double R = 0.6, r = 0.2;
      for (;;) {  // by area: accept the tube angle v with probability (R + r cos v) / (R + r)
        sincos_turns(g.uniform(), sn, cs);
        sincos_turns(g.uniform(), sv, cv);
        if (g.uniform() * (R + r) <= R + r * cv) break;
      }
      q.n[0] = cv * cs, q.n[1] = cv * sn, q.n[2] = sv;
      q.p[0] = (R + r * cv) * cs, q.p[1] = (R + r * cv) * sn, q.p[2] = 0.4 + r * sv;
      return q;
    }
    case Shape::ground: {
      const double x = -1.5 + 3.5 * g.uniform(), y = -1.2 + 2.7 * g.uniform();
      double s3, c3, s2, c2;
      sincos_rad(3 * x, s3, c3);
      sincos_rad(2 * y, s2, c2);
      q.p[0] = x, q.p[1] = y, q.p[2] = 0.03 * s3 * c2;
      q.n[0] = -0.09 * c3 * c2, q.n[1] = 0.06 * s3 * s2, q.n[2] = 1;
      unit(q.n);
      return q;
    }
    case Shape::cylinder: {
      sincos_turns(g.uniform(), sn, cs);
      q.n[0] = cs, q.n[1] = sn, q.n[2] = 0;
      q.p[0] = -0.9 + 0.25 * cs, q.p[1] = 0.6 + 0.25 * sn, q.p[2] = 0.8 * g.uniform();
      return q;
    }
  }
  return q;
}

// A monotonic stand-in for atan2(y, x) in [0, 4) (the "diamond angle"): no libm.
double pseudo_angle(double y, double x) {
  const double s = std::fabs(x) + std::fabs(y);
  if (!(s > 0)) return 0;
  const double t = y / s;  // in [-1, 1]
  return x >= 0 ? (t >= 0 ? t : 4 + t) : 2 - t;
}

}  // namespace

const std::vector<std::string>& shape_names() {
  static const std::vector<std::string> names = {"sphere", "torus", "ground", "cylinder"};
  return names;
}

Shape parse_shape(const std::string& name) {
  const auto& n = shape_names();
  for (size_t i = 0; i < n.size(); ++i)
    if (n[i] == name) return Shape(i);
  throw std::invalid_argument("unknown shape '" + name + "' (sphere, torus, ground, cylinder)");
}

ScanCloud scan_cloud(uint64_t seed, const ScanParams& params) {
  if (params.count > kMaxCount) throw std::invalid_argument("at most 10^9 points");
  if (params.shapes.empty()) throw std::invalid_argument("no shape");
  if (!(params.noise >= 0 && params.noise < 1)) throw std::invalid_argument("noise must be in [0, 1)");
  if (!(params.az_step > 0 && params.az_step <= 4)) throw std::invalid_argument("the azimuth step must be in (0, 4]");
  Rng g(seed);
  const size_t n = size_t(params.count), k = params.shapes.size();
  std::vector<Point> pts(n);
  for (size_t i = 0; i < n; ++i) {
    pts[i] = sample(params.shapes[i * k / n], g);
    for (double& c : pts[i].p) c += params.noise * noise(g);
  }
  // The scanner's order: azimuth bin, then elevation (pseudo-angles), ties kept in sampling order.
  const double eye[3] = {0.3, -2.5, 1.2};
  std::vector<double> bin(n), el(n);
  for (size_t i = 0; i < n; ++i) {
    const double dx = pts[i].p[0] - eye[0], dy = pts[i].p[1] - eye[1], dz = pts[i].p[2] - eye[2];
    bin[i] = std::floor(pseudo_angle(dy, dx) / params.az_step);
    el[i] = pseudo_angle(dz, std::sqrt(dx * dx + dy * dy));
  }
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (bin[a] != bin[b]) return bin[a] < bin[b];
    const double ea = el[a] >= 2 ? el[a] - 4 : el[a], eb = el[b] >= 2 ? el[b] - 4 : el[b];  // elevations in (-2, 2)
    return ea < eb;
  });
  ScanCloud out;
  out.positions.resize(3 * n);
  out.normals.resize(3 * n);
  if (params.surfels) {
    out.radius.resize(n);
    out.rgb.resize(3 * n);
  }
  for (size_t j = 0; j < n; ++j) {
    const Point& q = pts[order[j]];
    for (int c = 0; c < 3; ++c) {
      out.positions[3 * j + size_t(c)] = float(q.p[c]);
      out.normals[3 * j + size_t(c)] = float(q.n[c]);
    }
    if (params.surfels) {
      // A disc that grows with the distance from the scanner, as a scan's footprint does.
      const double dx = q.p[0] - eye[0], dy = q.p[1] - eye[1], dz = q.p[2] - eye[2];
      out.radius[j] = float(0.002 * std::sqrt(dx * dx + dy * dy + dz * dz) * (1 + 0.25 * g.uniform()));
      for (int c = 0; c < 3; ++c) out.rgb[3 * j + size_t(c)] = uint8_t(std::floor(127.5 + 127 * q.n[c]));
    }
  }
  return out;
}

}  // namespace uvc::datagen
