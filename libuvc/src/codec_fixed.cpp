#include "internal/codec.hpp"

#include "internal/bitpack.hpp"
#include "internal/buffer.hpp"
#include "internal/bytes.hpp"
#include "internal/kernels.hpp"
#include "internal/mapping.hpp"
#include "internal/quantizer.hpp"
#include "internal/windows.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace uvc::detail {

// ---- quantizer registry ---------------------------------------------------------------------

bool quantizer_known(int q) { return q == UVC_QUANTIZER_OCT || q == UVC_QUANTIZER_SF; }
int quantizer_min_bits(int) { return 8; }
int quantizer_max_bits(int) { return 32; }
const char* quantizer_name(int q) { return q == UVC_QUANTIZER_OCT ? "oct" : q == UVC_QUANTIZER_SF ? "sf" : "unknown"; }

// Measured on 10^7 uniform vectors at 13 window bits (README, "Choosing the margin"): the max error
// is flat within 3% for margins 0.5..1 (the cap's rim maps to the antipode, where precision
// collapses, below that; code space is wasted above), and the mean grows with the margin.
// 0.75 keeps the max within 2% of its minimum for oct and sf at 16 and 22 bits.
double default_margin(int, int) { return 0.75; }

int default_window_bits(uint64_t count) {
  // About 64 vectors per window at least (paper Sec. 3.2: fewer window bits for smaller sets),
  // never more than the paper's 13.
  int n = 0;
  while (n < 13 && (count >> (n + 1)) >= 64) ++n;
  return n;
}

namespace {

template <class F>
auto with_quantizer(int quantizer, int bits, F&& f) {
  if (quantizer == UVC_QUANTIZER_SF) return f(SfQuantizer(bits));
  return f(OctQuantizer(bits));
}

inline int count_bits_for(uint64_t max_count) {
  int b = 0;
  while (b < 64 && (max_count >> b) != 0) ++b;
  return b;
}

// The window's mapping, derived from its key alone (identical in encoder and decoder).
inline WindowMapping window_mapping(uint32_t key, int window_bits, bool mapping, double margin) {
  WindowMapping m{MapCentre(dvec3(0.0, 0.0, 1.0)), 1.0, 1.0, false};
  if (!mapping || window_bits == 0) return m;
  const WindowCap cap = window_cap(window_rect(key, window_bits));
  m.centre = MapCentre(cap.centre);
  m.k = window_ratio(cap.k_geom, margin);
  m.inv_k = 1.0 / m.k;
  m.stretch = m.k < 1.0;
  return m;
}

int thread_count() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

}  // namespace

size_t fixed_encode_bound(uint64_t count, const FixedConfig& cfg) {
  const uint64_t windows = uint64_t(1) << cfg.window_bits;
  const uint64_t table = 4 + packed_bytes(windows, 64);
  const uint64_t payload = packed_bytes(count, cfg.bits);
  return size_t(kHeaderSize + 2 * kChunkOverhead + table + 4 + 4 * block_count(payload, kBlockLog2) + payload);
}

