// The token coder of the lattice path's token stripes (payload version 3, format 1.4;
// docs/image-codec.md, "Token stripes"). The same decisions and integers as the adaptive range
// coder (range_coder.hpp), under the same contexts, but each integer is one token (0, +-1, or
// its Elias-gamma class, top mantissa bit and sign) from a static table the stripe sends, the
// other mantissa bits raw in a separate bit stream; one rANS state (12-bit frequencies, 16-bit
// word renormalization) carries every flag and token. A decoder thus takes one table
// lookup per integer where the adaptive coder takes 3-8 dependent binary decisions.
//
// Every frequency is at most kTokenMaxFreq (4088 of 4096): a symbol costs at least
// -log2(4088 / 4096) = 0.00282 bits, the adaptive coder's floor, so a stripe of n bytes still
// holds at most kMaxDecisionsPerByte * (n + kSlack) pixels (the payload directory's check).
#pragma once

#include "image/range_coder.hpp"
#include "internal/entropy.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace uvc::detail::image {

constexpr int kTokens = 123;  // 0; +1, -1; classes 1..30 times top bit times sign
constexpr uint32_t kTokenScale = 12, kTokenTotal = 1u << kTokenScale;
constexpr uint32_t kTokenMaxFreq = kTokenTotal - 8;
constexpr uint32_t kTokenLow = 1u << 16;  // the rANS state lies in [2^16, 2^32)
constexpr uint8_t kTokenStripeMarker = 1;  // a token stripe's first byte (a range-coder stream's is 0)
constexpr int kTokenPadWords = 8;          // zero words after a stream's end: more than a pixel's symbols

// r -> its token, and the mantissa bits below the top one (n of them) that go raw.
UVC_CODER_INLINE int int_token(int64_t r, uint32_t& raw, int& n) {
  const uint64_t a = uint64_t(r < 0 ? -r : r);
  raw = 0, n = 0;
  if (a <= 1) return a == 0 ? 0 : 1 + (r < 0);
  const int e = magnitude_class(a);  // 1..30
  n = e - 1;
  raw = uint32_t(a & ((uint64_t(1) << n) - 1));
  return 3 + 4 * (e - 1) + 2 * int((a >> n) & 1) + (r < 0);
}
// What a token means: |r| = base + the raw bits (nraw of them), negative or not.
struct TokenMeaning {
  int32_t base[kTokens];
  uint8_t nraw[kTokens];
  uint8_t neg[kTokens];
};
const TokenMeaning& token_meaning();

// ---- decoder ----------------------------------------------------------------------------------

// A flag context's table: the frequency of 0 (1 takes the rest). A context the stripe sent no
// table for (`absent`: it is not used) has the default one, f0 = 4088, so that the decoder needs
// no test for it.
struct FlagTable {
  uint32_t f0 = kTokenMaxFreq;
  uint32_t absent = 1;
};
// An integer context's table: cumulative frequencies over all tokens (unused ones are empty), and
// for each 16 slots the token holding the first of them. Absent, the default: token 0 4088, token 1 8.
struct IntTable {
  uint16_t cum[kTokens + 1];
  uint8_t coarse[kTokenTotal / 16];
  uint32_t absent;
};

// LSB-first bits, 32 at a time at most; past the end it reads zeros. A refill loads 8 bytes at
// once where 8 are left (the bits past those it takes are loaded again, the same, by the next).
class RawBits {
 public:
  RawBits(const uint8_t* p, size_t n) : p_(p), end_(p + n), bits_(uint64_t(n) * 8) {}
  UVC_CODER_INLINE uint32_t get(int n) {  // n <= 32
    if (fill_ < n) refill();
    const uint32_t v = uint32_t(buf_ & ((uint64_t(1) << n) - 1));
    buf_ >>= n;
    fill_ -= n;
    return v;
  }
  // Every bit read but the zero padding of the last byte, and none past the end.
  bool at_end() const {
    const uint64_t pos = loaded_ - uint64_t(fill_);
    return pos <= bits_ && (pos + 7) / 8 * 8 == bits_ && buf_ == 0;
  }
  bool ok() const { return loaded_ - uint64_t(fill_) <= bits_; }  // nothing read past the end

