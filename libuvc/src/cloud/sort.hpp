// Sorting of (key, index) pairs by key, ties in their given order: a least-significant-digit radix
// sort, 11 bits a pass, skipping the passes where every key has the same digit (grid keys use a
// few bands of their 64 bits). Where the indices ascend, as every caller builds them, the result
// is std::sort's order of the pairs, in a fraction of its time.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace uvc::detail::cloud {

inline void sort_by_key(std::vector<std::pair<uint64_t, uint32_t>>& v) {
  constexpr int kBits = 11;
  constexpr size_t kDigits = size_t(1) << kBits;
  const size_t n = v.size();
  if (n < 2) return;
  std::vector<std::pair<uint64_t, uint32_t>> tmp(n);
  std::vector<uint32_t> count(kDigits);
  for (int shift = 0; shift < 64; shift += kBits) {
    std::fill(count.begin(), count.end(), 0u);
    for (const auto& e : v) ++count[(e.first >> shift) & (kDigits - 1)];
    if (count[(v[0].first >> shift) & (kDigits - 1)] == n) continue;  // one digit: nothing moves
    uint32_t sum = 0;
    for (uint32_t& c : count) {
      const uint32_t here = c;
      c = sum;
      sum += here;
    }
    for (const auto& e : v) tmp[count[(e.first >> shift) & (kDigits - 1)]++] = e;
    v.swap(tmp);
  }
}

}  // namespace uvc::detail::cloud
