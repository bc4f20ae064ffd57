#include "internal/entropy.hpp"

#include <algorithm>
#include <cstring>

namespace uvc::detail {

std::vector<uint32_t> normalize_frequencies(const std::vector<uint64_t>& counts) {
  uint64_t total = 0;
  for (uint64_t c : counts) total += c;
  std::vector<uint32_t> f(counts.size(), 0);
  if (total == 0) return f;
  int64_t sum = 0;
  size_t largest = 0;
  for (size_t s = 0; s < counts.size(); ++s) {
    if (!counts[s]) continue;
    const uint64_t v = std::max<uint64_t>(1, (counts[s] * kRansTotal + total / 2) / total);
    f[s] = uint32_t(v);
    sum += int64_t(v);
    if (counts[s] > counts[largest]) largest = s;
  }
  // Give the rounding difference to the largest symbols, never taking one below 1.
  while (sum != int64_t(kRansTotal)) {
    if (sum < int64_t(kRansTotal)) {
      f[largest] += uint32_t(int64_t(kRansTotal) - sum);
      sum = kRansTotal;
    } else {
      // take from the symbol with the largest frequency above 1
      size_t best = largest;
      for (size_t s = 0; s < f.size(); ++s)
        if (f[s] > f[best]) best = s;
      const int64_t take = std::min<int64_t>(sum - int64_t(kRansTotal), int64_t(f[best]) - 1);
      f[best] -= uint32_t(take);
      sum -= take;
    }
  }
  return f;
}

std::vector<uint8_t> rans_encode(const std::vector<uint8_t>& symbols, const std::vector<uint32_t>& freq) {
  uint32_t cum[kMaxSymbols + 1] = {0};
  for (size_t s = 0; s < freq.size(); ++s) cum[s + 1] = cum[s] + freq[s];
  // Encode backwards into a buffer filled from its end, so the decoder reads forwards.
  std::vector<uint8_t> buf(symbols.size() * 2 + 16);
  size_t pos = buf.size();
  uint32_t x = kRansLow;
  for (size_t k = symbols.size(); k-- > 0;) {
    const uint32_t s = symbols[k], f = freq[s];
    const uint32_t x_max = ((kRansLow >> kRansProbBits) << 8) * f;  // keeps the state below 2^31 after the step
    while (x >= x_max) {
      if (pos == 0) {  // grow at the front
        const size_t extra = buf.size();
        buf.insert(buf.begin(), extra, 0);
        pos += extra;
      }
      buf[--pos] = uint8_t(x);
      x >>= 8;
    }
    x = ((x / f) << kRansProbBits) + (x % f) + cum[s];
  }
  // The final state, most significant byte first (the decoder shifts bytes in).
  for (int b = 0; b < 4; ++b) {
    if (pos == 0) {
      const size_t extra = buf.size();
      buf.insert(buf.begin(), extra, 0);
      pos += extra;
    }
    buf[--pos] = uint8_t(x >> (8 * b));
  }
  return std::vector<uint8_t>(buf.begin() + long(pos), buf.end());
}

RansDecoder::RansDecoder(const std::vector<uint32_t>& freq, const uint8_t* p, size_t n) : p_(p), end_(p + n) {
  uint32_t c = 0;
  std::memset(freq_, 0, sizeof freq_);
  for (size_t s = 0; s < freq.size() && s < size_t(kMaxSymbols); ++s) {
    freq_[s] = freq[s];
    cum_[s] = c;
    for (uint32_t k = 0; k < freq[s] && c + k < kRansTotal; ++k) slot_symbol_[c + k] = uint8_t(s);
    c += freq[s];
  }
  if (c != kRansTotal || n < 4) {
    ok_ = false;
    return;
  }
  x_ = 0;
  for (int b = 0; b < 4; ++b) x_ = (x_ << 8) | *p_++;
  if (x_ < kRansLow || x_ >= (kRansLow << 8)) ok_ = false;
}

}  // namespace uvc::detail
