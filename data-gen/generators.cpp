#include "generators.hpp"

#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

// The contract needs IEEE arithmetic evaluated at the declared precision and no value-changing
// optimizations; refuse to build where that does not hold.
#if defined(__FAST_MATH__)
#error "uvc-datagen must not be built with -ffast-math: its output would no longer be reproducible"
#endif
#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD != 0
#error "uvc-datagen needs FLT_EVAL_METHOD == 0 (no extended-precision intermediates, e.g. x87)"
#endif
static_assert(std::numeric_limits<double>::is_iec559 && std::numeric_limits<float>::is_iec559, "IEEE 754 floats required");

namespace uvc::datagen {

namespace {

constexpr double kHalfPi = 0x1.921fb54442d18p+0;  // the double nearest pi/2
constexpr double kTwoPi = 0x1.921fb54442d18p+2;   // the double nearest 2 pi

// The doubles nearest 1/k!.
constexpr double kF2 = 0x1.0000000000000p-1, kF3 = 0x1.5555555555555p-3, kF4 = 0x1.5555555555555p-5,
                 kF5 = 0x1.1111111111111p-7, kF6 = 0x1.6c16c16c16c17p-10, kF7 = 0x1.a01a01a01a01ap-13,
                 kF8 = 0x1.a01a01a01a01ap-16, kF9 = 0x1.71de3a556c734p-19, kF10 = 0x1.27e4fb7789f5cp-22,
                 kF11 = 0x1.ae64567f544e4p-26, kF12 = 0x1.1eed8eff8d898p-29, kF13 = 0x1.6124613a86d09p-33,
                 kF14 = 0x1.93974a8c07c9dp-37, kF15 = 0x1.ae7f3e733b81fp-41, kF16 = 0x1.ae7f3e733b81fp-45,
                 kF17 = 0x1.952c77030ad4ap-49;

// Taylor series to x^17 and x^16: below 1e-17 truncation error for |x| <= pi/4.
double sin_poly(double x) {
  const double s = x * x;
  const double p = -kF3 + s * (kF5 + s * (-kF7 + s * (kF9 + s * (-kF11 + s * (kF13 + s * (-kF15 + s * kF17))))));
  return x + x * s * p;
}
double cos_poly(double x) {
  const double s = x * x;
  const double p = -kF2 + s * (kF4 + s * (-kF6 + s * (kF8 + s * (-kF10 + s * (kF12 + s * (-kF14 + s * kF16))))));
  return 1.0 + s * p;
}

struct V3 {
  double x, y, z;
};
V3 operator*(double a, const V3& v) { return {a * v.x, a * v.y, a * v.z}; }
V3 operator+(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(const V3& a, const V3& b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V3 normalize(const V3& v) { return (1.0 / std::sqrt(dot(v, v))) * v; }

void put(std::vector<float>& out, float x, float y, float z) {
  out.push_back(x);
  out.push_back(y);
  out.push_back(z);
}
void put(std::vector<float>& out, const V3& v) { put(out, float(v.x), float(v.y), float(v.z)); }

void check_count(uint64_t count) {
  if (count > kMaxCount)
    throw std::invalid_argument("count " + std::to_string(count) + " is more than the limit of " + std::to_string(kMaxCount) + " vectors");
}

std::vector<float> reserved(uint64_t count) {
  check_count(count);
  std::vector<float> out;
  out.reserve(size_t(count) * 3);
  return out;
}

// A uniform random unit vector: two draws, z first.
V3 random_unit(Rng& rng) {
  const double z = 2.0 * rng.uniform() - 1.0;  // exact: a multiple of 2^-52 in [-1, 1)
  const double r = std::sqrt((1.0 - z) * (1.0 + z));
  double s, c;
  sincos_turns(rng.uniform(), s, c);
  return {r * c, r * s, z};
}

// Unit e1, e2 with (e1, e2, v) orthonormal: e1 = normalize(v x h), h the coordinate axis along
// v's smallest component (the first of equals), e2 = v x e1.
void basis(const V3& v, V3& e1, V3& e2) {
  const double ax = std::fabs(v.x), ay = std::fabs(v.y), az = std::fabs(v.z);
  V3 h{0.0, 0.0, 1.0};
  if (ax <= ay && ax <= az) h = {1.0, 0.0, 0.0};
  else if (ay <= az) h = {0.0, 1.0, 0.0};
  e1 = normalize(cross(v, h));
  e2 = cross(v, e1);
}

// Uniform on the cap of angular radius R around unit axis, given sin(R/2): two draws.
// With s = sqrt(u) sin(R/2) = sin(a/2), the angle a from the axis has 1 - cos a uniform in
// [0, 1 - cos R]; sin a = 2 s sqrt(1 - s^2) and cos a = 1 - 2 s^2 need no arc functions.
V3 cap_sample(Rng& rng, const V3& axis, double sin_half_radius) {
  const double s = std::sqrt(rng.uniform()) * sin_half_radius;
  const double sa = 2.0 * s * std::sqrt((1.0 - s) * (1.0 + s));
  const double ca = 1.0 - 2.0 * s * s;
  double sp, cp;
  sincos_turns(rng.uniform(), sp, cp);
  V3 e1, e2;
  basis(axis, e1, e2);
  return ca * axis + sa * (cp * e1 + sp * e2);
}

double sin_half_degrees(double degrees) {
  double s, c;
  sincos_turns(degrees / 720.0, s, c);
  return s;
}

float next_up(float f) { return std::nextafter(f, std::numeric_limits<float>::infinity()); }
float next_down(float f) { return std::nextafter(f, -std::numeric_limits<float>::infinity()); }

float from_bits(uint32_t b) {
  float f;
  std::memcpy(&f, &b, 4);
  return f;
}

// ----- adversarial kinds -----

std::vector<float> gen_identical(uint64_t seed, uint64_t count) {
  std::vector<float> out = reserved(count);
  Rng rng(seed);
  const V3 v = random_unit(rng);
  for (uint64_t i = 0; i < count; ++i) put(out, v);
  return out;
}

std::vector<float> gen_caps(uint64_t seed, uint64_t count, double sin_half_radius, bool antipodal) {
  std::vector<float> out = reserved(count);
  Rng rng(seed);
  const V3 v = random_unit(rng);
  const V3 minus_v = -1.0 * v;
  for (uint64_t i = 0; i < count; ++i) put(out, cap_sample(rng, antipodal && (i & 1) ? minus_v : v, sin_half_radius));
  return out;
}

std::vector<float> gen_poles(uint64_t seed, uint64_t count) {
  std::vector<float> out = reserved(count);
  for (float z : {1.0f, -1.0f})
    for (float x : {0.0f, -0.0f})
      for (float y : {0.0f, -0.0f})
        if (out.size() < count * 3) put(out, x, y, z);
  Rng rng(seed);
  for (uint64_t i = 8; i < count; ++i) {
    double a = kPoleOffset * (1.0 - rng.uniform());  // (0, 1e-7]
    if ((i - 8) / 2 % 2 == 1) a = std::ldexp(a, -int(rng.next() % 101));
    double sa, ca, sp, cp;
    sincos_rad(a, sa, ca);
    sincos_turns(rng.uniform(), sp, cp);
    put(out, V3{sa * cp, sa * sp, (i % 2 == 0 ? 1.0 : -1.0) * ca});
  }
  return out;
}

std::vector<float> gen_seams(uint64_t seed, uint64_t count) {
  std::vector<float> out = reserved(count);
  const float vertices[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const auto& v : vertices)
    if (out.size() < count * 3) put(out, v[0], v[1], v[2]);
  const float dmin = std::numeric_limits<float>::denorm_min(), nmin = FLT_MIN, e24 = 0x1p-24f;
  const float zeros[8] = {0.0f, -0.0f, dmin, -dmin, nmin, -nmin, e24, -e24};
  Rng rng(seed);
  for (uint64_t g = 0; out.size() < count * 3; ++g) {
    double s, c;
    sincos_turns(rng.uniform(), s, c);
    const float a = float(c), b = float(s);
    for (float z0 : zeros) {
      if (out.size() >= count * 3) break;
      switch (g % 3) {
        case 0: put(out, z0, a, b); break;
        case 1: put(out, a, z0, b); break;
        default: put(out, a, b, z0); break;
      }
    }
  }
  return out;
}

// Among guess and its two neighbouring floats, the one where f (monotonic, with its root within
// half an ulp of guess) is nearest zero.
template <class F>
float nearest_root(float guess, F f) {
  float best = guess;
  double best_abs = std::fabs(f(guess));
  for (float c : {next_down(guess), next_up(guess)}) {
    const double a = std::fabs(f(c));
    if (a < best_abs) best = c, best_abs = a;
  }
  return best == 0.0f ? 0.0f : best;  // +0 for "on"; the -0 variant is added separately
}

constexpr int kThetaBorders = 63, kPhiBorders = 128;

std::vector<float> gen_window_borders(uint64_t seed, uint64_t count, std::vector<BorderGroup>* groups) {
  std::vector<float> out = reserved(count);
  if (groups) groups->clear();
  Rng rng(seed);
  for (uint64_t g = 0; out.size() < count * 3; ++g) {
    const int b = int(g % (kThetaBorders + kPhiBorders));
    BorderGroup info{b < kThetaBorders, 0, 0, out.size() / 3, 0};
    float v[3];
    if (info.is_theta) {
      // The cone theta = i pi/64: keep x, y and find the float z that puts the vector on it,
      // i.e. where z sin(theta) - r cos(theta) (increasing in z) is nearest zero.
      info.index = b + 1;
      info.axis = 2;
      double st, ct, sp, cp;
      sincos_turns(info.index / 128.0, st, ct);
      sincos_turns(rng.uniform(), sp, cp);
      v[0] = float(st * cp);
      v[1] = float(st * sp);
      const double r = std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1]);
      v[2] = nearest_root(float(r * ct / st), [&](float z) { return z * st - r * ct; });
    } else {
      // The half-plane phi = -pi + j 2pi/128: x sin(phi) - y cos(phi) = 0 on the side where
      // x cos(phi) + y sin(phi) > 0. Keep z and the component along the larger of |cos phi| and
      // |sin phi|; solve for the other one.
      info.index = b - kThetaBorders;
      double sb, cb;
      sincos_turns(info.index / 128.0 - 0.5, sb, cb);
      v[2] = float(2.0 * rng.uniform() - 1.0);
      const double rxy = std::sqrt((1.0 - double(v[2])) * (1.0 + double(v[2])));
      if (std::fabs(cb) >= std::fabs(sb)) {
        info.axis = 1;  // solve for y
        v[0] = float(rxy * cb);
        v[1] = nearest_root(float(double(v[0]) * sb / cb), [&](float y) { return double(v[0]) * sb - y * cb; });
      } else {
        info.axis = 0;  // solve for x
        v[1] = float(rxy * sb);
        v[0] = nearest_root(float(double(v[1]) * cb / sb), [&](float x) { return x * sb - double(v[1]) * cb; });
      }
    }
    const float on = v[info.axis];
    float variants[4] = {next_down(on), on, next_up(on), -0.0f};
    const int n = on == 0.0f ? 4 : 3;
    for (int k = 0; k < n && out.size() < count * 3; ++k) {
      float w[3] = {v[0], v[1], v[2]};
      w[info.axis] = variants[k];
      put(out, w[0], w[1], w[2]);
      ++info.size;
    }
    if (groups) groups->push_back(info);
  }
  return out;
}

std::vector<float> gen_near_unit(uint64_t seed, uint64_t count) {
  std::vector<float> out = reserved(count);
  Rng rng(seed);
  const double scales[4] = {1e-30, 1e30, 1e-40, 3e38};
  while (out.size() < count * 3) {
    const V3 u = random_unit(rng);
    const float f[3] = {float(u.x), float(u.y), float(u.z)};
    float away[3], toward[3];
    for (int k = 0; k < 3; ++k) {
      away[k] = std::nextafter(f[k], std::copysign(std::numeric_limits<float>::infinity(), f[k]));
      toward[k] = std::nextafter(f[k], 0.0f);
    }
    std::vector<float> group;
    put(group, f[0], f[1], f[2]);
    put(group, away[0], away[1], away[2]);
    put(group, toward[0], toward[1], toward[2]);
    for (double s : scales) put(group, s * u);
    for (size_t k = 0; k < group.size() && out.size() < count * 3; ++k) out.push_back(group[k]);
  }
  return out;
}

std::vector<float> gen_great_circle(uint64_t seed, uint64_t count) {
  std::vector<float> out = reserved(count);
  Rng rng(seed);
  const V3 n = random_unit(rng);
  V3 e1, e2;
  basis(n, e1, e2);
  for (uint64_t i = 0; i < count; ++i) {
    double s, c;
    sincos_turns(rng.uniform(), s, c);
    put(out, c * e1 + s * e2);
  }
  return out;
}

std::vector<float> gen_invalid(uint64_t seed, uint64_t count) {
  std::vector<float> out = reserved(count);
  const float nan = from_bits(0x7fc00000u), neg_nan = from_bits(0xffc00000u);
  const float inf = std::numeric_limits<float>::infinity();
  const float bad[8][3] = {{0.0f, 0.0f, 0.0f}, {-0.0f, -0.0f, -0.0f}, {nan, nan, nan}, {0.6f, 0.8f, nan},
                           {neg_nan, 0.0f, 0.0f}, {inf, 0.0f, 0.0f}, {-inf, inf, 0.0f}, {inf, inf, inf}};
  Rng rng(seed);
  for (uint64_t i = 0; i < count; ++i) {
    if (i % 4 == 3) {
      const float* v = bad[(i / 4) % 8];
      put(out, v[0], v[1], v[2]);
    } else {
      put(out, random_unit(rng));
    }
  }
  return out;
}

const std::vector<std::string> kNames = {"identical", "antipodal", "poles", "seams", "window-borders",
                                         "tiny-cap", "near-unit", "great-circle", "invalid"};

}  // namespace

// ----- PRNG -----

uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

Rng::Rng(uint64_t seed) {
  uint64_t sm = seed;
  for (uint64_t& s : s_) s = splitmix64(sm);
}

Rng Rng::from_state(const uint64_t state[4]) {
  Rng r(0);
  for (int i = 0; i < 4; ++i) r.s_[i] = state[i];
  return r;
}

static inline uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

uint64_t Rng::next() {
  const uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() { return double(next() >> 11) * 0x1p-53; }

// ----- trigonometry -----

void sincos_turns(double turns, double& s, double& c) {
  const double t4 = turns * 4.0;           // quarter turns, exact
  const double q = std::floor(t4 + 0.5);   // nearest quarter
  const double x = (t4 - q) * kHalfPi;     // |x| <= pi/4
  const double s0 = sin_poly(x), c0 = cos_poly(x);
  const int64_t qi = int64_t(q);
  switch (((qi % 4) + 4) % 4) {  // 0.0 - v, not -v: +0 rather than -0 at exact quarter turns
    case 0: s = s0, c = c0; break;
    case 1: s = c0, c = 0.0 - s0; break;
    case 2: s = 0.0 - s0, c = 0.0 - c0; break;
    default: s = 0.0 - c0, c = s0; break;
  }
}

void sincos_rad(double radians, double& s, double& c) {
  if (std::fabs(radians) <= kHalfPi * 0.5) {
    s = sin_poly(radians);
    c = cos_poly(radians);
  } else {
    sincos_turns(radians / kTwoPi, s, c);
  }
}

// ----- generators -----

std::vector<float> uniform(uint64_t seed, uint64_t count) {
  check_count(count);
  std::vector<float> out(size_t(count) * 3);
  Rng rng(seed);
  float* p = out.data();
  for (uint64_t i = 0; i < count; ++i, p += 3) {
    const V3 v = random_unit(rng);
    p[0] = float(v.x);
    p[1] = float(v.y);
    p[2] = float(v.z);
  }
  return out;
}

std::vector<float> camera_rays(uint64_t seed, const Camera& cam) {
  if (cam.width == 0 || cam.height == 0) throw std::invalid_argument("the image width and height must be at least 1 pixel");
  if (!(cam.fov_deg > 0.0 && cam.fov_deg < 180.0)) throw std::invalid_argument("the field of view must be more than 0 and less than 180 degrees");
  const uint64_t count = uint64_t(cam.width) * cam.height;
  std::vector<float> out = reserved(count);
  double s, c;
  sincos_turns(cam.fov_deg / 720.0, s, c);
  const double t = s / c;  // tan(fov / 2)
  const double aspect = double(cam.width) / double(cam.height);
  Rng rng(seed);
  for (uint32_t j = 0; j < cam.height; ++j)
    for (uint32_t i = 0; i < cam.width; ++i) {
      double ox = 0.5, oy = 0.5;
      if (cam.jitter) {
        ox = rng.uniform();
        oy = rng.uniform();
      }
      const double px = (i + ox) / cam.width, py = (j + oy) / cam.height;
      const double sx = (2.0 * px - 1.0) * t * aspect, sy = (1.0 - 2.0 * py) * t;
      put(out, normalize(V3{sx, sy, -1.0}));
    }
  return out;
}

namespace {

struct Sphere {
  V3 c;
  double r;
};
// The scene of bounce_rays, described in README.md.
const Sphere kSpheres[3] = {{{-1.4, -0.3, -6.0}, 0.7}, {{1.2, -0.5, -5.0}, 0.5}, {{0.3, 0.6, -8.5}, 1.1}};
constexpr double kFloorY = -1.0, kBackZ = -12.0, kSideX = 4.0, kTopY = 3.0;

// The normal at the first hit of the ray t d (t > 0) from the origin; false when it escapes.
bool trace(const V3& d, V3& normal) {
  double best = std::numeric_limits<double>::infinity();
  auto take = [&](double t, const V3& n) {
    if (t > 0.0 && t < best) best = t, normal = n;
  };
  if (d.y < 0.0) take(kFloorY / d.y, {0.0, 1.0, 0.0});
  if (d.z < 0.0) {
    const double t = kBackZ / d.z;
    const V3 p = t * d;
    if (std::fabs(p.x) <= kSideX && p.y <= kTopY) take(t, {0.0, 0.0, 1.0});
  }
  if (d.x != 0.0) {
    const double wall = d.x < 0.0 ? -kSideX : kSideX;
    const double t = wall / d.x;
    const V3 p = t * d;
    if (p.y <= kTopY && p.z >= kBackZ) take(t, {d.x < 0.0 ? 1.0 : -1.0, 0.0, 0.0});
  }
  for (const Sphere& s : kSpheres) {
    const double b = dot(d, s.c);
    const double disc = b * b - (dot(s.c, s.c) - s.r * s.r);
    if (disc < 0.0) continue;
    const double t = b - std::sqrt(disc);
    if (t > 0.0 && t < best) take(t, normalize(t * d - s.c));
  }
  return best < std::numeric_limits<double>::infinity();
}

}  // namespace

std::vector<float> bounce_rays(uint64_t seed, uint64_t count, std::vector<float>* normals) {
  std::vector<float> out = reserved(count);
  if (normals) {
    normals->clear();
    normals->reserve(size_t(count) * 3);
  }
  double s, c;
  sincos_turns(1.0 / 12.0, s, c);
  const double t = s / c;  // tan 30 degrees: a 60 degree square camera
  Rng rng(seed);
  while (out.size() < count * 3) {
    const double a = 2.0 * rng.uniform() - 1.0, b = 2.0 * rng.uniform() - 1.0;
    V3 n;
    if (!trace(normalize(V3{a * t, b * t, -1.0}), n)) continue;  // escaped: draw another primary ray
    // Cosine-weighted around n (Malley): a uniform point of the unit disc lifted to the hemisphere.
    const double u1 = rng.uniform();
    const double r = std::sqrt(u1);
    double sp, cp;
    sincos_turns(rng.uniform(), sp, cp);
    const V3 h = std::fabs(n.y) < 0.9 ? V3{0.0, 1.0, 0.0} : V3{1.0, 0.0, 0.0};
    const V3 t1 = normalize(cross(h, n));
    const V3 t2 = cross(n, t1);
    put(out, normalize((r * cp) * t1 + (r * sp) * t2 + std::sqrt(1.0 - u1) * n));
    if (normals) put(*normals, n);
  }
  return out;
}

const std::vector<std::string>& adversarial_names() { return kNames; }

std::string adversarial_name(Adversarial kind) { return kNames.at(size_t(kind)); }

Adversarial parse_adversarial(const std::string& name) {
  for (size_t i = 0; i < kNames.size(); ++i)
    if (kNames[i] == name) return Adversarial(i);
  std::string all;
  for (const std::string& n : kNames) all += (all.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown adversarial kind '" + name + "' (kinds: " + all + ")");
}

double antipodal_radius() { return 0.01 / 180.0 * 0x1.921fb54442d18p+1; }
double tiny_cap_radius() { return 0.001 / 180.0 * 0x1.921fb54442d18p+1; }

std::vector<float> window_borders(uint64_t seed, uint64_t count, std::vector<BorderGroup>* groups) {
  return gen_window_borders(seed, count, groups);
}

std::vector<float> adversarial(Adversarial kind, uint64_t seed, uint64_t count) {
  switch (kind) {
    case Adversarial::identical: return gen_identical(seed, count);
    case Adversarial::antipodal: return gen_caps(seed, count, sin_half_degrees(0.01), true);
    case Adversarial::poles: return gen_poles(seed, count);
    case Adversarial::seams: return gen_seams(seed, count);
    case Adversarial::window_borders: return gen_window_borders(seed, count, nullptr);
    case Adversarial::tiny_cap: return gen_caps(seed, count, sin_half_degrees(0.001), false);
    case Adversarial::near_unit: return gen_near_unit(seed, count);
    case Adversarial::great_circle: return gen_great_circle(seed, count);
    case Adversarial::invalid: return gen_invalid(seed, count);
  }
  throw std::invalid_argument("unknown adversarial kind");
}

}  // namespace uvc::datagen
