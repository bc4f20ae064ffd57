#include "internal/kernels.hpp"

#include "internal/parallel.hpp"
#include "internal/simd.hpp"

#include <cstring>
#include <limits>

namespace uvc::detail {

// The octahedral kernels get an AVX2 clone; the spherical Fibonacci ones call sin/cos and stay
// scalar. target_clones needs GNU ifunc support (ELF with glibc); elsewhere one build is used.

namespace {

inline const float* at(const float* xyz, size_t stride, int i) {
  return reinterpret_cast<const float*>(reinterpret_cast<const char*>(xyz) + size_t(i) * stride);
}

template <class Q>
__attribute__((always_inline)) inline void encode_impl(const Q& q, const Normalized& v, int n, const WindowMapping& m, EncodedBatch& out) {
  alignas(32) double mx[kBatch], my[kBatch], mz[kBatch];
  if (m.stretch) {
    for (int i = 0; i < n; ++i) stretch_xyz(v.x[i], v.y[i], v.z[i], m.centre, m.inv_k, mx[i], my[i], mz[i]);
  } else {
    for (int i = 0; i < n; ++i) { mx[i] = v.x[i]; my[i] = v.y[i]; mz[i] = v.z[i]; }
  }
  for (int i = 0; i < n; ++i) out.code[i] = quantize(q, mx[i], my[i], mz[i]);
  for (int i = 0; i < n; ++i) dequantize(q, out.code[i], mx[i], my[i], mz[i]);
  if (m.stretch)
    for (int i = 0; i < n; ++i) stretch_xyz(mx[i], my[i], mz[i], m.centre, m.k, mx[i], my[i], mz[i]);
  for (int i = 0; i < n; ++i) {
    out.decoded[3 * i] = float(mx[i]);
    out.decoded[3 * i + 1] = float(my[i]);
    out.decoded[3 * i + 2] = float(mz[i]);
  }
  for (int i = 0; i < n; ++i) error_proxy(v.x[i], v.y[i], v.z[i], out.decoded + 3 * i, out.num[i], out.den[i]);
}

template <class Q>
__attribute__((always_inline)) inline void encode_lanes_impl(const Q& q, const Normalized& v, const uint32_t* keys, int n, const MappingTable& t,
                                                             EncodedBatch& out) {
  alignas(32) double px[kBatch], py[kBatch], pz[kBatch], ox[kBatch], oy[kBatch], oz[kBatch], k[kBatch], ik[kBatch];
  alignas(32) double mx[kBatch], my[kBatch], mz[kBatch];
  uint8_t st[kBatch];
  for (int i = 0; i < n; ++i) {  // gather each lane's window
    const MappingTable::Entry& e = t.windows[keys[i]];
    px[i] = e.px, py[i] = e.py, pz[i] = e.pz;
    ox[i] = e.ox, oy[i] = e.oy, oz[i] = e.oz;
    k[i] = e.k, ik[i] = e.inv_k;
    st[i] = e.k < 1.0;
  }
  for (int i = 0; i < n; ++i) {
    double x, y, z;
    stretch_xyz(v.x[i], v.y[i], v.z[i], px[i], py[i], pz[i], ox[i], oy[i], oz[i], ik[i], x, y, z);
    mx[i] = select(st[i] != 0, x, v.x[i]);
    my[i] = select(st[i] != 0, y, v.y[i]);
    mz[i] = select(st[i] != 0, z, v.z[i]);
  }
  for (int i = 0; i < n; ++i) out.code[i] = quantize(q, mx[i], my[i], mz[i]);
  for (int i = 0; i < n; ++i) dequantize(q, out.code[i], mx[i], my[i], mz[i]);
  for (int i = 0; i < n; ++i) {
    double x, y, z;
    stretch_xyz(mx[i], my[i], mz[i], px[i], py[i], pz[i], ox[i], oy[i], oz[i], k[i], x, y, z);
    out.decoded[3 * i] = float(select(st[i] != 0, x, mx[i]));
    out.decoded[3 * i + 1] = float(select(st[i] != 0, y, my[i]));
    out.decoded[3 * i + 2] = float(select(st[i] != 0, z, mz[i]));
  }
  for (int i = 0; i < n; ++i) error_proxy(v.x[i], v.y[i], v.z[i], out.decoded + 3 * i, out.num[i], out.den[i]);
}

template <class Q>
__attribute__((always_inline)) inline void decode_impl(const Q& q, const uint32_t* codes, int n, const WindowMapping& m, float* xyz, size_t stride) {
  alignas(32) double x[kBatch], y[kBatch], z[kBatch];
  for (int i = 0; i < n; ++i) dequantize(q, codes[i], x[i], y[i], z[i]);
  if (m.stretch)
    for (int i = 0; i < n; ++i) stretch_xyz(x[i], y[i], z[i], m.centre, m.k, x[i], y[i], z[i]);
  if (stride == 12) {
    for (int i = 0; i < n; ++i) {
      xyz[3 * i] = float(x[i]);
      xyz[3 * i + 1] = float(y[i]);
      xyz[3 * i + 2] = float(z[i]);
    }
  } else {
    for (int i = 0; i < n; ++i) {
      float* o = const_cast<float*>(at(xyz, stride, i));
      o[0] = float(x[i]);
      o[1] = float(y[i]);
      o[2] = float(z[i]);
    }
  }
}

}  // namespace

UVC_CLONES void load_raw(const float* xyz, size_t stride, int n, Normalized& out) {
  for (int i = 0; i < n; ++i) {
    const float* p = at(xyz, stride, i);
    out.x[i] = p[0];
    out.y[i] = p[1];
    out.z[i] = p[2];
  }
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const double l2 = out.x[i] * out.x[i] + out.y[i] * out.y[i] + out.z[i] * out.z[i];
    const bool ok = l2 > 0.0 && l2 < inf;
    out.x[i] = select(ok, out.x[i], 0.0);
    out.y[i] = select(ok, out.y[i], 0.0);
    out.z[i] = select(ok, out.z[i], 1.0);
    out.valid[i] = uint8_t(ok);
  }
}