namespace {
// Keys are 16 bits up to 15 window bits (the invalid bucket is 2^N): half the memory traffic.
template <class Key>
Status group_impl(const VectorsIn& in, int wb, Grouping& g, float* sorted_xyz, bool want_order) {
  const size_t n = in.count;
  const uint32_t windows = uint32_t(1) << wb;
  const uint32_t invalid_bucket = windows;  // invalid vectors sort after every window
  Buffer<Key> keys;
  try {
    keys.allocate(n);
    if (want_order) g.order.allocate(n);
  } catch (const std::bad_alloc&) {
    return fail(UVC_ERROR_MEMORY, "out of memory for " + std::to_string(n) + " vectors");
  }

  // Validate, normalize, key. Chunks are contiguous so the counting sort below is stable, which
  // makes the order (and the bytes) independent of the thread count.
  const int chunks = std::max(1, std::min<int>(thread_count(), int(std::max<size_t>(1, n / 65536))));
  std::vector<std::vector<uint64_t>> hist(size_t(chunks), std::vector<uint64_t>(size_t(windows) + 1, 0));
  std::vector<uint64_t> first_invalid(size_t(chunks), std::numeric_limits<uint64_t>::max());
  std::vector<uint64_t> invalid_in(size_t(chunks), 0);

  const WindowKeyer keyer(wb);
#pragma omp parallel for schedule(static, 1)
  for (int c = 0; c < chunks; ++c) {
    const size_t begin = n * size_t(c) / size_t(chunks), end = n * size_t(c + 1) / size_t(chunks);
    uint64_t* h = hist[size_t(c)].data();
    Normalized v;
    uint32_t k[kBatch];
    for (size_t i0 = begin; i0 < end; i0 += kBatch) {
      const int len = int(std::min<size_t>(kBatch, end - i0));
      load_normalized(in.at(i0), in.stride, len, v);
      key_batch(keyer, v, len, invalid_bucket, k);
      for (int i = 0; i < len; ++i) {
        keys[i0 + size_t(i)] = Key(k[i]);
        ++h[k[i]];
        if (!v.valid[i] && invalid_in[size_t(c)]++ == 0) first_invalid[size_t(c)] = i0 + size_t(i);
      }
    }
  }
  g.invalid = 0;
  g.first_invalid = std::numeric_limits<uint64_t>::max();
  for (int c = 0; c < chunks; ++c) {
    g.invalid += invalid_in[size_t(c)];
    g.first_invalid = std::min(g.first_invalid, first_invalid[size_t(c)]);
  }

  // Stable counting sort: per window, chunk by chunk.
  g.window_start.assign(size_t(windows) + 2, 0);
  {
    uint64_t run = 0;
    for (uint32_t w = 0; w <= windows; ++w) {
      g.window_start[w] = run;
      for (int c = 0; c < chunks; ++c) {
        const uint64_t h = hist[size_t(c)][w];
        hist[size_t(c)][w] = run;  // becomes the chunk's write cursor for this window
        run += h;
      }
    }
    g.window_start[size_t(windows) + 1] = run;
  }
#pragma omp parallel for schedule(static, 1)
  for (int c = 0; c < chunks; ++c) {
    const size_t begin = n * size_t(c) / size_t(chunks), end = n * size_t(c + 1) / size_t(chunks);
    uint64_t* cur = hist[size_t(c)].data();
    for (size_t i = begin; i < end; ++i) {
      const uint64_t j = cur[keys[i]]++;
      if (want_order) g.order[j] = uint32_t(i);
      // The vectors move into file order too, so the encoder then reads them sequentially.
      if (sorted_xyz) std::memcpy(sorted_xyz + 3 * j, in.at(i), 12);
    }
  }
  return Status::success();
}
}  // namespace

Status group_by_window(const VectorsIn& in, int wb, Grouping& g, float* sorted_xyz, bool want_order) {
  return wb <= 15 ? group_impl<uint16_t>(in, wb, g, sorted_xyz, want_order) : group_impl<uint32_t>(in, wb, g, sorted_xyz, want_order);
}

