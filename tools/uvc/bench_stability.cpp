// uvc bench --stability: where each method breaks (bench_stability.hpp).
//
// Four measurements, each against an exact or brute-force reference:
//  1. every method x depth x adversarial set: the max error, against the method's own error on
//     uniform vectors at that depth (and, for uvc, against the bound the file declares);
//  2. spherical Fibonacci from 2^16 to 2^32 points: the closed-form inverse of Keinert et al.
//     against the exact nearest point (SfQuantizer::encode, itself checked by exhaustive search);
//  3. the mapping in float against double (a float version written here, for this only);
//  4. caps shrinking to zero: window bits 0..20 through the public API, and the float mapping there.
#include "bench_stability.hpp"

#include "bench.hpp"
#include "bench_peers.hpp"
#include "bench_report.hpp"
#include "generators.hpp"
#include "vector_io.hpp"

#include "internal/codec.hpp"
#include "internal/mapping.hpp"
#include "internal/quantizer.hpp"
#include "internal/windows.hpp"

#include <nlohmann/json.hpp>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <limits>
#include <unordered_map>

namespace uvc::tools {

using detail::dvec3;

// ---- the sets ----------------------------------------------------------------------------------

namespace {

// count vectors uniform in the cap of angular radius r (radians) around a random direction.
std::vector<float> cap_set(uint64_t seed, uint64_t count, double r) {
  datagen::Rng rng(seed);
  const double cz = 2 * rng.uniform() - 1;
  double s, c;
  datagen::sincos_turns(rng.uniform(), s, c);
  const double sz = std::sqrt((1 - cz) * (1 + cz));
  const dvec3 v(sz * c, sz * s, cz);
  const dvec3 e1 = detail::any_orthogonal(v), e2 = glm::cross(v, e1);
  double sr, cr;
  datagen::sincos_rad(r, sr, cr);
  const double one_minus_cos_r = 2 * sr * sr / (1 + cr);  // 1 - cos r without cancellation
  std::vector<float> out(3 * count);
  for (uint64_t i = 0; i < count; ++i) {
    const double omc = rng.uniform() * one_minus_cos_r;  // 1 - cos(theta), uniform over the cap's area
    const double st = std::sqrt(omc * (2 - omc));
    double sp, cp;
    datagen::sincos_turns(rng.uniform(), sp, cp);
    const dvec3 x = (1 - omc) * v + st * cp * e1 + st * sp * e2;
    for (int k = 0; k < 3; ++k) out[3 * i + uint64_t(k)] = float(x[k]);
  }
  return out;
}

}  // namespace

std::vector<StabilitySet> stability_sets(uint64_t seed, uint64_t count) {
  using datagen::Adversarial;
  std::vector<StabilitySet> s;
  auto one = [&](const std::string& name, const std::string& what, std::vector<float> v) {
    StabilitySet t;
    t.name = name;
    t.description = what;
    t.parts.push_back(std::move(v));
    s.push_back(std::move(t));
  };
  const double deg = detail::kPi / 180;
  one("uniform", "uniform random unit vectors (the reference)", datagen::uniform(seed, count));
  one("poles", "the six signed zeros at both poles, then vectors within 1e-7 rad of a pole, down to 1e-37 (data-gen poles)",
      datagen::adversarial(Adversarial::poles, seed, count));
  one("seams", "the octahedral folds x, y or z = +-0, subnormal, FLT_MIN, 2^-24 (data-gen seams)", datagen::adversarial(Adversarial::seams, seed, count));
  one("window-borders", "1 ulp below, on and above every 13-bit window boundary (data-gen window-borders)",
      datagen::adversarial(Adversarial::window_borders, seed, count));
  one("cap-1deg", "uniform in a cap of radius 1 degree", cap_set(seed, count, 1 * deg));
  one("tiny-cap", "packed within 0.001 degrees of one direction (data-gen tiny-cap)", datagen::adversarial(Adversarial::tiny_cap, seed, count));
  one("cap-1e-6deg", "uniform in a cap of radius 1e-6 degrees (below float resolution: a few distinct floats)", cap_set(seed + 1, count, 1e-6 * deg));
  one("identical", "one vector, repeated (a cap of radius 0)", datagen::adversarial(Adversarial::identical, seed, count));
  one("antipodal", "two clusters of radius 0.01 degrees at opposite directions (data-gen antipodal)",
      datagen::adversarial(Adversarial::antipodal, seed, count));
  one("great-circle", "one great circle, exactly one-dimensional (data-gen great-circle)", datagen::adversarial(Adversarial::great_circle, seed, count));
  one("near-unit", "one ulp off unit length either way, and scaled by 1e-30, 1e30, 1e-40 (subnormal), 3e38 (data-gen near-unit)",
      datagen::adversarial(Adversarial::near_unit, seed, count));
  s.back().class_names = {"unit", "1 ulp longer", "1 ulp shorter", "x1e-30", "x1e30", "x1e-40", "x3e38"};
  for (uint64_t i = 0; i < s.back().parts[0].size() / 3; ++i) s.back().class_of.push_back(uint8_t(i % 7));  // groups of 7 (data-gen README)
  // sets of 1, 2 and 3 vectors: random ones, and the first vectors of each adversarial kind
  for (int n = 1; n <= 3; ++n) {
    StabilitySet t;
    t.name = "sets-of-" + std::to_string(n);
    t.description = std::to_string(n) + "-vector sets, each encoded alone: 32 uniform random ones, and slices of the poles, seams, antipodal and identical kinds";
    for (uint64_t k = 0; k < 32; ++k) t.parts.push_back(datagen::uniform(seed * 1000 + k, uint64_t(n)));
    for (Adversarial kind : {Adversarial::poles, Adversarial::seams, Adversarial::antipodal, Adversarial::identical})
      for (uint64_t k = 0; k < 4; ++k) {
        std::vector<float> v = datagen::adversarial(kind, seed + k, uint64_t(4 * n + 8));
        // different slices of the kind's groups: its first vectors, and later ones
        const size_t from = size_t(k) * size_t(n);
        t.parts.push_back(std::vector<float>(v.begin() + long(3 * from), v.begin() + long(3 * (from + size_t(n)))));
      }
    s.push_back(std::move(t));
  }
  return s;
}

BoundCheck check_uvc(const StabilitySet& set, const uvc_encode_params& p) {
  BoundCheck b;
  // Small parts on one thread (encoder, decoder and error pass alike: the output does not depend
  // on it): on a busy machine each parallel region can cost a scheduler slice.
  struct OneThread {
    int saved = omp_get_max_threads();
    bool on = false;
    void set(bool one) {
      if (one != on) omp_set_num_threads(one ? 1 : saved);
      on = one;
    }
    ~OneThread() { set(false); }
  } one_thread;
  uint64_t n_all = 0, bytes = 0;
  double sum = 0;
  for (const std::vector<float>& part : set.parts) {
    const size_t n = part.size() / 3;
    if (n == 0) continue;
    one_thread.set(n < 16384);
    BenchOptions o;
    o.timing = false;
    o.threads = n < 16384 ? 1 : 0;
    Measurement m;
    try {
      m = measure_uvc(part, p, o, set.name);
    } catch (const std::exception& e) {
      b.error = e.what();
      b.within_bound = false;
      return b;
    }
    b.max_deg = std::max(b.max_deg, m.max_deg);
    b.declared_max_deg = std::max(b.declared_max_deg, m.declared_max_deg);
    const double excess = m.max_deg - m.declared_max_deg;
    if (n_all == 0 || excess > b.worst_excess_deg) b.worst_excess_deg = excess;
    if (m.max_deg > m.declared_max_deg) b.within_bound = false;
    b.bad_outputs += m.bad_outputs;
    sum += m.mean_deg * double(n);
    n_all += n;
    bytes += uint64_t(std::llround(m.bits_per_vector * double(n) / 8));
  }
  b.mean_deg = n_all ? sum / double(n_all) : 0;
  b.bits_per_vector = n_all ? double(bytes) * 8 / double(n_all) : 0;
  return b;
}

// ---- the float mapping (for this benchmark only) -------------------------------------------------

namespace {

// uvc's cancellation-free form of Eq. 19 (libuvc/src/internal/mapping.hpp), with every operation in
// T: the same steps, so T = double reproduces the library and T = float shows what float costs.
template <class T>
void stretch_t(const T x[3], const T c[3], const T o[3], T scale, T r[3]) {
  T e[3], f[3];
  for (int i = 0; i < 3; ++i) {
    e[i] = x[i] - c[i];
    f[i] = x[i] + c[i];
  }
  const T omd = T(0.5) * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);  // 1 - <x,c>
  const T opd = T(0.5) * (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);  // 1 + <x,c>
  const bool near = omd <= T(1);
  T t[3];
  for (int i = 0; i < 3; ++i) t[i] = near ? e[i] + omd * c[i] : f[i] - opd * c[i];
  const T tl2 = t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
  const T q = omd * scale;
  const T two_minus_q = near ? T(2) - q : T(2) * (T(1) - scale) + scale * opd;
  const T s2 = std::max(q * two_minus_q, T(0));
  const T fs = tl2 > T(0) ? std::sqrt(s2 / tl2) : T(0);
  const T g = tl2 > T(0) ? T(0) : std::sqrt(s2);
  const bool beyond = !(two_minus_q > T(0));
  for (int i = 0; i < 3; ++i) r[i] = beyond ? -c[i] : (T(1) - q) * c[i] + fs * t[i] + g * o[i];
}

// Eq. 19 as the paper's Listing 1 writes it (c = 1 - (1 - <x,p0>) / k, p1 = normalize(x - <x,p0> p0)),
// in T. The one guard added: p1 is any orthogonal direction when x - <x,p0> p0 is 0 (Listing 1
// divides 0 by 0 there), so that only precision is measured.
template <class T>
void eq19_t(const T x[3], const T p0[3], const T o[3], T k, T r[3]) {
  const T d = x[0] * p0[0] + x[1] * p0[1] + x[2] * p0[2];
  T p1[3];
  for (int i = 0; i < 3; ++i) p1[i] = x[i] - d * p0[i];
  const T l = std::sqrt(p1[0] * p1[0] + p1[1] * p1[1] + p1[2] * p1[2]);
  for (int i = 0; i < 3; ++i) p1[i] = l > T(0) ? p1[i] / l : o[i];
  T c = T(1) - (T(1) - d) / k;
  c = std::min(T(1), std::max(T(-1), c));
  const T s = std::sqrt(T(1) - c * c);
  for (int i = 0; i < 3; ++i) r[i] = p1[i] * s + c * p0[i];
}

enum class MapVariant { uvc_double, uvc_float, eq19_double, eq19_float };
const char* variant_name(MapVariant v) {
  switch (v) {
    case MapVariant::uvc_double: return "double (uvc's form)";
    case MapVariant::uvc_float: return "float (uvc's form)";
    case MapVariant::eq19_double: return "double (Eq. 19 as written)";
    case MapVariant::eq19_float: return "float (Eq. 19 as written)";
  }
  return "?";
}

struct WindowMap {
  double c[3], o[3], k, inv_k;
  bool stretch;
};

WindowMap window_map(uint32_t key, int window_bits, double margin) {
  WindowMap m{{0, 0, 1}, {1, 0, 0}, 1, 1, false};
  if (window_bits == 0) return m;
  const detail::WindowCap cap = detail::window_cap(detail::window_rect(key, window_bits));
  const dvec3 o = detail::any_orthogonal(cap.centre);
  for (int i = 0; i < 3; ++i) {
    m.c[i] = cap.centre[i];
    m.o[i] = o[i];
  }
  m.k = detail::window_ratio(cap.k_geom, margin);
  m.inv_k = 1 / m.k;
  m.stretch = m.k < 1;
  return m;
}

template <class Q>
void quant_round_trip(const Q& q, const double in[3], double out[3]) {
  const uint32_t code = q.encode(dvec3(in[0], in[1], in[2]));
  const dvec3 d = q.decode(code);
  for (int i = 0; i < 3; ++i) out[i] = d[i];
}

// The codec's steps (windows by key, mapping, quantizer, inverse mapping) with the mapping computed
// in one of the variants; the quantizer is uvc's, in double, in every variant.
template <class Q>
std::vector<float> emulate(const Q& q, int window_bits, double margin, const std::vector<float>& xyz, MapVariant v) {
  const size_t n = xyz.size() / 3;
  const detail::WindowKeyer keyer(window_bits);
  std::unordered_map<uint32_t, WindowMap> maps;
  std::vector<uint32_t> keys(n);
  for (size_t i = 0; i < n; ++i) {
    keys[i] = keyer(dvec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]));
    if (!maps.count(keys[i])) maps.emplace(keys[i], window_map(keys[i], window_bits, margin));
  }
  std::vector<float> out(3 * n);
