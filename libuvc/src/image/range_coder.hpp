// Adaptive binary range coder for the image codec (docs/image-codec.md, "Entropy coding").
// A carry-propagating range coder in the style of LZMA (32-bit range, 64-bit low, one cached byte)
// with 15-bit probabilities that adapt by a shift which grows with the count of coded bits (fast
// at first, stable later). Probabilities are clamped to [kPMin, kOne - kPMin], so every decision
// costs at least -log2(1 - kPMin / kOne) bits: that floor lets the decoder bound the number of
// pixels a stream of n bytes can hold before it allocates anything (kMaxDecisionsPerByte).
//
// The decoder never reads outside its bytes: past the end it shifts in zeros and counts them;
// more than kSlack of them means the stream is damaged (the encoder's flush writes all it needs).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__GNUC__) || defined(__clang__)
#define UVC_CODER_INLINE inline __attribute__((always_inline))
#else
#define UVC_CODER_INLINE inline
#endif

namespace uvc::detail::image {

constexpr int kProbBits = 15;
constexpr uint32_t kOne = 1u << kProbBits;
constexpr uint32_t kPMin = 64;
constexpr uint32_t kTop = 1u << 24;
constexpr int kSlack = 8;
// ceil(8 / -log2(1 - kPMin / kOne)) decisions can fit in one byte at most (0.00282 bits each).
constexpr uint64_t kMaxDecisionsPerByte = 2840;

// One adaptive binary context: probability of a 0 and how many bits it has seen (capped at 40,
// from where the shift stays 6).
struct Bit {
  static constexpr uint8_t kShift[41] = {1, 2, 3, 3, 4, 4, 4, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5,
                                         5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 6};
  uint16_t p = kOne / 2;
  uint8_t n = 0;
  void update(int bit) {
    const int s = kShift[n];
    n = uint8_t(n + (n < 40));
    int v = p;
    v += bit ? -(v >> s) : (int(kOne) - v) >> s;
    v = v < int(kPMin) ? int(kPMin) : v;
    v = v > int(kOne - kPMin) ? int(kOne - kPMin) : v;
    p = uint16_t(v);
  }
  // update() after a decoded bit given as a mask (all ones for a 1) while the model held p0: the
  // same states, without a branch on the bit (RangeDecoder).
  UVC_CODER_INLINE void update_masked(uint32_t p0, uint32_t mask) {
    const unsigned s = kShift[n];
    const int up = int(kOne - p0) >> s, down = int(p0) >> s;
    int v = int(p0) + up - int(uint32_t(up + down) & mask);
    v = v < int(kPMin) ? int(kPMin) : v;
    v = v > int(kOne - kPMin) ? int(kOne - kPMin) : v;
    p = uint16_t(v);
    n = uint8_t(n + (n < 40));
  }
};

class RangeEncoder {
 public:
  void encode(Bit& b, int bit) {
    const uint32_t bound = (range_ >> kProbBits) * b.p;
    if (!bit) {
      range_ = bound;
    } else {
      low_ += bound;
      range_ -= bound;
    }
    b.update(bit);
    while (range_ < kTop) {
      range_ <<= 8;
      shift_low();
    }
  }
  // n raw bits (n <= 24), most significant first, at probability one half.
  void encode_direct(uint32_t v, int n) {
    for (int i = n - 1; i >= 0; --i) {
      range_ >>= 1;
      if ((v >> i) & 1) low_ += range_;
      while (range_ < kTop) {
        range_ <<= 8;
        shift_low();
      }
    }
  }
  std::vector<uint8_t> finish() {
    for (int i = 0; i < 5; ++i) shift_low();
    return std::move(out_);
  }
  size_t bytes() const { return out_.size() + cache_size_; }

 private:
  void shift_low() {
    if (uint32_t(low_) < 0xFF000000u || (low_ >> 32) != 0) {
      const uint8_t carry = uint8_t(low_ >> 32);
      uint8_t temp = cache_;
      do {
        out_.push_back(uint8_t(temp + carry));
        temp = 0xFF;
      } while (--cache_size_ != 0);
      cache_ = uint8_t(uint32_t(low_) >> 24);
    }
    ++cache_size_;
    low_ = uint64_t(uint32_t(low_) << 8);
  }
  std::vector<uint8_t> out_;
  uint64_t low_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint8_t cache_ = 0;
  uint64_t cache_size_ = 1;
};

// The decoder selects by masks rather than by branches on the decoded bit (the bits of a noisy
// residual or a position difference are close to random, so a branch on them mispredicts about
// half the time), and every member is inlined, so that a decoder local to a function lives in
// registers. Bit for bit the arithmetic and the model states of RangeEncoder's decisions.
class RangeDecoder {
 public:
  RangeDecoder(const uint8_t* p, size_t n) : p_(p), end_(p + n) {
    for (int i = 0; i < 5; ++i) code_ = (code_ << 8) | next();
    if (n < 5 || p[0] != 0) over_ = kSlack + 1;  // the encoder's first byte is always 0
  }
  UVC_CODER_INLINE int decode(Bit& b) {
    const uint32_t p = b.p;
    const uint32_t bound = (range_ >> kProbBits) * p;
    const uint32_t bit = code_ >= bound;
    const uint32_t mask = 0u - bit;
    code_ -= bound & mask;
    range_ = bound + ((range_ - 2 * bound) & mask);  // bit ? range - bound : bound (mod 2^32)
    b.update_masked(p, mask);
    if (range_ < kTop) {  // at most twice: a decision keeps at least kPMin / kOne of the range
      range_ <<= 8;
      code_ = (code_ << 8) | next();
      if (range_ < kTop) {
        range_ <<= 8;
        code_ = (code_ << 8) | next();
      }
    }
    return int(bit);
  }
  // n raw bits (n <= 24), most significant first.
  UVC_CODER_INLINE uint32_t decode_direct(int n) {
    uint32_t v = 0;
    for (int i = 0; i < n; ++i) {
      range_ >>= 1;
      const uint32_t bit = code_ >= range_;
      code_ -= range_ & (0u - bit);
      v = (v << 1) | bit;
      if (range_ < kTop) {  // once at most: range_ was at least kTop before the halving
        range_ <<= 8;
        code_ = (code_ << 8) | next();
      }
    }
    return v;
  }
  // False once the stream has been read past its end by more than the encoder's flush allows.
  bool ok() const { return over_ <= kSlack; }

