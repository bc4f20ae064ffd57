// The positions stream (docs/cloud-codec.md, "Positions"): lossless, as differences of the
// order-preserving integer images of the float bits between consecutive stored points; or
// quantized on a grid of step < 2 * position_error, as differences of grid coordinates (mode 1)
// or, reordered, as the leaves of an octree of the grid coordinates (mode 2, cloud/octree.hpp).
#include "cloud/coder.hpp"
#include "cloud/octree.hpp"
#include "cloud/sort.hpp"
#include "cloud/streams.hpp"
#include "internal/morton.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <memory>

namespace uvc::detail::cloud {

namespace {

constexpr uint8_t kLossless = 0, kQuantized = 1, kOctree = 2;
constexpr size_t kHeader = 4, kQuantHeader = 4 + 5 * 8, kOctreeHeader = kQuantHeader + 4 + 1;
constexpr int kClasses = 65;  // wide_class values
constexpr size_t kAhead = 16;

double value_at(const Source& s, size_t i, int c) {
  if (s.position_type == PositionType::f32) return double(static_cast<const float*>(s.positions)[3 * i + size_t(c)]);
  return static_cast<const double*>(s.positions)[3 * i + size_t(c)];
}
uint64_t bits_at(const Source& s, size_t i, int c) {
  if (s.position_type == PositionType::f32) return f32_bits(static_cast<const float*>(s.positions)[3 * i + size_t(c)]);
  return f64_bits(static_cast<const double*>(s.positions)[3 * i + size_t(c)]);
}
// A coordinate's bits into the output (vb bytes, 4 or 8): with a constant width, one store.
void store_value(uint8_t* p, uint64_t bits, size_t vb) {
  if (vb == 4) store_le(p, bits, 4);
  else store_le(p, bits, 8);
}
double value_of_bits(uint64_t b, int width) { return width == 32 ? double(f32_from(uint32_t(b))) : f64_from(b); }

bool finite_point(const Source& s, size_t i) {
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(value_at(s, i, c))) return false;
  return true;
}

// The context of coordinate c's difference: the class of its previous difference, and whether
// this point's previous coordinate jumped (class 2 or more above its own previous) or settled.
int jump(const uint64_t prev_d[3], const uint64_t cur_d[3], int c) {
  if (c == 0) return 0;
  const int now = wide_class(cur_d[c - 1]), before = wide_class(prev_d[c - 1]);
  return int(now >= before + 2) + 2 * int(now + 2 <= before);  // (no branch: the classes are noisy)
}

// Per-axis bounds of the points with three finite coordinates, and their largest |coordinate|.
void finite_bounds(const Source& s, double lo[3], double hi[3], double& amax) {
  for (int c = 0; c < 3; ++c) lo[c] = hi[c] = 0;
  amax = 0;
  bool first = true;
  for (size_t i = 0; i < s.count; ++i) {
    if (!finite_point(s, i)) continue;
    for (int c = 0; c < 3; ++c) {
      const double v = value_at(s, i, c);
      if (first || v < lo[c]) lo[c] = v;
      if (first || v > hi[c]) hi[c] = v;
      amax = std::max(amax, std::fabs(v));
    }
    first = false;
  }
}

struct Models {
  WideModel d[3][kClasses][3];
  Bit escape[2];
};

// The grid of modes 1 and 2: a point's grid integers q and its decoded values y, or false
// (the point escapes) for a non-finite coordinate or one outside the bound once decoded.
struct Grid {
  double lo[3] = {0, 0, 0}, step = 0, bound = 0;
  int width = 32;
  bool quantize(const Source& s, size_t i, uint64_t q[3], double y[3], double& err) const {
    if (!finite_point(s, i)) return false;
    err = 0;
    for (int c = 0; c < 3; ++c) {
      const double x = value_at(s, i, c);
      q[c] = uint64_t(int64_t(std::nearbyint((x - lo[c]) / step)));
      y[c] = value(q[c], c);
      err = std::max(err, std::fabs(y[c] - x));
    }
    return err <= bound;
  }
  // grid integer q's coordinate c, in double and as the position type holds it
  double exact(uint64_t q, int c) const { return lo[c] + double(int64_t(q)) * step; }
  double typed(double v) const { return width == 32 ? double(float(v)) : v; }
  double value(uint64_t q, int c) const { return typed(exact(q, c)); }
  // The decoder's value(): false where float32 cannot hold the coordinate (a damaged stream: the
  // encoder's grid never leaves float32).
  bool decode(uint64_t q, int c, double& y) const {
    const double v = exact(q, c);
    if (width == 32 && !(std::fabs(v) <= double(FLT_MAX))) return false;
    y = typed(v);
    return true;
  }
  // The bits the position type stores for a value() or decode() result.
  uint64_t bits(double y) const { return width == 32 ? f32_bits(float(y)) : f64_bits(y); }
};

// The grid header of modes 1 and 2 (bytes 4 to 43): step, origin, declared max error; false
// unless they are finite, the step above 0 and the error at least 0.
bool read_grid(const uint8_t* data, int width, Grid& g, double& declared) {
  g = Grid{{0, 0, 0}, load_f64(data + 4), 0, width};
  for (int c = 0; c < 3; ++c) g.lo[c] = load_f64(data + 12 + 8 * c);
  declared = load_f64(data + 36);
  return g.step > 0 && std::isfinite(g.step) && std::isfinite(g.lo[0]) && std::isfinite(g.lo[1]) && std::isfinite(g.lo[2]) &&
         declared >= 0 && std::isfinite(declared);
}


// Mode 2 (reordered grids of up to 2^21 steps an axis): the stored order is the grid points in
// Morton order of q (ties by input index), then the escaped points in input order, which is the
// order the decoder produces. False (nothing written) for a grid too fine for the octree.
bool encode_octree_positions(const Source& src, const Grid& g, std::vector<uint32_t>& order, std::vector<uint8_t>& out,
                             std::vector<double>& decoded, std::vector<uint8_t>& usable, double& max_error) {
  const size_t n = src.count;
  std::vector<std::pair<uint64_t, uint32_t>> keyed;
  keyed.reserve(n);
  std::vector<uint32_t> escaped;
  std::vector<double> values(3 * n);  // the decoded values, by input index (grid points)
  uint64_t span = 0;
  max_error = 0;
  for (size_t i = 0; i < n; ++i) {
    uint64_t q[3];
    double err = 0;
    if (!g.quantize(src, i, q, &values[3 * i], err)) {
      escaped.push_back(uint32_t(i));
      continue;
    }
    max_error = std::max(max_error, err);
    span |= q[0] | q[1] | q[2];
    if (span >> kMaxOctreeDepth) return false;
    keyed.push_back({morton3_encode(q[0], q[1], q[2]), uint32_t(i)});
  }
  int depth = 0;
  while (span >> depth) ++depth;
  sort_by_key(keyed);
  std::vector<uint64_t> codes(keyed.size());
  order.resize(n);
  decoded.assign(3 * n, 0);
  usable.assign(n, 0);
  for (size_t s = 0; s < keyed.size(); ++s) {
    codes[s] = keyed[s].first;
    const size_t i = order[s] = keyed[s].second;
    std::copy(&values[3 * i], &values[3 * i] + 3, &decoded[3 * s]);
    usable[s] = 1;
  }
  out.assign({kPositionsOctreeVersion, uint8_t(g.width == 32 ? 0 : 1), kOctree, 0});
  put_f64(out, g.step);
  for (int c = 0; c < 3; ++c) put_f64(out, g.lo[c]);
  put_f64(out, max_error);
  uint8_t e[4];
  store_le(e, escaped.size(), 4);
  out.insert(out.end(), e, e + 4);
  out.push_back(uint8_t(depth));
  RangeEncoder rc;
  encode_octree(rc, codes, depth);
  BitWriter raw;
  for (size_t k = 0; k < escaped.size(); ++k) {  // the source's bits
    const size_t s = keyed.size() + k, i = order[s] = escaped[k];
    for (int c = 0; c < 3; ++c) {
      const uint64_t b = bits_at(src, i, c);
      put_bits(raw, b, g.width);
      decoded[3 * s + size_t(c)] = value_of_bits(b, g.width);
    }
    usable[s] = finite_point(src, i);
  }
  append_bodies(out, rc.finish(), raw.finish());
  return true;
}

// Mode 2 (version 2): the grid header, the escaped count and the depth, then the bodies.
Status decode_octree_positions(const uint8_t* data, size_t size, size_t n, Decoded& out, std::vector<double>& decoded,
                               std::vector<uint8_t>& usable) {
  if (size < kOctreeHeader) return fail(UVC_ERROR_TRUNCATED, "cloud positions: the stream is shorter than its octree header");
  if (data[1] > 1 || data[2] != kOctree || data[3] != 0) return fail(UVC_ERROR_CORRUPT, "cloud positions: bad header (type, mode or flags)");
  Grid g;
  const bool grid_ok = read_grid(data, data[1] == 0 ? 32 : 64, g, out.max_position_error);
  const uint64_t escaped = load_le(data + 44, 4);
  const int depth = data[48];
  if (!grid_ok || depth > kMaxOctreeDepth)
    return fail(UVC_ERROR_CORRUPT, "cloud positions: bad grid (step, origin, declared error or depth)");
  size_t body = 0, raw_size = 0;
  if (!bodies_fit(data, size, kOctreeHeader, body, raw_size))
    return fail(UVC_ERROR_TRUNCATED, "cloud positions: the stream's sizes do not match its bytes");
  // every grid point costs a decision at least (its leaf's count), every escaped one its raw bits
  if (n > 0xFFFFFFFFull || escaped > n || escaped * uint64_t(3 * g.width) > 8 * uint64_t(raw_size) ||
      n - escaped > uint64_t(body) * kMaxDecisionsPerByte)
    return fail(UVC_ERROR_CORRUPT, "cloud positions: the stream is too short for " + std::to_string(n) + " points");
  const size_t grid = size_t(n - escaped), at = kOctreeHeader + 8;
  Decoder rd(data + at, body);
  std::vector<uint64_t> codes;
  UVC_TRY(decode_octree(rd, depth, grid, codes));
  if (!rd.ok()) return fail(UVC_ERROR_TRUNCATED, "cloud positions: the stream ends inside the octree");
  out.count = n;
  out.position_type = g.width == 32 ? PositionType::f32 : PositionType::f64;
  const size_t vb = size_t(g.width / 8);
  out.positions.assign(3 * n * vb, 0);
  decoded.assign(3 * n, 0);
  usable.assign(n, 0);
  for (size_t s = 0; s < grid; ++s) {
    for (int c = 0; c < 3; ++c) {
      const uint64_t q = morton3_compact(codes[s] >> (2 - c));
      double y;
      if (!g.decode(q, c, y)) return fail(UVC_ERROR_CORRUPT, "cloud positions: a value out of range at point " + std::to_string(s));
      decoded[3 * s + size_t(c)] = y;
      store_value(out.positions.data() + (3 * s + size_t(c)) * vb, g.bits(y), vb);
    }
    usable[s] = 1;
  }
  BitReader raw(data + at + body + 8, raw_size);
  for (size_t s = grid; s < n; ++s) {
    bool finite = true;
    for (int c = 0; c < 3; ++c) {
      const uint64_t b = get_bits(raw, g.width);
      const double v = value_of_bits(b, g.width);
      finite = finite && std::isfinite(v);
      decoded[3 * s + size_t(c)] = v;
      store_value(out.positions.data() + (3 * s + size_t(c)) * vb, b, vb);
    }
    usable[s] = finite;
  }
  if (!raw.ok()) return fail(UVC_ERROR_TRUNCATED, "cloud positions: the stream ends inside its escaped points");
  return Status::success();
}

}  // namespace

