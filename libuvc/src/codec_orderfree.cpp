// Codec 1: order-free, error-bounded coding of sets (see internal/codec_orderfree.hpp and
// format/SPEC.md, "Codec 1").
#include "internal/codec_orderfree.hpp"

#include "internal/buffer.hpp"
#include "internal/bytes.hpp"
#include "internal/entropy.hpp"
#include "internal/grouping.hpp"
#include "internal/kernels.hpp"
#include "internal/parallel.hpp"
#include "internal/rings.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>

namespace uvc::detail {

namespace {

constexpr uint64_t kBlockVectors = 65536;  // blocks are cut at ring boundaries past this many vectors
constexpr int kEscape = kMaxSymbols - 1;   // the rANS symbol of quotients >= 63 (then Elias gamma)
constexpr double kOutputSlackRad = 6e-8;   // rounding a unit vector to float32 moves it by < 5.2e-8 rad

enum : uint8_t { kModeGapsRans = 0, kModeCountsRans = 1, kModeGapsGolomb = 2 };
constexpr int kMaxSplit = 56;  // k: raw remainders of at most 56 bits (one 8-byte read)

inline int bit_length(uint64_t v) { return v ? 64 - __builtin_clzll(v) : 0; }

// ---- cell assignment, checked by decoding ---------------------------------------------------

// The cell of a vector whose representative decodes within the bound: the computed cell, or the
// best of its neighbours where rounding at a boundary put it just outside. Returns the exact
// error (radians) when it was computed, else -1 (the proxy showed it is below `screen`).
struct Assignment {
  uint32_t ring;
  uint64_t j;
  double error;
};

class Assigner {
 public:
  Assigner(const RingGrid& g, double bound) : g_(g), bound_(bound) {}

  // Lane i of a batch that cells_batch has placed; screen: sin^2 of the chunk's running maximum
  // (vectors below it need no exact error).
  bool settle(double x, double y, double z, const float* rep, double num, double den, double screen, Assignment& a) const {
    if (num < screen * den) {
      a.error = -1.0;
      return true;
    }
    a.error = error_exact(x, y, z, rep);
    if (a.error <= bound_) return true;
    // Rounding at a boundary put it just outside: take the best of the 3 x 3 neighbourhood
    // (azimuth wraps around each ring).
    const double phi = azimuth_fast(x, y);
    bool found = false;
    const uint32_t ring0 = a.ring;
    for (int dr = -1; dr <= 1; ++dr) {
      const int64_t r = int64_t(ring0) + dr;
      if (r < 0 || r >= int64_t(g_.rings())) continue;
      const uint64_t n = g_.ring_cells(uint32_t(r));
      const int64_t j0 = int64_t(std::min(std::max(std::floor((phi + kPi) * (double(n) / kTwoPi)), 0.0), double(n - 1)));
      for (int dj = -1; dj <= 1; ++dj) {
        const uint64_t j = uint64_t((j0 + dj + int64_t(n)) % int64_t(n));
        float d[3];
        g_.representative(uint32_t(r), j, d);
        const double e = error_exact(x, y, z, d);
        if (e <= bound_ && (!found || e < a.error)) {
          a = Assignment{uint32_t(r), j, e};
          found = true;
        }
      }
    }
    return found;
  }
  const RingGrid& grid() const { return g_; }

