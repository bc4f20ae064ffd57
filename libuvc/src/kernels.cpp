#include "internal/kernels.hpp"

#include <cstring>
#include <limits>

namespace uvc::detail {

// The octahedral kernels get an AVX2 clone; the spherical Fibonacci ones call sin/cos and stay
// scalar. target_clones needs GNU ifunc support (ELF with glibc); elsewhere one build is used.
#if defined(__x86_64__) && defined(__ELF__) && !defined(__clang__) && !defined(UVC_NO_CLONES)
#define UVC_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define UVC_CLONES
#endif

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

UVC_CLONES void load_normalized(const float* xyz, size_t stride, int n, Normalized& out) {
  alignas(32) double rx[kBatch], ry[kBatch], rz[kBatch];
  for (int i = 0; i < n; ++i) {
    const float* p = at(xyz, stride, i);
    rx[i] = p[0];
    ry[i] = p[1];
    rz[i] = p[2];
  }
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const double l2 = rx[i] * rx[i] + ry[i] * ry[i] + rz[i] * rz[i];
    const bool ok = l2 > 0.0 && l2 < inf;  // false for NaN, Inf, zero and float overflow of l2
    const double inv = 1.0 / std::sqrt(select(ok, l2, 1.0));
    out.x[i] = select(ok, rx[i] * inv, 0.0);
    out.y[i] = select(ok, ry[i] * inv, 0.0);
    out.z[i] = select(ok, rz[i] * inv, 1.0);
    out.valid[i] = uint8_t(ok);
  }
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

UVC_CLONES void decode_batch(const OctQuantizer& q, const uint32_t* codes, int n, const WindowMapping& m, float* xyz, size_t stride) {
  decode_impl(q, codes, n, m, xyz, stride);
}
void decode_batch(const SfQuantizer& q, const uint32_t* codes, int n, const WindowMapping& m, float* xyz, size_t stride) {
  decode_impl(q, codes, n, m, xyz, stride);
}

}  // namespace uvc::detail