 private:
  void refill() {
    if (end_ - p_ >= 8) {
      uint64_t w;
      std::memcpy(&w, p_, 8);  // little-endian hosts (libuvc's platforms; the build checks)
      buf_ |= w << fill_;
      const int bytes = (63 - fill_) >> 3;
      p_ += bytes, fill_ += 8 * bytes, loaded_ += uint64_t(8 * bytes);
      return;
    }
    while (fill_ <= 56) {
      buf_ |= uint64_t(p_ < end_ ? *p_++ : 0) << fill_;
      fill_ += 8, loaded_ += 8;
    }
  }
  const uint8_t* p_;
  const uint8_t* end_;
  uint64_t bits_, loaded_ = 0;
  uint64_t buf_ = 0;
  int fill_ = 0;
};

// The rANS state x lies in [2^16, 2^32); after each symbol, below 2^16 it takes one 16-bit word
// (little-endian). The words are read from a copy with zero words after its end (TokenStream), so
// that the renormalization needs no branch and no test: a damaged stream reads zeros past the end,
// which ok() catches once a pixel and finished() at the end. The decoder is a few scalars, for
// the compiler to keep in registers.
class TokenStream {
 public:
  // bytes: the rANS stream: the initial state (u32, little-endian), then the words; false if it
  // cannot be one (shorter than 4 bytes, an odd count of word bytes, a state below 2^16).
  bool assign(const uint8_t* p, size_t n) {
    if (n < 4 || (n - 4) % 2 != 0) return false;
    x0_ = uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
    words_.assign(p + 4, p + n);
    words_.resize(words_.size() + 2 * kTokenPadWords + 2, 0);
    return x0_ >= kTokenLow;
  }
  uint32_t x0() const { return x0_; }
  const uint8_t* begin() const { return words_.data(); }
  const uint8_t* end() const { return words_.data() + words_.size() - 2 * kTokenPadWords - 2; }

 private:
  std::vector<uint8_t> words_;
  uint32_t x0_ = 0;
};

class TokenDecoder {
 public:
  TokenDecoder(const TokenStream& s, const RawBits& raw)
      : w_(s.begin()), end_(s.end()), raw_(raw), meaning_(&token_meaning()), x_(s.x0()) {}
  UVC_CODER_INLINE int flag(const FlagTable& t) {
    const uint32_t slot = x_ & (kTokenTotal - 1);
    const uint32_t bit = slot >= t.f0, mask = 0u - bit;
    const uint32_t f = t.f0 ^ ((t.f0 ^ (kTokenTotal - t.f0)) & mask), c = t.f0 & mask;  // by masks: no branch on the bit
    x_ = f * (x_ >> kTokenScale) + slot - c;
    renorm();
    return int(bit);
  }
  UVC_CODER_INLINE int token(const IntTable& t) {
    const uint32_t slot = x_ & (kTokenTotal - 1);
    uint32_t i = t.coarse[slot >> 4];
    while (slot >= t.cum[i + 1]) ++i;
    x_ = uint32_t(t.cum[i + 1] - t.cum[i]) * (x_ >> kTokenScale) + slot - t.cum[i];
    renorm();
    return int(i);
  }
  UVC_CODER_INLINE int64_t integer(const IntTable& t) {
    const int k = token(t);
    const int64_t a = int64_t(meaning_->base[k]) + raw_.get(meaning_->nraw[k]);
    const int64_t neg = meaning_->neg[k];
    return (a ^ -neg) + neg;
  }
  // Every word used and the encoder's initial state reached.
  // The bit stream too: every bit read but the last byte's zero padding.
  bool finished() const { return w_ == end_ && x_ == kTokenLow && raw_.at_end(); }
  // The words read stay within the padding: true while at most kTokenPadWords past the end, which
  // a caller checks once a pixel (a pixel reads at most 6 symbols).
  UVC_CODER_INLINE bool ok() const { return w_ <= end_ + 2 * kTokenPadWords; }