Status encode_fixed(const VectorsIn& in, const FixedConfig& cfg, uint8_t* dst, size_t capacity, size_t* written,
                    uint64_t* permutation) {
  const size_t n = in.count;
  const int wb = cfg.window_bits;
  const uint32_t windows = uint32_t(1) << wb;
  Grouping g;
  Buffer<float> sorted;
  try {
    sorted.allocate(3 * n + 3);
  } catch (const std::bad_alloc&) {
    return fail(UVC_ERROR_MEMORY, "out of memory for " + std::to_string(n) + " vectors");
  }
  UVC_TRY(group_by_window(in, wb, g, sorted.data(), permutation != nullptr));
  const uint64_t invalid = g.invalid;
  if (invalid > 0 && !cfg.keep_invalid)
    return fail(UVC_ERROR_INPUT, std::to_string(invalid) + " of " + std::to_string(n) +
                                     " vectors are NaN, infinite or of zero length; the first is at index " + std::to_string(g.first_invalid) +
                                     " (to keep them as \"no vector\": UVC_INVALID_KEEP, or uvc encode --keep-invalid)");
  const std::vector<uint64_t>& window_start = g.window_start;
  std::vector<uint64_t> window_count(windows);
  for (uint32_t w = 0; w < windows; ++w) window_count[w] = window_start[w + 1] - window_start[w];

  const uint64_t valid = n - invalid;
  const int cbits = count_bits_for(*std::max_element(window_count.begin(), window_count.end()));
  const uint64_t table_bytes = 4 + packed_bytes(windows, cbits);
  const uint64_t payload = packed_bytes(valid, cfg.bits);
  const uint64_t blocks = block_count(payload, kBlockLog2);
  const uint64_t data_bytes = 4 + 4 * blocks + payload;
  const uint64_t total = kHeaderSize + 2 * kChunkOverhead + table_bytes + data_bytes;
  if (total > capacity)
    return fail(UVC_ERROR_BUFFER_TOO_SMALL, "the output needs " + std::to_string(total) + " bytes, the buffer holds " + std::to_string(capacity));

  std::memset(dst, 0, size_t(kHeaderSize + kChunkOverhead + table_bytes + kChunkOverhead + 4 + 4 * blocks));
  uint8_t* const table_chunk = dst + kHeaderSize;
  uint8_t* const data_chunk = table_chunk + kChunkOverhead + table_bytes;
  uint8_t* const data_body = data_chunk + 12;
  uint8_t* const pl = data_body + 4 + 4 * blocks;

  // Pass 2: map, quantize, check and pack. The work is cut into runs of 64 file positions: a run
  // fills exactly 8 * bits payload bytes, so threads own disjoint bytes and pack directly. A run
  // may span windows; each piece takes its own window's mapping. The error of every vector is
  // screened with a cheap proxy (sin^2 of the angle) and computed exactly, with atan2 as uvc stat
  // does, only where it may beat the thread's running maximum.
  double max_err = 0.0;
  const int64_t runs = int64_t((valid + 63) / 64);
  with_quantizer(cfg.quantizer, cfg.bits, [&](const auto q) {
#pragma omp parallel
    {
      double local_max = 0.0, threshold = 0.0;  // threshold: proxy ratio of the running maximum
      uint32_t cand[kMaxNeighbours];
      uint32_t run_codes[64];
      Normalized v;
      EncodedBatch e;
      int64_t cached_window = -1;
      WindowMapping m = window_mapping(0, 0, false, 0.0);
#pragma omp for schedule(static)
      for (int64_t r = 0; r < runs; ++r) {
        const uint64_t first = uint64_t(r) * 64, last = std::min<uint64_t>(first + 64, valid);
        // the window holding position first: the last window starting at or before it
        int64_t w = int64_t(std::upper_bound(window_start.begin(), window_start.begin() + windows + 1, first) - window_start.begin()) - 1;
        for (uint64_t j0 = first; j0 < last;) {
          while (window_start[size_t(w) + 1] <= j0) ++w;  // skip windows that end here (or are empty)
          const uint64_t j1 = std::min<uint64_t>(last, window_start[size_t(w) + 1]);
          if (w != cached_window) {
            m = window_mapping(uint32_t(w), wb, cfg.mapping, cfg.margin);
            cached_window = w;
          }
          const int len = int(j1 - j0);
          load_normalized(sorted.data() + 3 * j0, 12, len, v);
          encode_batch(q, v, len, m, e);
          for (int i = 0; i < len; ++i) {
            if (cfg.precise) {
              // Keep whichever neighbouring cell decodes nearest the input (same proxy order).
              const int nc = q.neighbours(e.code[i], cand);
              for (int c = 1; c < nc; ++c) {
                float d[3];
                decode_one(q, cand[c], m, d);
                double num, den;
                error_proxy(v.x[i], v.y[i], v.z[i], d, num, den);
                if (num * e.den[i] < e.num[i] * den || (num * e.den[i] == e.num[i] * den && cand[c] < e.code[i])) {
                  e.code[i] = cand[c];
                  e.num[i] = num;
                  e.den[i] = den;
                  std::memcpy(e.decoded + 3 * i, d, sizeof d);
                }
              }
            }
            run_codes[j0 - first + uint64_t(i)] = e.code[i];
            if (e.num[i] >= threshold * e.den[i]) {
              const double err = error_exact(v.x[i], v.y[i], v.z[i], e.decoded + 3 * i);
              if (err > local_max) {
                local_max = err;
                threshold = (e.num[i] / e.den[i]) * (1.0 - 1e-9);
              }
            }
          }
          j0 = j1;
        }
        pack_codes(run_codes, size_t(last - first), cfg.bits, pl + (first * uint64_t(cfg.bits)) / 8);
      }
#pragma omp critical
      max_err = std::max(max_err, local_max);
    }
    return 0;
  });

  // Header, window table, block checksums.
  Header h;
  h.quantizer = uint8_t(cfg.quantizer);
  h.bits = uint8_t(cfg.bits);
  h.window_bits = uint8_t(wb);
  h.flags = cfg.mapping ? kFlagMapping : 0;
  h.chunk_count = 2;
  h.file_size = total;
  h.count = n;
  h.invalid_count = invalid;
  h.margin = cfg.mapping ? cfg.margin : 0.0;
  h.max_error_deg = max_err * kDegPerRad;
  write_header(h, dst);

  uint8_t* t = table_chunk;
  uint8_t* tb = t + 12;
  tb[0] = 0;  // entry format 0: element counts only
  tb[1] = uint8_t(cbits);
  {
    uint64_t pos = 0;  // counts are packed LSB-first like the codes, cbits each
    for (uint64_t c : window_count) {
      for (int b = 0; b < cbits; ++b, ++pos)
        if ((c >> b) & 1) tb[4 + (pos >> 3)] |= uint8_t(1u << (pos & 7));
    }
  }
  finish_chunk(t, kTagWindows, table_bytes);
  uint8_t* dc = data_chunk;
  uint8_t* db = data_body;
  db[0] = uint8_t(kBlockLog2);
  write_block_checksums(pl, payload, kBlockLog2, db + 4);
  finish_chunk(dc, kTagData, data_bytes);

  if (permutation)
    for (size_t j = 0; j < n; ++j) permutation[j] = g.order[j];
  *written = size_t(total);
  return Status::success();
}

