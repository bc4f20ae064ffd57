// The bench's probe into libuvc's internals (probe.hpp says why it exists and why apart).
#include "probe.hpp"

#include <uvc/uvc.h>

#include "internal/mapping.hpp"
#include "internal/quantizer.hpp"
#include "internal/quantizer_registry.hpp"
#include "internal/windows.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace uvc::probe {

using detail::dvec3;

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

}  // namespace

const char* variant_name(MapVariant v) {
  switch (v) {
    case MapVariant::uvc_double: return "double (uvc's form)";
    case MapVariant::uvc_float: return "float (uvc's form)";
    case MapVariant::eq19_double: return "double (Eq. 19 as written)";
    case MapVariant::eq19_float: return "float (Eq. 19 as written)";
  }
  return "?";
}

std::vector<float> emulate_mapping(uint32_t quantizer, int bits, int window_bits, const std::vector<float>& xyz, MapVariant v) {
  const double margin = detail::default_margin(int(quantizer), bits);
  if (quantizer == UVC_QUANTIZER_OCT) return emulate(detail::OctQuantizer(bits), window_bits, margin, xyz, v);
  return emulate(detail::SfQuantizer(bits), window_bits, margin, xyz, v);
}

std::vector<float> sf_closed_form_trip(int bits, const std::vector<float>& xyz) {
  return sf_trip(bits, xyz, [](const detail::SfQuantizer& q, const dvec3& v) { return q.encode_closed_form(v); });
}

std::vector<float> sf_closed_form_float_trip(int bits, const std::vector<float>& xyz) {
  return sf_trip(bits, xyz, [](const detail::SfQuantizer& q, const dvec3& v) { return sf_closed_form_float(q, v); });
}


SfRow sf_closed_form_row(int bits, const std::vector<double>& samples_xyz, size_t brute) {
  std::vector<dvec3> samples(samples_xyz.size() / 3);
  for (size_t i = 0; i < samples.size(); ++i) samples[i] = dvec3(samples_xyz[3 * i], samples_xyz[3 * i + 1], samples_xyz[3 * i + 2]);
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

void any_orthogonal(const double v[3], double out[3]) {
  const dvec3 o = detail::any_orthogonal(dvec3(v[0], v[1], v[2]));
  for (int i = 0; i < 3; ++i) out[i] = o[i];
}

void window_keys(const float* xyz, size_t n, int bits, uint32_t* keys, int threads) {
  const detail::WindowKeyer keyer(bits);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (int64_t i = 0; i < int64_t(n); ++i) keys[size_t(i)] = keyer(dvec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]));
}

}  // namespace uvc::probe