#pragma omp parallel for schedule(static) if (n >= 16384)
  for (int64_t i = 0; i < int64_t(n); ++i) {
    const float* f = &xyz[3 * size_t(i)];
    const double l = std::sqrt(double(f[0]) * f[0] + double(f[1]) * f[1] + double(f[2]) * f[2]);
    const double x[3] = {f[0] / l, f[1] / l, f[2] / l};  // normalized in double in every variant
    const WindowMap& m = maps.at(keys[size_t(i)]);
    double y[3];
    if (!m.stretch) {
      quant_round_trip(q, x, y);
    } else if (v == MapVariant::uvc_double || v == MapVariant::eq19_double) {
      double a[3], b[3];
      if (v == MapVariant::uvc_double) stretch_t<double>(x, m.c, m.o, m.inv_k, a);
      else eq19_t<double>(x, m.c, m.o, m.k, a);
      quant_round_trip(q, a, b);
      if (v == MapVariant::uvc_double) stretch_t<double>(b, m.c, m.o, m.k, y);
      else eq19_t<double>(b, m.c, m.o, m.inv_k, y);
    } else {
      const float xf[3] = {float(x[0]), float(x[1]), float(x[2])};
      const float cf[3] = {float(m.c[0]), float(m.c[1]), float(m.c[2])}, of[3] = {float(m.o[0]), float(m.o[1]), float(m.o[2])};
      float a[3], bf[3], yf[3];
      if (v == MapVariant::uvc_float) stretch_t<float>(xf, cf, of, float(m.inv_k), a);
      else eq19_t<float>(xf, cf, of, float(m.k), a);
      const double ad[3] = {a[0], a[1], a[2]};
      double b[3];
      quant_round_trip(q, ad, b);
      for (int k = 0; k < 3; ++k) bf[k] = float(b[k]);
      if (v == MapVariant::uvc_float) stretch_t<float>(bf, cf, of, float(m.k), yf);
      else eq19_t<float>(bf, cf, of, float(m.inv_k), yf);
      for (int k = 0; k < 3; ++k) y[k] = yf[k];
    }
    for (int k = 0; k < 3; ++k) out[3 * size_t(i) + size_t(k)] = float(y[k]);
  }
  return out;
}

