// The 8-bit lattice path's linear predictor in 16-bit lanes: its sums (below) and the encoder's
// least-squares fit of its taps (PairGram, further below).
//
// The sums (lattice.cpp, docs/image-codec.md "The linear predictor") come from rows kept as 16-bit
// planes: with SSE2, the 9 neighbours of a channel are two
// loads (NW N NE NEE of the row above, NNW NN NNE of the one above it; WW W of the pixel's row)
// and each channel's taps two multiply-adds of 8 lanes (pmaddwd), where the pixel loop would take
// 46 scalar products. Exact: a tap is a 16-bit integer and a value at most 255, so a product is
// below 2^23 and the 18 of a channel below 2^28; the 32-bit sums equal the 64-bit ones, and the
// bias is added in 64 bits as the scalar sum adds it. 16-bit stripes (values to 65535) keep the
// scalar sum.
#pragma once

#include "image/stripe.hpp"

#include <cstdint>
#include <cstring>

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#define UVC_LINEAR_SSE2 1
#endif

namespace uvc::detail::image {

// The taps in lane order: row above [NW N NE NEE], two above [NNW NN NNE, 0], the pixel's row
// [WW W, 0 ...] (indices into a channel's 9 taps: W 0, N 1, NW 2, NE 3, WW 4, NN 5, NEE 6, NNW 7, NNE 8).
struct LinearLanes {
  alignas(16) int16_t above[3][2][8] = {};  // [output channel][own channel, other channel]
  alignas(16) int16_t row[3][2][8] = {};
  int64_t bias[3] = {};
};

inline void make_lanes(const LinearCoefs& lc, LinearLanes& l) {
  static constexpr int kAbove[8] = {2, 1, 3, 6, 7, 5, 8, -1}, kRow[8] = {4, 0, -1, -1, -1, -1, -1, -1};
  l = LinearLanes();
  for (int c = 0; c < 3; ++c) {
    for (int block = 0; block < (c < 2 ? 2 : 1); ++block)
      for (int j = 0; j < 8; ++j) {
        l.above[c][block][j] = kAbove[j] < 0 ? 0 : int16_t(lc.tap[c][9 * block + kAbove[j]]);
        l.row[c][block][j] = kRow[j] < 0 ? 0 : int16_t(lc.tap[c][9 * block + kRow[j]]);
      }
    l.bias[c] = lc.bias[c];
  }
}

// Three rows of 16-bit planes per channel, the current one at row % 3 (as RowWindow).
class U8Planes {
 public:
  explicit U8Planes(uint32_t w) {
    for (auto& r : v_)
      for (auto& c : r) c.assign(w, 0);
  }
  struct View {
    int16_t* cur[3];
    const int16_t* prev[3];
    const int16_t* prev2[3];
  };
  View at(uint32_t row) {
    View v{};
    for (int c = 0; c < 3; ++c) {
      v.cur[c] = v_[row % 3][c].data();
      v.prev[c] = row < 1 ? nullptr : v_[(row + 2) % 3][c].data();
      v.prev2[c] = row < 2 ? nullptr : v_[(row + 1) % 3][c].data();
    }
    return v;
  }

 private:
  std::vector<int16_t> v_[3][3];
};

// acc[c]: the bias plus channel c's taps on its own channel's neighbours and, for x and y, on the
// other's, at pixel x (2 <= x, x + 2 < width, two rows above in the stripe): linear_sum's values.
// Without SSE2, lane by lane (the tests hold both to the scalar definition).
inline void linear_sums_u8_portable(const LinearLanes& l, const U8Planes::View& r, uint32_t x, int64_t acc[3]) {
  for (int c = 0; c < 3; ++c) {
    int64_t s = l.bias[c];
    for (int block = 0; block < (c < 2 ? 2 : 1); ++block) {
      const int ch = block == 0 ? c : 1 - c;
      for (int j = 0; j < 4; ++j) s += int64_t(l.above[c][block][j]) * r.prev[ch][x - 1 + j];
      for (int j = 0; j < 3; ++j) s += int64_t(l.above[c][block][4 + j]) * r.prev2[ch][x - 1 + j];
      for (int j = 0; j < 2; ++j) s += int64_t(l.row[c][block][j]) * r.cur[ch][x - 2 + j];
    }
    acc[c] = s;
  }
}

UVC_PIXEL_INLINE void linear_sums_u8(const LinearLanes& l, const U8Planes::View& r, uint32_t x, int64_t acc[3]) {
#if defined(UVC_LINEAR_SSE2)
  __m128i above[3], row[3];
  for (int c = 0; c < 3; ++c) {
    above[c] = _mm_unpacklo_epi64(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(r.prev[c] + x - 1)),
                                  _mm_loadl_epi64(reinterpret_cast<const __m128i*>(r.prev2[c] + x - 1)));
    int32_t wv;
    std::memcpy(&wv, r.cur[c] + x - 2, 4);
    row[c] = _mm_cvtsi32_si128(wv);
  }
  const auto lanes = [](const int16_t* t) { return _mm_load_si128(reinterpret_cast<const __m128i*>(t)); };
  for (int c = 0; c < 3; ++c) {
    __m128i s = _mm_add_epi32(_mm_madd_epi16(above[c], lanes(l.above[c][0])), _mm_madd_epi16(row[c], lanes(l.row[c][0])));
    if (c < 2) {
      const int o = 1 - c;
      s = _mm_add_epi32(s, _mm_add_epi32(_mm_madd_epi16(above[o], lanes(l.above[c][1])), _mm_madd_epi16(row[o], lanes(l.row[c][1]))));
    }
    s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0x4E));
    s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0xB1));
    acc[c] = l.bias[c] + int64_t(_mm_cvtsi128_si32(s));
  }
