// 2D Morton codes (bit interleaving) of two 16-bit coordinates into 32 bits: x takes the even bits,
// y the odd bits, as in libmorton's morton2D_32_encode used by the paper's reference code. And 3D
// codes of three 21-bit coordinates into 63 bits (the cloud codec's stored order and octree).
// Two implementations give identical results: BMI2 pdep/pext where the CPU has it (chosen at run
// time) and a portable bit-twiddling path. set_morton_path forces one, so tests can compare them.
#pragma once

#include <cstdint>

namespace uvc::detail {

// 16 bits to the even bits of 32: the portable interleave, inline so batch loops vectorize it.
inline uint32_t morton_spread(uint32_t v) {
  v &= 0x0000FFFFu;
  v = (v | (v << 8)) & 0x00FF00FFu;
  v = (v | (v << 4)) & 0x0F0F0F0Fu;
  v = (v | (v << 2)) & 0x33333333u;
  v = (v | (v << 1)) & 0x55555555u;
  return v;
}
inline uint32_t morton_encode_portable(uint32_t x, uint32_t y) { return morton_spread(x) | (morton_spread(y) << 1); }
void morton_decode_portable(uint32_t code, uint32_t& x, uint32_t& y);

// 21 bits to every third bit of 63, and back.
inline uint64_t morton3_spread(uint64_t v) {
  v &= 0x1FFFFF;
  v = (v | (v << 32)) & 0x1F00000000FFFFull;
  v = (v | (v << 16)) & 0x1F0000FF0000FFull;
  v = (v | (v << 8)) & 0x100F00F00F00F00Full;
  v = (v | (v << 4)) & 0x10C30C30C30C30C3ull;
  v = (v | (v << 2)) & 0x1249249249249249ull;
  return v;
}
inline uint64_t morton3_compact(uint64_t v) {
  v &= 0x1249249249249249ull;
  v = (v | (v >> 2)) & 0x10C30C30C30C30C3ull;
  v = (v | (v >> 4)) & 0x100F00F00F00F00Full;
  v = (v | (v >> 8)) & 0x1F0000FF0000FFull;
  v = (v | (v >> 16)) & 0x1F00000000FFFFull;
  v = (v | (v >> 32)) & 0x1FFFFF;
  return v;
}
// x in bit 2 of each triple, y in bit 1, z in bit 0.
inline uint64_t morton3_encode(uint64_t x, uint64_t y, uint64_t z) {
  return morton3_spread(x) << 2 | morton3_spread(y) << 1 | morton3_spread(z);
}

bool cpu_has_bmi2();
uint32_t morton_encode_bmi2(uint32_t x, uint32_t y);     // only call when cpu_has_bmi2()
void morton_decode_bmi2(uint32_t code, uint32_t& x, uint32_t& y);

enum class MortonPath { automatic, portable, bmi2 };
// Forces a path for this process (tests and benchmarks); returns false if bmi2 is asked for on a
// CPU without it. The environment variable UVC_MORTON=portable does the same at start-up.
bool set_morton_path(MortonPath path);
bool morton_uses_bmi2();

uint32_t morton_encode(uint32_t x, uint32_t y);
void morton_decode(uint32_t code, uint32_t& x, uint32_t& y);

}  // namespace uvc::detail