// ---- spherical Fibonacci: the closed form against the exact nearest point ------------------------

// The nearest point by exhaustion over a latitude band: |z_i - v.z| <= |p_i - v| and z_i falls with
// i, so from v's latitude outwards each direction stops at the first point whose z alone is farther
// than the best so far. The lower index wins a tie. Depends on decode() only.
uint32_t sf_nearest_brute(const detail::SfQuantizer& q, const dvec3& v) {
  const uint64_t n = q.size();
  const double g = (1 - v.z) * 0.5 * double(n);
  const uint64_t i0 = g <= 0 ? 0 : g >= double(n - 1) ? n - 1 : uint64_t(g);
  uint64_t best = i0;
  double bd = detail::squared_length(q.decode(uint32_t(i0)) - v);
  auto visit = [&](uint64_t i) {
    const dvec3 p = q.decode(uint32_t(i));
    const double dz = p.z - v.z;
    if (dz * dz > bd) return false;
    const double d = detail::squared_length(p - v);
    if (d < bd || (d == bd && i < best)) {
      bd = d;
      best = i;
    }
    return true;
  };
  for (uint64_t i = i0 + 1; i < n && visit(i); ++i) {
  }
  for (uint64_t i = i0; i-- > 0 && visit(i);) {
  }
  return uint32_t(best);
}

// Keinert et al.'s Listing 1 at the precision of the published implementations (a shader, and the
// C++ port the paper measured: "limited to about 8 millions of points"): the lattice basis, its
// inverse and the right-hand side (phi, cos(theta) - (1 - 1/N)) in float; the corners' indices
// (from the lattice coordinates) and distances in double. A corner outside [0, N) is skipped (the
// listing's NaN), so when all four are outside the answer stays index 0, the far end of the spiral.
uint32_t sf_closed_form_float(const detail::SfQuantizer& q, const dvec3& p) {
  constexpr double kPhi = 1.61803398874989484820458683436563811772;
  const double n = double(q.size());
  const double phi = std::min(std::atan2(p.y, p.x), detail::kPi);
  const double z = p.z;
  const double k = std::max(2.0, std::floor(std::log(n * detail::kPi * std::sqrt(5.0) * (1.0 - z * z)) / std::log(kPhi * kPhi)));
  const double fk = std::pow(kPhi, k) / std::sqrt(5.0);
  const double f0 = std::round(fk), f1 = std::round(fk * kPhi);
  auto frac = [](double x) { return x - std::floor(x); };
  const float b00 = float(detail::kTwoPi * (frac((f0 + 1.0) * (kPhi - 1.0)) - (kPhi - 1.0)));
  const float b01 = float(detail::kTwoPi * (frac((f1 + 1.0) * (kPhi - 1.0)) - (kPhi - 1.0)));
  const float b10 = float(-2.0 * f0 / n), b11 = float(-2.0 * f1 / n);
  const float det = b00 * b11 - b01 * b10;
  const float y0 = float(phi), y1 = float(z - (1.0 - 1.0 / n));
  const double c0 = std::floor(double((b11 / det) * y0 - (b01 / det) * y1));
  const double c1 = std::floor(double((b00 / det) * y1 - (b10 / det) * y0));
  double best = std::numeric_limits<double>::infinity();
  uint32_t j = 0;
  for (int s = 0; s < 4; ++s) {
    const double i = f0 * (c0 + double(s & 1)) + f1 * (c1 + double(s >> 1));
    if (!(i >= 0.0 && i <= n - 1.0)) continue;
    const double d = detail::squared_length(q.decode(uint32_t(i)) - p);
    if (d < best) {
      best = d;
      j = uint32_t(i);
    }
  }
  return j;
}