// ---- decoding -------------------------------------------------------------------------------

namespace {

struct FixedView {
  const uint8_t* table = nullptr;  // packed counts
  int count_bits = 0;
  const uint8_t* sums = nullptr;
  const uint8_t* payload = nullptr;
  uint64_t payload_size = 0;
  int block_log2 = 0;
};

uint64_t table_count(const FixedView& v, uint64_t w) {
  uint64_t c = 0;
  const uint64_t pos = w * uint64_t(v.count_bits);
  for (int b = 0; b < v.count_bits; ++b) {
    const uint64_t p = pos + uint64_t(b);
    c |= uint64_t((v.table[p >> 3] >> (p & 7)) & 1) << b;
  }
  return c;
}

Status view_fixed(const ParsedFile& f, FixedView& v) {
  const Header& h = f.header;
  if (h.layout != kLayoutSet) return fail(UVC_ERROR_UNSUPPORTED, "layout " + std::to_string(h.layout) + " is unknown to this reader");
  if (h.codec != kCodecFixedRate) return fail(UVC_ERROR_UNSUPPORTED, "codec " + std::to_string(h.codec) + " is unknown to this reader");
  if (!quantizer_known(h.quantizer)) return fail(UVC_ERROR_UNSUPPORTED, "quantizer " + std::to_string(h.quantizer) + " is unknown to this reader");
  if (h.bits < quantizer_min_bits(h.quantizer) || h.bits > quantizer_max_bits(h.quantizer))
    return fail(UVC_ERROR_CORRUPT, "header: " + std::to_string(h.bits) + " bits is out of range for " + quantizer_name(h.quantizer));
  if (h.window_bits > kMaxWindowBits) return fail(UVC_ERROR_CORRUPT, "header: window bits " + std::to_string(h.window_bits) + " out of range (0..20)");
  if (h.flags & ~kFlagMapping) return fail(UVC_ERROR_CORRUPT, "header: reserved flag bits are set");
  const Chunk* t = f.find(kTagWindows);
  const Chunk* d = f.find(kTagData);
  if (!t) return fail(UVC_ERROR_CORRUPT, "the window table chunk 'WTAB' is missing");
  if (!d) return fail(UVC_ERROR_CORRUPT, "the data chunk 'DATA' is missing");
  const uint64_t windows = uint64_t(1) << h.window_bits;
  if (t->size < 4) return fail(UVC_ERROR_CORRUPT, "WTAB: shorter than its 4-byte preamble");
  if (t->body[0] != 0) return fail(UVC_ERROR_UNSUPPORTED, "WTAB: entry format " + std::to_string(t->body[0]) + " is unknown to this reader");
  v.count_bits = t->body[1];
  if (v.count_bits > 64 || t->body[2] != 0 || t->body[3] != 0) return fail(UVC_ERROR_CORRUPT, "WTAB: bad count width or reserved bytes");
  if (t->size != 4 + packed_bytes(windows, v.count_bits))
    return fail(UVC_ERROR_CORRUPT, "WTAB: " + std::to_string(t->size) + " bytes, expected " + std::to_string(4 + packed_bytes(windows, v.count_bits)));
  v.table = t->body + 4;
  uint64_t sum = 0;
  for (uint64_t w = 0; w < windows; ++w) {
    const uint64_t c = table_count(v, w);
    if (c > h.count - sum) return fail(UVC_ERROR_CORRUPT, "WTAB: window " + std::to_string(w) + " overflows the vector count");
    sum += c;
  }
  if (sum != h.count - h.invalid_count)
    return fail(UVC_ERROR_CORRUPT, "WTAB: the windows hold " + std::to_string(sum) + " vectors, the header declares " + std::to_string(h.count - h.invalid_count));
  if (d->size < 4) return fail(UVC_ERROR_CORRUPT, "DATA: shorter than its 4-byte preamble");
  v.block_log2 = d->body[0];
  if (v.block_log2 < 10 || v.block_log2 > 30 || d->body[1] || d->body[2] || d->body[3])
    return fail(UVC_ERROR_CORRUPT, "DATA: bad block size or reserved bytes");
  if (sum > (std::numeric_limits<uint64_t>::max() / 64)) return fail(UVC_ERROR_CORRUPT, "header: vector count out of range");
  v.payload_size = packed_bytes(sum, h.bits);
  const uint64_t blocks = block_count(v.payload_size, v.block_log2);
  if (d->size != 4 + 4 * blocks + v.payload_size)
    return fail(UVC_ERROR_CORRUPT, "DATA: " + std::to_string(d->size) + " bytes, expected " + std::to_string(4 + 4 * blocks + v.payload_size) + " for " +
                                       std::to_string(sum) + " codes of " + std::to_string(h.bits) + " bits");
  v.sums = d->body + 4;
  v.payload = v.sums + 4 * blocks;
  return Status::success();
}

}  // namespace