 private:
  const RingGrid& g_;
  double bound_;
};

// ---- block coding -----------------------------------------------------------------------------

struct Plan {
  uint8_t mode = kModeGapsGolomb;
  int k = 0;       // rANS modes: the raw remainder's bits
  uint64_t m = 1;  // Golomb mode: the parameter
  double bits = std::numeric_limits<double>::infinity();
};

inline uint64_t gamma_bits(uint64_t v) { return uint64_t(2 * bit_length(v + 1) - 1); }

// The exact size in bits of coding values with rANS at split k, its table included.
double rans_cost(const std::vector<uint64_t>& values, int k, std::vector<uint64_t>* hist_out) {
  std::vector<uint64_t> hist(kMaxSymbols, 0);
  uint64_t raw = 0;
  for (uint64_t v : values) {
    const uint64_t q = v >> k;
    if (q >= uint64_t(kEscape)) {
      ++hist[kEscape];
      raw += gamma_bits(q - kEscape);
    } else {
      ++hist[size_t(q)];
    }
  }
  raw += uint64_t(k) * values.size();
  const std::vector<uint32_t> f = normalize_frequencies(hist);
  double bits = double(raw);
  int nsym = 0;
  for (int s = 0; s < kMaxSymbols; ++s)
    if (hist[size_t(s)]) {
      bits += double(hist[size_t(s)]) * (kRansProbBits - std::log2(double(f[size_t(s)])));
      nsym = s + 1;
    }
  for (int s = 0; s < nsym; ++s) bits += 8.0 * double(varint_size(f[size_t(s)]));
  bits += 8.0 * (3 + 5 + 4);  // mode, k, nsym, the rANS length, the final state
  if (hist_out) *hist_out = hist;
  return bits;
}

// Golomb coding with parameter m: q = v / m in unary (q zeros, a one), then r = v % m in
// truncated binary, most significant bit first: with b = bits of m - 1 and u = 2^b - m, r < u
// takes b - 1 bits, others r + u in b bits. Rice coding is the case m = 2^k.
struct Golomb {
  uint64_t m;
  int b;
  uint64_t u;
  explicit Golomb(uint64_t m_) : m(m_), b(bit_length(m_ - 1)), u((uint64_t(1) << b) - m_) {}
  uint64_t bits(uint64_t v) const {
    const uint64_t r = v % m;
    return v / m + 1 + uint64_t(b == 0 ? 0 : (r < u ? b - 1 : b));
  }
};

double golomb_cost(const std::vector<uint64_t>& values, uint64_t m) {
  const Golomb g(m);
  double bits = 8.0 * double(1 + varint_size(m));  // mode, m
  for (uint64_t v : values) {
    if (v / m > 4096) return std::numeric_limits<double>::infinity();
    bits += double(g.bits(v));
  }
  return bits;
}

Plan plan_values(const std::vector<uint64_t>& values, uint8_t rans_mode, bool golomb_ok) {
  Plan best;
  if (values.empty()) {
    best.mode = rans_mode;
    return best;
  }
  long double sum = 0;
  for (uint64_t v : values) sum += v;
  const double mean = double(sum / values.size());
  const int k0 = mean > 8 ? std::max(0, int(std::floor(std::log2(mean))) - 3) : 0;
  for (int k = std::max(0, k0 - 1); k <= std::min(kMaxSplit, k0 + 2); ++k) {
    const double b = rans_cost(values, k, nullptr);
    if (b < best.bits) best = Plan{rans_mode, k, 1, b};
  }
  if (golomb_ok) {
    // the best m for geometric gaps is near ln 2 times the mean
    const double m0 = std::max(1.0, std::round(0.6931 * mean));
    for (double f : {0.8, 0.9, 1.0, 1.1, 1.25}) {
      const uint64_t m = uint64_t(std::max(1.0, std::round(m0 * f)));
      const double b = golomb_cost(values, m);
      if (b < best.bits) best = Plan{kModeGapsGolomb, 0, m, b};
    }
  }
  return best;
}

void emit_values(const std::vector<uint64_t>& values, const Plan& p, std::vector<uint8_t>& out) {
  out.push_back(p.mode);
  BitWriter raw;
  if (p.mode == kModeGapsGolomb) {
    put_varint(out, p.m);
    const Golomb g(p.m);
    for (uint64_t v : values) {
      const uint64_t q = v / g.m, r = v % g.m;
      for (uint64_t i = 0; i < q; ++i) raw.put(0, 1);
      raw.put(1, 1);
      const uint64_t code = r < g.u ? r : r + g.u;
      const int len = g.b == 0 ? 0 : (r < g.u ? g.b - 1 : g.b);
      for (int bit = len - 1; bit >= 0; --bit) raw.put((code >> bit) & 1, 1);
    }
    const std::vector<uint8_t> r = raw.finish();
    out.insert(out.end(), r.begin(), r.end());
    return;
  }
  out.push_back(uint8_t(p.k));
  std::vector<uint64_t> hist;
  rans_cost(values, p.k, &hist);
  const std::vector<uint32_t> f = normalize_frequencies(hist);
  int nsym = 0;
  for (int s = 0; s < kMaxSymbols; ++s)
    if (hist[size_t(s)]) nsym = s + 1;
  std::vector<uint8_t> symbols;
  symbols.reserve(values.size());
  for (uint64_t v : values) {
    const uint64_t q = v >> p.k;
    if (q >= uint64_t(kEscape)) {
      symbols.push_back(uint8_t(kEscape));
      raw.put_gamma(q - kEscape);
    } else {
      symbols.push_back(uint8_t(q));
    }
    raw.put(v, p.k);
  }
  const std::vector<uint32_t> used(f.begin(), f.begin() + nsym);
  const std::vector<uint8_t> stream = rans_encode(symbols, used);
  out.push_back(uint8_t(nsym));
  for (int s = 0; s < nsym; ++s) put_varint(out, f[size_t(s)]);
  put_varint(out, stream.size());
  out.insert(out.end(), stream.begin(), stream.end());
  const std::vector<uint8_t> r = raw.finish();
  out.insert(out.end(), r.begin(), r.end());
}

// Reads `count` values of a block and hands them to sink(value, repeat) in order, repeat being how
// many times the value occurs in a row (1, but for the one stream that codes any number of values
// in no bits: one rANS symbol of frequency 4096 and k = 0, where every value is 0). Nothing is kept
// per value, so a block costs time in its bytes and its values, and no memory. sink returns false
// on damage. False on any damage.
template <class Sink>
bool read_values(ByteReader& in, uint64_t count, Sink&& sink) {
  const uint8_t mode = in.u8();
  if (!in.ok()) return false;
  if (mode == kModeGapsGolomb) {
    const uint64_t m = in.varint();
    if (!in.ok() || m < 1 || m > (uint64_t(1) << 62)) return false;
    const Golomb g(m);
    BitReader raw(in.pos(), in.left());
    for (uint64_t i = 0; i < count; ++i) {
      uint64_t q = 0;
      while (raw.bit() == 0) {
        if (!raw.ok() || ++q > (uint64_t(1) << 40)) return false;
      }
      uint64_t r = 0;
      if (g.b > 0) {
        for (int bit = 0; bit < g.b - 1; ++bit) r = (r << 1) | raw.bit();
        if (r >= g.u) r = ((r << 1) | raw.bit()) - g.u;
      }
      if (!raw.ok() || q > ((uint64_t(1) << 62) - r) / m) return false;  // the value stays below 2^62
      if (!sink(q * m + r, 1)) return false;
    }
    return raw.at_end();
  }
  if (mode != kModeGapsRans && mode != kModeCountsRans) return false;
  const int k = in.u8();
  if (!in.ok() || k > kMaxSplit) return false;
  const int nsym = in.u8();
  if (!in.ok() || nsym < 1 || nsym > kMaxSymbols) return false;
  std::vector<uint32_t> f(static_cast<size_t>(nsym));
  uint64_t total = 0;
  for (int s = 0; s < nsym; ++s) {
    const uint64_t v = in.varint();
    if (!in.ok() || v > kRansTotal) return false;
    f[size_t(s)] = uint32_t(v);
    total += v;
  }
  if (total != kRansTotal) return false;
  const uint64_t len = in.varint();
  const uint8_t* stream = in.take(len);
  if (!in.ok() || !stream) return false;
  RansDecoder dec(f, stream, size_t(len));
  if (!dec.ok()) return false;
  BitReader raw(in.pos(), in.left());
  // A symbol at frequency 4096 (symbol 0 when nsym = 1, or any with the others at 0) leaves the
  // state as it is and reads no byte, and k = 0 reads no raw bit: the values left are all that
  // symbol, counted at once (the same verdict as reading them one by one, which took 0.4 s on a
  // 118-byte file declaring 2^26 cells, 30 s under the fuzzer: tests/fuzz/findings/reseal_set).
  int whole = -1;
  for (int s = 0; s < nsym; ++s)
    if (f[size_t(s)] == kRansTotal) whole = s;
  if (whole >= 0 && whole != kEscape && k == 0) {
    dec.next();
    return sink(uint64_t(whole), count) && dec.finished() && raw.at_end();
  }
  for (uint64_t i = 0; i < count; ++i) {
    uint64_t q = dec.next();
    // Out of stream or raw bytes: the verdict is already "corrupt" (finished() and at_end() need
    // them), so stop here rather than after the declared count.
    if (!dec.ok() || !raw.ok()) return false;
    if (q == uint64_t(kEscape)) {
      const uint64_t extra = raw.get_gamma();
      if (extra > (uint64_t(1) << 62)) return false;
      q += extra;
    }
    if (q >= (uint64_t(1) << (62 - k))) return false;  // the value stays below 2^62
    if (!sink((q << k) | raw.get_fast(k), 1)) return false;
  }
  return dec.finished() && raw.at_end();
}

// ---- the chunk payload ----------------------------------------------------------------------

struct BlockInfo {
  uint64_t rings = 0, vectors = 0, bytes = 0;
  // derived
  uint32_t first_ring = 0;
  uint64_t first_cell = 0, cells = 0, first_vector = 0;
  const uint8_t* data = nullptr;
};

struct OrderFreeView {
  uint32_t rings = 0;
  double width = 0;
  std::vector<BlockInfo> blocks;
};

// The codec's part of the header and the DATA payload's grid and block directory. Nothing here
// allocates per ring: a file's cost follows its size and its vectors, not its ring count.
// cells: also each block's first cell and cell count (M14), a pass over every ring: the block
// count alone does not need it once the file is checked.
Status view_orderfree(const ParsedFile& f, OrderFreeView& v, bool cells = true) {
  const Header& h = f.header;
  // layout and codec: matched by the dispatcher (codecs.cpp)
  if (h.quantizer != UVC_QUANTIZER_RINGS)
    return fail(UVC_ERROR_UNSUPPORTED, "quantizer " + std::to_string(h.quantizer) + " is unknown to this reader for codec 1 (written by a newer uvc?)");
  if (h.bits != 0 || h.window_bits != 0 || h.required_flags != 0 || h.margin != 0.0)
    return fail(UVC_ERROR_CORRUPT, "header: codec 1 needs bits 0, window bits 0, no required flags and margin 0");
  const Chunk* d = f.find(kTagData);
  if (!d) return fail(UVC_ERROR_CORRUPT, "the data chunk 'DATA' is missing");
  for (const Chunk& c : f.chunks)
    if (c.tag == kTagWindows) return fail(UVC_ERROR_CORRUPT, "codec 1 has no window table, but the file holds 'WTAB'");
  ByteReader in(d->payload, size_t(d->payload_size));
  const uint64_t rings = in.varint();
  const uint8_t* w = in.take(8);
  const uint64_t nblocks = in.varint();
  if (!in.ok() || !w) return fail(UVC_ERROR_CORRUPT, "DATA: the ring grid's parameters are cut short");
  if (rings < 1 || rings > kMaxRings) return fail(UVC_ERROR_CORRUPT, "DATA: " + std::to_string(rings) + " rings is out of range (1..2^23)");
  v.rings = uint32_t(rings);
  v.width = load_f64(w);
  if (!(v.width >= 0.0) || !(v.width <= 1e15)) return fail(UVC_ERROR_CORRUPT, "DATA: ring grid width out of range (0..1e15)");
  const uint64_t valid = h.count - h.invalid_count;
  if (nblocks > rings) return fail(UVC_ERROR_CORRUPT, "DATA: more blocks than rings");
  // each directory entry takes at least 3 bytes: the count is checked against them before the
  // directory is allocated
  if (nblocks > in.left() / 3)
    return fail(UVC_ERROR_CORRUPT, "DATA: a directory of " + std::to_string(nblocks) + " blocks does not fit the payload's " + std::to_string(in.left()) + " remaining bytes");
  v.blocks.resize(size_t(nblocks));
  uint64_t ring_sum = 0, vec_sum = 0, byte_sum = 0;
  for (BlockInfo& b : v.blocks) {
    b.rings = in.varint();
    b.vectors = in.varint();
    b.bytes = in.varint();
    if (!in.ok()) return fail(UVC_ERROR_CORRUPT, "DATA: the block directory is cut short");
    if (b.rings == 0 || b.rings > rings - ring_sum) return fail(UVC_ERROR_CORRUPT, "DATA: the blocks' rings exceed the grid");
    if (b.vectors > valid - vec_sum) return fail(UVC_ERROR_CORRUPT, "DATA: the blocks hold more vectors than the header declares");
    if ((b.bytes == 0) != (b.vectors == 0)) return fail(UVC_ERROR_CORRUPT, "DATA: a block has bytes without vectors, or vectors without bytes");
    if (b.bytes > d->payload_size) return fail(UVC_ERROR_CORRUPT, "DATA: a block is larger than the payload");
    b.first_ring = uint32_t(ring_sum);
    b.first_vector = vec_sum;
    ring_sum += b.rings;
    vec_sum += b.vectors;
    byte_sum += b.bytes;
  }
  if (ring_sum != rings) return fail(UVC_ERROR_CORRUPT, "DATA: the blocks do not cover every ring");
  if (vec_sum != valid) return fail(UVC_ERROR_CORRUPT, "DATA: the blocks hold " + std::to_string(vec_sum) + " vectors, the header declares " + std::to_string(valid));
  if (byte_sum != in.left()) return fail(UVC_ERROR_CORRUPT, "DATA: the blocks' sizes do not add up to the payload");
  if (!cells) return Status::success();
  // each block's first cell and cell count, ring by ring (the integer structure of the grid)
  const uint8_t* at = in.pos();
  uint64_t cell = 0;
  for (BlockInfo& b : v.blocks) {
    b.data = at;
    at += b.bytes;
    b.first_cell = cell;
    for (uint64_t r = b.first_ring; r < b.first_ring + b.rings; ++r) {
      cell += ring_cell_count(v.rings, v.width, uint32_t(r));  // at most 1e15 a ring: checked ring by ring, it cannot wrap
      if (cell > (uint64_t(1) << 62)) return fail(UVC_ERROR_CORRUPT, "DATA: the ring grid has more than 2^62 cells");
    }
    b.cells = cell - b.first_cell;
  }
  return Status::success();
}

// Streams block b's sorted cells (global indices): emit(cell, repeat) for each run of equal cells,
// in order, after the checks of SPEC.md 16.6 on the values that give them. False on damage (what
// was emitted before is then meaningless: check every block before writing any output).
template <class Emit>
bool block_cells(const BlockInfo& b, Emit&& emit) {
  if (b.bytes == 0) return b.vectors == 0;
  ByteReader in(b.data, size_t(b.bytes));
  // the mode byte decides how many values follow: n gaps, or one count per cell
  const uint8_t mode = b.data[0];
  if (mode == kModeCountsRans) {
    // a count per cell for many more cells than vectors: encoders never choose it
    if (b.cells > (uint64_t(1) << 20) && (b.cells - (uint64_t(1) << 20)) / 64 > b.vectors) return false;
    uint64_t total = 0, cell = b.first_cell;
    const bool ok = read_values(in, b.cells, [&](uint64_t k, uint64_t repeat) {
      if (k > 0) {  // repeat is 1 unless k is 0
        if (k > b.vectors - total) return false;
        total += k;
        emit(cell, k);
      }
      cell += repeat;
      return true;
    });
    return ok && total == b.vectors;
  }
  uint64_t c = b.first_cell;
  const uint64_t end = b.first_cell + b.cells;
  return read_values(in, b.vectors, [&](uint64_t g, uint64_t repeat) {
    if (g >= end - c) return false;  // repeat is 1 unless g is 0
    c += g;
    emit(c, repeat);
    return true;
  });
}

// Pass 1/2 driver shared by the encoder and order_orderfree: per contiguous input chunk, in input
// order, each valid vector's checked cell.
template <class F>
void for_each_cell(const VectorsIn& in, int chunks, const Assigner& as, std::vector<double>& chunk_max, std::vector<uint8_t>& chunk_ok, F&& f) {
  for_each_chunk(in.count, chunks, [&](int c, size_t begin, size_t end) {
    Normalized v;
    uint32_t ring[kBatch];
    uint64_t jj[kBatch];
    float rep[3 * kBatch];
    alignas(32) double num[kBatch], den[kBatch];
    double local_max = chunk_max[size_t(c)], screen = 0.0;
    if (local_max > 0) screen = std::sin(local_max) * std::sin(local_max) * (1.0 - 1e-9);
    for (size_t i0 = begin; i0 < end; i0 += kBatch) {
      const int len = int(std::min<size_t>(kBatch, end - i0));
      load_raw(in.at(i0), in.stride, len, v);
      normalize(v, len);
      as.grid().cells_batch(v.x, v.y, v.z, len, ring, jj, rep, num, den);
      for (int i = 0; i < len; ++i) {
        if (!v.valid[i]) {
          f(c, i0 + size_t(i), false, Assignment{0, 0, 0});
          continue;
        }
        Assignment a{ring[i], jj[i], 0};
        if (!as.settle(v.x[i], v.y[i], v.z[i], rep + 3 * i, num[i], den[i], screen, a)) {
          chunk_ok[size_t(c)] = 0;
          continue;
        }
        if (a.error > local_max) {
          local_max = a.error;
          screen = std::sin(local_max) * std::sin(local_max) * (1.0 - 1e-9);
        }
        f(c, i0 + size_t(i), true, a);
      }
    }
    chunk_max[size_t(c)] = local_max;
  });
}

struct Sorted {
  RingGrid grid;
  Buffer<uint64_t> keys;  // per file position: j << 32 | input index
  // The rings holding a valid vector, in order, and the first file position of each; a last entry
  // gives the start of the invalid run (the valid count). Nothing per empty ring.
  std::vector<uint32_t> used_rings;
  std::vector<uint64_t> used_start;
  uint64_t invalid = 0, first_invalid = 0;
  double max_error = 0;
};

// Whether a grid has so many more rings than there are vectors that the vectors are sorted by
// comparison, without a table per ring (RingGrid's, the counting sort's): the cost of encoding a
// few vectors on the finest grid, or recomputing a small file's order, then follows the vectors.
// Either way gives the same order.
bool sparse_grid(uint32_t rings, uint64_t n) { return uint64_t(rings) > 4 * n + 65536; }

// The sparse way: each vector's (ring, cell), then one sort of the valid ones by (ring, cell,
// input index).
Status sort_cells_sparse(const VectorsIn& in, const Assigner& as, int chunks, std::vector<double>& chunk_max, std::vector<uint8_t>& chunk_ok,
                         Sorted& s) {
  const size_t n = in.count;
  constexpr uint64_t kInvalid = ~uint64_t(0);
  std::vector<uint64_t> cell(n, kInvalid);  // ring << 32 | j (j < 2^32: checked by the callers)
  for_each_cell(in, chunks, as, chunk_max, chunk_ok, [&](int, size_t i, bool valid, const Assignment& a) {
    if (valid) cell[i] = uint64_t(a.ring) << 32 | a.j;
  });
  for (uint8_t ok : chunk_ok)
    if (!ok) return fail(UVC_ERROR_BOUND, "internal: a vector found no cell within the bound");
  std::vector<uint32_t> order;
  order.reserve(n);
  for (size_t i = 0; i < n; ++i)
    if (cell[i] != kInvalid) order.push_back(uint32_t(i));
  std::stable_sort(order.begin(), order.end(), [&](uint32_t x, uint32_t y) { return cell[x] < cell[y]; });
  s.keys.allocate(n);
  size_t p = 0;
  for (uint32_t i : order) {
    const uint32_t ring = uint32_t(cell[i] >> 32);
    if (s.used_rings.empty() || s.used_rings.back() != ring) {
      s.used_rings.push_back(ring);
      s.used_start.push_back(p);
    }
    s.keys[p++] = (cell[i] & 0xFFFFFFFFull) << 32 | i;
  }
  s.used_start.push_back(p);
  s.invalid = n - p;
  s.first_invalid = std::numeric_limits<uint64_t>::max();
  for (size_t i = 0; i < n; ++i)
    if (cell[i] == kInvalid) {
      if (s.first_invalid > i) s.first_invalid = i;
      s.keys[p++] = i;
    }
  return Status::success();
}

// Assigns every vector its cell and sorts: rings by counting sort, cells within a ring by sort
// (or, on a sparse grid, everything by one comparison sort).
Status sort_cells(const VectorsIn& in, double bound, Sorted& s) {
  const size_t n = in.count;
  const uint32_t rings = s.grid.rings();
  const Assigner as(s.grid, bound);
  const int chunks = input_chunks(n);
  std::vector<double> chunk_max(size_t(chunks), 0.0);
  std::vector<uint8_t> chunk_ok(size_t(chunks), 1);
  if (!s.grid.has_tables()) {
    UVC_TRY(sort_cells_sparse(in, as, chunks, chunk_max, chunk_ok, s));
    s.max_error = *std::max_element(chunk_max.begin(), chunk_max.end());
    return Status::success();
  }
  // The rings are the buckets (grouping.hpp), the invalid vectors the last one.
  Grouping g;
  g.init(chunks, size_t(rings) + 1);
  // pass 1: count per ring
  for_each_cell(in, chunks, as, chunk_max, chunk_ok, [&](int c, size_t i, bool valid, const Assignment& a) {
    ++g.cursor[size_t(c)][valid ? a.ring : rings];
    if (!valid) g.note_invalid(c, i);
  });
  for (uint8_t ok : chunk_ok)
    if (!ok) return fail(UVC_ERROR_BOUND, "internal: a vector found no cell within the bound");
  s.max_error = *std::max_element(chunk_max.begin(), chunk_max.end());
  s.first_invalid = g.least_invalid();
  g.counts_to_cursors();
  const std::vector<uint64_t>& ring_start = g.start;  // each ring's first file position, the invalid run's, the end
  for (uint32_t r = 0; r < rings; ++r)
    if (g.bucket_size(r) > 0) {
      s.used_rings.push_back(r);
      s.used_start.push_back(ring_start[r]);
    }
  s.used_start.push_back(ring_start[rings]);
  s.invalid = g.bucket_size(rings);
  try {
    s.keys.allocate(n);
  } catch (const std::bad_alloc&) {
    return fail(UVC_ERROR_MEMORY, "out of memory for " + std::to_string(n) + " vectors");
  }
  // pass 2: the same decisions again, placed
  for_each_cell(in, chunks, as, chunk_max, chunk_ok, [&](int c, size_t i, bool valid, const Assignment& a) {
    const uint64_t p = g.cursor[size_t(c)][valid ? a.ring : rings]++;
    s.keys[p] = (valid ? a.j << 32 : 0) | uint64_t(i);
  });
  // Within each ring by cell: the pass above placed each ring's vectors in input order, so a
  // stable LSD radix sort on the cell (8 bits a pass, as many passes as the ring's cells need)
  // leaves equal cells in input order: the order of the full keys.
  RegionGuard guard;
#pragma omp parallel num_threads(team())
  {
    std::vector<uint64_t> tmp;
#pragma omp for schedule(dynamic, 16)
    for (int64_t r = 0; r < int64_t(rings); ++r)
      guard.run([&] {
        uint64_t* a = s.keys.data() + ring_start[size_t(r)];
        const size_t m = size_t(ring_start[size_t(r) + 1] - ring_start[size_t(r)]);
        if (m < 2) return;
        if (m < 64) {
          std::sort(a, a + m);
          return;
        }
        const int bits = bit_length(s.grid.ring_cells(uint32_t(r)) - 1);
        tmp.resize(m);
        uint64_t* src = a;
        uint64_t* dst = tmp.data();
        for (int shift = 32; shift < 32 + bits; shift += 8) {
          size_t count[257] = {0};
          for (size_t i = 0; i < m; ++i) ++count[((src[i] >> shift) & 0xff) + 1];
          for (int b = 0; b < 256; ++b) count[b + 1] += count[b];
          for (size_t i = 0; i < m; ++i) dst[count[(src[i] >> shift) & 0xff]++] = src[i];
          std::swap(src, dst);
        }
        if (src != a) std::memcpy(a, src, m * sizeof(uint64_t));
      });
  }
  if (guard.failed()) return fail(UVC_ERROR_MEMORY, "out of memory");
  return Status::success();
}

// The codec's only parameters are the bound and the invalid policy, which the C API has checked.
Status bound_orderfree(const uvc_encode_params&, uint64_t count, uint64_t& bytes) {
  // A value costs at most a 12-bit symbol, an Elias gamma code of its quotient and k raw bits:
  // under 16 bytes, whatever the data.
  const uint64_t payload = 16 + (count / 1024 + 2) * 40 + count * 16 + 4096;
  bytes = kHeaderSize + kChunkOverhead + blocked_body_size(payload, kBlockLog2);
  return Status::success();
}

Status encode_orderfree(const VectorsIn& in, const uvc_encode_params& p, uint8_t* dst, size_t capacity, size_t* written, uint64_t* permutation) {
  const size_t n = in.count;
  const double max_error_deg = p.max_error_deg;
  const bool keep_invalid = p.invalid_policy == UVC_INVALID_KEEP;
  const double bound = max_error_deg / kDegPerRad;
  // cells must lie within the bound less what float32 output rounding can add
  const double radius = bound - kOutputSlackRad - 1e-12 * bound;
  if (!(max_error_deg >= kMinMaxErrorDeg))
    return fail(UVC_ERROR_BOUND, "a bound of " + std::to_string(max_error_deg) + " degrees cannot be met: the finest ring grid has cells of 1.7e-5 degrees and float32 output errs by up to 3e-6 (the least bound is 2.5e-5)");
  Sorted s;
  uint32_t rings;
  double width;
  UVC_TRY(choose_ring_grid(std::min(radius, kPi), rings, width));
  UVC_TRY(s.grid.build(rings, width, !sparse_grid(rings, n)));
  UVC_TRY(sort_cells(in, bound, s));
  if (s.invalid > 0 && !keep_invalid) return invalid_input(s.invalid, n, s.first_invalid);
  const uint64_t valid = n - s.invalid;

  // Blocks: whole rings, cut after a ring once a block holds kBlockVectors vectors, the last one
  // running to the last ring. Only a ring that holds vectors can cut, so the used rings decide.
  std::vector<BlockInfo> blocks;
  std::vector<size_t> block_used;  // each block's first entry in s.used_rings
  {
    BlockInfo b;
    size_t first_used = 0;
    for (size_t u = 0; u < s.used_rings.size(); ++u) {
      b.vectors += s.used_start[u + 1] - s.used_start[u];
      if (b.vectors < kBlockVectors) continue;
      b.rings = s.used_rings[u] + 1 - b.first_ring;
      blocks.push_back(b);
      block_used.push_back(first_used);
      b = BlockInfo{};
      b.first_ring = s.used_rings[u] + 1;
      b.first_vector = s.used_start[u + 1];
      first_used = u + 1;
    }
    if (b.first_ring < rings) {
      b.rings = rings - b.first_ring;
      blocks.push_back(b);
      block_used.push_back(first_used);
    }
  }
  // The first cell of every used ring and of every block's first and past-the-end ring.
  std::vector<uint32_t> at_rings = s.used_rings;
  for (const BlockInfo& b : blocks) {
    at_rings.push_back(b.first_ring);
    at_rings.push_back(b.first_ring + uint32_t(b.rings));
  }
  std::sort(at_rings.begin(), at_rings.end());
  at_rings.erase(std::unique(at_rings.begin(), at_rings.end()), at_rings.end());
  const std::vector<uint64_t> at_offsets = s.grid.offsets_of(at_rings);
  auto offset_of = [&](uint32_t r) { return at_offsets[size_t(std::lower_bound(at_rings.begin(), at_rings.end(), r) - at_rings.begin())]; };
  std::vector<uint64_t> used_offset(s.used_rings.size());
  for (size_t u = 0; u < s.used_rings.size(); ++u) used_offset[u] = offset_of(s.used_rings[u]);
  for (BlockInfo& b : blocks) {
    b.first_cell = offset_of(b.first_ring);
    b.cells = offset_of(b.first_ring + uint32_t(b.rings)) - b.first_cell;
  }
  std::vector<std::vector<uint8_t>> coded(blocks.size());
  RegionGuard guard;
#pragma omp parallel for num_threads(team()) schedule(dynamic, 1)
  for (int64_t bi = 0; bi < int64_t(blocks.size()); ++bi)
    guard.run([&] {
      BlockInfo& b = blocks[size_t(bi)];
      if (b.vectors == 0) return;  // an empty block has no bytes
      std::vector<uint64_t> gaps(size_t(b.vectors));
      uint64_t prev = b.first_cell;
      size_t u = block_used[size_t(bi)];
      for (uint64_t k = 0; k < b.vectors; ++k) {
        const uint64_t key = s.keys[b.first_vector + k];
        // the key holds j; its ring follows from the file position
        while (s.used_start[u + 1] <= b.first_vector + k) ++u;
        const uint64_t cell = used_offset[u] + (key >> 32);
        gaps[size_t(k)] = cell - prev;
        prev = cell;
      }
      Plan best = plan_values(gaps, kModeGapsRans, true);
      std::vector<uint64_t> counts;
      if (b.cells <= 8 * b.vectors + 4096) {
        counts.assign(size_t(b.cells), 0);
        uint64_t cell = b.first_cell;
        for (uint64_t k = 0; k < b.vectors; ++k) {
          cell += gaps[size_t(k)];
          ++counts[size_t(cell - b.first_cell)];
        }
        const Plan pc = plan_values(counts, kModeCountsRans, false);
        if (pc.bits < best.bits) best = pc;
      }
      emit_values(best.mode == kModeCountsRans ? counts : gaps, best, coded[size_t(bi)]);
      b.bytes = coded[size_t(bi)].size();
    });
  if (guard.failed()) return fail(UVC_ERROR_MEMORY, "out of memory");

  // Assemble: header, DATA (ring grid, block directory, blocks).
  std::vector<uint8_t> dir;  // the grid, then the block directory
  put_varint(dir, rings);
  for (int b = 0; b < 8; ++b) dir.push_back(0);
  store_f64(dir.data() + dir.size() - 8, width);
  put_varint(dir, blocks.size());
  for (const BlockInfo& b : blocks) {
    put_varint(dir, b.rings);
    put_varint(dir, b.vectors);
    put_varint(dir, b.bytes);
  }
  uint64_t payload = dir.size();
  for (const auto& c : coded) payload += c.size();
  const uint64_t body = blocked_body_size(payload, kBlockLog2);
  const uint64_t total = kHeaderSize + kChunkOverhead + body;
  if (total > capacity)
    return fail(UVC_ERROR_BUFFER_TOO_SMALL, "the output needs " + std::to_string(total) + " bytes, the buffer holds " + std::to_string(capacity));
  Header h;
  h.codec = kCodecOrderFree;
  h.quantizer = UVC_QUANTIZER_RINGS;
  h.bits = 0;
  h.window_bits = 0;
  h.chunk_count = 1;
  h.file_size = total;
  h.count = n;
  h.invalid_count = s.invalid;
  h.margin = 0.0;
  h.max_error_deg = s.max_error * kDegPerRad;
  write_header(h, dst);
  uint8_t* const chunk = dst + kHeaderSize;
  uint8_t* const pl = blocked_payload(chunk + 12, payload, kBlockLog2);
  uint8_t* o = pl;
  std::memcpy(o, dir.data(), dir.size());
  o += dir.size();
  for (const auto& c : coded) {
    if (!c.empty()) std::memcpy(o, c.data(), c.size());
    o += c.size();
  }
  write_blocked_body(chunk + 12, payload, kBlockLog2);
  finish_blocked_chunk(chunk, kTagData, body);
  if (permutation)
    for (uint64_t i = 0; i < n; ++i) permutation[i] = s.keys[i] & 0xFFFFFFFFull;
  (void)valid;
  *written = size_t(total);
  return Status::success();
}

}  // namespace

Status check_orderfree(const ParsedFile& f) {
  OrderFreeView v;
  UVC_TRY(view_orderfree(f, v));
  const int64_t bad = first_bad_block(*f.find(kTagData));
  if (bad >= 0) return fail(UVC_ERROR_CORRUPT, "DATA: checksum mismatch in payload block " + std::to_string(bad));
  // Every block's streams, so that a file is refused before anything is decoded from it.
  const int64_t nb = int64_t(v.blocks.size());
  int64_t broken = nb;  // the first block that does not decode
  RegionGuard guard;
#pragma omp parallel for num_threads(team()) schedule(dynamic, 1) reduction(min : broken)
  for (int64_t bi = 0; bi < nb; ++bi)
    guard.run([&] {
      if (!block_cells(v.blocks[size_t(bi)], [](uint64_t, uint64_t) {})) broken = std::min(broken, bi);
    });
  if (guard.failed()) return fail(UVC_ERROR_MEMORY, "out of memory");
  if (broken < nb) return fail(UVC_ERROR_CORRUPT, "DATA: block " + std::to_string(broken) + " does not decode (its streams are inconsistent)");
  return Status::success();
}

Status orderfree_stats(const ParsedFile& f, CodecStats& out) {
  OrderFreeView v;
  UVC_TRY(view_orderfree(f, v, false));  // after check_orderfree (uvc_inspect)
  out.blocks = v.blocks.size();
  out.has_blocks = true;
  return Status::success();
}

namespace {

// Called after check_orderfree: the streams are known to decode.
Status decode_orderfree(const ParsedFile& f, float* xyz, size_t stride) {
  OrderFreeView v;
  UVC_TRY(view_orderfree(f, v));
  char* out = reinterpret_cast<char*>(xyz);
  const int64_t nb = int64_t(v.blocks.size());
  int64_t bad = nb;
  RegionGuard guard;
#pragma omp parallel for num_threads(team()) schedule(dynamic, 1) reduction(min : bad)
  for (int64_t bi = 0; bi < nb; ++bi)
    guard.run([&] {
      const BlockInfo& b = v.blocks[size_t(bi)];
      // walk the block's rings as its cells come (a ring's representative is computed when a vector
      // first needs it), gathering each cell's ring parameters for the batch kernel, 64 at a time
      uint32_t ring = b.first_ring;
      uint64_t ring_first = b.first_cell, ring_n = ring_cell_count(v.rings, v.width, ring);
      RingRep rep;
      bool have = false;
      alignas(32) double st[64], ct[64], inv[64], jj[64];
      int len = 0;
      uint64_t at = b.first_vector, end = b.first_vector + b.vectors;  // the next file position, the block's end
      auto flush = [&] {
        represent_batch(st, ct, inv, jj, len, reinterpret_cast<float*>(out + at * stride), stride);
        at += uint64_t(len);
        len = 0;
      };
      const bool ok = block_cells(b, [&](uint64_t c, uint64_t repeat) {
        while (c >= ring_first + ring_n) {
          ring_first += ring_n;
          ring_n = ring_cell_count(v.rings, v.width, ++ring);
          have = false;
        }
        if (!have) {
          rep = ring_rep(v.rings, ring, ring_n);
          have = true;
        }
        // the checks passed before: the runs add up to the block's vectors (the bound is defence)
        for (uint64_t i = 0; i < repeat && at + uint64_t(len) < end; ++i) {
          st[len] = rep.sin_t, ct[len] = rep.cos_t, inv[len] = rep.inv_n, jj[len] = double(c - ring_first);
          if (++len == 64) flush();
        }
      });
      if (len) flush();
      if (!ok) bad = std::min(bad, bi);
    });
  if (guard.failed()) return fail(UVC_ERROR_MEMORY, "out of memory");
  if (bad < nb) return fail(UVC_ERROR_CORRUPT, "DATA: block " + std::to_string(bad) + " does not decode (its streams are inconsistent)");
  return Status::success();
}

Status order_orderfree(const ParsedFile& f, const VectorsIn& in, uint64_t* permutation) {
  OrderFreeView v;
  UVC_TRY(view_orderfree(f, v));
  // The file's order is recomputed with 32-bit cell indices within a ring, as the encoder sorts
  // them: its grids never have rings of more cells (the widest ring has ceil(W) of them).
  if (!(v.width < 4294967295.0))
    return fail(UVC_ERROR_ARGUMENT, "the file's ring grid is wider than any encoder writes (width " + std::to_string(v.width) + "): its order cannot be recomputed");
  Sorted s;
  UVC_TRY(s.grid.build(v.rings, v.width, !sparse_grid(v.rings, in.count)));
  // the encoder's bound is not stored; the file's declared error is at most it, and the cells the
  // encoder chose are the first within it, so the declared error (rounded up) finds the same ones
  const double bound = f.header.max_error_deg / kDegPerRad * (1.0 + 1e-12);
  const Status sorted = sort_cells(in, bound, s);
  // a vector farther than the file's bound from every cell was not encoded into it
  if (sorted.code == UVC_ERROR_BOUND)
    return fail(UVC_ERROR_ARGUMENT, "a reference vector lies farther than the file's declared bound from every cell: not the file's source");
  UVC_TRY(sorted);
  if (s.invalid != f.header.invalid_count) return fail(UVC_ERROR_ARGUMENT, "the reference's invalid vectors differ from the file's: not the file's source");
  for (uint64_t p = 0; p < in.count; ++p) permutation[p] = s.keys[p] & 0xFFFFFFFFull;
  return Status::success();
}

}  // namespace

const SetCodec kOrderFreeSet = {bound_orderfree, encode_orderfree, decode_orderfree, order_orderfree};

}  // namespace uvc::detail
