// Entropy coding for the order-free codec: LEB128 varints, an LSB-first raw bit stream, and a
// static rANS coder (Duda 2009; byte-wise renormalization with a 32-bit state, as in Giesen's
// ryg_rans) over a small alphabet with 12-bit frequencies. format/SPEC.md, "Codec 1", defines
// the streams byte for byte. Every reader here is bounds-checked: it never reads past its end
// and reports overruns through ok().
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace uvc::detail {

// ---- varints --------------------------------------------------------------------------------
inline void put_varint(std::vector<uint8_t>& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(uint8_t(v) | 0x80);
    v >>= 7;
  }
  out.push_back(uint8_t(v));
}
inline size_t varint_size(uint64_t v) {
  size_t n = 1;
  while (v >= 0x80) v >>= 7, ++n;
  return n;
}

class ByteReader {
 public:
  ByteReader(const uint8_t* p, size_t n) : p_(p), end_(p + n) {}
  bool ok() const { return ok_; }
  size_t left() const { return size_t(end_ - p_); }
  const uint8_t* pos() const { return p_; }
  uint8_t u8() {
    if (p_ == end_) return fail0();
    return *p_++;
  }
  uint64_t varint() {  // at most 10 bytes, canonical (no redundant trailing zero groups)
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (p_ == end_) return fail0();
      const uint8_t b = *p_++;
      if (shift == 63 && b > 1) return fail0();
      v |= uint64_t(b & 0x7f) << shift;
      if (!(b & 0x80)) {
        if (b == 0 && shift > 0) return fail0();
        return v;
      }
    }
    return fail0();
  }
  const uint8_t* take(uint64_t n) {
    if (n > left()) {
      ok_ = false;
      return nullptr;
    }
    const uint8_t* r = p_;
    p_ += n;
    return r;
  }

 private:
  uint8_t fail0() {
    ok_ = false;
    p_ = end_;
    return 0;
  }
  const uint8_t* p_;
  const uint8_t* end_;
  bool ok_ = true;
};

// ---- raw bits ---------------------------------------------------------------------------------
class BitWriter {
 public:
  void put(uint64_t v, int n) {  // n <= 57
    acc_ |= (n ? (v & ((uint64_t(1) << n) - 1)) : 0) << fill_;
    fill_ += n;
    while (fill_ >= 8) {
      out_.push_back(uint8_t(acc_));
      acc_ >>= 8;
      fill_ -= 8;
    }
  }
  void put_gamma(uint64_t v) {  // Elias gamma of v + 1: (len - 1) zeros, then the bits of v + 1 from the top
    const uint64_t w = v + 1;
    int len = 0;
    while (len < 64 && (w >> len)) ++len;
    put(0, len - 1);
    for (int b = len - 1; b >= 0; --b) put((w >> b) & 1, 1);
  }
  std::vector<uint8_t> finish() {
    if (fill_) out_.push_back(uint8_t(acc_));
    fill_ = 0;
    acc_ = 0;
    return std::move(out_);
  }
  uint64_t bits() const { return out_.size() * 8 + uint64_t(fill_); }

 private:
  std::vector<uint8_t> out_;
  uint64_t acc_ = 0;
  int fill_ = 0;
};

class BitReader {
 public:
  BitReader(const uint8_t* p, size_t n) : p_(p), n_(n) {}
  uint64_t get(int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= uint64_t(bit()) << i;
    return v;
  }
  uint64_t get_fast(int n) {  // n <= 56, when 8 bytes are readable at the current byte
    if ((pos_ >> 3) + 8 > n_) return get(n);
    uint64_t w;
    __builtin_memcpy(&w, p_ + (pos_ >> 3), 8);
    const uint64_t v = (w >> (pos_ & 7)) & (n ? ((uint64_t(1) << n) - 1) : 0);
    pos_ += uint64_t(n);
    return v;
  }
  uint64_t get_gamma() {
    int zeros = 0;
    while (ok_ && bit() == 0)
      if (++zeros > 63) ok_ = false;
    if (!ok_) return 0;
    uint64_t w = 1;
    for (int i = 0; i < zeros; ++i) w = (w << 1) | bit();
    return w - 1;
  }
  uint32_t bit() {
    if (pos_ >= uint64_t(n_) * 8) {
      ok_ = false;
      return 0;
    }
    const uint32_t b = (p_[pos_ >> 3] >> (pos_ & 7)) & 1;
    ++pos_;
    return b;
  }
  bool ok() const { return ok_ && pos_ <= uint64_t(n_) * 8; }
  // All bits consumed but the zero padding of the last byte.
  bool at_end() const {
    if (!ok() || (pos_ + 7) / 8 != n_) return false;
    return (pos_ & 7) == 0 || (p_[pos_ >> 3] >> (pos_ & 7)) == 0;
  }

 private:
  const uint8_t* p_;
  size_t n_;
  uint64_t pos_ = 0;
  bool ok_ = true;
};

// ---- static rANS --------------------------------------------------------------------------------
constexpr int kRansProbBits = 12;
constexpr uint32_t kRansTotal = 1u << kRansProbBits;
constexpr uint32_t kRansLow = 1u << 23;  // state in [2^23, 2^31)
constexpr int kMaxSymbols = 64;

// Scales counts to frequencies summing to kRansTotal, every used symbol at least 1.
std::vector<uint32_t> normalize_frequencies(const std::vector<uint64_t>& counts);

// Encodes symbols (each with frequency > 0) into bytes; the decoder reads them front to back.
std::vector<uint8_t> rans_encode(const std::vector<uint8_t>& symbols, const std::vector<uint32_t>& freq);

class RansDecoder {
 public:
  // freq must sum to kRansTotal (checked by the caller).
  RansDecoder(const std::vector<uint32_t>& freq, const uint8_t* p, size_t n);
  bool ok() const { return ok_; }
  uint32_t next() {
    const uint32_t slot = x_ & (kRansTotal - 1);
    const uint32_t s = slot_symbol_[slot];
    x_ = freq_[s] * (x_ >> kRansProbBits) + slot - cum_[s];
    while (x_ < kRansLow) {
      if (p_ == end_) {
        ok_ = false;
        x_ = kRansLow;
        break;
      }
      x_ = (x_ << 8) | *p_++;
    }
    return s;
  }
  // The stream ends exactly where the encoder started: every byte used, the initial state back.
  bool finished() const { return ok_ && p_ == end_ && x_ == kRansLow; }

 private:
  uint32_t freq_[kMaxSymbols], cum_[kMaxSymbols];
  uint8_t slot_symbol_[kRansTotal];
  const uint8_t* p_;
  const uint8_t* end_;
  uint32_t x_ = kRansLow;
  bool ok_ = true;
};

}  // namespace uvc::detail