Status check_fixed(const ParsedFile& f) {
  FixedView v;
  UVC_TRY(view_fixed(f, v));
  const int64_t bad = first_bad_block(v.payload, v.payload_size, v.block_log2, v.sums);
  if (bad >= 0) {
    const uint64_t bits = f.header.bits;
    const uint64_t first = (uint64_t(bad) << v.block_log2) * 8 / bits;
    return fail(UVC_ERROR_CORRUPT, "DATA: checksum mismatch in payload block " + std::to_string(bad) + " (codes from " + std::to_string(first) + ")");
  }
  return Status::success();
}

Status fixed_window_stats(const ParsedFile& f, uint64_t& windows, uint64_t& nonempty) {
  FixedView v;
  UVC_TRY(view_fixed(f, v));
  windows = uint64_t(1) << f.header.window_bits;
  nonempty = 0;
  for (uint64_t w = 0; w < windows; ++w) nonempty += table_count(v, w) != 0;
  return Status::success();
}

Status order_fixed(const ParsedFile& f, const VectorsIn& in, uint64_t* permutation) {
  FixedView v;
  UVC_TRY(view_fixed(f, v));
  if (in.count != f.header.count)
    return fail(UVC_ERROR_ARGUMENT, "the reference holds " + std::to_string(in.count) + " vectors, the file " + std::to_string(f.header.count));
  Grouping g;
  UVC_TRY(group_by_window(in, f.header.window_bits, g, nullptr, true));
  if (g.invalid != f.header.invalid_count)
    return fail(UVC_ERROR_ARGUMENT, "the reference has " + std::to_string(g.invalid) + " invalid vectors, the file " + std::to_string(f.header.invalid_count) + ": not the file's source");
  const uint64_t windows = uint64_t(1) << f.header.window_bits;
  for (uint64_t w = 0; w < windows; ++w)
    if (g.window_start[size_t(w) + 1] - g.window_start[size_t(w)] != table_count(v, w))
      return fail(UVC_ERROR_ARGUMENT, "the reference's vectors fall into other windows than the file's (window " + std::to_string(w) + "): not the file's source");
  for (size_t j = 0; j < in.count; ++j) permutation[j] = g.order[j];
  return Status::success();
}

