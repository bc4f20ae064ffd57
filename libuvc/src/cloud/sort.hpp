// Sorting of (key, index) pairs by key, ties in their given order: a least-significant-digit radix
// sort, 11 bits a pass, skipping the passes where every key has the same digit (grid keys use a
// few bands of their 64 bits). One read of the keys counts the digits of every pass. Where the
// indices ascend, as every caller builds them, the result is std::sort's order of the pairs, in a
// fraction of its time.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace uvc::detail::cloud {

inline uint64_t sort_key(const std::pair<uint64_t, uint32_t>& e) { return e.first; }
inline uint64_t sort_key(uint64_t k) { return k; }

// T: std::pair<uint64_t, uint32_t> (by its first) or uint64_t.
template <class T>
void sort_by_key(std::vector<T>& v) {
  constexpr int kBits = 11, kPasses = (64 + kBits - 1) / kBits;
  constexpr size_t kDigits = size_t(1) << kBits;
  const size_t n = v.size();
  if (n < 2) return;
  std::vector<uint32_t> count(kPasses * kDigits, 0u);
  for (const T& e : v) {
    const uint64_t k = sort_key(e);
    for (int p = 0; p < kPasses; ++p) ++count[size_t(p) * kDigits + ((k >> (p * kBits)) & (kDigits - 1))];
  }
  std::vector<T> tmp;
  for (int p = 0; p < kPasses; ++p) {
    uint32_t* c = count.data() + size_t(p) * kDigits;
    const int shift = p * kBits;
    if (c[(sort_key(v[0]) >> shift) & (kDigits - 1)] == n) continue;  // one digit: nothing moves
    uint32_t sum = 0;
    for (size_t d = 0; d < kDigits; ++d) {
      const uint32_t here = c[d];
      c[d] = sum;
      sum += here;
    }
    if (tmp.empty()) tmp.resize(n);
    for (const T& e : v) tmp[c[(sort_key(e) >> shift) & (kDigits - 1)]++] = e;
    v.swap(tmp);
  }
}

}  // namespace uvc::detail::cloud
