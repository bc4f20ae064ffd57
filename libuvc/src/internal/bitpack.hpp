// Fixed-width codes in an LSB-first bit stream: code j (b bits) occupies stream bits
// [j*b, (j+1)*b), and stream bit i is bit (i mod 8) of byte i/8 (format/SPEC.md, "Bit packing").
// Any run of 64 codes fills exactly 8*b bytes, so threads packing disjoint 64-code runs never
// touch the same byte.
#pragma once

#include "bytes.hpp"

#include <cstddef>
#include <cstdint>

namespace uvc::detail {

inline size_t packed_bytes(uint64_t count, int bits) { return size_t((count * uint64_t(bits) + 7) / 8); }

// Packs codes[0..n) starting at stream bit 0 of out (which must be zeroed in the last, partial byte
// range it touches: the function writes whole bytes it owns only).
inline void pack_codes(const uint32_t* codes, size_t n, int bits, uint8_t* out) {
  uint64_t acc = 0;
  int fill = 0;
  size_t o = 0;
  const uint64_t mask = bits == 64 ? ~uint64_t(0) : ((uint64_t(1) << bits) - 1);
  for (size_t j = 0; j < n; ++j) {
    const uint64_t c = codes[j] & mask;
    acc |= c << fill;
    fill += bits;
    if (fill >= 32) {
      store_le(out + o, acc, 4);
      o += 4;
      acc >>= 32;
      fill -= 32;
    }
  }
  while (fill > 0) {
    out[o++] = uint8_t(acc);
    acc >>= 8;
    fill -= 8;
  }
}

// Reads the n codes starting at code index first from a stream of size bytes (the caller has
// checked that the stream holds them).
inline void unpack_codes(const uint8_t* in, size_t size, uint64_t first, size_t n, int bits, uint32_t* codes) {
  const uint64_t mask = (uint64_t(1) << bits) - 1;
  uint64_t pos = first * uint64_t(bits);
  size_t j = 0;
  // Fast path while 8 bytes can be read at the code's byte.
  for (; j < n && (pos >> 3) + 8 <= size; ++j, pos += bits) codes[j] = uint32_t((load_u64(in + (pos >> 3)) >> (pos & 7)) & mask);
  for (; j < n; ++j, pos += bits) {
    const size_t b = size_t(pos >> 3);
    const int avail = int(size - b) < 8 ? int(size - b) : 8;
    codes[j] = uint32_t((load_le(in + b, avail) >> (pos & 7)) & mask);
  }
}

}  // namespace uvc::detail
