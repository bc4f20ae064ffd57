// The lattice path (u8 / u16 output, n = 2 v / M - 1): x and y are predicted per channel from the
// decoded neighbours' integer values and their residuals quantized with step 2 delta + 1 (delta 0 is
// lossless in x and y); z is taken from unit length at the decoded x, y (its sign from the
// neighbours) and only a small correction is coded. Near the equator, where unit length says
// little about z, z is predicted like x and y. The encoder checks the angle of the written lattice
// value, tries the cells around, and escapes to the exact lattice value where none passes.
#include "image/stripe.hpp"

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

struct Models {
  MaskModel mask;
  Bit zero[kBuckets][2];  // kx = ky = rz = 0, the prediction itself: one decision for most pixels
  Bit escape[2];
  IntModel x[kBuckets];
  IntModel y[kBuckets][3];
  IntModel z[kBuckets];
  IntModel ex, ey, ez;
};

int32_t med(int32_t a, int32_t b, int32_t c) {
  if (c >= std::max(a, b)) return std::min(a, b);
  if (c <= std::min(a, b)) return std::max(a, b);
  return a + b - c;
}

// Per-channel prediction of the three lattice values; fallbacks as in the tangent path.
UVC_PIXEL_INLINE void predict(const Px* cur, const Px* prev, const Px* prev2, uint32_t x, uint32_t width, Predictor pr, int32_t M,
             int32_t out[3]) {
  const Px* w = x > 0 && cur[x - 1].valid ? &cur[x - 1] : nullptr;
  const Px* n = prev && prev[x].valid ? &prev[x] : nullptr;
  const Px* nw = prev && x > 0 && prev[x - 1].valid ? &prev[x - 1] : nullptr;
  const Px* ne = prev && x + 1 < width && prev[x + 1].valid ? &prev[x + 1] : nullptr;
  const auto clamp = [M](int32_t v) { return std::min(M, std::max(0, v)); };
  if (w && n && pr != Predictor::west) {
    const Px* ww = x > 1 && cur[x - 2].valid ? &cur[x - 2] : nullptr;
    const Px* nn = prev2 && prev2[x].valid ? &prev2[x] : nullptr;
    if (nw && pr == Predictor::med) {
      for (int c = 0; c < 3; ++c) out[c] = med(w->v[c], n->v[c], nw->v[c]);
    } else if (nw && ne && ww && nn && pr == Predictor::wide) {
      for (int c = 0; c < 3; ++c)
        out[c] = clamp((4 * w->v[c] + 2 * n->v[c] - nw->v[c] + 5 * ne->v[c] + ww->v[c] - 3 * nn->v[c] + 4) >> 3);
    } else if (nw && ne && (pr == Predictor::smooth || pr == Predictor::wide)) {
      for (int c = 0; c < 3; ++c) out[c] = clamp((2 * w->v[c] + ne->v[c] - nw->v[c] + 1) >> 1);
    } else if (nw && (pr == Predictor::planar || pr == Predictor::smooth)) {
      for (int c = 0; c < 3; ++c) out[c] = clamp(w->v[c] + n->v[c] - nw->v[c]);
    } else {
      for (int c = 0; c < 3; ++c) out[c] = (w->v[c] + n->v[c] + 1) >> 1;
    }
    return;
  }
  const Px* one = w ? w : n ? n : ne ? ne : nw;
  for (int c = 0; c < 3; ++c) out[c] = one ? one->v[c] : c == 2 ? M : (M + 1) / 2;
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
UVC_PIXEL_INLINE int32_t z_from_unit(int32_t X, int32_t Y, int32_t pz, int32_t M) {
  const bool negative = 2 * pz < M;
  if (M == 255) {
    static const std::vector<int16_t> t = make_z8_table();
    const int32_t z = t[size_t(int32_t(negative) << 16 | X << 8 | Y)];
    return z < 0 ? pz : z;
  }
  return z_from_unit_formula(X, Y, negative, pz, M);
}

dvec3 lattice_vector(const int32_t v[3], int32_t M) {
  const double m = double(M);
  return dvec3(2.0 * v[0] / m - 1.0, 2.0 * v[1] / m - 1.0, 2.0 * v[2] / m - 1.0);
}

int64_t round_div(int64_t a, int64_t q) {  // nearest integer to a / q, q > 0 odd (no ties)
  return a >= 0 ? (a + q / 2) / q : -((-a + q / 2) / q);
}

uint32_t mag3(int64_t a) { return uint32_t(std::min<int64_t>(a < 0 ? -a : a, 4095)); }

constexpr uint32_t kEscapeMag = 4095;

}  // namespace