#else
  linear_sums_u8_portable(l, r, x, acc);
#endif
}

// The encoder's fit (fit_linear) on 8-bit stripes: the Gram sums of N features, each an offset in
// -255..255, two samples at a time. With SSE2 a register holds four features' pairs (u_j of the
// first sample, of the second) and one multiply-add against feature i's pair broadcast gives four
// entries' u_i u_j + u_i' u_j' (pmaddwd), where the double loop takes a multiply and an add per
// entry and sample. The 32-bit sums are flushed to 64 bits every kFlush pairs (an entry gains at
// most 2 * 255^2 = 130050 a pair). Exact: the double sums are the same integers (products below
// 2^16, sums far below 2^53), in any order.
template <int N>
class PairGram {
 public:
  // One sample's features.
  void add(const int16_t* u) {
    std::memcpy(have_first_ ? second_ : first_, u, N * sizeof(int16_t));
    have_first_ = !have_first_;
    if (!have_first_) pair(first_, second_);
  }
  // The sums, out[i][j] = sum over samples of u_i u_j.
  void finish(double (&out)[N][N]) {
    if (have_first_) {
      const int16_t zero[kPad] = {};
      pair(first_, zero);
      have_first_ = false;
    }
    flush();
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) out[i][j] = double(sum_[i][j]);
  }

 private:
  static constexpr int kBlocks = (N + 3) / 4, kPad = 4 * kBlocks;
  static constexpr int kFlush = 8192;  // 8192 * 130050 < 2^31

  void pair(const int16_t* a, const int16_t* b) {
#if defined(UVC_LINEAR_SSE2)
    alignas(16) int16_t lanes[2 * kPad];
    for (int j = 0; j < kPad; ++j) lanes[2 * j] = a[j], lanes[2 * j + 1] = b[j];
    __m128i v[kBlocks];
    for (int k = 0; k < kBlocks; ++k) v[k] = _mm_load_si128(reinterpret_cast<const __m128i*>(lanes + 8 * k));
    for (int i = 0; i < N; ++i) {
      int32_t pi;
      std::memcpy(&pi, lanes + 2 * i, 4);
      const __m128i bi = _mm_set1_epi32(pi);
      for (int k = 0; k < kBlocks; ++k) {
        __m128i* acc = reinterpret_cast<__m128i*>(acc_[i] + 4 * k);
        _mm_store_si128(acc, _mm_add_epi32(_mm_load_si128(acc), _mm_madd_epi16(bi, v[k])));
      }
    }
#else
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) acc_[i][j] += int32_t(a[i]) * a[j] + int32_t(b[i]) * b[j];
#endif
    if (++pairs_ == kFlush) flush();
  }
  void flush() {
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) sum_[i][j] += acc_[i][j], acc_[i][j] = 0;
    pairs_ = 0;
  }

  alignas(16) int32_t acc_[N][kPad] = {};
  int64_t sum_[N][N] = {};
  int16_t first_[kPad] = {}, second_[kPad] = {};  // a pair's samples (lanes past N stay 0)
  bool have_first_ = false;                       // first_ waits for its second
  int pairs_ = 0;
};

}  // namespace uvc::detail::image