 private:
  UVC_CODER_INLINE void renorm() {
    const uint32_t need = x_ < kTokenLow;
    const uint32_t w = uint32_t(w_[0]) | uint32_t(w_[1]) << 8;
    x_ = (x_ << (need << 4)) | (w & (0u - need));  // by a shift of 16 or 0: no branch
    w_ += 2 * need;
  }
  const uint8_t* w_;
  const uint8_t* end_;
  RawBits raw_;
  const TokenMeaning* meaning_;
  uint32_t x_;
};

// Reads one context's table from the bit stream (docs/image-codec.md, "Token tables"); false on
// a table the format does not allow. A context without a table gets the default one.
void clear_int_table(IntTable& t);
// prev: the previous present table of the kind, which a table may say it is (null: none yet).
bool read_flag_table(RawBits& b, FlagTable& t, const FlagTable* prev);
bool read_int_table(RawBits& b, IntTable& t, const IntTable* prev);

// ---- encoder ----------------------------------------------------------------------------------

// Records a stripe's flags and tokens in order (each under its context's id) and writes the
// mantissa bits as they come; finish() sends the tables and the rANS stream.
class TokenWriter {
 public:
  // Contexts 0 .. flags-1 are flags, flags .. flags+ints-1 integers: the order of the tables.
  TokenWriter(int flags, int ints) : flags_(flags), ints_(ints), counts_(size_t(flags) * 2 + size_t(ints) * kTokens, 0) {}
  // Each symbol is kept as its index into counts_ (its context's slots, then its value).
  void flag(uint32_t id, int bit) {
    const uint32_t i = id * 2 + uint32_t(bit);
    syms_.push_back(i);
    ++counts_[i];
  }
  void integer(uint32_t id, int64_t r) {
    uint32_t raw;
    int n;
    const uint32_t i = uint32_t(int_slot(id)) + uint32_t(int_token(r, raw, n));
    syms_.push_back(i);
    ++counts_[i];
    raw_.put(raw, n);
  }
  void reserve(size_t symbols) { syms_.reserve(symbols); }
  BitWriter& head() { return head_; }  // the stripe's own choices, before the tables
  // The stripe's bytes: marker, rANS length, rANS stream, bit stream (head, tables, mantissas).
  // Consumes the writer.
  std::vector<uint8_t> finish();

 private:
  size_t int_slot(uint32_t id) const { return size_t(flags_) * 2 + size_t(id - uint32_t(flags_)) * kTokens; }
  int flags_, ints_;
  std::vector<uint32_t> counts_;
  std::vector<uint32_t> syms_;
  BitWriter head_, raw_;
};

// floor(x / f) for any 32-bit x and f in 1..4096, by a multiply: with m = ceil(2^44 / f) the error
// x (m - 2^44 / f) / 2^44 < 2^-12 <= 1 / f never carries past the next integer (tested on every f).
uint64_t token_reciprocal(uint32_t f);  // m, cached for f = 1..4096
UVC_CODER_INLINE uint32_t divide_by_reciprocal(uint32_t x, uint64_t m) {
#if defined(__SIZEOF_INT128__)
  return uint32_t((unsigned __int128)x * m >> 44);
#else
  const uint64_t lo = uint64_t(uint32_t(m)) * x, hi = (m >> 32) * x;  // m < 2^45: two 32 x 32 products
  return uint32_t((hi + (lo >> 32)) >> 12);
#endif
}

// An integer context's table as the encoder sends it (docs/image-codec.md, "Token tables"): the
// frequencies, the token that takes what the others leave (the most frequent), the largest
// token, and the bits kept below each frequency's top bit, chosen for the fewest bits of table
// and tokens together.
struct IntTableChoice {
  uint32_t f[kTokens] = {};
  int rest = 0, last = 0, keep = 11;
  double bits = 0;  // the table's bits and the tokens' under it
};
IntTableChoice choose_int_table(const uint32_t* counts);

}  // namespace uvc::detail::image
