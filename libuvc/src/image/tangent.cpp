// The tangent path (float and half output): predict from decoded neighbours, rotate the prediction
// to +z, project the target stereographically (u, v) = 2 (x, y) / (1 + z) and quantize (u, v) on a
// square grid of the given step. The inverse projection never lengthens distances (its metric
// factor is 1 / (1 + rho^2 / 4)^2 <= 1), so a cell centre lies within step / sqrt(2) of the target
// before output rounding; the encoder checks the output-typed value and, where rounding pushed it
// over, tries the cells around (rings 1 and 2), then an escape with the raw output value.
#include "image/half.hpp"
#include "image/stripe.hpp"
#include "internal/sphere.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

namespace uvc::detail::image {
namespace {

constexpr int kSub = 4;  // the adaptive predictor's parts: the linear one, W, N, NE

struct Px {
  dvec3 n{0, 0, 1};  // decoded output value, normalized
  bool valid = false;
  // Squared chord from each part's prediction to n, rounded to float32 (the format's precision)
  // and held as double: the scores add them up in double without a conversion each.
  double err[kSub] = {0, 0, 0, 0};
};

struct Models {
  MaskModel mask;
  Bit zero_cell[kBuckets];  // the cell (0, 0): most pixels, one decision
  Bit escape[2];
  IntModel a[kBuckets];
  IntModel b[kBuckets][3];
};

double med(double a, double b, double c) {
  if (c >= std::max(a, b)) return std::min(a, b);
  if (c <= std::min(a, b)) return std::max(a, b);
  return a + b - c;
}

// Where no combination applies: the first valid of W, N, NE, NW, else +z.
UVC_PIXEL_INLINE dvec3 single_neighbour(const Px* w, const Px* n, const Px* ne, const Px* nw) {
  if (w) return w->n;
  if (n) return n->n;
  if (ne) return ne->n;
  if (nw) return nw->n;
  return dvec3(0, 0, 1);
}

dvec3 predict(const Px* cur, const Px* prev, const Px* prev2, uint32_t x, uint32_t width, Predictor pr) {
  const Px* w = x > 0 && cur[x - 1].valid ? &cur[x - 1] : nullptr;
  const Px* n = prev && prev[x].valid ? &prev[x] : nullptr;
  const Px* nw = prev && x > 0 && prev[x - 1].valid ? &prev[x - 1] : nullptr;
  const Px* ne = prev && x + 1 < width && prev[x + 1].valid ? &prev[x + 1] : nullptr;
  if (w && n && pr != Predictor::west) {
    dvec3 q = w->n + n->n;
    if (nw && (pr == Predictor::planar || (pr == Predictor::smooth && !ne))) q = w->n + n->n - nw->n;
    if (nw && ne && (pr == Predictor::smooth || pr == Predictor::wide)) q = w->n + 0.5 * (ne->n - nw->n);
    if (nw && ne && pr == Predictor::wide && x > 1 && cur[x - 2].valid && prev2 && prev2[x].valid)
      q = 0.5 * w->n + 0.25 * n->n - 0.125 * nw->n + 0.625 * ne->n + 0.125 * cur[x - 2].n - 0.375 * prev2[x].n;
    if (nw && pr == Predictor::med)
      q = dvec3(med(w->n.x, n->n.x, nw->n.x), med(w->n.y, n->n.y, nw->n.y), med(w->n.z, n->n.z, nw->n.z));
    const double len = glm::length(q);
    if (len > 1e-3) return q / len;
  }
  return single_neighbour(w, n, ne, nw);
}

constexpr double kHexRow = 0.86602540378443864676;  // sqrt(3) / 2

// The adaptive predictor (Predictor::adaptive): the linear (wide) prediction, W, N and NE, each
// weighted by the inverse square of its errors at the decoded neighbours W, N, NW, NE; near an
// edge the parts from the pixel's own side win, in smooth regions the linear one does.
struct Parts {
  dvec3 sub[kSub] = {dvec3(0, 0, 0), dvec3(0, 0, 0), dvec3(0, 0, 0), dvec3(0, 0, 0)};
  bool has[kSub] = {false, false, false, false};
};

// The wide prediction with predict()'s fallbacks, from the neighbours' pointers (null: missing).
UVC_PIXEL_INLINE dvec3 wide_part(const Px* w, const Px* n, const Px* nw, const Px* ne, const Px* ww, const Px* nn) {
  if (w && n) {
    dvec3 q;
    if (nw && ne && ww && nn)
      return 0.5 * w->n + 0.25 * n->n - 0.125 * nw->n + 0.625 * ne->n + 0.125 * ww->n - 0.375 * nn->n;
    if (nw && ne)
      q = w->n + 0.5 * (ne->n - nw->n);
    else
      q = w->n + n->n;
    const double len = glm::length(q);
    if (len > 1e-3) return q / len;
  }
  return single_neighbour(w, n, ne, nw);
}

UVC_PIXEL_INLINE dvec3 predict_adaptive(const Px* cur, const Px* prev, const Px* prev2, uint32_t x, uint32_t width, double eps, Parts& parts) {
  const Px* w = x > 0 && cur[x - 1].valid ? &cur[x - 1] : nullptr;
  const Px* n = prev && prev[x].valid ? &prev[x] : nullptr;
  const Px* nw = prev && x > 0 && prev[x - 1].valid ? &prev[x - 1] : nullptr;
  const Px* ne = prev && x + 1 < width && prev[x + 1].valid ? &prev[x + 1] : nullptr;
  const Px* ww = x > 1 && cur[x - 2].valid ? &cur[x - 2] : nullptr;
  const Px* nn = prev2 && prev2[x].valid ? &prev2[x] : nullptr;
  parts.sub[0] = wide_part(w, n, nw, ne, ww, nn);
  parts.has[0] = true;
  const Px* single[3] = {w, n, ne};
  for (int k = 1; k < kSub; ++k) {
    parts.has[k] = single[k - 1] != nullptr;
    if (parts.has[k]) parts.sub[k] = single[k - 1]->n;
  }
  if (!(w || n || nw || ne)) return parts.sub[0];
  double score[kSub] = {0, 0, 0, 0};
  for (const Px* q : {w, n, nw, ne})
    if (q)
      for (int k = 0; k < kSub; ++k) score[k] += q->err[k];
  dvec3 sum(0, 0, 0);
  for (int k = 0; k < kSub; ++k)
    if (parts.has[k]) {
      const double d = score[k] + eps;
      sum += parts.sub[k] * (1.0 / (d * d));
    }
  const double len = glm::length(sum);
  return len > 1e-3 ? sum / len : parts.sub[0];
}

UVC_PIXEL_INLINE void record_errors(Px& px, const Parts& parts) {
  for (int k = 0; k < kSub; ++k) {
    const dvec3 d = parts.sub[k] - px.n;
    px.err[k] = parts.has[k] ? double(float(glm::dot(d, d))) : 4.0;
  }
}

struct Frame {
  dvec3 e1, e2, p;
  explicit Frame(const dvec3& pred) : e1(any_orthogonal(pred)), e2(glm::cross(pred, e1)), p(pred) {}
  // Cell (a, b) of the grid: square (a s, b s), or hexagonal (s (a + b / 2), s b sqrt(3) / 2).
  dvec3 from_cell(double step, bool hex, int64_t a, int64_t b) const {
    if (a == 0 && b == 0) return p;  // exactly, and the decoder needs no frame for it
    const double u = hex ? (double(a) + 0.5 * double(b)) * step : double(a) * step;
    const double v = hex ? double(b) * (step * kHexRow) : double(b) * step;
    const double q = 0.25 * (u * u + v * v);
    const double k = 1.0 / (1.0 + q);
    return (u * k) * e1 + (v * k) * e2 + ((1.0 - q) * k) * p;
  }
};

// The output-typed value of r: its components as float or as half (bits in h).
UVC_PIXEL_INLINE void round_out(const dvec3& r, PixelType t, float o[3], uint16_t h[3]) {
  const double c[3] = {r.x, r.y, r.z};
  for (int i = 0; i < 3; ++i) {
    o[i] = float(c[i]);
    if (t == PixelType::f16) o[i] = round_to_half(o[i], h[i]);
  }
}

dvec3 as_dvec(const float o[3]) { return dvec3(o[0], o[1], o[2]); }

void store(Decoded& out, PixelType t, size_t i, const float o[3], const uint16_t h[3]) {
  std::memcpy(&out.xyz[3 * i], o, 12);
  if (t == PixelType::f16) std::memcpy(&out.typed[6 * i], h, 6);  // the host is little-endian
  else std::memcpy(&out.typed[12 * i], o, 12);
}

constexpr int64_t kCellLimit = int64_t(1) << 30;
constexpr uint32_t kEscapeMag = 1024;

int64_t clamp_cell(double c) {
  if (!(c > -double(kCellLimit))) return -kCellLimit;
  if (!(c < double(kCellLimit))) return kCellLimit;
  return int64_t(std::llround(c));
}

// Ring r around (0, 0): its cells in a fixed order.
int ring_cells(int r, int (*cells)[2]) {
  int n = 0;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      if (std::max(std::abs(dx), std::abs(dy)) == r) cells[n][0] = dx, cells[n][1] = dy, ++n;
  return n;
}

}  // namespace

void encode_tangent(const Source& s, const StripeParams& p, StripeOut& out) {
  const uint32_t W = p.width;
  RangeEncoder rc;
  auto m = std::make_unique<Models>();
  RowWindow<Px> rows(W);
  int ring[25][2];
  // The stripe's own choices first: predictor, then the grid step's bits.
  rc.encode_direct(uint32_t(p.predictor), 3);
  rc.encode_direct(p.hex, 1);
  uint64_t step_bits;
  std::memcpy(&step_bits, &p.step, 8);
  for (int k = 3; k >= 0; --k) rc.encode_direct(uint32_t(step_bits >> (16 * k)) & 0xffffu, 16);
  const double eps = 0.05 * p.step * p.step;  // the adaptive predictor's floor (measured: 0.01..0.05 alike, 1 worse)
  for (uint32_t y = p.y0; y < p.y1; ++y) {
    [[maybe_unused]] const auto [cur, prev, prev2, mc, mp, zc, zp, vc, vp] = rows.at(y - p.y0);
    for (uint32_t x = 0; x < W; ++x) {
      const bool v = source_valid(s, x, y);
      if (p.has_mask) rc.encode(m->mask.at(vc, vp, x, W), v);
      vc[x] = v;
      cur[x].valid = v;
      mc[x] = 0;
      if (!v) continue;
      dvec3 t;
      if (!source_vector(s, p.type, x, y, t)) {
        if (!out.bad_input) out.bad_input = true, out.bad_index = uint64_t(y) * W + x;
        t = dvec3(0, 0, 1);
      }
      Parts parts;
      const dvec3 pred = p.predictor == Predictor::adaptive ? predict_adaptive(cur, prev, prev2, x, W, eps, parts)
                                                            : predict(cur, prev, prev2, x, W, p.predictor);
      const Frame f(pred);
      const double lz = glm::dot(t, pred), den = 1.0 + lz;
      int64_t a0 = 0, b0 = 0;
      bool found = false;
      int64_t best_a = 0, best_b = 0;
      float o[3];
      uint16_t h[3];
      double ratio = 0;
      dvec3 rec;  // the reconstruction before output rounding: what later predictions use
      if (den > 1e-9) {
        const double u = 2.0 * glm::dot(t, f.e1) / den, v = 2.0 * glm::dot(t, f.e2) / den;
        b0 = clamp_cell(p.hex ? v / (p.step * kHexRow) : v / p.step);
        a0 = clamp_cell(p.hex ? u / p.step - 0.5 * double(b0) : u / p.step);
        for (int r = 0; r <= 2 && !found; ++r) {
          const int nc = ring_cells(r, ring);
          int64_t best_cost = std::numeric_limits<int64_t>::max();
          for (int k = 0; k < nc; ++k) {
            const int64_t a = a0 + ring[k][0], b = b0 + ring[k][1];
            float oo[3];
            uint16_t hh[3];
            const dvec3 c = f.from_cell(p.step, p.hex, a, b);
            round_out(c, p.type, oo, hh);
            const int64_t cost = std::abs(a) + std::abs(b);
            if (cost < best_cost && within(as_dvec(oo), t, p.tan_bound)) {
              best_cost = cost, best_a = a, best_b = b, found = true, ratio = angle_ratio(as_dvec(oo), t);
              std::memcpy(o, oo, 12), std::memcpy(h, hh, 6);
              rec = c;
            }
          }
        }
      }
      const uint32_t act = activity(mc, mp, x);
      const int escaped_near = mc[ptrdiff_t(x) - 1] == kEscapeMag || mp[x] == kEscapeMag;
      const int ba = bucket(act);
      const bool zero_cell = found && best_a == 0 && best_b == 0;
      rc.encode(m->zero_cell[ba], !zero_cell);
      if (!zero_cell) rc.encode(m->escape[escaped_near], !found);
      if (zero_cell) {
        mc[x] = 0;
      } else if (found) {
        encode_int(rc, m->a[ba], best_a);
        encode_int(rc, m->b[ba][std::min<int64_t>(std::abs(best_a), 2)], best_b, best_a == 0);
        mc[x] = uint32_t(std::min<int64_t>(std::abs(best_a) + std::abs(best_b), kEscapeMag - 1));
      } else {
        // The output value nearest the target; for half, the best of the 27 around its rounding.
        round_out(t, p.type, o, h);
        ratio = angle_ratio(as_dvec(o), t);
        if (p.type == PixelType::f16) {
          const uint16_t h0[3] = {h[0], h[1], h[2]};
          for (int d = 0; d < 27; ++d) {
            uint16_t hh[3];
            float oo[3];
            for (int i = 0, q = d; i < 3; ++i, q /= 3) {
              const int step = q % 3 - 1;  // one ulp either way; sign-magnitude bits stay finite near 1
              hh[i] = uint16_t((h0[i] & 0x7fffu) == 0 && step < 0 ? h0[i] : h0[i] + step);
              oo[i] = half_to_float(hh[i]);
            }
            if (!std::isfinite(oo[0]) || !std::isfinite(oo[1]) || !std::isfinite(oo[2])) continue;
            if (oo[0] == 0 && oo[1] == 0 && oo[2] == 0) continue;
            const double rr = angle_ratio(as_dvec(oo), t);
            if (rr < ratio) ratio = rr, std::memcpy(o, oo, 12), std::memcpy(h, hh, 6);
          }
          for (int i = 0; i < 3; ++i) rc.encode_direct(h[i], 16);
        } else {
          for (int i = 0; i < 3; ++i) {
            uint32_t bits;
            std::memcpy(&bits, &o[i], 4);
            rc.encode_direct(bits >> 16, 16);
            rc.encode_direct(bits & 0xffffu, 16);
          }
        }
        mc[x] = kEscapeMag;
        rec = glm::normalize(as_dvec(o));
      }
      out.max_ratio = std::max(out.max_ratio, ratio);
      cur[x].n = rec;
      if (p.predictor == Predictor::adaptive) record_errors(cur[x], parts);
    }
  }
  out.bytes = rc.finish();
}

bool decode_tangent(const uint8_t* data, size_t n, const StripeParams& sp, Decoded& out) {
  const uint32_t W = sp.width;
  RangeDecoder rd(data, n);
  StripeParams p = sp;
  p.predictor = Predictor(rd.decode_direct(3));
  if (p.predictor > Predictor::adaptive) return false;
  p.hex = rd.decode_direct(1);
  uint64_t step_bits = 0;
  for (int k = 0; k < 4; ++k) step_bits = (step_bits << 16) | rd.decode_direct(16);
  std::memcpy(&p.step, &step_bits, 8);
  if (!(p.step > 0 && p.step <= 4)) return false;
  auto m = std::make_unique<Models>();
  RowWindow<Px> rows(W);
  const double eps = 0.05 * p.step * p.step;  // the adaptive predictor's floor (measured: 0.01..0.05 alike, 1 worse)
  for (uint32_t y = p.y0; y < p.y1; ++y) {
    [[maybe_unused]] const auto [cur, prev, prev2, mc, mp, zc, zp, vc, vp] = rows.at(y - p.y0);
    for (uint32_t x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x;
      const bool v = p.has_mask ? rd.decode(m->mask.at(vc, vp, x, W)) != 0 : true;
      vc[x] = v;
      cur[x].valid = v;
      mc[x] = 0;
      out.mask[i] = v;
      if (!v) continue;
      const uint32_t act = activity(mc, mp, x);
      const int escaped_near = mc[ptrdiff_t(x) - 1] == kEscapeMag || mp[x] == kEscapeMag;
      float o[3];
      uint16_t h[3];
      Parts parts;
      const dvec3 pred = p.predictor == Predictor::adaptive ? predict_adaptive(cur, prev, prev2, x, W, eps, parts)
                                                            : predict(cur, prev, prev2, x, W, p.predictor);
      const int ba = bucket(act);
      const bool zero_cell = !rd.decode(m->zero_cell[ba]);
      dvec3 rec;  // the reconstruction before output rounding: what later predictions use
      if (zero_cell || !rd.decode(m->escape[escaped_near])) {
        int64_t a = 0, b = 0;
        if (!zero_cell) {
          decode_int(rd, m->a[ba], a);
          decode_int(rd, m->b[ba][std::min<int64_t>(std::abs(a), 2)], b, a == 0);
        }
        rec = zero_cell ? pred : Frame(pred).from_cell(p.step, p.hex, a, b);
        round_out(rec, p.type, o, h);
        mc[x] = uint32_t(std::min<int64_t>(std::abs(a) + std::abs(b), kEscapeMag - 1));
      } else {
        for (int k = 0; k < 3; ++k) {
          if (p.type == PixelType::f16) {
            h[k] = uint16_t(rd.decode_direct(16));
            o[k] = half_to_float(h[k]);
          } else {
            const uint32_t bits = (rd.decode_direct(16) << 16) | rd.decode_direct(16);
            std::memcpy(&o[k], &bits, 4);
          }
        }
        if (!std::isfinite(o[0]) || !std::isfinite(o[1]) || !std::isfinite(o[2])) return false;
        if (o[0] == 0 && o[1] == 0 && o[2] == 0) return false;
        mc[x] = kEscapeMag;
        rec = glm::normalize(as_dvec(o));
      }
      if (!rd.ok()) return false;
      store(out, p.type, i, o, h);
      cur[x].n = rec;
      if (p.predictor == Predictor::adaptive) record_errors(cur[x], parts);
    }
  }
  return rd.ok();
}

}  // namespace uvc::detail::image
