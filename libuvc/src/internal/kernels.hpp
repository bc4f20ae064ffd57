// Batch kernels of the fixed-rate codec: the per-vector work on up to kBatch vectors at a time,
// as structure-of-arrays loops without branches, so that the compiler vectorizes them. The
// octahedral kernels are built twice (AVX2 and baseline x86-64, chosen at load time); IEEE
// add/mul/div/sqrt round the same in vector and scalar form and nothing is contracted into FMA,
// so both builds give bit-identical codes and vectors (tests compare them).
#pragma once

#include "mapping.hpp"
#include "quantizer.hpp"
#include "windows.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace uvc::detail {

constexpr int kBatch = 64;

// Element access to either quantizer with plain doubles.
inline uint32_t quantize(const OctQuantizer& q, double x, double y, double z) { return q.encode_xyz(x, y, z); }
inline uint32_t quantize(const SfQuantizer& q, double x, double y, double z) { return q.encode(dvec3(x, y, z)); }
inline void dequantize(const OctQuantizer& q, uint32_t code, double& x, double& y, double& z) { q.decode_xyz(code, x, y, z); }
inline void dequantize(const SfQuantizer& q, uint32_t code, double& x, double& y, double& z) {
  const dvec3 v = q.decode(code);
  x = v.x;
  y = v.y;
  z = v.z;
}

// Raw vectors in, normalized in double: the one normalization every path uses (the encoder,
// its error check and uvc stat), x * (1 / sqrt(x.x)). valid[i] is 0 for NaN, Inf and zero.
struct Normalized {
  alignas(32) double x[kBatch], y[kBatch], z[kBatch];
  uint8_t valid[kBatch];
};

// Loads n <= kBatch float triplets at xyz + i * stride bytes (as doubles; invalid lanes hold
// (0, 0, 1) so later arithmetic stays defined), then normalizes them in place. Keys are computed
// on the raw values (they are scale-invariant), so every pass that keys a vector sees the very
// same doubles.
void load_raw(const float* xyz, size_t stride, int n, Normalized& out);
void normalize(Normalized& v, int n);
void load_normalized(const float* xyz, size_t stride, int n, Normalized& out);  // both

// The window key of each lane (invalid lanes get invalid_key).
void key_batch(const WindowKeyer& keyer, const Normalized& v, int n, uint32_t invalid_key, uint32_t* keys);

struct WindowMapping {
  MapCentre centre;
  double k;        // the window's ratio: decode scales 1 - <x,p0> by k
  double inv_k;    // encode scales by 1/k
  bool stretch;    // false: identity (no mapping, or k = 1)
};

// The window's mapping, derived from its key alone (identical in encoder and decoder).
inline WindowMapping window_mapping(uint32_t key, int window_bits, bool mapping, double margin) {
  WindowMapping m{MapCentre(dvec3(0.0, 0.0, 1.0)), 1.0, 1.0, false};
  if (!mapping || window_bits == 0) return m;
  const WindowCap cap = window_cap(window_rect(key, window_bits));
  m.centre = MapCentre(cap.centre);
  m.k = window_ratio(cap.k_geom, margin);
  m.inv_k = 1.0 / m.k;
  m.stretch = m.k < 1.0;
  return m;
}

// Every window's mapping as flat arrays, so that vectors can be encoded in input order, each lane
// with its own window. Entry 2^N (the invalid bucket) is the identity.
struct MappingTable {
  struct alignas(64) Entry {  // one cache line per window
    double px, py, pz, ox, oy, oz, k, inv_k;  // k = 1: no stretching
  };
  std::vector<Entry> windows;
  void build(int window_bits, bool mapping, double margin);
  WindowMapping at(uint32_t w) const {
    const Entry& e = windows[w];
    WindowMapping m{MapCentre(dvec3(0.0, 0.0, 1.0)), e.k, e.inv_k, e.k < 1.0};
    m.centre.px = e.px, m.centre.py = e.py, m.centre.pz = e.pz;
    m.centre.ox = e.ox, m.centre.oy = e.oy, m.centre.oz = e.oz;
    return m;
  }
};

struct EncodedBatch {
  uint32_t code[kBatch];
  alignas(32) double num[kBatch], den[kBatch];  // error proxy: sin^2 = num / den (>= 4 past 90 degrees)
  float decoded[3 * kBatch];                    // what the decoder will output
};

// Maps, quantizes and decodes again (for the error check) n valid, normalized vectors.
void encode_batch(const OctQuantizer& q, const Normalized& v, int n, const WindowMapping& m, EncodedBatch& out);
void encode_batch(const SfQuantizer& q, const Normalized& v, int n, const WindowMapping& m, EncodedBatch& out);

// The same for vectors of any windows: lane i belongs to window keys[i].
void encode_lanes(const OctQuantizer& q, const Normalized& v, const uint32_t* keys, int n, const MappingTable& t, EncodedBatch& out);
void encode_lanes(const SfQuantizer& q, const Normalized& v, const uint32_t* keys, int n, const MappingTable& t, EncodedBatch& out);

// The decoder's output for n codes, written as float triplets at xyz + i * stride bytes.
void decode_batch(const OctQuantizer& q, const uint32_t* codes, int n, const WindowMapping& m, float* xyz, size_t stride);
void decode_batch(const SfQuantizer& q, const uint32_t* codes, int n, const WindowMapping& m, float* xyz, size_t stride);

// One vector's decoded floats (the precise encoder's candidates; same arithmetic as the batches).
template <class Q>
inline void decode_one(const Q& q, uint32_t code, const WindowMapping& m, float out[3]) {
  double x, y, z;
  dequantize(q, code, x, y, z);
  if (m.stretch) stretch_xyz(x, y, z, m.centre, m.k, x, y, z);
  out[0] = float(x);
  out[1] = float(y);
  out[2] = float(z);
}

// sin^2 of the angle between unit (x, y, z) and d as num / den, or a ratio of at least 4 when the
// angle exceeds 90 degrees: monotone in the angle up to rounding, with no atan2 and no division.
inline void error_proxy(double x, double y, double z, const float d[3], double& num, double& den) {
  const double bx = d[0], by = d[1], bz = d[2];
  const double cx = y * bz - z * by, cy = z * bx - x * bz, cz = x * by - y * bx;
  const double bb = bx * bx + by * by + bz * bz;
  const double cc = cx * cx + cy * cy + cz * cz;
  const bool acute = x * bx + y * by + z * bz > 0.0;
  num = select(acute, cc, 4.0 * bb);
  den = bb;
}

// The exact error, as uvc stat measures it: atan2(|x cross d|, x . d), radians.
inline double error_exact(double x, double y, double z, const float d[3]) {
  return angle_between(dvec3(x, y, z), dvec3(d[0], d[1], d[2]));
}

// The error of decoded d against lane i of a load_normalized batch, in degrees, or -1 for an
// invalid lane: the one measure that uvc_angular_errors reports and every encoder that declares
// its maximum (the cloud codec) checks and declares, so that the two agree bit for bit.
inline double error_deg(const Normalized& v, int i, const float d[3]) {
  return v.valid[i] ? error_exact(v.x[i], v.y[i], v.z[i], d) * kDegPerRad : -1.0;
}

}  // namespace uvc::detail