void choose_order(const Source& src, bool keep_order, std::vector<uint32_t>& order) {
  const size_t n = src.count;
  order.resize(n);
  for (size_t i = 0; i < n; ++i) order[i] = uint32_t(i);
  if (keep_order || n < 2) return;
  double lo[3], hi[3], amax;
  finite_bounds(src, lo, hi, amax);
  // one scale for the three axes (cubic cells), so that the curve's steps are alike in space
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  const double scale = extent > 0 && std::isfinite(extent) ? double((1 << 21) - 1) / extent : 0;
  std::vector<std::pair<uint64_t, uint32_t>> keyed(n);
  for (size_t i = 0; i < n; ++i) {
    uint64_t key = ~uint64_t(0);  // non-finite points last, in input order
    if (finite_point(src, i)) {
      uint64_t q[3];
      for (int c = 0; c < 3; ++c) {
        double t = (value_at(src, i, c) - lo[c]) * scale;
        if (!(t >= 0)) t = 0;
        if (t > double((1 << 21) - 1)) t = double((1 << 21) - 1);
        q[c] = uint64_t(t);
      }
      key = morton3_encode(q[0], q[1], q[2]);
    }
    keyed[i] = {key, uint32_t(i)};
  }
  sort_by_key(keyed);
  for (size_t i = 0; i < n; ++i) order[i] = keyed[i].second;
}

