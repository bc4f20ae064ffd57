// IEEE 754 binary16 conversions (round to nearest, ties to even), exact at every value.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace uvc::detail::image {

inline uint16_t float_to_half(float f) {
  uint32_t x;
  std::memcpy(&x, &f, 4);
  const uint16_t sign = uint16_t((x >> 16) & 0x8000u);
  x &= 0x7fffffffu;
  if (x >= 0x7f800000u) return uint16_t(sign | (x > 0x7f800000u ? 0x7e00u : 0x7c00u));  // NaN, Inf
  if (x >= 0x477ff000u) return uint16_t(sign | 0x7c00u);  // rounds past 65504: Inf
  if (x < 0x38800000u) {                                  // below 2^-14: subnormal half or zero
    float a;
    std::memcpy(&a, &x, 4);
    // a * 2^24 is exact in float; nearest-even to the subnormal's units of 2^-24 (1024 is the
    // smallest normal, whose bits are the same 0x0400).
    return uint16_t(sign | uint16_t(std::nearbyint(a * 16777216.0f)));
  }
  x += 0xfffu + ((x >> 13) & 1u);  // round the 13 dropped bits to nearest even; a carry bumps the exponent
  return uint16_t(sign | ((x - 0x38000000u) >> 13));
}

inline float half_to_float(uint16_t h) {
  const uint32_t sign = uint32_t(h & 0x8000u) << 16;
  const uint32_t e = (h >> 10) & 0x1fu, m = h & 0x3ffu;
  uint32_t x;
  if (e == 0) {
    const float v = float(m) * (1.0f / 16777216.0f);  // exact
    std::memcpy(&x, &v, 4);
    x |= sign;
  } else if (e == 31) {
    x = sign | 0x7f800000u | (m << 13);
  } else {
    x = sign | ((e + 112u) << 23) | (m << 13);
  }
  float f;
  std::memcpy(&f, &x, 4);
  return f;
}

// f rounded to the nearest half: its bits in h, its value back as float; the same as
// half_to_float(float_to_half(f)), with the common case (a normal half) in a few integer steps.
inline float round_to_half(float f, uint16_t& h) {
  uint32_t x;
  std::memcpy(&x, &f, 4);
  const uint32_t sign = x & 0x80000000u, a = x & 0x7fffffffu;
  if (a < 0x38800000u || a >= 0x477ff000u) {  // subnormal or zero, rounds past 65504, Inf, NaN
    h = float_to_half(f);
    return half_to_float(h);
  }
  const uint32_t r = (a + 0xfffu + ((a >> 13) & 1u)) & ~0x1fffu;  // float_to_half's rounding
  h = uint16_t((sign >> 16) | ((r - 0x38000000u) >> 13));
  const uint32_t b = sign | r;
  std::memcpy(&f, &b, 4);
  return f;
}

}  // namespace uvc::detail::image
