// uvc bench --stability: where each method breaks (bench_stability.hpp).
//
// Four measurements, each against an exact or brute-force reference:
//  1. every method x depth x adversarial set: the max error, against the method's own error on
//     uniform vectors at that depth (and, for uvc, against the bound the file declares);
//  2. spherical Fibonacci from 2^16 to 2^32 points: the closed-form inverse of Keinert et al.
//     against the exact nearest point (SfQuantizer::encode, itself checked by exhaustive search);
//  3. the mapping in float against double (a float version written for this only);
//  4. caps shrinking to zero: window bits 0..20 through the public API, and the float mapping there.
// Measurements 2 and 3 compare the library's own steps: they go through the probe (probe/probe.hpp),
// the bench's one deliberate window onto libuvc's internals.
#include "bench_stability.hpp"

#include "bench.hpp"
#include "bench_peers.hpp"
#include "bench_report.hpp"
#include "generators.hpp"
#include "vector_io.hpp"

#include "probe/probe.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>

namespace uvc::tools {

using glm::dvec3;
using probe::MapVariant;

constexpr double kPi = 3.14159265358979323846;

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
  dvec3 e1;
  probe::any_orthogonal(&v[0], &e1[0]);
  const dvec3 e2 = glm::cross(v, e1);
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
  const double deg = kPi / 180;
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

// ---- spherical Fibonacci samples -------------------------------------------------------------------

namespace {

// Samples for depth `bits`: the common ones, and vectors within 1 and 10 cells of either pole,
// where the closed form is weakest (a cell: the points' spacing, ~sqrt(4 pi / N) rad).
std::vector<dvec3> sf_samples(int bits, const std::vector<dvec3>& common, uint64_t seed, size_t near_pole) {
  std::vector<dvec3> v = common;
  v.push_back(dvec3(0, 0, 1));
  v.push_back(dvec3(0, 0, -1));
  datagen::Rng rng(seed * 131 + uint64_t(bits));
  const double cell = std::sqrt(4 * kPi / std::ldexp(1.0, bits));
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
          for (const StabilitySet& s : sets)
            rows.push_back(emulated_on_set(qn + std::to_string(d) + "-map-" + vn, "uvc-" + qn + "-map-" + vn, d, s,
                                           [&](const std::vector<float>& part) { return probe::emulate_mapping(q, d, 13, part, v); }));
        }
    for (int d : even) {
      progress.step("sf closed form " + std::to_string(d) + " bits", 1);
      for (const StabilitySet& s : sets) {
        rows.push_back(emulated_on_set("sf" + std::to_string(d) + "-closed-form", "sf-closed-form", d, s,
                                       [&](const std::vector<float>& part) { return probe::sf_closed_form_trip(d, part); }));
        rows.push_back(emulated_on_set("sf" + std::to_string(d) + "-closed-form-float", "sf-closed-form-float", d, s,
                                       [&](const std::vector<float>& part) { return probe::sf_closed_form_float_trip(d, part); }));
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
    std::vector<probe::SfRow> sf_rows;
    for (int d : sf_depths) {
      progress.step("sf closed form vs exact, 2^" + std::to_string(d), 2);
      const std::vector<dvec3> v = sf_samples(d, samples, a.seed, a.quick ? 1000 : 3000);
      std::vector<double> flat;
      for (const dvec3& x : v) flat.insert(flat.end(), {x.x, x.y, x.z});
      sf_rows.push_back(probe::sf_closed_form_row(d, flat, a.quick ? 8 : 32));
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
            const std::vector<float> dec = probe::emulate_mapping(q, d, w, uni, v);
            Measurement e;
            measure_errors(dec.data(), uni.data(), uni.size() / 3, nullptr, e);
            window_rows.push_back({qn, probe::variant_name(v), d, w, e.max_deg, e.mean_deg, -1});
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
        for (const probe::SfRow& r : sf_rows)
          if (pred(r)) return r.bits;
        return -1;
      };
      auto at = [](int b) { return b < 0 ? std::string("no depth up to 2^32") : "2^" + std::to_string(b) + " points"; };
      uint64_t checked = 0, agree = 0;
      for (const probe::SfRow& r : sf_rows) {
        checked += r.brute_checked;
        agree += r.brute_agree;
      }
      std::snprintf(buf, sizeof buf,
                    "sf closed form, double (SfQuantizer::encode_closed_form, index from the lattice coordinates): first misses the nearest point at "
                    "%s; first exceeds the exact quantizer's max error by 1%% at %s",
                    at(first([](const probe::SfRow& r) { return r.closed_double.misses > 0; })).c_str(),
                    at(first([](const probe::SfRow& r) { return r.closed_double.max_deg > 1.01 * r.max_exact_deg; })).c_str());
      findings.push_back(buf);
      std::snprintf(buf, sizeof buf,
                    "sf closed form, float basis (the published implementations' precision): first misses the nearest point at %s; first exceeds "
                    "the exact max error by 1%% at %s; first answer more than 90 degrees off at %s",
                    at(first([](const probe::SfRow& r) { return r.closed_float.misses > 0; })).c_str(),
                    at(first([](const probe::SfRow& r) { return r.closed_float.max_deg > 1.01 * r.max_exact_deg; })).c_str(),
                    at(first([](const probe::SfRow& r) { return r.closed_float.far > 0; })).c_str());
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
    auto variant_json = [](const probe::SfVariantStats& v) {
      return nlohmann::ordered_json{{"misses", v.misses}, {"beyond_exact_max", v.beyond}, {"over_90_deg", v.far}, {"max_error_deg", v.max_deg},
                                    {"worst_excess_deg", v.worst_excess_deg}};
    };
    for (const probe::SfRow& r : sf_rows)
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
    for (const probe::SfRow& r : sf_rows)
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