Status encode_positions(const Source& src, const Params& params, std::vector<uint32_t>& order, std::vector<uint8_t>& out,
                        std::vector<double>& decoded, std::vector<uint8_t>& usable, double& max_error) {
  const size_t n = src.count;
  const double position_error = params.position_error;
  const int width = src.position_type == PositionType::f32 ? 32 : 64;
  decoded.assign(3 * n, 0);
  usable.assign(n, 0);
  max_error = 0;
  // The grid: step = 2 (D - margin), the margin covering the rounding of o + q * step and of the
  // cast to the output type; without room for it (or with too fine a grid) positions stay lossless.
  double lo[3], hi[3], amax;
  finite_bounds(src, lo, hi, amax);
  const double margin = amax * (width == 32 ? 0x1p-23 : 0x1p-50) + 0x1p-1000;
  double step = 2 * (position_error - margin);
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  const bool quantized = position_error > 0 && step > 0 && extent / step < 0x1p40;
  const Grid grid{{lo[0], lo[1], lo[2]}, step, position_error, width};
  if (quantized && !params.keep_order && params.position_coder != 1 &&
      encode_octree_positions(src, grid, order, out, decoded, usable, max_error))
    return Status::success();
  choose_order(src, params.keep_order, order);
  out.assign({kPositionsVersion, uint8_t(width == 32 ? 0 : 1), quantized ? kQuantized : kLossless, 0});
  const size_t measured_at = out.size() + 4 * 8;
  if (quantized) {
    put_f64(out, step);
    for (int c = 0; c < 3; ++c) put_f64(out, lo[c]);
    put_f64(out, 0);  // the measured max error, written below
  }
  auto models = std::make_unique<Models>();
  RangeEncoder rc;
  BitWriter raw;
  uint64_t prev[3] = {0, 0, 0}, prev_d[3] = {0, 0, 0}, cur_d[3] = {0, 0, 0};
  int prev_escape = 0;
  const size_t vb = width / 8;
  for (size_t s = 0; s < n; ++s) {
    const size_t i = order[s];
    // the points are read in stored order, scattered in the source: ask for one a few ahead
    if (s + kAhead < n) prefetch(static_cast<const uint8_t*>(src.positions) + 3 * vb * order[s + kAhead]);
    if (!quantized) {
      for (int c = 0; c < 3; ++c) {
        const uint64_t b = bits_at(src, i, c);
        const uint64_t u = ordered_bits(b, width);
        const uint64_t d = u - prev[c];
        encode_wide(rc, raw, models->d[c][wide_class(prev_d[c])][jump(prev_d, cur_d, c)], d);
        prev[c] = u;
        cur_d[c] = d;
        decoded[3 * s + size_t(c)] = value_of_bits(b, width);
      }
      std::copy(cur_d, cur_d + 3, prev_d);
      usable[s] = finite_point(src, i);
      continue;
    }
    uint64_t q[3] = {0, 0, 0};
    double y[3] = {0, 0, 0}, err = 0;
    const bool escape = !grid.quantize(src, i, q, y, err);
    rc.encode(models->escape[prev_escape], escape);
    prev_escape = escape;
    if (escape) {  // the source's bits
      for (int c = 0; c < 3; ++c) {
        const uint64_t b = bits_at(src, i, c);
        put_bits(raw, b, width);
        decoded[3 * s + size_t(c)] = value_of_bits(b, width);
      }
      usable[s] = finite_point(src, i);
      continue;
    }
    max_error = std::max(max_error, err);
    for (int c = 0; c < 3; ++c) {
      const uint64_t d = q[c] - prev[c];
      encode_wide(rc, raw, models->d[c][wide_class(prev_d[c])][jump(prev_d, cur_d, c)], d);
      prev[c] = q[c];
      cur_d[c] = d;
      decoded[3 * s + size_t(c)] = y[c];
    }
    std::copy(cur_d, cur_d + 3, prev_d);
    usable[s] = 1;
  }
  if (quantized) store_f64(out.data() + measured_at, max_error);
  append_bodies(out, rc.finish(), raw.finish());
  return Status::success();
}

