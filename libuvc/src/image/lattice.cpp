// The lattice path (u8 / u16 output, n = 2 v / M - 1): x and y are predicted per channel from the
// decoded neighbours' integer values and their residuals quantized with step 2 delta + 1 (delta 0 is
// lossless in x and y); z is taken from unit length at the decoded x, y (its sign from the
// neighbours) and only a small correction is coded. Near the equator, where unit length says
// little about z, z is predicted like x and y. The encoder checks the angle of the written lattice
// value, tries the cells around, and escapes to the exact lattice value where none passes.
#include "image/linear_u8.hpp"
#include "image/stripe.hpp"
#include "image/token_coder.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

namespace uvc::detail::image {
namespace {

struct Px {
  int32_t v[3] = {0, 0, 0};
  bool valid = false;
};

constexpr int kFrac = 4;
// The fit's sampling in stripes of 2^16 pixels or more (fit_linear).
// Every second row and column: against every pixel, sizes within 0.05 % on bumps, Metal049A and
// Bricks102 (every fourth row and column: up to 0.4 % larger).
constexpr uint32_t kFitRowStep = 2, kFitColStep = 2;

// The quarter context only where the neighbours' residuals are small (activity below 7): there
// the residual is a few units and the rounding edge tells; above, the quarters only split the
// statistics (measured on Metal049A and Bricks102, docs/image-codec.md).
constexpr int kFracBuckets = 5;
UVC_PIXEL_INLINE int frac_ctx(int ba, int f) { return ba < kFracBuckets ? f : 0; }

// The contexts of a lattice stripe, for any coder: F a flag's context, I an integer's (an adaptive
// Bit and IntModel for the range coder, tables for a token stripe, both for the encoder's last run).
template <class F, class I>
struct ModelSet {
  MaskContexts<F> mask;
  // The linear predictor adds the quarter of its rounding cell that x's (y's) unrounded prediction
  // fell in (kFrac): where it sat near a rounding edge, a residual of one towards it is likelier.
  // The other predictors use quarter 0 only.
  F zero[kBuckets][2][kFrac];  // kx = ky = rz = 0, the prediction itself: one decision for most pixels
  F escape[2];
  I x[kBuckets][kFrac];
  I y[kBuckets][5][kFrac];  // by |kx| (0..2); the linear predictor by kx's sign too (-2..2)
  I z[kBuckets];            // a token stripe: two tables each, the second where kx = ky = 0 (rz != 0)
  I ex, ey, ez;
};
using Models = ModelSet<Bit, IntModel>;

// A token stripe's tables in order: the flags (mask, zero, escape), then the integers (x, y, z
// and z where it is known nonzero, the escapes' three); v.flag(F&), v.integer(I&, tables).
template <class M, class V>
void visit_contexts(M& m, V& v) {
  for (auto& b : m.mask.bit) v.flag(b);
  for (auto& a : m.zero)
    for (auto& b : a)
      for (auto& c : b) v.flag(c);
  for (auto& b : m.escape) v.flag(b);
  for (auto& a : m.x)
    for (auto& b : a) v.integer(b, 1);
  for (auto& a : m.y)
    for (auto& b : a)
      for (auto& c : b) v.integer(c, 1);
  for (auto& b : m.z) v.integer(b, 2);
  v.integer(m.ex, 1), v.integer(m.ey, 1), v.integer(m.ez, 1);
}
// How many tables visit_contexts visits, from ModelSet's own shape (one byte a context).
using ContextCount = ModelSet<uint8_t, uint8_t>;
constexpr int kTokenFlags = int(sizeof(ContextCount::mask) + sizeof(ContextCount::zero) + sizeof(ContextCount::escape));
constexpr int kTokenInts = int(sizeof(ContextCount::x) + sizeof(ContextCount::y) + 2 * sizeof(ContextCount::z) + 3);

// ---- the coders the stripe loops run on ---------------------------------------------------------

struct RangeSink {  // trials: the adaptive coder alone
  RangeEncoder rc;
  void flag(Bit& b, int bit) { rc.encode(b, bit); }
  void integer(IntModel& m, int64_t r, bool known_nonzero) { encode_int(rc, m, r, known_nonzero); }
};

// The encoder's last run codes the stripe both ways at once (the pixels' search is shared).
struct DualFlag {
  Bit b;
  uint32_t id = 0;
};
struct DualInt {
  IntModel m;
  uint32_t id[2] = {0, 0};
};
struct DualSink {
  RangeEncoder rc;
  TokenWriter tw{kTokenFlags, kTokenInts};
  void flag(DualFlag& f, int bit) { rc.encode(f.b, bit), tw.flag(f.id, bit); }
  void integer(DualInt& m, int64_t r, bool known_nonzero) {
    encode_int(rc, m.m, r, known_nonzero);
    tw.integer(m.id[known_nonzero], r);
  }
};
struct IdAssigner {
  uint32_t next_flag = 0, next_int = kTokenFlags;
  void flag(DualFlag& f) { f.id = next_flag++; }
  void integer(DualInt& m, int tables) {
    m.id[0] = next_int++;
    m.id[1] = tables == 2 ? next_int++ : m.id[0];
  }
};

struct RangeSource {
  RangeDecoder rd;
  UVC_PIXEL_INLINE int flag(Bit& b) { return rd.decode(b); }
  UVC_PIXEL_INLINE void integer(IntModel& m, int64_t& r, bool known_nonzero) { decode_int(rd, m, r, known_nonzero); }
  UVC_PIXEL_INLINE bool ok() const { return rd.ok(); }
  bool finished() const { return rd.ok(); }
};
struct TokenInt {
  const IntTable* t[2] = {nullptr, nullptr};
};
struct TokenSource {
  TokenDecoder td;
  UVC_PIXEL_INLINE int flag(const FlagTable& f) { return td.flag(f); }
  UVC_PIXEL_INLINE void integer(const TokenInt& m, int64_t& r, bool known_nonzero) { r = td.integer(*m.t[known_nonzero]); }
  UVC_PIXEL_INLINE bool ok() const { return td.ok(); }
  bool finished() const { return td.finished(); }
};
// Reads the tables in order into the decoder's contexts.
struct TableReader {
  RawBits& bits;
  IntTable* tables;  // kTokenInts of them
  int next = 0;
  bool ok = true;
  const FlagTable* prev_flag = nullptr;
  const IntTable* prev_int = nullptr;
  void flag(FlagTable& f) {
    ok = read_flag_table(bits, f, prev_flag) && ok;
    if (!f.absent) prev_flag = &f;
  }
  void integer(TokenInt& m, int n) {
    for (int k = 0; k < n; ++k) {
      ok = read_int_table(bits, tables[next + k], prev_int) && ok;
      if (!tables[next + k].absent) prev_int = &tables[next + k];
    }
    m.t[0] = &tables[next];
    m.t[1] = &tables[next + n - 1];
    next += n;
  }
};

int32_t med(int32_t a, int32_t b, int32_t c) {
  if (c >= std::max(a, b)) return std::min(a, b);
  if (c <= std::min(a, b)) return std::max(a, b);
  return a + b - c;
}

// |a| capped at 4095, without a branch (the residuals' signs are close to random).
UVC_PIXEL_INLINE uint32_t mag3(int64_t a) {
  const uint64_t m = (uint64_t(a) ^ uint64_t(a >> 63)) - uint64_t(a >> 63);
  return uint32_t(m < 4095 ? m : 4095);
}

// v clamped to [lo, hi] by selects the compiler turns into conditional moves (std::min and
// std::max through references became branches here, mispredicted on residuals' random signs).
UVC_PIXEL_INLINE int64_t clamp_branchless(int64_t v, int64_t lo, int64_t hi) {
  v = v < lo ? lo : v;
  return v > hi ? hi : v;
}

// floor((acc + 2^11) / 2^12): the linear predictor's rounding, the same for negative sums.
// An arithmetic shift is that floor (C++20 says so; GCC, Clang and MSVC did before), and takes no
// branch on the sum's sign, which a sum near 0 (a z near the equator) mispredicts.
static_assert((int64_t(-5) >> 1) == -3, "right shifts of negative integers must be arithmetic");
UVC_PIXEL_INLINE int64_t lin_round(int64_t acc) { return (acc + (int64_t(1) << (LinearCoefs::kShift - 1))) >> LinearCoefs::kShift; }

// The quarter of its rounding cell a linear sum fell in: 0 just above the lower edge .. 3 below the upper.
UVC_PIXEL_INLINE int lin_quarter(int64_t acc) {
  return int((uint64_t(acc + (int64_t(1) << (LinearCoefs::kShift - 1))) & ((uint64_t(1) << LinearCoefs::kShift) - 1)) >>
             (LinearCoefs::kShift - 2));
}

// A pixel's prediction: x, y, z; with the linear predictor y also moves with the pixel's decoded x.
struct Pred {
  int32_t v[3];
  bool linear = false;
  int fx = 0;         // linear: the quarter of x's unrounded prediction (else 0)
  int64_t acc_y = 0;  // linear: y's sum without the tap on x
  int32_t cross = 0;  // linear: y's tap on the pixel's own x
  int32_t M = 0;
  // y's prediction once x is decoded as X, and the quarter of its unrounded value (0 unless linear).
  UVC_PIXEL_INLINE int32_t y_at(int64_t X, int* quarter = nullptr) const {
    if (!linear) {
      if (quarter) *quarter = 0;
      return v[1];
    }
    const int64_t acc = acc_y + int64_t(cross) * X;
    if (quarter) *quarter = lin_quarter(acc);
    return int32_t(clamp_branchless(lin_round(acc), 0, M));
  }
};

// Channel c's linear sum over the neighbours' values (without y's tap on the pixel's x).
UVC_PIXEL_INLINE int64_t linear_sum(const LinearCoefs& lc, int c, const Px* const t[9]) {
  int64_t acc = lc.bias[c];
  const int other = c == 0 ? 1 : 0;
  for (int k = 0; k < 9; ++k) acc += int64_t(lc.tap[c][k]) * t[k]->v[c];
  if (c < 2)
    for (int k = 0; k < 9; ++k) acc += int64_t(lc.tap[c][9 + k]) * t[k]->v[other];
  return acc;
}

// The linear predictor's taps where all 9 are valid pixels of the stripe; else false.
UVC_PIXEL_INLINE bool linear_taps(const Px* cur, const Px* prev, const Px* prev2, uint32_t x, uint32_t width, const Px* t[9]) {
  if (x < 2 || x + 2 >= width || !prev2) return false;
  t[0] = &cur[x - 1], t[1] = &prev[x], t[2] = &prev[x - 1], t[3] = &prev[x + 1], t[4] = &cur[x - 2], t[5] = &prev2[x],
  t[6] = &prev[x + 2], t[7] = &prev2[x - 1], t[8] = &prev2[x + 1];
  bool all = true;
  for (int k = 0; k < 9; ++k) all &= t[k]->valid;
  return all;
}

// An 8-bit stripe's linear predictor (linear_u8.hpp): its taps in lanes and its rows as planes;
// all_valid: the stripe has no mask, so only the stripe's edges leave a neighbour out.
struct U8Linear {
  const LinearLanes* lanes = nullptr;  // null: the scalar sums
  U8Planes::View rows{};
  bool all_valid = false;
};

// The linear sums of the three channels where all 9 neighbours are valid pixels of the stripe; else false.
UVC_PIXEL_INLINE bool linear_sums(const Px* cur, const Px* prev, const Px* prev2, uint32_t x, uint32_t width, const LinearCoefs& lc,
                                  const U8Linear& u8, int64_t acc[3]) {
  const Px* t[9];
  if (u8.lanes && u8.all_valid) {  // only the stripe's edges to test
    if (x < 2 || x + 2 >= width || !prev2) return false;
  } else if (!linear_taps(cur, prev, prev2, x, width, t)) {
    return false;
  }
  if (u8.lanes) linear_sums_u8(*u8.lanes, u8.rows, x, acc);
  else
    for (int c = 0; c < 3; ++c) acc[c] = linear_sum(lc, c, t);
  return true;
}

// Per-channel prediction of the three lattice values; fallbacks as in the tangent path.
UVC_PIXEL_INLINE void predict(const Px* cur, const Px* prev, const Px* prev2, uint32_t x, uint32_t width, Predictor pr,
                              const LinearCoefs& lc, const U8Linear& u8, int32_t M, Pred& out) {
  const auto clamp = [M](int64_t v) { return int32_t(clamp_branchless(v, 0, M)); };
  out.M = M;
  out.linear = false;
  out.fx = 0;
  if (pr == Predictor::linear) {
    int64_t acc[3];
    if (linear_sums(cur, prev, prev2, x, width, lc, u8, acc)) {
      const int64_t ax = acc[0];
      out.v[0] = clamp(lin_round(ax));
      out.v[2] = clamp(lin_round(acc[2]));
      out.fx = lin_quarter(ax);
      out.linear = true;
      out.acc_y = acc[1];
      out.cross = lc.tap[1][18];
      out.v[1] = out.y_at(out.v[0]);  // y at x's prediction (what a caller sees before x is known)
      return;
    }
    pr = Predictor::wide;  // near the stripe's edges and the mask's
  }
  int32_t* o = out.v;
  const Px* w = x > 0 && cur[x - 1].valid ? &cur[x - 1] : nullptr;
  const Px* n = prev && prev[x].valid ? &prev[x] : nullptr;
  const Px* nw = prev && x > 0 && prev[x - 1].valid ? &prev[x - 1] : nullptr;
  const Px* ne = prev && x + 1 < width && prev[x + 1].valid ? &prev[x + 1] : nullptr;
  if (w && n && pr != Predictor::west) {
    const Px* ww = x > 1 && cur[x - 2].valid ? &cur[x - 2] : nullptr;
    const Px* nn = prev2 && prev2[x].valid ? &prev2[x] : nullptr;
    if (nw && pr == Predictor::med) {
      for (int c = 0; c < 3; ++c) o[c] = med(w->v[c], n->v[c], nw->v[c]);
    } else if (nw && ne && ww && nn && pr == Predictor::wide) {
      for (int c = 0; c < 3; ++c)
        o[c] = clamp((4 * w->v[c] + 2 * n->v[c] - nw->v[c] + 5 * ne->v[c] + ww->v[c] - 3 * nn->v[c] + 4) >> 3);
    } else if (nw && ne && (pr == Predictor::smooth || pr == Predictor::wide)) {
      for (int c = 0; c < 3; ++c) o[c] = clamp((2 * w->v[c] + ne->v[c] - nw->v[c] + 1) >> 1);
    } else if (nw && (pr == Predictor::planar || pr == Predictor::smooth)) {
      for (int c = 0; c < 3; ++c) o[c] = clamp(w->v[c] + n->v[c] - nw->v[c]);
    } else {
      for (int c = 0; c < 3; ++c) o[c] = (w->v[c] + n->v[c] + 1) >> 1;
    }
    return;
  }
  const Px* one = w ? w : n ? n : ne ? ne : nw;
  for (int c = 0; c < 3; ++c) o[c] = one ? one->v[c] : c == 2 ? M : (M + 1) / 2;
}

// 2 v / M - 1 for every lattice value v (computed once per type, the same doubles as the formula);
// as float, what the decoder writes (one conversion per lattice value, not three per pixel).
template <class T>
std::vector<T> make_unit_table(int32_t M) {
  std::vector<T> t(size_t(M) + 1);
  for (int32_t v = 0; v <= M; ++v) t[size_t(v)] = T(2.0 * v / double(M) - 1.0);
  return t;
}
template <class T = double>
const T* unit_table(int32_t M) {
  if (M == 255) {
    static const std::vector<T> t8 = make_unit_table<T>(255);
    return t8.data();
  }
  static const std::vector<T> t16 = make_unit_table<T>(65535);
  return t16.data();
}

// z predicted from unit length at lattice x, y (sign of the neighbours' z), or pz near the equator.
int32_t z_from_unit_formula(int32_t X, int32_t Y, bool negative, int32_t pz, int32_t M) {
  const double* u = unit_table(M);
  const double m = double(M), nx = u[X], ny = u[Y];
  const double s = 1.0 - nx * nx - ny * ny;
  if (s < 0.1) return pz;
  const double nz = std::sqrt(s) * (negative ? -1.0 : 1.0);
  return int32_t(std::floor((nz + 1.0) * 0.5 * m + 0.5));  // >= 0: rounds half up
}
// For 8 bits, the formula's values for every x, y and sign, once (-1: near the equator).
std::vector<int16_t> make_z8_table() {
  std::vector<int16_t> t(size_t(2) << 16);
  for (int32_t neg = 0; neg < 2; ++neg)
    for (int32_t X = 0; X < 256; ++X)
      for (int32_t Y = 0; Y < 256; ++Y) t[size_t(neg << 16 | X << 8 | Y)] = int16_t(z_from_unit_formula(X, Y, neg, -1, 255));
  return t;
}
const int16_t* z8_table() {
  static const std::vector<int16_t> t = make_z8_table();
  return t.data();
}
// z8: z8_table() for 8 bits (fetched once per stripe, not once per pixel), else null.
UVC_PIXEL_INLINE int32_t z_from_unit(int32_t X, int32_t Y, int32_t pz, int32_t M, const int16_t* z8) {
  const bool negative = 2 * pz < M;
  if (z8) {
    const int32_t z = z8[size_t(int32_t(negative) << 16 | X << 8 | Y)];
    return z < 0 ? pz : z;
  }
  return z_from_unit_formula(X, Y, negative, pz, M);
}

// 2 v / M - 1 per component (the unit table's doubles: the same as the formula).
UVC_PIXEL_INLINE dvec3 lattice_vector(const int32_t v[3], int32_t M) {
  const double* u = unit_table(M);
  return dvec3(u[v[0]], u[v[1]], u[v[2]]);
}

// The nearest integer to a / q, q > 0 odd (no ties): floor((a + (q - 1) / 2) / q), the floor by a
// correction of the truncating division rather than a branch on a's sign (random: mispredicted).
UVC_PIXEL_INLINE int64_t round_div(int64_t a, int64_t q) {
  const int64_t n = a + q / 2, t = n / q;
  return t - int64_t(t * q > n);
}

constexpr uint32_t kEscapeMag = 4095;

// y's context from x's residual: its magnitude (0, 1, 2 or more); with the linear predictor, whose
// x and y residuals are correlated (brushed metal), its sign as well.
UVC_PIXEL_INLINE int y_context(int64_t kx, Predictor pr) {
  if (pr == Predictor::linear) return int(clamp_branchless(kx, -2, 2) + 2);
  return int(std::min<uint32_t>(mag3(kx), 2));
}

// The source's lattice value: its own integers, or the nearest lattice point of its vector t.
void source_lattice(const Source& s, const dvec3& t, uint32_t x, uint32_t y, int32_t M, int32_t T[3]) {
  const size_t idx = size_t(y) * s.width + x;
  for (int k = 0; k < 3; ++k) {
    if (s.ints) T[k] = s.ints[3 * idx + k];
    else T[k] = int32_t(std::lround((t[k] + 1.0) * 0.5 * double(M)));
    T[k] = std::min(M, std::max(0, T[k]));
  }
}

// The linear predictor's taps in the stripe's stream, after the quantizer: per channel its taps
// (18, 19, 9), 16 bits each, two's complement, then the bias, 32 bits (high half first). put(v, n)
// and get(n) are the stream's raw bits (the range coder's, or a token stripe's bit stream).
template <class Put>
void write_linear(Put put, const LinearCoefs& lc) {
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < LinearCoefs::taps(c); ++k) put(uint32_t(lc.tap[c][k]) & 0xFFFF, 16);
    put(uint32_t(lc.bias[c]) >> 16, 16);
    put(uint32_t(lc.bias[c]) & 0xFFFF, 16);
  }
}
template <class Get>
void read_linear(Get get, LinearCoefs& lc) {
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < LinearCoefs::taps(c); ++k) lc.tap[c][k] = int32_t(int16_t(uint16_t(get(16))));
    const uint32_t hi = get(16), lo = get(16);
    lc.bias[c] = int32_t(hi << 16 | lo);
  }
}
// The stripe's own choices first: predictor (3 bits), delta (16), the linear taps.
template <class Put>
void write_choices(Put put, const StripeParams& p) {
  put(uint32_t(p.predictor), 3);
  put(uint32_t(p.delta), 16);
  if (p.predictor == Predictor::linear) write_linear(put, p.linear);
}
template <class Get>
bool read_choices(Get get, StripeParams& p, int32_t M) {
  p.predictor = Predictor(get(3));
  if (p.predictor == Predictor::adaptive || p.predictor > Predictor::linear) return false;
  if (p.predictor == Predictor::linear && p.version < 2) return false;
  p.delta = int(get(16));
  if (p.delta > M / 4) return false;
  if (p.predictor == Predictor::linear) read_linear(get, p.linear);
  return true;
}

