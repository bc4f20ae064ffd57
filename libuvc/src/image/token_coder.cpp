// Token tables and the token stripe's rANS stream (docs/image-codec.md, "Token stripes").
#include "image/token_coder.hpp"

#include <algorithm>
#include <cmath>

namespace uvc::detail::image {

namespace {
constexpr int kLastBits = 7;  // an integer table's largest token, 0..122
constexpr int kLenBits = 4;   // a frequency's bit length, 1..12 (0: the token that takes the rest)
constexpr int kKeepBits = 4;  // the bits kept below a frequency's top bit, 0..11

// A frequency of bit length len (1..12) with `keep` bits kept below its top bit: the bits it
// drops, and its value from the kept ones (the dropped bits zero).
int dropped_bits(int len, int keep) { return std::max(0, len - 1 - keep); }
uint32_t kept_value(int len, int keep, uint32_t kept) { return ((1u << (len - 1 - dropped_bits(len, keep))) | kept) << dropped_bits(len, keep); }
int bit_length(uint32_t v) { return magnitude_class(v) + 1; }  // v >= 1
}  // namespace

bool read_flag_table(RawBits& b, FlagTable& t, const FlagTable* prev) {
  t = FlagTable();
  if (!b.get(1)) return b.ok();
  if (b.get(1)) {  // the previous table
    if (!prev) return false;
    t = *prev;
    return b.ok();
  }
  t.f0 = b.get(12);
  t.absent = 0;
  return b.ok() && t.f0 >= kTokenTotal - kTokenMaxFreq && t.f0 <= kTokenMaxFreq;
}

void clear_int_table(IntTable& t) {  // the default table: token 0 4088, token 1 8
  t.cum[0] = 0;
  for (int k = 1; k <= kTokens; ++k) t.cum[k] = uint16_t(k == 1 ? kTokenMaxFreq : kTokenTotal);
  for (uint32_t j = 0; j < kTokenTotal / 16; ++j) t.coarse[j] = uint8_t(16 * j >= kTokenMaxFreq);
  t.absent = 1;
}

bool read_int_table(RawBits& b, IntTable& t, const IntTable* prev) {
  clear_int_table(t);
  if (!b.get(1)) return b.ok();
  if (b.get(1)) {  // the previous table
    if (!prev) return false;
    t = *prev;
    return b.ok();
  }
  const int last = int(b.get(kLastBits));
  if (last >= kTokens) return false;
  bool used[kTokens] = {};
  used[last] = true;
  for (int k = 0; k < last; ++k) used[k] = b.get(1) != 0;
  const int keep = int(b.get(kKeepBits));
  if (keep > 11) return false;
  uint32_t f[kTokens] = {}, sum = 0;
  int rest = -1;  // the token whose frequency is what the others leave
  for (int k = 0; k <= last; ++k) {
    if (!used[k]) continue;
    const int len = int(b.get(kLenBits));
    if (len == 0) {
      if (rest >= 0) return false;
      rest = k;
      continue;
    }
    if (len > 12) return false;
    f[k] = kept_value(len, keep, b.get(len - 1 - dropped_bits(len, keep)));
    sum += f[k];
    if (f[k] > kTokenMaxFreq || sum >= kTokenTotal) return false;
  }
  if (rest < 0 || !b.ok()) return false;
  f[rest] = kTokenTotal - sum;
  if (f[rest] > kTokenMaxFreq) return false;
  t.cum[0] = 0;
  for (int k = 0; k < kTokens; ++k) t.cum[k + 1] = uint16_t(t.cum[k] + f[k]);
  // coarse[j]: the token whose interval holds slot 16 j (the first non-empty one there).
  int k = 0;
  for (uint32_t j = 0; j < kTokenTotal / 16; ++j) {
    while (16 * j >= t.cum[k + 1]) ++k;
    t.coarse[j] = uint8_t(k);
  }
  t.absent = 0;
  return true;
}

uint64_t token_reciprocal(uint32_t f) {
  static const std::vector<uint64_t> m = [] {
    std::vector<uint64_t> t(kTokenTotal + 1, 0);
    for (uint64_t v = 1; v <= kTokenTotal; ++v) t[v] = ((uint64_t(1) << 44) + v - 1) / v;
    return t;
  }();
  return m[f];
}

const TokenMeaning& token_meaning() {
  static const TokenMeaning m = [] {
    TokenMeaning t{};
    t.base[0] = 0, t.base[1] = t.base[2] = 1, t.neg[2] = 1;
    for (int k = 3; k < kTokens; ++k) {
      const int u = k - 3, e = u / 4 + 1;
      t.base[k] = int32_t((1u << e) | (uint32_t((u >> 1) & 1) << (e - 1)));
      t.nraw[k] = uint8_t(e - 1);
      t.neg[k] = uint8_t(u & 1);
    }
    return t;
  }();
  return m;
}

// log2(f) for the frequencies 0..4096 (0 for 0, never used): the cost of a token of frequency f
// is 12 - log2(f) bits.
const double* log2_table() {
  static const std::vector<double> t = [] {
    std::vector<double> v(kTokenTotal + 1, 0.0);
    for (uint32_t f = 1; f <= kTokenTotal; ++f) v[f] = std::log2(double(f));
    return v;
  }();
  return t.data();
}

IntTableChoice choose_int_table(const uint32_t* counts) {
  uint64_t n = 0;
  int top = 0, last = 0, used[kTokens], nused = 0;
  for (int s = 0; s < kTokens; ++s) {
    n += counts[s];
    if (counts[s] > counts[top]) top = s;
    if (counts[s]) last = s, used[nused++] = s;
  }
  // One token seen: a neighbour takes the 8 the cap leaves.
  const int spare = nused == 1 ? (top + 1 < kTokens ? top + 1 : top - 1) : -1;
  if (spare >= 0) used[nused++] = spare;
  last = std::max(last, spare);
  const double* lg = log2_table();
  IntTableChoice best;
  double best_cost = HUGE_VAL;
  for (int keep = 0; keep <= 11; ++keep) {
    IntTableChoice c;
    c.keep = keep, c.rest = top, c.last = last;
    uint32_t sum = 0;
    double table_bits = 1 + kLastBits + last + kKeepBits + kLenBits;  // present, last, used, keep, the rest's length
    int largest = -1;  // the most frequent token besides the rest
    for (int u = 0; u < nused; ++u) {
      const int s = used[u];
      if (s == top) continue;
      // the representable value nearest to the count's share (at least 1)
      const double want = std::max(1.0, double(counts[s]) * kTokenTotal / double(n));
      uint32_t v = uint32_t(std::min(4088.0, std::floor(want)));
      v = std::max<uint32_t>(1, v);
      int len = bit_length(v);
      const uint32_t lo = kept_value(len, keep, (v >> dropped_bits(len, keep)) & ((1u << (len - 1 - dropped_bits(len, keep))) - 1));
      const uint32_t step = 1u << dropped_bits(len, keep);
      const uint32_t hi = lo + step;  // representable too: the same length, or a power of two
      v = hi <= kTokenMaxFreq && double(hi) - want < want - double(lo) ? hi : lo;
      c.f[s] = v;
      sum += v;
      table_bits += kLenBits + (bit_length(v) - 1 - dropped_bits(bit_length(v), keep));
      if (largest < 0 || counts[s] > counts[largest]) largest = s;
    }
    if (sum < kTokenTotal - kTokenMaxFreq) {  // the rest would pass the cap: the largest other takes more
      const uint32_t v = c.f[largest] + (kTokenTotal - kTokenMaxFreq - sum);
      int len = bit_length(v);
      uint32_t r = kept_value(len, keep, (v >> dropped_bits(len, keep)) & ((1u << (len - 1 - dropped_bits(len, keep))) - 1));
      if (r < v) r += 1u << dropped_bits(len, keep);  // rounded up
      table_bits += (bit_length(r) - 1 - dropped_bits(bit_length(r), keep)) - (bit_length(c.f[largest]) - 1 - dropped_bits(bit_length(c.f[largest]), keep));
      sum += r - c.f[largest];
      c.f[largest] = r;
    }
    if (sum >= kTokenTotal) continue;
    c.f[top] = kTokenTotal - sum;
    double bits = table_bits;
    for (int u = 0; u < nused; ++u) bits += double(counts[used[u]]) * (kTokenScale - lg[c.f[used[u]]]);
    if (bits < best_cost) best_cost = bits, best = c, best.bits = bits;
  }
  return best;
}

std::vector<uint8_t> TokenWriter::finish() {
  const size_t contexts = size_t(flags_) + size_t(ints_);
  // Tables: frequencies and cumulative frequencies per context (empty for unused ones).
  std::vector<uint32_t> freq(counts_.size(), 0), cum(counts_.size(), 0);
  BitWriter& bits = head_;  // the tables and the mantissas follow the head
  constexpr size_t kNone = ~size_t(0);
  size_t prev_flag = kNone, prev_int = kNone;  // where the previous tables of each kind are in freq
  for (size_t id = 0; id < contexts; ++id) {
    const bool is_flag = id < size_t(flags_);
    const size_t base = is_flag ? id * 2 : int_slot(uint32_t(id));
    const int n = is_flag ? 2 : kTokens;
    uint64_t seen = 0;
    for (int s = 0; s < n; ++s) seen += counts_[base + size_t(s)];
    bits.put(seen != 0, 1);
    if (!seen) continue;
    // Coded with the previous table of its kind where that costs no more than a table of its own.
    const uint32_t* cnt = &counts_[base];
    const double* lg = log2_table();
    auto coding_bits = [&](const uint32_t* f) {
      double bits = 0;
      for (int s = 0; s < n; ++s)
        if (cnt[s]) {
          if (!f[s]) return HUGE_VAL;
          bits += double(cnt[s]) * (kTokenScale - lg[f[s]]);
        }
      return bits;
    };
    size_t& prev = is_flag ? prev_flag : prev_int;
    if (is_flag) {
      const std::vector<uint64_t> c(cnt, cnt + 2);
      std::vector<uint32_t> f = normalize_frequencies(c);
      const int top = f[1] > f[0];  // the cap: at most 4088 each
      if (f[top] > kTokenMaxFreq) f[1 - top] += f[top] - kTokenMaxFreq, f[top] = kTokenMaxFreq;
      const bool reuse = prev != kNone && coding_bits(&freq[prev]) <= 12 + coding_bits(f.data());
      bits.put(reuse, 1);
      if (reuse) {
        freq[base] = freq[prev], freq[base + 1] = freq[prev + 1];
      } else {
        freq[base] = f[0], freq[base + 1] = f[1];
        bits.put(f[0], 12);
      }
      cum[base] = 0, cum[base + 1] = freq[base];
      prev = base;
      continue;
    }
    const IntTableChoice t = choose_int_table(cnt);
    const bool reuse = prev != kNone && coding_bits(&freq[prev]) <= t.bits;
    bits.put(reuse, 1);
    const uint32_t* f = reuse ? &freq[prev] : t.f;
    uint32_t c = 0;
    for (int s = 0; s < kTokens; ++s) freq[base + size_t(s)] = f[s], cum[base + size_t(s)] = c, c += f[s];
    prev = base;
    if (reuse) continue;
    bits.put(uint64_t(t.last), kLastBits);
    for (int s = 0; s < t.last; ++s) bits.put(t.f[s] != 0, 1);
    bits.put(uint64_t(t.keep), kKeepBits);
    for (int s = 0; s <= t.last; ++s) {
      if (!t.f[s]) continue;
      if (s == t.rest) {
        bits.put(0, kLenBits);
        continue;
      }
      const int len = bit_length(t.f[s]), drop = dropped_bits(len, t.keep);
      bits.put(uint64_t(len), kLenBits);
      bits.put((t.f[s] >> drop) & ((1u << (len - 1 - drop)) - 1), len - 1 - drop);
    }
  }
  // The mantissas after the tables.
  const uint64_t raw_bits = raw_.bits();
  const std::vector<uint8_t> rb = raw_.finish();
  for (uint64_t k = 0; k < raw_bits; k += 8) bits.put(rb[size_t(k / 8)], int(std::min<uint64_t>(8, raw_bits - k)));

  // rANS, backwards, so that the decoder reads forwards: the final state, then the words the
  // encoder emitted, last first.
  std::vector<uint16_t> rev;
  rev.reserve(syms_.size() / 4 + 16);
  uint32_t x = kTokenLow;
  for (size_t k = syms_.size(); k-- > 0;) {
    const uint32_t i = syms_[k];
    const uint32_t f = freq[i];
    const uint64_t x_max = uint64_t((kTokenLow >> kTokenScale) << 16) * f;  // 2^20 f
    if (x >= x_max) rev.push_back(uint16_t(x)), x >>= 16;
    const uint32_t q = divide_by_reciprocal(x, token_reciprocal(f));
    x = (q << kTokenScale) + (x - q * f) + cum[i];
  }
  std::vector<uint8_t> out;
  out.push_back(kTokenStripeMarker);
  put_varint(out, 4 + 2 * rev.size());
  for (int k = 0; k < 4; ++k) out.push_back(uint8_t(x >> (8 * k)));
  for (size_t k = rev.size(); k-- > 0;) out.push_back(uint8_t(rev[k])), out.push_back(uint8_t(rev[k] >> 8));
  const std::vector<uint8_t> tail = bits.finish();
  out.insert(out.end(), tail.begin(), tail.end());
  return out;
}

}  // namespace uvc::detail::image