 private:
  UVC_CODER_INLINE uint32_t next() {
    if (p_ < end_) return *p_++;
    ++over_;
    return 0;
  }
  const uint8_t* p_;
  const uint8_t* end_;
  uint32_t code_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  int over_ = 0;
};

// floor(log2(a)), a >= 1: an integer's Elias-gamma class (the clouds' coder and token stripes).
inline int magnitude_class(uint64_t a) {
#if defined(__GNUC__) || defined(__clang__)
  return 63 - __builtin_clzll(a);
#else
  int e = 0;
  while ((a >> 1 >> e) != 0) ++e;
  return e;
#endif
}

// Signed integers as: zero flag, sign, Elias-gamma class of |r| (unary, adaptive), the class's top
// mantissa bit adaptive and the rest raw. One model per context.
constexpr int kMaxClass = 30;  // |r| < 2^31
struct IntModel {
  Bit zero, sign, cls[kMaxClass + 1], top[kMaxClass + 1];
};

// known_nonzero: the caller knows r != 0 (the zero flag is not coded).
inline void encode_int(RangeEncoder& rc, IntModel& m, int64_t r, bool known_nonzero = false) {
  if (!known_nonzero) rc.encode(m.zero, r != 0);
  if (r == 0) return;
  rc.encode(m.sign, r < 0);
  const uint64_t a = uint64_t(r < 0 ? -r : r);  // >= 1, < 2^31
  int e = 0;
  while ((a >> (e + 1)) != 0) ++e;
  for (int i = 0; i < e; ++i) rc.encode(m.cls[i], 1);
  if (e < kMaxClass) rc.encode(m.cls[e], 0);
  if (e == 0) return;
  rc.encode(m.top[e], int((a >> (e - 1)) & 1));
  if (e > 1) rc.encode_direct(uint32_t(a & ((uint64_t(1) << (e - 1)) - 1)), e - 1);
}

// The part of decode_int after a nonzero flag (kept out of line: most integers are zero).
bool decode_int_nonzero(RangeDecoder& rd, IntModel& m, int64_t& r);

// Returns false (and 0) on a class past kMaxClass, which the encoder never writes.
UVC_CODER_INLINE bool decode_int(RangeDecoder& rd, IntModel& m, int64_t& r, bool known_nonzero = false) {
  r = 0;
  if (!known_nonzero && !rd.decode(m.zero)) return true;
  return decode_int_nonzero(rd, m, r);
}

#if defined(__GNUC__)
__attribute__((noinline))
#endif
inline bool decode_int_nonzero(RangeDecoder& rd, IntModel& m, int64_t& r) {
  const bool neg = rd.decode(m.sign);
  int e = 0;
  while (e < kMaxClass && rd.decode(m.cls[e])) ++e;
  uint64_t a = 1;
  if (e > 0) {
    a = (uint64_t(1) << e) | (uint64_t(rd.decode(m.top[e])) << (e - 1));
    if (e > 1) a |= rd.decode_direct(e - 1);
  }
  r = neg ? -int64_t(a) : int64_t(a);
  return true;
}

// Neighbourhood activity (a sum of residual magnitudes) to one of kBuckets context classes.
constexpr int kBuckets = 12;
inline int bucket(uint32_t activity) {
  // Bucket b holds activities from kEdges[b - 1] (1, 2, 3, 5, 7, 10, 14, 20, 30, 48, 80) on.
  static constexpr uint8_t kTable[80] = {0, 1, 2, 3, 3, 4, 4, 5, 5, 5, 6, 6, 6, 6, 7, 7, 7, 7, 7, 7,
                                         8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9,
                                         9, 9, 9, 9, 9, 9, 9, 9, 10, 10, 10, 10, 10, 10, 10, 10, 10, 10, 10, 10,
                                         10, 10, 10, 10, 10, 10, 10, 10, 10, 10, 10, 10, 10, 10, 10, 10, 10, 10, 10, 10};
  return activity < 80 ? kTable[activity] : kBuckets - 1;
}

}  // namespace uvc::detail::image
