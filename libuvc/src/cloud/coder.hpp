// Shared pieces of the cloud codec's streams (docs/cloud-codec.md): the image codec's adaptive
// binary range coder (image/range_coder.hpp), a signed-integer model wide enough for 64-bit
// deltas, the order-preserving map of float bits to integers, and little-endian header helpers.
#pragma once

#include "image/range_coder.hpp"
#include "internal/bytes.hpp"
#include "internal/entropy.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace uvc::detail::cloud {

using image::Bit;
using image::IntModel;
using image::RangeEncoder;


using image::magnitude_class;

// The image codec's decoder (branch-free on the decoded bit, inlined: image/range_coder.hpp).
using Decoder = image::RangeDecoder;

using image::decode_int;  // zero flag (unless known non-zero), sign, unary class, top bit, the rest raw

// A decision costs at least 0.00282 bits, so n bytes hold at most n * 2840 of them: a decoder
// refuses a count of points the bytes cannot hold before it allocates (image/range_coder.hpp).
constexpr uint64_t kMaxDecisionsPerByte = image::kMaxDecisionsPerByte;

inline void prefetch(const void* p) {
#if defined(__GNUC__) || defined(__clang__)
  __builtin_prefetch(p);
#else
  (void)p;
#endif
}

// Raw bits, any width up to 64, in chunks the coder takes (<= 24 bits each), most significant first.
inline void put_raw(RangeEncoder& rc, uint64_t v, int n) {
  while (n > 0) {
    const int c = n > 24 ? 24 : n;
    n -= c;
    rc.encode_direct(uint32_t((v >> n) & ((uint64_t(1) << c) - 1)), c);
  }
}
UVC_CODER_INLINE uint64_t get_raw(Decoder& rd, int n) {
  uint64_t v = 0;
  while (n > 0) {
    const int c = n > 24 ? 24 : n;
    n -= c;
    v = (v << c) | rd.decode_direct(c);
  }
  return v;
}

// Raw bits kept out of the range coder (it takes them one at a time): the project's packed bit
// streams (least significant first), in chunks of at most 32 bits so that any width up to 64 goes.
inline void put_bits(BitWriter& w, uint64_t v, int n) {
  for (int at = 0; at < n; at += 32) w.put(v >> at, n - at < 32 ? n - at : 32);
}
inline uint64_t get_bits(BitReader& r, int n) {
  uint64_t v = 0;
  for (int at = 0; at < n; at += 32) v |= r.get_fast(n - at < 32 ? n - at : 32) << at;
  return v;
}

// Signed integers of any 64-bit magnitude (two's complement wrap-around deltas): zero flag, sign,
// Elias-gamma class of |r| (0 .. 63) as 6 decisions of an adaptive binary tree, the class's top
// mantissa bit adaptive, the rest raw (into a BitWriter).
struct WideModel {
  Bit zero, sign, cls[64], top[64];
};
inline void encode_wide(RangeEncoder& rc, BitWriter& raw, WideModel& m, uint64_t r /* as int64 */) {
  rc.encode(m.zero, r != 0);
  if (r == 0) return;
  const bool neg = (r >> 63) != 0;
  rc.encode(m.sign, neg);
  const uint64_t a = neg ? uint64_t(0) - r : r;  // 1 .. 2^63
  const int e = magnitude_class(a);
  unsigned node = 1;
  for (int k = 5; k >= 0; --k) {
    const int bit = (e >> k) & 1;
    rc.encode(m.cls[node], bit);
    node = 2 * node + unsigned(bit);
  }
  if (e == 0) return;
  rc.encode(m.top[e], int((a >> (e - 1)) & 1));
  if (e > 1) put_bits(raw, a, e - 1);
}
UVC_CODER_INLINE uint64_t decode_wide(Decoder& rd, BitReader& raw, WideModel& m) {
  if (!rd.decode(m.zero)) return 0;
  const bool neg = rd.decode(m.sign);
  unsigned node = 1;
  for (int k = 0; k < 6; ++k) node = 2 * node + unsigned(rd.decode(m.cls[node]));
  const int e = int(node - 64);
  uint64_t a = uint64_t(1) << e;
  if (e > 0) {
    a |= uint64_t(rd.decode(m.top[e])) << (e - 1);
    if (e > 1) a |= get_bits(raw, e - 1);
  }
  return neg ? uint64_t(0) - a : a;
}
inline int wide_class(uint64_t r) {  // 0 for 0, else 1 + floor(log2 |r|)
  if (r == 0) return 0;
  const uint64_t a = (r >> 63) ? uint64_t(0) - r : r;
  return 1 + magnitude_class(a);
}

// Float bits to unsigned integers in the order of the values (-0 just below +0, NaNs at the ends):
// neighbours in space are neighbours as integers, so their differences are small.
inline uint64_t ordered_bits(uint64_t bits, int width) {
  const uint64_t sign = uint64_t(1) << (width - 1);
  const uint64_t all = width == 64 ? ~uint64_t(0) : (uint64_t(1) << width) - 1;
  return (bits & sign) ? (~bits & all) : (bits | sign);
}
inline uint64_t bits_from_ordered(uint64_t u, int width) {
  const uint64_t sign = uint64_t(1) << (width - 1);
  const uint64_t all = width == 64 ? ~uint64_t(0) : (uint64_t(1) << width) - 1;
  return (u & sign) ? (u & ~sign) : (~u & all);
}

inline uint32_t f32_bits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, 4);
  return b;
}
inline float f32_from(uint32_t b) {
  float f;
  std::memcpy(&f, &b, 4);
  return f;
}
inline uint64_t f64_bits(double d) {
  uint64_t b;
  std::memcpy(&b, &d, 8);
  return b;
}
inline double f64_from(uint64_t b) {
  double d;
  std::memcpy(&d, &b, 8);
  return d;
}

// Every stream ends with its range-coded body, preceded by the body's size (8 bytes): a prefix of
// a stream, or bytes after it, are refused before anything is decoded.
inline void append_body(std::vector<uint8_t>& out, const std::vector<uint8_t>& body) {
  uint8_t b[8];
  store_le(b, body.size(), 8);
  out.insert(out.end(), b, b + 8);
  out.insert(out.end(), body.begin(), body.end());
}
// True when data[at, size) is exactly a size field and the body it announces.
inline bool body_fits(const uint8_t* data, size_t size, size_t at, size_t& body) {
  if (size < at + 8) return false;
  const uint64_t n = load_le(data + at, 8);
  if (n != uint64_t(size - at - 8)) return false;
  body = size_t(n);
  return true;
}
// Two bodies (the range-coded one, then the raw bits), each preceded by its size.
inline void append_bodies(std::vector<uint8_t>& out, const std::vector<uint8_t>& coded, const std::vector<uint8_t>& raw) {
  uint8_t b[8];
  store_le(b, coded.size(), 8);
  out.insert(out.end(), b, b + 8);
  out.insert(out.end(), coded.begin(), coded.end());
  append_body(out, raw);
}
inline bool bodies_fit(const uint8_t* data, size_t size, size_t at, size_t& coded, size_t& raw) {
  if (size < at + 8) return false;
  const uint64_t n = load_le(data + at, 8);
  if (n > uint64_t(size - at - 8)) return false;
  coded = size_t(n);
  return body_fits(data, size, at + 8 + coded, raw);
}

inline void put_f64(std::vector<uint8_t>& out, double d) {
  uint8_t b[8];
  store_f64(b, d);
  out.insert(out.end(), b, b + 8);
}

}  // namespace uvc::detail::cloud