struct SfVariantStats {
  uint64_t misses = 0;       // strictly farther than the nearest point (ties are not misses)
  uint64_t beyond = 0;       // farther than the exact quantizer's largest error on the samples
  uint64_t far = 0;          // more than 90 degrees off
  double max_deg = 0, worst_excess_deg = 0;
};

struct SfRow {
  int bits;
  uint64_t samples = 0;
  double max_exact_deg = 0;
  SfVariantStats closed_double, closed_float;
  uint64_t brute_checked = 0, brute_agree = 0;
};

// Samples for depth `bits`: the common ones, and vectors within 1 and 10 cells of either pole,
// where the closed form is weakest (a cell: the points' spacing, ~sqrt(4 pi / N) rad).
std::vector<dvec3> sf_samples(int bits, const std::vector<dvec3>& common, uint64_t seed, size_t near_pole) {
  std::vector<dvec3> v = common;
  v.push_back(dvec3(0, 0, 1));
  v.push_back(dvec3(0, 0, -1));
  datagen::Rng rng(seed * 131 + uint64_t(bits));
  const double cell = std::sqrt(4 * detail::kPi / std::ldexp(1.0, bits));
  for (size_t k = 0; k < near_pole; ++k) {
    const double reach = (k % 3 == 0 ? 1.0 : 10.0) * cell;
    const bool south = k % 4 != 3;
    double st, ct, sp, cp;
    datagen::sincos_rad(std::min(rng.uniform() * reach, 0.78), st, ct);
    datagen::sincos_turns(rng.uniform(), sp, cp);
    v.push_back(dvec3(st * cp, st * sp, south ? -ct : ct));
  }
  return v;
}

SfRow sf_closed_form_row(int bits, const std::vector<dvec3>& samples, size_t brute) {
  const detail::SfQuantizer q(bits);
  SfRow r;
  r.bits = bits;
  r.samples = samples.size();
  const size_t n = samples.size();
  std::vector<double> ee(n), ed(n), ef(n);
  std::vector<uint8_t> md(n), mf(n);
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < int64_t(n); ++i) {
    const dvec3& v = samples[size_t(i)];
    const uint32_t e = q.encode(v), cd = q.encode_closed_form(v), cf = sf_closed_form_float(q, v);
    const double de = detail::squared_length(q.decode(e) - v);
    ee[size_t(i)] = detail::angle_between(v, q.decode(e)) * detail::kDegPerRad;
    ed[size_t(i)] = detail::angle_between(v, q.decode(cd)) * detail::kDegPerRad;
    ef[size_t(i)] = detail::angle_between(v, q.decode(cf)) * detail::kDegPerRad;
    md[size_t(i)] = detail::squared_length(q.decode(cd) - v) > de;
    mf[size_t(i)] = detail::squared_length(q.decode(cf) - v) > de;
  }
  for (size_t i = 0; i < n; ++i) r.max_exact_deg = std::max(r.max_exact_deg, ee[i]);
  auto fill = [&](const std::vector<double>& err, const std::vector<uint8_t>& miss, SfVariantStats& st) {
    for (size_t i = 0; i < n; ++i) {
      st.misses += miss[i];
      st.max_deg = std::max(st.max_deg, err[i]);
      st.worst_excess_deg = std::max(st.worst_excess_deg, err[i] - ee[i]);
      if (err[i] > r.max_exact_deg) ++st.beyond;
      if (err[i] > 90) ++st.far;
    }
  };
  fill(ed, md, r.closed_double);
  fill(ef, mf, r.closed_float);
  // the exact encoder against exhaustion on a few samples (spread over the set, poles included)
  const size_t step = std::max<size_t>(1, n / std::max<size_t>(1, brute));
  std::vector<size_t> idx;
  for (size_t i = 0; i < n && idx.size() < brute; i += step) idx.push_back(i);
  uint64_t agree = 0;
#pragma omp parallel for reduction(+ : agree) schedule(dynamic, 1)
  for (int64_t k = 0; k < int64_t(idx.size()); ++k) {
    const dvec3& v = samples[idx[size_t(k)]];
    if (sf_nearest_brute(q, v) == q.encode(v)) ++agree;
  }
  r.brute_checked = idx.size();
  r.brute_agree = agree;
  return r;
}

// Every vector through a spherical Fibonacci encoder and the exact decoder.
template <class Encode>
std::vector<float> sf_trip(int bits, const std::vector<float>& xyz, Encode&& encode) {
  const detail::SfQuantizer q(bits);
  std::vector<float> out(xyz.size());
#pragma omp parallel for schedule(static) if (xyz.size() >= 3 * 16384)
  for (int64_t i = 0; i < int64_t(xyz.size() / 3); ++i) {
    const float* f = &xyz[3 * size_t(i)];
    const double l = std::sqrt(double(f[0]) * f[0] + double(f[1]) * f[1] + double(f[2]) * f[2]);
    const dvec3 d = q.decode(encode(q, dvec3(f[0] / l, f[1] / l, f[2] / l)));
    for (int k = 0; k < 3; ++k) out[3 * size_t(i) + size_t(k)] = float(d[k]);
  }
  return out;
}

std::vector<float> sf_closed_form_float_trip(int bits, const std::vector<float>& xyz) {
  return sf_trip(bits, xyz, [](const detail::SfQuantizer& q, const dvec3& v) { return sf_closed_form_float(q, v); });
}

// ---- the per-method sweep ----------------------------------------------------------------------------

struct MethodRow {
  std::string method, family;
  int bits;
  std::string set;
  uint64_t count;
  double bits_per_vector = 0, mean_deg = 0, max_deg = 0, declared_max_deg = -1;
  uint64_t bad_outputs = 0;
  bool within_bound = true;
  std::string error;
  double uniform_max_deg = 0;  // the same method and depth on uniform vectors
  std::string status;          // "ok", "worse", "bad-output", "bound-violated", "failed"
  std::vector<double> class_max_deg;  // per class of the set's vectors (when it has classes)
};