UVC_CLONES void normalize(Normalized& v, int n) {
  for (int i = 0; i < n; ++i) {
    const double l2 = v.x[i] * v.x[i] + v.y[i] * v.y[i] + v.z[i] * v.z[i];  // (0, 0, 1) on invalid lanes
    const double inv = 1.0 / std::sqrt(l2);
    v.x[i] *= inv;
    v.y[i] *= inv;
    v.z[i] *= inv;
  }
}

void load_normalized(const float* xyz, size_t stride, int n, Normalized& out) {
  load_raw(xyz, stride, n, out);
  normalize(out, n);
}

UVC_CLONES void key_batch(const WindowKeyer& keyer, const Normalized& v, int n, uint32_t invalid_key, uint32_t* keys) {
  if (keyer.bits() == 0) {
    for (int i = 0; i < n; ++i) keys[i] = v.valid[i] ? 0u : invalid_key;
    return;
  }
  const int shift = 32 - keyer.bits();
  for (int i = 0; i < n; ++i) {
    int u, w;
    keyer.bins(v.x[i], v.y[i], v.z[i], u, w);
    const uint32_t k = keyer.key(u, w) >> shift;
    keys[i] = v.valid[i] ? k : invalid_key;
  }
}

UVC_CLONES void encode_batch(const OctQuantizer& q, const Normalized& v, int n, const WindowMapping& m, EncodedBatch& out) {
  encode_impl(q, v, n, m, out);
}
void encode_batch(const SfQuantizer& q, const Normalized& v, int n, const WindowMapping& m, EncodedBatch& out) { encode_impl(q, v, n, m, out); }

UVC_CLONES void encode_lanes(const OctQuantizer& q, const Normalized& v, const uint32_t* keys, int n, const MappingTable& t, EncodedBatch& out) {
  encode_lanes_impl(q, v, keys, n, t, out);
}
void encode_lanes(const SfQuantizer& q, const Normalized& v, const uint32_t* keys, int n, const MappingTable& t, EncodedBatch& out) {
  encode_lanes_impl(q, v, keys, n, t, out);
}

void MappingTable::build(int window_bits, bool mapping, double margin) {
  const size_t n = (size_t(1) << window_bits) + 1;
  windows.assign(n, Entry{});
#pragma omp parallel for num_threads(team()) schedule(static)
  for (int64_t w = 0; w < int64_t(n); ++w) {
    const WindowMapping m = w + 1 < int64_t(n) ? window_mapping(uint32_t(w), window_bits, mapping, margin) : window_mapping(0, 0, false, 0.0);
    windows[size_t(w)] = Entry{m.centre.px, m.centre.py, m.centre.pz, m.centre.ox, m.centre.oy, m.centre.oz, m.stretch ? m.k : 1.0, m.stretch ? m.inv_k : 1.0};
  }
}

UVC_CLONES void decode_batch(const OctQuantizer& q, const uint32_t* codes, int n, const WindowMapping& m, float* xyz, size_t stride) {
  decode_impl(q, codes, n, m, xyz, stride);
}
void decode_batch(const SfQuantizer& q, const uint32_t* codes, int n, const WindowMapping& m, float* xyz, size_t stride) {
  decode_impl(q, codes, n, m, xyz, stride);
}

}  // namespace uvc::detail