// The planes an 8-bit stripe with the linear predictor keeps for linear_sums_u8 (none otherwise).
class U8Rows {
 public:
  U8Rows(const StripeParams& p, uint32_t w) {
    if (p.type != PixelType::u8 || p.predictor != Predictor::linear) return;
    planes_ = std::make_unique<U8Planes>(w);
    make_lanes(p.linear, lanes_);
    all_valid_ = !p.has_mask;
  }
  U8Linear at(uint32_t row) {
    U8Linear u;
    if (!planes_) return u;
    u.lanes = &lanes_;
    u.rows = planes_->at(row);
    u.all_valid = all_valid_;
    return u;
  }
  // Pixel x's decoded values (written only where they are valid; the lanes read no others).
  static void put(const U8Linear& u, uint32_t x, const int32_t R[3]) {
    if (u.lanes)
      for (int k = 0; k < 3; ++k) u.rows.cur[k][x] = int16_t(R[k]);
  }

 private:
  std::unique_ptr<U8Planes> planes_;
  LinearLanes lanes_;
  bool all_valid_ = false;
};

template <class Sink, class Mods>
void encode_pixels(const Source& s, const StripeParams& p, StripeOut& out, Sink& sink, Mods& m) {
  const uint32_t W = p.width;
  const int32_t M = p.type == PixelType::u8 ? 255 : 65535;
  const int64_t q = 2 * int64_t(p.delta) + 1;
  const int16_t* z8 = M == 255 ? z8_table() : nullptr;
  RowWindow<Px> rows(W);
  static constexpr int kOrder[9][2] = {{0, 0}, {1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
  U8Rows u8rows(p, W);
  for (uint32_t y = p.y0; y < p.y1; ++y) {
    const auto [cur, prev, prev2, mc, mp, zc, zp, vc, vp] = rows.at(y - p.y0);
    const U8Linear u8 = u8rows.at(y - p.y0);
    for (uint32_t x = 0; x < W; ++x) {
      const bool v = source_valid(s, x, y);
      if (p.has_mask) sink.flag(m.mask.at(vc, vp, x, W), v);
      vc[x] = v;
      cur[x].valid = v;
      mc[x] = zc[x] = 0;
      if (!v) continue;
      dvec3 t;
      if (!source_vector(s, p.type, x, y, t)) {
        if (!out.bad_input) out.bad_input = true, out.bad_index = uint64_t(y) * W + x;
        t = dvec3(0, 0, 1);
      }
      int32_t T[3];
      source_lattice(s, t, x, y, M, T);
      Pred P;
      predict(cur, prev, prev2, x, W, p.predictor, p.linear, u8, M, P);
      const int32_t* pr = P.v;
      bool found = false;
      int64_t kx = 0, ky = 0, rz = 0;
      int32_t R[3] = {0, 0, 0};
      double ratio = 0;
      // Cell (ax, ay) with z at zp + rz: takes it when its written value passes.
      auto take = [&](int64_t ax, int64_t ay, int32_t X, int32_t Y, int32_t zp, int64_t z) {
        if (z < 0 || z > M) return false;
        const int32_t full[3] = {X, Y, int32_t(z)};
        const dvec3 lv = lattice_vector(full, M);
        if (!(p.lossless ? (X == T[0] && Y == T[1] && z == T[2]) : within(lv, t, p.tan_bound))) return false;
        kx = ax, ky = ay, rz = z - zp, ratio = angle_ratio(lv, t), std::memcpy(R, full, sizeof R);
        return true;
      };
      // The z that passes for (X, Y) nearest the unit-length z: the best z (the one closest in
      // angle to t) must pass first; then the smallest correction towards it.
      auto try_cell = [&](int64_t ax, int64_t ay) {
        const int64_t X = pr[0] + q * ax;
        if (X < 0 || X > M) return false;
        const int64_t Y = P.y_at(X) + q * ay;
        if (Y < 0 || Y > M) return false;
        const int32_t zp = z_from_unit(int32_t(X), int32_t(Y), pr[2], M, z8);
        if (!p.lossless) {
          if (take(ax, ay, int32_t(X), int32_t(Y), zp, zp)) return true;
          const double vx = 2.0 * double(X) / M - 1.0, vy = 2.0 * double(Y) / M - 1.0, sxy = vx * t.x + vy * t.y;
          double zs = sxy > 1e-12 ? t.z * (vx * vx + vy * vy) / sxy : (t.z >= 0 ? 1.0 : -1.0);
          zs = std::min(1.0, std::max(-1.0, zs));
          const int64_t zc = int64_t(std::floor((zs + 1.0) * 0.5 * M + 0.5));
          if (zc != zp && take(ax, ay, int32_t(X), int32_t(Y), zp, zc)) {
            const int64_t dir = zc > zp ? 1 : -1;  // the passing set is an interval around zc
            for (int64_t z = zp + dir; z != zc && std::abs(z - zp) <= 2; z += dir)
              if (take(ax, ay, int32_t(X), int32_t(Y), zp, z)) return true;
            return take(ax, ay, int32_t(X), int32_t(Y), zp, zc);
          }
        }
        return p.delta == 0 && take(ax, ay, int32_t(X), int32_t(Y), zp, T[2]);  // x, y exact: the exact z
      };
      const int64_t k0x = round_div(int64_t(T[0]) - pr[0], q), k0y = round_div(int64_t(T[1]) - P.y_at(pr[0] + q * k0x), q);
      for (int d = 0; d < (p.delta == 0 ? 1 : 9) && !found; ++d) found = try_cell(k0x + kOrder[d][0], k0y + kOrder[d][1]);
      const uint32_t act = activity(mc, mp, x);
      const int escaped_near = mc[ptrdiff_t(x) - 1] == kEscapeMag || mp[x] == kEscapeMag;
      const int ba = bucket(act);
      const uint32_t za = activity(zc, zp, x);
      const bool zero = found && kx == 0 && ky == 0 && rz == 0;
      sink.flag(m.zero[ba][za != 0][frac_ctx(ba, P.fx)], !zero);
      if (!zero) sink.flag(m.escape[escaped_near], !found);
      if (zero) {
        mc[x] = zc[x] = 0;
      } else if (found) {
        int fy;
        P.y_at(pr[0] + q * kx, &fy);
        sink.integer(m.x[ba][frac_ctx(ba, P.fx)], kx, false);
        sink.integer(m.y[ba][y_context(kx, p.predictor)][frac_ctx(ba, fy)], ky, false);
        sink.integer(m.z[bucket(za)], rz, kx == 0 && ky == 0);
        mc[x] = uint32_t(clamp_branchless(mag3(kx) + mag3(ky), 0, kEscapeMag - 1));
        zc[x] = mag3(rz);
      } else {
        sink.integer(m.ex, int64_t(T[0]) - pr[0], false);
        sink.integer(m.ey, int64_t(T[1]) - P.y_at(T[0]), false);
        sink.integer(m.ez, int64_t(T[2]) - z_from_unit(T[0], T[1], pr[2], M, z8), false);
        std::memcpy(R, T, sizeof R);
        ratio = angle_ratio(lattice_vector(R, M), t);
        mc[x] = kEscapeMag;
        zc[x] = 0;
      }
      out.max_ratio = std::max(out.max_ratio, ratio);
      std::memcpy(cur[x].v, R, sizeof R);
      u8rows.put(u8, x, R);
    }
  }
}

}  // namespace

void encode_lattice(const Source& s, const StripeParams& p, StripeOut& out) {
  out.predictor = p.predictor;
  if (!p.tokens) {
    RangeSink k;
    write_choices([&](uint32_t v, int n) { k.rc.encode_direct(v, n); }, p);
    auto m = std::make_unique<Models>();
    encode_pixels(s, p, out, k, *m);
    out.bytes = k.rc.finish();
    return;
  }
  auto k = std::make_unique<DualSink>();
  k->tw.reserve(size_t(p.y1 - p.y0) * p.width * 2);  // most pixels take one or two symbols, some five
  write_choices([&](uint32_t v, int n) { k->rc.encode_direct(v, n), k->tw.head().put(v, n); }, p);
  auto m = std::make_unique<ModelSet<DualFlag, DualInt>>();
  IdAssigner ids;
  visit_contexts(*m, ids);
  encode_pixels(s, p, out, *k, *m);
  out.bytes = k->rc.finish();
  out.token_bytes = k->tw.finish();
}

namespace {

// make() builds the coder here, a local whose address never escapes, so that the compiler keeps its
// state in registers (through a reference or a by-value parameter, which the ABI passes by address
// for a class like these, every byte the loop stores might alias it).
// M (255 or 65535) a constant: its clamps, the z table and the typed stores resolved at compile time.
template <int32_t M, class Make, class Mods>
bool decode_pixels(Make make, Mods& m, const StripeParams& p, Decoded& out) {
  auto src = make();
  const uint32_t W = p.width;
  const int64_t q = 2 * int64_t(p.delta) + 1;
  RowWindow<Px> rows(W);
  const float* unit = unit_table<float>(M);
  const int16_t* z8 = M == 255 ? z8_table() : nullptr;
  U8Rows u8rows(p, W);
  for (uint32_t y = p.y0; y < p.y1; ++y) {
    const auto [cur, prev, prev2, mc, mp, zc, zp, vc, vp] = rows.at(y - p.y0);
    const U8Linear u8 = u8rows.at(y - p.y0);
    for (uint32_t x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x;
      const bool v = p.has_mask ? src.flag(m.mask.at(vc, vp, x, W)) != 0 : true;
      vc[x] = v;
      cur[x].valid = v;
      mc[x] = zc[x] = 0;
      out.mask[i] = v;
      if (!v) {
        if (!src.ok()) return false;  // a run of invalid pixels reads too
        continue;
      }
      const uint32_t act = activity(mc, mp, x);
      const int escaped_near = mc[ptrdiff_t(x) - 1] == kEscapeMag || mp[x] == kEscapeMag;
      Pred P;
      predict(cur, prev, prev2, x, W, p.predictor, p.linear, u8, M, P);
      const int32_t* pr = P.v;
      int64_t R[3];
      const int ba = bucket(act);
      const uint32_t za = activity(zc, zp, x);
      const bool zero = !src.flag(m.zero[ba][za != 0][frac_ctx(ba, P.fx)]);
      if (zero) {  // the prediction itself (its magnitudes stay 0)
        R[0] = pr[0], R[1] = pr[1];
        R[2] = z_from_unit(pr[0], pr[1], pr[2], M, z8);
      } else if (!src.flag(m.escape[escaped_near])) {
        int64_t kx = 0, ky = 0, rz = 0;
        src.integer(m.x[ba][frac_ctx(ba, P.fx)], kx, false);
        R[0] = pr[0] + q * kx;
        if (R[0] < 0 || R[0] > M) return false;
        int fy;
        const int32_t py = P.y_at(R[0], &fy);
        src.integer(m.y[ba][y_context(kx, p.predictor)][frac_ctx(ba, fy)], ky, false);
        src.integer(m.z[bucket(za)], rz, kx == 0 && ky == 0);
        R[1] = py + q * ky;
        if (R[1] < 0 || R[1] > M) return false;
        R[2] = z_from_unit(int32_t(R[0]), int32_t(R[1]), pr[2], M, z8) + rz;
        mc[x] = uint32_t(clamp_branchless(mag3(kx) + mag3(ky), 0, kEscapeMag - 1));
        zc[x] = mag3(rz);
      } else {
        int64_t e[3];
        src.integer(m.ex, e[0], false);
        src.integer(m.ey, e[1], false);
        src.integer(m.ez, e[2], false);
        R[0] = pr[0] + e[0];
        if (R[0] < 0 || R[0] > M) return false;
        R[1] = P.y_at(R[0]) + e[1];
        if (R[1] < 0 || R[1] > M) return false;
        R[2] = z_from_unit(int32_t(R[0]), int32_t(R[1]), pr[2], M, z8) + e[2];
        mc[x] = kEscapeMag;
      }
      if (R[2] < 0 || R[2] > M || !src.ok()) return false;
      const int32_t r32[3] = {int32_t(R[0]), int32_t(R[1]), int32_t(R[2])};
      u8rows.put(u8, x, r32);
      for (int k = 0; k < 3; ++k) {
        cur[x].v[k] = int32_t(R[k]);
        out.xyz[3 * i + k] = unit[R[k]];
        if (M == 255) {
          out.typed[3 * i + k] = uint8_t(R[k]);
        } else {
          out.typed[6 * i + 2 * k] = uint8_t(R[k]);
          out.typed[6 * i + 2 * k + 1] = uint8_t(R[k] >> 8);
        }
      }
    }
  }
  return src.finished();
}

}  // namespace

bool decode_lattice(const uint8_t* data, size_t n, const StripeParams& sp, Decoded& out) {
  const int32_t M = sp.type == PixelType::u8 ? 255 : 65535;
  StripeParams p = sp;
  if (n > 0 && data[0] == kTokenStripeMarker) {  // a token stripe (payload version 3)
    if (p.version < kPayloadVersionTokens) return false;
    ByteReader br(data + 1, n - 1);
    const uint64_t len = br.varint();
    if (!br.ok() || len > br.left()) return false;
    const uint8_t* rans = br.pos();
    RawBits bits(rans + len, br.left() - size_t(len));
    if (!read_choices([&](int k) { return bits.get(k); }, p, M)) return false;
    auto m = std::make_unique<ModelSet<FlagTable, TokenInt>>();
    auto tables = std::make_unique<IntTable[]>(kTokenInts);
    TableReader tr{bits, tables.get()};
    visit_contexts(*m, tr);
    if (!tr.ok) return false;
    TokenStream stream;
    if (!stream.assign(rans, size_t(len))) return false;
    const auto make = [&] { return TokenSource{TokenDecoder(stream, bits)}; };
    return M == 255 ? decode_pixels<255>(make, *m, p, out) : decode_pixels<65535>(make, *m, p, out);
  }
  // The choices are read by a first decoder, whose state the stripe's goes on from.
  RangeDecoder head(data, n);
  if (!read_choices([&](int k) { return head.decode_direct(k); }, p, M)) return false;
  auto m = std::make_unique<Models>();
  const auto make = [&] { return RangeSource{head}; };
  return M == 255 ? decode_pixels<255>(make, *m, p, out) : decode_pixels<65535>(make, *m, p, out);
}

// Solves the normal equations of k features (their indices into the centred Gram matrix g, and
// the target's) by Cholesky with a small ridge (a flat stripe has g = 0); false where the system
// is singular even so.
template <int N>
bool solve_normal(const double (&g)[N][N], const int* idx, int k, int target, double n, double noise, double* a) {
  double A[N][N] = {}, b[N] = {};
  double tr = 0;
  for (int i = 0; i < k; ++i) {
    const int ii = idx[i];
    b[i] = g[ii][target];
    for (int j = 0; j <= i; ++j) A[i][j] = g[ii][idx[j]];
    tr += A[i][i];
  }
  const double ridge = 1e-6 * tr / k + 1e-9 * n + noise * n;
  for (int i = 0; i < k; ++i) {
    A[i][i] += ridge;
    for (int j = 0; j <= i; ++j) {
      double v = A[i][j];
      for (int l = 0; l < j; ++l) v -= A[i][l] * A[j][l];
      if (i == j) {
        if (!(v > 0)) return false;
        A[i][i] = std::sqrt(v);
      } else {
        A[i][j] = v / A[j][j];
      }
    }
  }
  for (int i = 0; i < k; ++i) {  // A A^T a = b
    for (int l = 0; l < i; ++l) b[i] -= A[i][l] * b[l];
    b[i] /= A[i][i];
  }
  for (int i = k - 1; i >= 0; --i) {
    for (int l = i + 1; l < k; ++l) b[i] -= A[l][i] * b[l];
    b[i] /= A[i][i];
  }
  for (int i = 0; i < k; ++i) a[i] = b[i];
  return true;
}

// The linear predictor's taps: least squares over the stripe's source lattice values (every pixel
// whose 9 neighbours are valid; in stripes of 2^16 pixels or more a sample, kFitRowStep), in
// double. x and y share one Gram matrix (x's 9 neighbours, y's, the pixel's own x and y), z has
// its own. A channel whose fit fails (too few pixels, a singular system) predicts from W. The
// decoder never fits.
void fit_linear(const Source& s, const StripeParams& p, LinearFit& fit) {
  fit = LinearFit();
  const uint32_t W = p.width, H = p.y1 - p.y0;
  const int32_t M = p.type == PixelType::u8 ? 255 : 65535;
  std::vector<Px> img(size_t(W) * H);
  for (uint32_t y = 0; y < H; ++y)
    for (uint32_t x = 0; x < W; ++x) {
      Px& px = img[size_t(y) * W + x];
      dvec3 t;
      px.valid = source_valid(s, x, p.y0 + y) && (s.ints || source_vector(s, p.type, x, p.y0 + y, t));
      if (px.valid) source_lattice(s, t, x, p.y0 + y, M, px.v);
    }
  const bool sparse = uint64_t(W) * H >= (uint64_t(1) << 16);
  const uint32_t sy = sparse ? kFitRowStep : 1, sx = sparse ? kFitColStep : 1;
  constexpr int kXY = LinearFit::kXY, kZ = LinearFit::kZ;
  int32_t v[kXY], vz[kZ];
  // Calls f() for every sampled pixel whose neighbours are all valid, its features in v and vz.
  auto each = [&](auto&& f) {
    const Px* t[9];
    for (uint32_t y = 2; y < H; y += sy) {
      const Px* r0 = &img[size_t(y) * W];
      const Px* r1 = r0 - W;
      const Px* r2 = r1 - W;
      for (uint32_t x = 2; x + 2 < W; x += sx) {
        if (!r0[x].valid || !linear_taps(r0, r1, r2, x, W, t)) continue;
        for (int j = 0; j < 9; ++j) v[j] = t[j]->v[0], v[9 + j] = t[j]->v[1], vz[j] = t[j]->v[2];
        v[18] = r0[x].v[0], v[19] = r0[x].v[1], vz[9] = r0[x].v[2];
        f();
      }
    }
  };
  // One pass over the samples, on their offsets from the first sample's features: the sums of
  // integer-valued products stay exact (8 bits; 16 bits below 2^21 samples), and a flat stripe's
  // are exactly zero, so the centred matrix, S2 - S1 S1^T / n, loses nothing to cancellation.
  double* mean = fit.mean;
  double* meanz = fit.meanz;
  double& n = fit.n;
  auto& g = fit.g;
  auto& gz = fit.gz;
  int32_t o[kXY], oz[kZ];
  // 8 bits: the offsets are integers in -255..255, summed in integer lanes (PairGram, the same
  // sums); 16 bits: in double, the upper triangle (the lower is its mirror: u_i u_j = u_j u_i
  // exactly, summed in the same order).
  const bool lanes = M == 255;
  auto gxy = lanes ? std::make_unique<PairGram<kXY>>() : nullptr;
  auto gzz = lanes ? std::make_unique<PairGram<kZ>>() : nullptr;
  double u[kXY], uz[kZ];
  each([&] {
    if (n == 0) std::copy(v, v + kXY, o), std::copy(vz, vz + kZ, oz);
    if (lanes) {
      int16_t a[kXY], az[kZ];
      for (int j = 0; j < kXY; ++j) a[j] = int16_t(v[j] - o[j]), mean[j] += a[j];
      for (int j = 0; j < kZ; ++j) az[j] = int16_t(vz[j] - oz[j]), meanz[j] += az[j];
      gxy->add(a), gzz->add(az);
    } else {
      for (int j = 0; j < kXY; ++j) u[j] = double(v[j] - o[j]), mean[j] += u[j];
      for (int j = 0; j < kZ; ++j) uz[j] = double(vz[j] - oz[j]), meanz[j] += uz[j];
      for (int i = 0; i < kXY; ++i)
        for (int j = i; j < kXY; ++j) g[i][j] += u[i] * u[j];
      for (int i = 0; i < kZ; ++i)
        for (int j = i; j < kZ; ++j) gz[i][j] += uz[i] * uz[j];
    }
    n += 1;
  });
  if (n == 0) return;
  if (lanes) {
    gxy->finish(g), gzz->finish(gz);
  } else {
    for (int i = 0; i < kXY; ++i)
      for (int j = 0; j < i; ++j) g[i][j] = g[j][i];
    for (int i = 0; i < kZ; ++i)
      for (int j = 0; j < i; ++j) gz[i][j] = gz[j][i];
  }
  for (int i = 0; i < kXY; ++i)
    for (int j = 0; j < kXY; ++j) g[i][j] -= mean[i] * mean[j] / n;
  for (int i = 0; i < kZ; ++i)
    for (int j = 0; j < kZ; ++j) gz[i][j] -= meanz[i] * meanz[j] / n;
  for (int j = 0; j < kXY; ++j) mean[j] = o[j] + mean[j] / n;
  for (int j = 0; j < kZ; ++j) meanz[j] = oz[j] + meanz[j] / n;
}

// The taps for quantizer half-width delta: decoded neighbours carry its quantization noise
// (variance ((2 delta + 1)^2 - 1) / 12 per value), which adds that much to the Gram matrix's
// diagonal of clean values (errors in the variables); fitting for noise_share times it keeps the
// taps from amplifying the noise (0: the clean fit).
void solve_linear(const LinearFit& fit, int delta, double noise_share, LinearCoefs& out) {
  out = LinearCoefs();
  const double n = fit.n, q = 2.0 * delta + 1, noise = (q * q - 1) / 12 * noise_share;
  const double* mean = fit.mean;
  const double* meanz = fit.meanz;
  // Channel c's features (indices into u or uz) in the order of its taps, and its target.
  static constexpr int kIdx[3][LinearCoefs::kMaxTaps] = {
      {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17},
      {9, 10, 11, 12, 13, 14, 15, 16, 17, 0, 1, 2, 3, 4, 5, 6, 7, 8, 18},
      {0, 1, 2, 3, 4, 5, 6, 7, 8}};
  static constexpr int kTarget[3] = {18, 19, 9};
  const double unit = double(1 << LinearCoefs::kShift);
  for (int c = 0; c < 3; ++c) {
    const int k = LinearCoefs::taps(c);
    double a[LinearCoefs::kMaxTaps];
    const bool ok = n >= 64 && (c < 2 ? solve_normal(fit.g, kIdx[c], k, kTarget[c], n, noise, a) : solve_normal(fit.gz, kIdx[c], k, kTarget[c], n, noise, a));
    if (!ok) {
      out.tap[c][0] = int32_t(unit);  // W
      continue;
    }
    const double* m = c < 2 ? mean : meanz;
    double bias = m[kTarget[c]];
    for (int j = 0; j < k; ++j) {
      const int32_t q = int32_t(std::min(32767.0, std::max(-32768.0, std::nearbyint(a[j] * unit))));
      out.tap[c][j] = q;
      bias -= q / unit * m[kIdx[c][j]];
    }
    out.bias[c] = int32_t(std::min(2147483647.0, std::max(-2147483648.0, std::nearbyint(bias * unit))));
  }
}

}  // namespace uvc::detail::image