// The max error per class of the set's first part (decoded in input order).
std::vector<double> class_max(const StabilitySet& s, const std::vector<float>& decoded) {
  std::vector<double> out;
  if (s.class_names.empty()) return out;
  const std::vector<float>& src = s.parts[0];
  for (size_t c = 0; c < s.class_names.size(); ++c) {
    std::vector<float> a, b;
    for (size_t i = 0; i < s.class_of.size(); ++i)
      if (s.class_of[i] == c) {
        a.insert(a.end(), src.begin() + long(3 * i), src.begin() + long(3 * i + 3));
        b.insert(b.end(), decoded.begin() + long(3 * i), decoded.begin() + long(3 * i + 3));
      }
    Measurement m;
    if (!a.empty()) measure_errors(b.data(), a.data(), a.size() / 3, nullptr, m);
    out.push_back(m.max_deg);
  }
  return out;
}

// A set through a lossy peer, part by part.
MethodRow peer_on_set(const PeerConfig& c, const StabilitySet& s) {
  MethodRow r;
  r.method = c.method;
  r.family = c.family;
  r.bits = int(c.bits);
  r.set = s.name;
  r.count = s.count();
  double sum = 0, bytes = 0;
  uint64_t n_all = 0;
  for (const std::vector<float>& part : s.parts) {
    const size_t n = part.size() / 3;
    try {
      const PeerRoundTrip rt = peer_round_trip(c, part.data(), n);
      if (&part == &s.parts[0] && rt.perm.empty()) r.class_max_deg = class_max(s, rt.decoded);
      Measurement m;
      measure_errors(rt.decoded.data(), part.data(), n, rt.perm.empty() ? nullptr : rt.perm.data(), m);
      r.max_deg = std::max(r.max_deg, m.max_deg);
      r.bad_outputs += m.bad_outputs;
      sum += m.mean_deg * double(n);
      bytes += double(rt.bytes);
      n_all += n;
    } catch (const std::exception& e) {
      r.error = e.what();
      break;
    }
  }
  r.mean_deg = n_all ? sum / double(n_all) : 0;
  r.bits_per_vector = n_all ? bytes * 8 / double(n_all) : 0;
  return r;
}

// A set through uvc's steps with the mapping in one variant (or the closed-form SF inverse).
template <class F>
MethodRow emulated_on_set(const std::string& method, const std::string& family, int bits, const StabilitySet& s, F&& round_trip) {
  MethodRow r;
  r.method = method;
  r.family = family;
  r.bits = bits;
  r.set = s.name;
  r.count = s.count();
  double sum = 0;
  uint64_t n_all = 0;
  for (const std::vector<float>& part : s.parts) {
    const size_t n = part.size() / 3;
    const std::vector<float> dec = round_trip(part);
    if (&part == &s.parts[0]) r.class_max_deg = class_max(s, dec);
    Measurement m;
    measure_errors(dec.data(), part.data(), n, nullptr, m);
    r.max_deg = std::max(r.max_deg, m.max_deg);
    r.bad_outputs += m.bad_outputs;
    sum += m.mean_deg * double(n);
    n_all += n;
  }
  r.mean_deg = n_all ? sum / double(n_all) : 0;
  r.bits_per_vector = bits;
  return r;
}

std::vector<float> sf_closed_form_trip(int bits, const std::vector<float>& xyz) {
  return sf_trip(bits, xyz, [](const detail::SfQuantizer& q, const dvec3& v) { return q.encode_closed_form(v); });
}

nlohmann::ordered_json row_json(const MethodRow& r) {
  nlohmann::ordered_json j = {{"method", r.method}, {"family", r.family}, {"bits", r.bits}, {"set", r.set}, {"count", r.count},
                              {"bits_per_vector", r.bits_per_vector}, {"mean_error_deg", r.mean_deg}, {"max_error_deg", r.max_deg}};
  if (r.declared_max_deg >= 0) {
    j["declared_max_error_deg"] = r.declared_max_deg;
    j["within_bound"] = r.within_bound;
  }
  j["bad_outputs"] = r.bad_outputs;
  j["uniform_max_error_deg"] = r.uniform_max_deg;
  j["status"] = r.status;
  if (!r.error.empty()) j["error"] = r.error;
  if (!r.class_max_deg.empty()) j["max_error_deg_by_class"] = r.class_max_deg;
  return j;
}

}  // namespace

// ---- the command -----------------------------------------------------------------------------