Status decode_positions(const uint8_t* data, size_t size, size_t n, Decoded& out, std::vector<double>& decoded,
                        std::vector<uint8_t>& usable) {
  if (size < kHeader) return fail(UVC_ERROR_TRUNCATED, "cloud positions: the stream is shorter than its header");
  if (data[0] == kPositionsOctreeVersion) return decode_octree_positions(data, size, n, out, decoded, usable);
  if (data[0] != kPositionsVersion) return fail(UVC_ERROR_UNSUPPORTED, "cloud positions: unknown stream version " + std::to_string(data[0]));
  if (data[1] > 1 || data[2] > 1 || data[3] != 0) return fail(UVC_ERROR_CORRUPT, "cloud positions: bad header (type, mode or flags)");
  const int width = data[1] == 0 ? 32 : 64;
  const bool quantized = data[2] == kQuantized;
  Grid g;
  size_t at = kHeader;
  out.max_position_error = 0;
  if (quantized) {
    if (size < kQuantHeader) return fail(UVC_ERROR_TRUNCATED, "cloud positions: the stream is shorter than its grid header");
    if (!read_grid(data, width, g, out.max_position_error))
      return fail(UVC_ERROR_CORRUPT, "cloud positions: bad grid (step, origin or declared error)");
    at = kQuantHeader;
  }
  size_t body = 0, raw_size = 0;
  if (!bodies_fit(data, size, at, body, raw_size))
    return fail(UVC_ERROR_TRUNCATED, "cloud positions: the stream's sizes do not match its bytes");
  at += 8;
  // a point costs 3 decisions at least (three zero flags), or an escape and 96 raw bits: 3 n is at
  // most the decisions the body can hold plus 3 per 12 raw bytes
  if (n > 0xFFFFFFFFull || 3 * uint64_t(n) > uint64_t(body) * kMaxDecisionsPerByte + uint64_t(raw_size) / 4 + 3)
    return fail(UVC_ERROR_CORRUPT, "cloud positions: the stream is too short for " + std::to_string(n) + " points");
  out.count = n;
  out.position_type = width == 32 ? PositionType::f32 : PositionType::f64;
  const size_t vb = size_t(width / 8);
  out.positions.assign(3 * n * vb, 0);
  decoded.assign(3 * n, 0);
  usable.assign(n, 0);
  auto models = std::make_unique<Models>();
  Decoder rd(data + at, body);
  BitReader raw(data + at + body + 8, raw_size);
  uint64_t prev[3] = {0, 0, 0}, prev_d[3] = {0, 0, 0}, cur_d[3] = {0, 0, 0};
  int prev_escape = 0;
  const uint64_t top = width == 32 ? 0xFFFFFFFFull : ~uint64_t(0);
  for (size_t s = 0; s < n; ++s) {
    uint64_t bits[3];
    bool finite = true;
    int escape = 0;
    if (quantized) {
      escape = rd.decode(models->escape[prev_escape]);
      prev_escape = escape;
    }
    if (!quantized || escape) {
      for (int c = 0; c < 3; ++c) {
        if (!quantized) {
          const uint64_t d = decode_wide(rd, raw, models->d[c][wide_class(prev_d[c])][jump(prev_d, cur_d, c)]);
          const uint64_t u = prev[c] + d;
          if (u > top) return fail(UVC_ERROR_CORRUPT, "cloud positions: a value out of range at point " + std::to_string(s));
          prev[c] = u;
          cur_d[c] = d;
          bits[c] = bits_from_ordered(u, width);
        } else {
          bits[c] = get_bits(raw, width);
        }
        const double v = value_of_bits(bits[c], width);
        finite = finite && std::isfinite(v);
        decoded[3 * s + size_t(c)] = v;
      }
    } else {
      for (int c = 0; c < 3; ++c) {
        const uint64_t d = decode_wide(rd, raw, models->d[c][wide_class(prev_d[c])][jump(prev_d, cur_d, c)]);
        prev[c] += d;
        cur_d[c] = d;
        double y;
        if (!g.decode(prev[c], c, y)) return fail(UVC_ERROR_CORRUPT, "cloud positions: a value out of range at point " + std::to_string(s));
        bits[c] = g.bits(y);
        decoded[3 * s + size_t(c)] = y;
        finite = finite && std::isfinite(decoded[3 * s + size_t(c)]);
      }
    }
    if (!escape) std::copy(cur_d, cur_d + 3, prev_d);
    usable[s] = finite;
    for (int c = 0; c < 3; ++c) store_value(out.positions.data() + (3 * s + size_t(c)) * vb, bits[c], vb);
    if (!rd.ok() || !raw.ok()) return fail(UVC_ERROR_TRUNCATED, "cloud positions: the stream ends inside point " + std::to_string(s));
  }
  return Status::success();
}

}  // namespace uvc::detail::cloud