Status decode_fixed(const ParsedFile& f, float* xyz, size_t stride) {
  FixedView v;
  UVC_TRY(view_fixed(f, v));
  const Header& h = f.header;
  const int wb = h.window_bits;
  const uint64_t windows = uint64_t(1) << wb;
  std::vector<uint64_t> start(size_t(windows) + 1, 0);
  for (uint64_t w = 0; w < windows; ++w) start[size_t(w) + 1] = start[size_t(w)] + table_count(v, w);
  const bool mapping = (h.flags & kFlagMapping) != 0;
  char* out = reinterpret_cast<char*>(xyz);

  with_quantizer(h.quantizer, h.bits, [&](const auto q) {
#pragma omp parallel
    {
      uint32_t buf[kBatch];
#pragma omp for schedule(dynamic, 16)
      for (int64_t w = 0; w < int64_t(windows); ++w) {
        const uint64_t begin = start[size_t(w)], end = start[size_t(w) + 1];
        if (begin == end) continue;
        const WindowMapping m = window_mapping(uint32_t(w), wb, mapping, h.margin);
        for (uint64_t j0 = begin; j0 < end; j0 += kBatch) {
          const int len = int(std::min<uint64_t>(kBatch, end - j0));
          unpack_codes(v.payload, size_t(v.payload_size), j0, size_t(len), h.bits, buf);
          decode_batch(q, buf, len, m, reinterpret_cast<float*>(out + j0 * stride), stride);
        }
      }
    }
    return 0;
  });
  for (uint64_t j = start[size_t(windows)]; j < h.count; ++j) {
    float* o = reinterpret_cast<float*>(out + j * stride);
    o[0] = o[1] = o[2] = 0.0f;
  }
  return Status::success();
}

}  // namespace uvc::detail