int run_bench_stability(const BenchArgs& a) {
  try {
    const uint64_t count = a.stability_count ? a.stability_count : a.quick ? 10000 : 100000;
    const std::vector<int> all_depths = a.depths.empty() ? parse_int_list("8-32", 8, 32, "--depths") : parse_int_list(a.depths, 8, 32, "--depths");
    std::vector<int> even;  // the peers' and emulations' depths
    for (int d : all_depths)
      if (d % 2 == 0 && (!a.quick || d % 4 == 0)) even.push_back(d);
    std::vector<StabilitySet> sets = stability_sets(a.seed, count);
    if (!a.input.empty()) {  // the user's vectors as one more set (the first `count` valid ones)
      uint64_t dropped = 0;
      std::vector<float> v = drop_invalid_vectors(io::read_vectors(a.input).xyz, dropped);
      if (v.empty()) throw io::Error(a.input + ": no valid vectors");
      v.resize(std::min<size_t>(v.size(), 3 * size_t(count)));
      StabilitySet t;
      t.name = "input";
      t.description = "the first " + std::to_string(v.size() / 3) + " valid vectors of " + a.input;
      t.parts.push_back(std::move(v));
      sets.insert(sets.begin() + 1, std::move(t));  // uniform stays first: the reference
    }
    const std::vector<PeerConfig> peers = a.no_peers ? std::vector<PeerConfig>{} : peer_configs_by_depth(even);
    std::filesystem::create_directories(a.out);

    // the work, with rough costs for the progress bar
    std::vector<int> sf_depths;
    for (int d = 16; d <= 32; ++d)
      if (!a.quick || d % 2 == 0) sf_depths.push_back(d);
    const std::vector<int> window_depths = {16, 24, 32};
    const int max_window_bits = 20;
    double total = 0;
    total += double(all_depths.size()) * 2 * (1 + 4) * 2;  // uvc oct/sf, mapping on/off (sf costs 4)
    total += double(even.size()) * 2 * 4;                   // float mapping emulations
    total += double(even.size());                           // sf closed form on the sets
    total += double(peers.size()) * 2;
    total += double(sf_depths.size()) * 2;
    total += double(window_depths.size()) * (max_window_bits + 1) * 2;
    Progress progress(total, !a.no_progress);

    std::vector<MethodRow> rows;
    // 1. uvc, every shipped configuration (mapping on, default window bits) and without windows
    for (uint32_t q : {uint32_t(UVC_QUANTIZER_OCT), uint32_t(UVC_QUANTIZER_SF)})
      for (bool mapping : {true, false})
        for (int d : all_depths) {
          const std::string qn = q == UVC_QUANTIZER_OCT ? "oct" : "sf";
          const std::string family = "uvc-" + qn + (mapping ? "" : "-nomap");
          progress.step(family + " " + std::to_string(d) + " bits", (q == UVC_QUANTIZER_SF ? 4 : 1) * 2.0);
          uvc_encode_params p;
          uvc_encode_params_init(&p);
          p.quantizer = q;
          p.bits = uint32_t(d);
          p.window_bits = mapping ? -1 : 0;
          p.mapping = mapping;
          for (const StabilitySet& s : sets) {
            const BoundCheck b = check_uvc(s, p);
            MethodRow r;
            r.method = qn + std::to_string(d) + (mapping ? "" : "-nomap");
            r.family = family;
            r.bits = d;
            r.set = s.name;
            r.count = s.count();
            r.bits_per_vector = b.bits_per_vector;
            r.mean_deg = b.mean_deg;
            r.max_deg = b.max_deg;
            r.declared_max_deg = b.declared_max_deg;
            r.bad_outputs = b.bad_outputs;
            r.within_bound = b.within_bound;
            r.error = b.error;
            rows.push_back(r);
          }
        }
    // the mapping in float and in Eq. 19's form, on every set (window bits 13, as the paper)
    for (uint32_t q : {uint32_t(UVC_QUANTIZER_OCT), uint32_t(UVC_QUANTIZER_SF)})
      for (MapVariant v : {MapVariant::uvc_double, MapVariant::uvc_float, MapVariant::eq19_double, MapVariant::eq19_float})
        for (int d : even) {
          const std::string qn = q == UVC_QUANTIZER_OCT ? "oct" : "sf";
          const std::string vn = v == MapVariant::uvc_double ? "double" : v == MapVariant::uvc_float ? "float" : v == MapVariant::eq19_double ? "eq19-double" : "eq19-float";
          progress.step("uvc-" + qn + " mapping " + vn + " " + std::to_string(d) + " bits", q == UVC_QUANTIZER_SF ? 1.5 : 0.5);
          const double margin = detail::default_margin(int(q), d);
          for (const StabilitySet& s : sets)
            rows.push_back(emulated_on_set(qn + std::to_string(d) + "-map-" + vn, "uvc-" + qn + "-map-" + vn, d, s, [&](const std::vector<float>& part) {
              if (q == UVC_QUANTIZER_OCT) return emulate(detail::OctQuantizer(d), 13, margin, part, v);
              return emulate(detail::SfQuantizer(d), 13, margin, part, v);
            }));
        }
    for (int d : even) {
      progress.step("sf closed form " + std::to_string(d) + " bits", 1);
      for (const StabilitySet& s : sets) {
        rows.push_back(emulated_on_set("sf" + std::to_string(d) + "-closed-form", "sf-closed-form", d, s,
                                       [&](const std::vector<float>& part) { return sf_closed_form_trip(d, part); }));
        rows.push_back(emulated_on_set("sf" + std::to_string(d) + "-closed-form-float", "sf-closed-form-float", d, s,
                                       [&](const std::vector<float>& part) { return sf_closed_form_float_trip(d, part); }));
      }
    }
    for (const PeerConfig& c : peers) {
      progress.step(c.method, 2);
      for (const StabilitySet& s : sets) rows.push_back(peer_on_set(c, s));
    }
    // status: against the same method and depth on uniform vectors
    std::map<std::pair<std::string, int>, double> uniform_max;
    for (const MethodRow& r : rows)
      if (r.set == "uniform") uniform_max[{r.family, r.bits}] = r.max_deg;
    for (MethodRow& r : rows) {
      // uvc picks no windows for sets this small (default window bits: ~64 vectors a window), so
      // its reference there is the same quantizer without windows
      const bool tiny = r.set.rfind("sets-of-", 0) == 0 && (r.family == "uvc-oct" || r.family == "uvc-sf");
      r.uniform_max_deg = uniform_max[{tiny ? r.family + "-nomap" : r.family, r.bits}];
      if (!r.error.empty()) r.status = "failed";
      else if (r.declared_max_deg >= 0 && !r.within_bound) r.status = "bound-violated";
      else if (r.bad_outputs > 0) r.status = "bad-output";
      else if (r.max_deg > 1.5 * r.uniform_max_deg + 1e-12) r.status = "worse";
      else r.status = "ok";
    }

    // 2. spherical Fibonacci: closed form against exact, 2^16..2^32 points
    std::vector<dvec3> samples;
    {
      const std::vector<float> u = datagen::uniform(a.seed + 7, std::min<uint64_t>(count, 100000));
      const std::vector<float> p = datagen::adversarial(datagen::Adversarial::poles, a.seed + 7, std::min<uint64_t>(count / 10 + 8, 10000));
      for (const std::vector<float>* v : {&u, &p})
        for (size_t i = 0; i < v->size() / 3; ++i) {
          const dvec3 x((*v)[3 * i], (*v)[3 * i + 1], (*v)[3 * i + 2]);
          samples.push_back(x / glm::length(x));
        }
    }
    std::vector<SfRow> sf_rows;
    for (int d : sf_depths) {
      progress.step("sf closed form vs exact, 2^" + std::to_string(d), 2);
      sf_rows.push_back(sf_closed_form_row(d, sf_samples(d, samples, a.seed, a.quick ? 1000 : 3000), a.quick ? 8 : 32));
    }

    // 3/4. caps shrinking to zero: window bits 0..20 (public API), and the float mapping there
    struct WindowRow {
      std::string quantizer, variant;
      int bits, window_bits;
      double max_deg, mean_deg, declared_max_deg;
    };
    std::vector<WindowRow> window_rows;
    const std::vector<float>& uni = sets[0].parts[0];
    for (uint32_t q : {uint32_t(UVC_QUANTIZER_OCT), uint32_t(UVC_QUANTIZER_SF)})
      for (int d : window_depths)
        for (int w = 0; w <= max_window_bits; ++w) {
          const std::string qn = q == UVC_QUANTIZER_OCT ? "oct" : "sf";
          progress.step("windows: " + qn + std::to_string(d) + " w" + std::to_string(w), 1);
          uvc_encode_params p;
          uvc_encode_params_init(&p);
          p.quantizer = q;
          p.bits = uint32_t(d);
          p.window_bits = w;
          BenchOptions o;
          o.timing = false;
          const Measurement m = measure_uvc(uni, p, o, "windows");
          window_rows.push_back({qn, "library (double)", d, w, m.max_deg, m.mean_deg, m.declared_max_deg});
          for (MapVariant v : {MapVariant::uvc_double, MapVariant::uvc_float, MapVariant::eq19_double, MapVariant::eq19_float}) {
            const double margin = detail::default_margin(int(q), d);
            const std::vector<float> dec =
                q == UVC_QUANTIZER_OCT ? emulate(detail::OctQuantizer(d), w, margin, uni, v) : emulate(detail::SfQuantizer(d), w, margin, uni, v);
            Measurement e;
            measure_errors(dec.data(), uni.data(), uni.size() / 3, nullptr, e);
            window_rows.push_back({qn, variant_name(v), d, w, e.max_deg, e.mean_deg, -1});
          }
        }
    progress.done();

    // ---- findings --------------------------------------------------------------------------
    std::vector<std::string> findings;
    std::vector<std::string> families;
    for (const MethodRow& r : rows)
      if (std::find(families.begin(), families.end(), r.family) == families.end()) families.push_back(r.family);
    char buf[512];
    for (const std::string& f : families) {
      // where the uniform error stops falling: less than half the improvement per bit it should have
      std::vector<std::pair<int, double>> u;
      for (const MethodRow& r : rows)
        if (r.family == f && r.set == "uniform") u.push_back({r.bits, r.max_deg});
      std::sort(u.begin(), u.end());
      int floor_at = -1;
      for (size_t i = 0; i < u.size() && floor_at < 0; ++i)
        for (size_t k = i + 1; k < u.size(); ++k) {
          const int step = u[k].first - u[i].first;
          if (step < 2 || step % 2) continue;  // same parity: odd octahedral depths have cells twice as long as wide
          const double expected = std::pow(2.0, -step / 2.0);  // error ~ 2^(-bits/2)
          // and it stays there: the deepest depth is not much better either (not just a noisy step)
          if (u[i].second > 0 && u[i].second < 90 && u[k].second / u[i].second > std::sqrt(expected) && u.back().second > 0.5 * u[i].second)
            floor_at = u[i].first;
          break;
        }
      std::string s = f + ": ";
      if (floor_at >= 0) {
        std::snprintf(buf, sizeof buf, "max error on uniform vectors stops falling beyond %d bits (%.3g deg there, %.3g deg at %d bits); ", floor_at,
                      u[size_t(std::find_if(u.begin(), u.end(), [&](auto& p) { return p.first == floor_at; }) - u.begin())].second, u.back().second,
                      u.back().first);
        s += buf;
      }
      // per set: the depths where it is worse than on uniform vectors, or wrong
      std::map<std::string, std::vector<const MethodRow*>> bad;
      for (const MethodRow& r : rows)
        if (r.family == f && r.status != "ok") bad[r.set].push_back(&r);
      if (bad.empty()) {
        s += "within 1.5x of its uniform-set max error on every set at every depth";
        if (f.rfind("uvc-", 0) == 0 && f.find("-map-") == std::string::npos) s += ", and within its declared bound everywhere";
      } else {
        bool first = true;
        for (const auto& [set, rs] : bad) {
          double worst = 0;
          const MethodRow* w = rs[0];
          for (const MethodRow* r : rs)
            if (r->max_deg / std::max(r->uniform_max_deg, 1e-300) > worst) {
              worst = r->max_deg / std::max(r->uniform_max_deg, 1e-300);
              w = r;
            }
          int lo = 99, hi = 0;
          for (const MethodRow* r : rs) {
            lo = std::min(lo, r->bits);
            hi = std::max(hi, r->bits);
          }
          std::snprintf(buf, sizeof buf, "%s%s %s at %d..%d bits (%zu depths; worst %s: %.3g deg, %.3gx uniform%s)", first ? "" : "; ", set.c_str(),
                        w->status.c_str(), lo, hi, rs.size(), w->method.c_str(), w->max_deg, worst,
                        w->bad_outputs ? (", " + std::to_string(w->bad_outputs) + " bad outputs").c_str() : "");
          s += buf;
          // which kinds of vector, where the set names them
          const StabilitySet* st = nullptr;
          for (const StabilitySet& x : sets)
            if (x.name == set) st = &x;
          if (st && !st->class_names.empty() && w->class_max_deg.size() == st->class_names.size()) {
            std::string which;
            for (size_t c = 0; c < st->class_names.size(); ++c)
              if (w->class_max_deg[c] > 1.5 * w->uniform_max_deg + 1e-12) which += (which.empty() ? "" : ", ") + st->class_names[c];
            if (!which.empty()) s += " [" + which + "]";
          }
          first = false;
        }
      }
      findings.push_back(s);
    }
    {
      auto first = [&](auto&& pred) {
        for (const SfRow& r : sf_rows)
          if (pred(r)) return r.bits;
        return -1;
      };
      auto at = [](int b) { return b < 0 ? std::string("no depth up to 2^32") : "2^" + std::to_string(b) + " points"; };
      uint64_t checked = 0, agree = 0;
      for (const SfRow& r : sf_rows) {
        checked += r.brute_checked;
        agree += r.brute_agree;
      }
      std::snprintf(buf, sizeof buf,
                    "sf closed form, double (SfQuantizer::encode_closed_form, index from the lattice coordinates): first misses the nearest point at "
                    "%s; first exceeds the exact quantizer's max error by 1%% at %s",
                    at(first([](const SfRow& r) { return r.closed_double.misses > 0; })).c_str(),
                    at(first([](const SfRow& r) { return r.closed_double.max_deg > 1.01 * r.max_exact_deg; })).c_str());
      findings.push_back(buf);
      std::snprintf(buf, sizeof buf,
                    "sf closed form, float basis (the published implementations' precision): first misses the nearest point at %s; first exceeds "
                    "the exact max error by 1%% at %s; first answer more than 90 degrees off at %s",
                    at(first([](const SfRow& r) { return r.closed_float.misses > 0; })).c_str(),
                    at(first([](const SfRow& r) { return r.closed_float.max_deg > 1.01 * r.max_exact_deg; })).c_str(),
                    at(first([](const SfRow& r) { return r.closed_float.far > 0; })).c_str());
      findings.push_back(buf);
      std::snprintf(buf, sizeof buf, "SfQuantizer::encode (exact) agreed with exhaustive search on %llu of %llu samples over 2^%d..2^%d points",
                    (unsigned long long)agree, (unsigned long long)checked, sf_rows.front().bits, sf_rows.back().bits);
      findings.push_back(buf);
    }

    // ---- the tables ------------------------------------------------------------------------
    nlohmann::ordered_json j;
    j["meta"] = {{"kind", "stability"}, {"seed", a.seed}, {"count_per_set", count}, {"machine", machine_description()}, {"window_bits_emulated", 13},
                 {"missing_peers", missing_peer_families()}};
    j["sets"] = nlohmann::ordered_json::array();
    for (const StabilitySet& s : sets) j["sets"].push_back({{"name", s.name}, {"description", s.description}, {"count", s.count()}, {"parts", s.parts.size()}});
    j["rows"] = nlohmann::ordered_json::array();
    for (const MethodRow& r : rows) j["rows"].push_back(row_json(r));
    j["sf_closed_form"] = nlohmann::ordered_json::array();
    auto variant_json = [](const SfVariantStats& v) {
      return nlohmann::ordered_json{{"misses", v.misses}, {"beyond_exact_max", v.beyond}, {"over_90_deg", v.far}, {"max_error_deg", v.max_deg},
                                    {"worst_excess_deg", v.worst_excess_deg}};
    };
    for (const SfRow& r : sf_rows)
      j["sf_closed_form"].push_back({{"bits", r.bits},
                                     {"points", double(uint64_t(1) << r.bits)},
                                     {"samples", r.samples},
                                     {"max_error_exact_deg", r.max_exact_deg},
                                     {"closed_form_double", variant_json(r.closed_double)},
                                     {"closed_form_float", variant_json(r.closed_float)},
                                     {"brute_force_checked", r.brute_checked},
                                     {"brute_force_agree", r.brute_agree}});
    j["window_bits"] = nlohmann::ordered_json::array();
    for (const WindowRow& r : window_rows) {
      nlohmann::ordered_json w = {{"quantizer", r.quantizer}, {"variant", r.variant},   {"bits", r.bits},
                                  {"window_bits", r.window_bits}, {"max_error_deg", r.max_deg}, {"mean_error_deg", r.mean_deg}};
      if (r.declared_max_deg >= 0) w["declared_max_error_deg"] = r.declared_max_deg;
      j["window_bits"].push_back(w);
    }
    j["findings"] = findings;
    write_text(a.out + "/stability.json", j.dump(1) + "\n");
    std::string csv = "method,family,bits,set,count,bits_per_vector,mean_error_deg,max_error_deg,declared_max_error_deg,within_bound,bad_outputs,uniform_max_error_deg,status\n";
    for (const MethodRow& r : rows) {
      std::snprintf(buf, sizeof buf, "%s,%s,%d,%s,%llu,%.4f,%.9g,%.9g,%.9g,%d,%llu,%.9g,%s\n", r.method.c_str(), r.family.c_str(), r.bits, r.set.c_str(),
                    (unsigned long long)r.count, r.bits_per_vector, r.mean_deg, r.max_deg, r.declared_max_deg, int(r.within_bound),
                    (unsigned long long)r.bad_outputs, r.uniform_max_deg, r.status.c_str());
      csv += buf;
    }
    write_text(a.out + "/stability.csv", csv);

    // ---- the summary -----------------------------------------------------------------------
    std::printf("uvc bench --stability: %zu sets of up to %llu vectors, depths %d..%d\n", sets.size(), (unsigned long long)count, all_depths.front(),
                all_depths.back());
    uint64_t violations = 0, uvc_checked = 0;
    for (const MethodRow& r : rows)
      if (r.declared_max_deg >= 0) {
        ++uvc_checked;
        if (!r.within_bound || !r.error.empty()) ++violations;
      }
    std::printf("uvc's declared bound (uvc_inspect max_error_deg) against the decoded vectors: %llu of %llu configuration x set checks hold\n\n",
                (unsigned long long)(uvc_checked - violations), (unsigned long long)uvc_checked);
    std::printf("spherical Fibonacci, closed-form inverse against the exact nearest point (uniform, poles and near-pole samples):\n");
    std::printf("  %6s %8s %13s | %-28s | %-36s | %s\n", "points", "samples", "exact max deg", "closed form, double: misses", "closed form, float basis: misses",
                "exhaustive");
    for (const SfRow& r : sf_rows)
      std::printf("  2^%-4d %8llu %13.4g | %6llu, max %-15.4g | %6llu (%5llu > 90 deg), max %-9.4g | %llu/%llu\n", r.bits, (unsigned long long)r.samples,
                  r.max_exact_deg, (unsigned long long)r.closed_double.misses, r.closed_double.max_deg, (unsigned long long)r.closed_float.misses,
                  (unsigned long long)r.closed_float.far, r.closed_float.max_deg, (unsigned long long)r.brute_agree, (unsigned long long)r.brute_checked);
    std::printf("\nfindings:\n");
    for (const std::string& f : findings) std::printf("  - %s\n", f.c_str());
    bool charts = false;
    if (!a.no_charts) charts = run_charts(a.out, a.python, true);
    std::printf("\nwrote %s/stability.csv, %s/stability.json%s\n", a.out.c_str(), a.out.c_str(),
                charts ? (", " + a.out + "/{stability_max_error,stability_sf_closed_form,stability_float_mapping,stability_window_bits}.png").c_str()
                       : " (no charts)");
    return violations ? 2 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uvc: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace uvc::tools