void encode_lattice(const Source& s, const StripeParams& p, StripeOut& out) {
  const uint32_t W = p.width;
  const int32_t M = p.type == PixelType::u8 ? 255 : 65535;
  const int64_t q = 2 * int64_t(p.delta) + 1;
  RangeEncoder rc;
  auto m = std::make_unique<Models>();
  RowWindow<Px> rows(W);
  static constexpr int kOrder[9][2] = {{0, 0}, {1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
  rc.encode_direct(uint32_t(p.predictor), 3);  // the stripe's own choices first
  rc.encode_direct(uint32_t(p.delta), 16);
  for (uint32_t y = p.y0; y < p.y1; ++y) {
    const auto [cur, prev, prev2, mc, mp, zc, zp, vc, vp] = rows.at(y - p.y0);
    for (uint32_t x = 0; x < W; ++x) {
      const bool v = source_valid(s, x, y);
      if (p.has_mask) rc.encode(m->mask.at(vc, vp, x, W), v);
      vc[x] = v;
      cur[x].valid = v;
      mc[x] = zc[x] = 0;
      if (!v) continue;
      dvec3 t;
      if (!source_vector(s, p.type, x, y, t)) {
        if (!out.bad_input) out.bad_input = true, out.bad_index = uint64_t(y) * W + x;
        t = dvec3(0, 0, 1);
      }
      // The source's lattice value: its own integers, or the nearest lattice point of the vector.
      int32_t T[3];
      const size_t idx = size_t(y) * W + x;
      for (int k = 0; k < 3; ++k) {
        if (s.ints) T[k] = s.ints[3 * idx + k];
        else T[k] = int32_t(std::lround((t[k] + 1.0) * 0.5 * double(M)));
        T[k] = std::min(M, std::max(0, T[k]));
      }
      int32_t pr[3];
      predict(cur, prev, prev2, x, W, p.predictor, M, pr);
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
        const int64_t X = pr[0] + q * ax, Y = pr[1] + q * ay;
        if (X < 0 || X > M || Y < 0 || Y > M) return false;
        const int32_t zp = z_from_unit(int32_t(X), int32_t(Y), pr[2], M);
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
      const int64_t k0x = round_div(int64_t(T[0]) - pr[0], q), k0y = round_div(int64_t(T[1]) - pr[1], q);
      for (int d = 0; d < (p.delta == 0 ? 1 : 9) && !found; ++d) found = try_cell(k0x + kOrder[d][0], k0y + kOrder[d][1]);
      const uint32_t act = activity(mc, mp, x, W);
      const int escaped_near = (x > 0 && mc[x - 1] == kEscapeMag) || (mp && mp[x] == kEscapeMag);
      const int ba = bucket(act);
      const uint32_t za = activity(zc, zp, x, W);
      const bool zero = found && kx == 0 && ky == 0 && rz == 0;
      rc.encode(m->zero[ba][za != 0], !zero);
      if (!zero) rc.encode(m->escape[escaped_near], !found);
      if (zero) {
        mc[x] = zc[x] = 0;
      } else if (found) {
        encode_int(rc, m->x[ba], kx);
        encode_int(rc, m->y[ba][std::min<int64_t>(std::abs(kx), 2)], ky);
        encode_int(rc, m->z[bucket(za)], rz, kx == 0 && ky == 0);
        mc[x] = std::min(mag3(kx) + mag3(ky), kEscapeMag - 1);
        zc[x] = mag3(rz);
      } else {
        encode_int(rc, m->ex, int64_t(T[0]) - pr[0]);
        encode_int(rc, m->ey, int64_t(T[1]) - pr[1]);
        encode_int(rc, m->ez, int64_t(T[2]) - z_from_unit(T[0], T[1], pr[2], M));
        std::memcpy(R, T, sizeof R);
        ratio = angle_ratio(lattice_vector(R, M), t);
        mc[x] = kEscapeMag;
        zc[x] = 0;
      }
      out.max_ratio = std::max(out.max_ratio, ratio);
      std::memcpy(cur[x].v, R, sizeof R);
    }
  }
  out.bytes = rc.finish();
}

bool decode_lattice(const uint8_t* data, size_t n, const StripeParams& sp, Decoded& out) {
  const uint32_t W = sp.width;
  const int32_t M = sp.type == PixelType::u8 ? 255 : 65535;
  RangeDecoder rd(data, n);
  StripeParams p = sp;
  p.predictor = Predictor(rd.decode_direct(3));
  if (p.predictor >= Predictor::adaptive) return false;
  p.delta = int(rd.decode_direct(16));
  if (p.delta > M / 4) return false;
  const int64_t q = 2 * int64_t(p.delta) + 1;
  auto m = std::make_unique<Models>();
  RowWindow<Px> rows(W);
  const float* unit = unit_table<float>(M);
  for (uint32_t y = p.y0; y < p.y1; ++y) {
    const auto [cur, prev, prev2, mc, mp, zc, zp, vc, vp] = rows.at(y - p.y0);
    for (uint32_t x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x;
      const bool v = p.has_mask ? rd.decode(m->mask.at(vc, vp, x, W)) != 0 : true;
      vc[x] = v;
      cur[x].valid = v;
      mc[x] = zc[x] = 0;
      out.mask[i] = v;
      if (!v) continue;
      const uint32_t act = activity(mc, mp, x, W);
      const int escaped_near = (x > 0 && mc[x - 1] == kEscapeMag) || (mp && mp[x] == kEscapeMag);
      int32_t pr[3];
      predict(cur, prev, prev2, x, W, p.predictor, M, pr);
      int64_t R[3];
      const int ba = bucket(act);
      const uint32_t za = activity(zc, zp, x, W);
      const bool zero = !rd.decode(m->zero[ba][za != 0]);
      if (zero || !rd.decode(m->escape[escaped_near])) {
        int64_t kx = 0, ky = 0, rz = 0;
        if (!zero) {
          decode_int(rd, m->x[ba], kx);
          decode_int(rd, m->y[ba][std::min<int64_t>(std::abs(kx), 2)], ky);
          decode_int(rd, m->z[bucket(za)], rz, kx == 0 && ky == 0);
        }
        R[0] = pr[0] + q * kx;
        R[1] = pr[1] + q * ky;
        if (R[0] < 0 || R[0] > M || R[1] < 0 || R[1] > M) return false;
        R[2] = z_from_unit(int32_t(R[0]), int32_t(R[1]), pr[2], M) + rz;
        mc[x] = std::min(mag3(kx) + mag3(ky), kEscapeMag - 1);
        zc[x] = mag3(rz);
      } else {
        int64_t e[3];
        decode_int(rd, m->ex, e[0]);
        decode_int(rd, m->ey, e[1]);
        decode_int(rd, m->ez, e[2]);
        R[0] = pr[0] + e[0];
        R[1] = pr[1] + e[1];
        if (R[0] < 0 || R[0] > M || R[1] < 0 || R[1] > M) return false;
        R[2] = z_from_unit(int32_t(R[0]), int32_t(R[1]), pr[2], M) + e[2];
        mc[x] = kEscapeMag;
      }
      if (R[2] < 0 || R[2] > M || !rd.ok()) return false;
      for (int k = 0; k < 3; ++k) {
        cur[x].v[k] = int32_t(R[k]);
        out.xyz[3 * i + k] = unit[R[k]];
        if (p.type == PixelType::u8) {
          out.typed[3 * i + k] = uint8_t(R[k]);
        } else {
          out.typed[6 * i + 2 * k] = uint8_t(R[k]);
          out.typed[6 * i + 2 * k + 1] = uint8_t(R[k] >> 8);
        }
      }
    }
  }
  return rd.ok();
}

}  // namespace uvc::detail::image
