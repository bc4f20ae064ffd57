// Codec 0, the fixed-rate set codec (internal/codec_fixed.hpp; format/SPEC.md sections 10-15).
#include "internal/codec_fixed.hpp"

#include "internal/bitpack.hpp"
#include "internal/buffer.hpp"
#include "internal/bytes.hpp"
#include "internal/grouping.hpp"
#include "internal/kernels.hpp"
#include "internal/limits.hpp"
#include "internal/mapping.hpp"
#include "internal/parallel.hpp"
#include "internal/quantizer.hpp"
#include "internal/windows.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <vector>

namespace uvc::detail {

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

// The precise encoder: keeps whichever neighbouring cell decodes nearest the input (by the proxy).
template <class Q>
void refine(const Q& q, const MappingTable& t, uint32_t w, const Normalized& v, int i, EncodedBatch& e) {
  const WindowMapping m = t.at(w);
  uint32_t cand[kMaxNeighbours];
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

// The parameters of codec 0, checked (uvc_encode_params has been checked for what the set codecs
// share) and defaults filled in.
struct FixedConfig {
  int quantizer = UVC_QUANTIZER_OCT;
  int bits = 16;
  int window_bits = 13;
  bool mapping = true;
  bool precise = false;
  double margin = 0.75;
  bool keep_invalid = false;
};

int default_window_bits(uint64_t count) {
  // About 64 vectors per window at least (paper Sec. 3.2: fewer window bits for smaller sets),
  // never more than the paper's 13.
  int n = 0;
  while (n < 13 && (count >> (n + 1)) >= 64) ++n;
  return n;
}

Status fixed_config(const uvc_encode_params& p, uint64_t count, FixedConfig& cfg) {
  cfg.keep_invalid = p.invalid_policy == UVC_INVALID_KEEP;
  if (!quantizer_known(p.quantizer)) return fail(UVC_ERROR_ARGUMENT, "unknown quantizer " + std::to_string(p.quantizer) + " (0: oct, 1: sf)");
  const int q = int(p.quantizer);
  if (p.bits < uint32_t(quantizer_min_bits(q)) || p.bits > uint32_t(quantizer_max_bits(q)))
    return fail(UVC_ERROR_ARGUMENT, std::to_string(p.bits) + " bits is out of range for " + quantizer_name(q) + " (" + std::to_string(quantizer_min_bits(q)) + ".." +
                                        std::to_string(quantizer_max_bits(q)) + ")");
  if (p.window_bits < -1 || p.window_bits > kMaxWindowBits) return fail(UVC_ERROR_ARGUMENT, "window bits " + std::to_string(p.window_bits) + " out of range (0..20, or -1 for automatic)");
  if (!(p.margin < 0.0) && !(p.margin >= 0.0 && p.margin <= kMaxMargin)) return fail(UVC_ERROR_ARGUMENT, "margin out of range (0..1e6, or negative for the default)");
  cfg.quantizer = q;
  cfg.bits = int(p.bits);
  cfg.window_bits = p.window_bits < 0 ? default_window_bits(count) : p.window_bits;
  cfg.mapping = p.mapping != 0;
  cfg.precise = p.precise != 0;
  cfg.margin = p.margin < 0.0 ? default_margin(q, cfg.bits) : p.margin;
  return Status::success();
}

// The file order groups the vectors by window key (grouping.hpp), invalid vectors last.
struct WindowGroups : Grouping {
  int window_bits = 0;
  uint64_t invalid = 0;
};

// Runs f(chunk, first index, length, normalized vectors, keys) over the input in batches, each
// chunk in input order on one thread.
template <class F>
void for_each_batch(const VectorsIn& in, const WindowGroups& g, bool normalize_vectors, F&& f) {
  const WindowKeyer keyer(g.window_bits);
  const uint32_t invalid_bucket = uint32_t(1) << g.window_bits;
  for_each_chunk(in.count, g.chunks, [&](int c, size_t begin, size_t end) {
    Normalized v;
    uint32_t keys[kBatch];
    for (size_t i0 = begin; i0 < end; i0 += kBatch) {
      const int len = int(std::min<size_t>(kBatch, end - i0));
      load_raw(in.at(i0), in.stride, len, v);
      key_batch(keyer, v, len, invalid_bucket, keys);
      if (normalize_vectors) normalize(v, len);
      f(c, i0, len, v, keys);
    }
  });
}

// Pass 1: the counts of every (chunk, window), made cursors. Nothing of the size of the input is
// allocated.
void count_windows(const VectorsIn& in, int wb, WindowGroups& g) {
  const uint32_t windows = uint32_t(1) << wb;
  g.window_bits = wb;
  g.init(input_chunks(in.count), size_t(windows) + 1);
  for_each_batch(in, g, false, [&](int c, size_t i0, int len, const Normalized& v, const uint32_t* keys) {
    uint64_t* h = g.cursor[size_t(c)].data();
    for (int i = 0; i < len; ++i) {
      ++h[keys[i]];
      if (!v.valid[i]) g.note_invalid(c, i0 + size_t(i));
    }
  });
  g.counts_to_cursors();
  g.invalid = g.bucket_size(windows);
}

uint64_t fixed_bound(uint64_t count, const FixedConfig& cfg) {
  const uint64_t windows = uint64_t(1) << cfg.window_bits;
  const uint64_t table = 4 + packed_bytes(windows, 64);
  const uint64_t payload = packed_bytes(count, cfg.bits);
  return kHeaderSize + 2 * kChunkOverhead + table + 4 + 4 * block_count(payload, kBlockLog2) + payload;
}

Status bound_fixed(const uvc_encode_params& p, uint64_t count, uint64_t& bytes) {
  FixedConfig cfg;
  UVC_TRY(fixed_config(p, count, cfg));
  bytes = fixed_bound(count, cfg);
  return Status::success();
}

Status encode_fixed(const VectorsIn& in, const uvc_encode_params& p, uint8_t* dst, size_t capacity, size_t* written, uint64_t* permutation) {
  FixedConfig cfg;
  UVC_TRY(fixed_config(p, in.count, cfg));
  const size_t n = in.count;
  const int wb = cfg.window_bits;
  const uint32_t windows = uint32_t(1) << wb;
  WindowGroups g;
  count_windows(in, wb, g);
  const uint64_t invalid = g.invalid;
  if (invalid > 0 && !cfg.keep_invalid) return invalid_input(invalid, n, g.least_invalid());
  std::vector<uint64_t> window_count(windows);
  for (uint32_t w = 0; w < windows; ++w) window_count[w] = g.bucket_size(w);

  const uint64_t valid = n - invalid;
  const int cbits = count_bits_for(*std::max_element(window_count.begin(), window_count.end()));
  const uint64_t table_bytes = 4 + packed_bytes(windows, cbits);
  const uint64_t payload = packed_bytes(valid, cfg.bits);
  const uint64_t blocks = block_count(payload, kBlockLog2);
  const uint64_t data_bytes = blocked_body_size(payload, kBlockLog2);
  const uint64_t total = kHeaderSize + 2 * kChunkOverhead + table_bytes + data_bytes;
  if (total > capacity)
    return fail(UVC_ERROR_BUFFER_TOO_SMALL, "the output needs " + std::to_string(total) + " bytes, the buffer holds " + std::to_string(capacity));

  Buffer<uint32_t> codes;
  try {
    codes.allocate(size_t(valid) + 64);
  } catch (const std::bad_alloc&) {
    return fail(UVC_ERROR_MEMORY, "out of memory for " + std::to_string(n) + " codes");
  }
  MappingTable table;
  table.build(wb, cfg.mapping, cfg.margin);

  // Pass 2: map, quantize, decode again to measure the error, and place the code. The error of
  // every vector is screened with a cheap proxy (sin^2 of the angle) and computed exactly, with
  // atan2 as uvc stat does, only where it may beat the thread's running maximum.
  std::vector<double> chunk_max(size_t(g.chunks), 0.0);
  with_quantizer(cfg.quantizer, cfg.bits, [&](const auto q) {
    std::vector<double> threshold(size_t(g.chunks), 0.0);  // proxy ratio of each chunk's running maximum
    for_each_batch(in, g, true, [&](int c, size_t i0, int len, const Normalized& v, const uint32_t* keys) {
      EncodedBatch e;
      encode_lanes(q, v, keys, len, table, e);
      uint64_t* cur = g.cursor[size_t(c)].data();
      double& local_max = chunk_max[size_t(c)];
      double& thr = threshold[size_t(c)];
      for (int i = 0; i < len; ++i) {
        const uint64_t j = cur[keys[i]]++;
        if (permutation) permutation[j] = i0 + size_t(i);
        if (!v.valid[i]) continue;
        if (cfg.precise) refine(q, table, keys[i], v, i, e);
        codes[j] = e.code[i];
        if (e.num[i] >= thr * e.den[i]) {
          const double err = error_exact(v.x[i], v.y[i], v.z[i], e.decoded + 3 * i);
          if (err > local_max) {
            local_max = err;
            thr = (e.num[i] / e.den[i]) * (1.0 - 1e-9);
          }
        }
      }
    });
    return 0;
  });
  const double max_err = *std::max_element(chunk_max.begin(), chunk_max.end());

  // Header, window table, payload (runs of 64 codes fill whole bytes: threads own disjoint bytes),
  // block checksums.
  std::memset(dst, 0, size_t(kHeaderSize + kChunkOverhead + table_bytes + kChunkOverhead + 4 + 4 * blocks));
  Header h;
  h.quantizer = uint8_t(cfg.quantizer);
  h.bits = uint8_t(cfg.bits);
  h.window_bits = uint8_t(wb);
  h.required_flags = cfg.mapping ? kFlagMapping : 0;
  h.chunk_count = 2;
  h.file_size = total;
  h.count = n;
  h.invalid_count = invalid;
  h.margin = cfg.mapping ? cfg.margin : 0.0;
  h.max_error_deg = max_err * kDegPerRad;
  write_header(h, dst);

  // The window table chunk, then the data chunk (each chunk's body begins 12 bytes in).
  uint8_t* const table_chunk = dst + kHeaderSize;
  uint8_t* const table_body = table_chunk + 12;
  table_body[0] = 0;  // entry format 0: element counts only
  table_body[1] = uint8_t(cbits);
  uint64_t pos = 0;  // counts are packed LSB-first like the codes, cbits each
  for (uint64_t c : window_count)
    for (int b = 0; b < cbits; ++b, ++pos)
      if ((c >> b) & 1) table_body[4 + (pos >> 3)] |= uint8_t(1u << (pos & 7));
  finish_chunk(table_chunk, kTagWindows, table_bytes);

  uint8_t* const data_chunk = table_chunk + kChunkOverhead + table_bytes;
  uint8_t* const data_body = data_chunk + 12;
  uint8_t* const codes_out = blocked_payload(data_body, payload, kBlockLog2);
  const int64_t runs = int64_t((valid + 63) / 64);
#pragma omp parallel for num_threads(team()) schedule(static)
  for (int64_t r = 0; r < runs; ++r) {
    const uint64_t first = uint64_t(r) * 64;
    pack_codes(codes.data() + first, size_t(std::min<uint64_t>(64, valid - first)), cfg.bits, codes_out + (first * uint64_t(cfg.bits)) / 8);
  }
  write_blocked_body(data_body, payload, kBlockLog2);
  finish_blocked_chunk(data_chunk, kTagData, data_bytes);
  *written = size_t(total);
  return Status::success();
}

// ---- decoding -------------------------------------------------------------------------------

struct FixedView {
  const uint8_t* table = nullptr;  // packed counts
  int count_bits = 0;
  const Chunk* data = nullptr;
  const uint8_t* payload = nullptr;
  uint64_t payload_size = 0;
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
  // layout and codec: matched by the dispatcher (codecs.cpp)
  if (!quantizer_known(h.quantizer)) return fail(UVC_ERROR_UNSUPPORTED, "quantizer " + std::to_string(h.quantizer) + " is unknown to this reader");
  if (h.bits < quantizer_min_bits(h.quantizer) || h.bits > quantizer_max_bits(h.quantizer))
    return fail(UVC_ERROR_CORRUPT, "header: " + std::to_string(h.bits) + " bits is out of range for " + quantizer_name(h.quantizer));
  if (h.window_bits > kMaxWindowBits) return fail(UVC_ERROR_CORRUPT, "header: window bits " + std::to_string(h.window_bits) + " out of range (0..20)");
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
  if (const uint64_t used = windows * uint64_t(v.count_bits); used % 8 && (v.table[used / 8] >> (used % 8)))
    return fail(UVC_ERROR_CORRUPT, "WTAB: padding bits after the last count are not zero");
  uint64_t sum = 0;
  for (uint64_t w = 0; w < windows; ++w) {
    const uint64_t c = table_count(v, w);
    if (c > h.count - sum) return fail(UVC_ERROR_CORRUPT, "WTAB: window " + std::to_string(w) + " overflows the vector count");
    sum += c;
  }
  if (sum != h.count - h.invalid_count)
    return fail(UVC_ERROR_CORRUPT, "WTAB: the windows hold " + std::to_string(sum) + " vectors, the header declares " + std::to_string(h.count - h.invalid_count));
  if (sum > (std::numeric_limits<uint64_t>::max() / 64)) return fail(UVC_ERROR_CORRUPT, "header: vector count out of range");
  if (d->payload_size != packed_bytes(sum, h.bits))
    return fail(UVC_ERROR_CORRUPT, "DATA: a payload of " + std::to_string(d->payload_size) + " bytes, expected " + std::to_string(packed_bytes(sum, h.bits)) +
                                       " for " + std::to_string(sum) + " codes of " + std::to_string(unsigned(h.bits)) + " bits");
  v.data = d;
  v.payload = d->payload;
  v.payload_size = d->payload_size;
  return Status::success();
}

}  // namespace

Status check_fixed(const ParsedFile& f) {
  FixedView v;
  UVC_TRY(view_fixed(f, v));
  const int64_t bad = first_bad_block(*v.data);
  if (bad >= 0) {
    const uint64_t first = (uint64_t(bad) << v.data->block_log2) * 8 / f.header.bits;  // the first code the block holds
    return fail(UVC_ERROR_CORRUPT, "DATA: checksum mismatch in payload block " + std::to_string(bad) + " (vectors from file position " + std::to_string(first) + ")");
  }
  if (const uint64_t used = (f.header.count - f.header.invalid_count) * f.header.bits; used % 8 && (v.payload[used / 8] >> (used % 8)))
    return fail(UVC_ERROR_CORRUPT, "DATA: padding bits after the last code are not zero");
  return Status::success();
}

Status fixed_stats(const ParsedFile& f, CodecStats& out) {
  FixedView v;
  UVC_TRY(view_fixed(f, v));
  out.windows = uint64_t(1) << f.header.window_bits;
  out.nonempty_windows = 0;
  for (uint64_t w = 0; w < out.windows; ++w) out.nonempty_windows += table_count(v, w) != 0;
  return Status::success();
}

namespace {

Status order_fixed(const ParsedFile& f, const VectorsIn& in, uint64_t* permutation) {
  FixedView v;
  UVC_TRY(view_fixed(f, v));
  WindowGroups g;
  count_windows(in, f.header.window_bits, g);
  if (g.invalid != f.header.invalid_count)
    return fail(UVC_ERROR_ARGUMENT, "the reference has " + std::to_string(g.invalid) + " invalid vectors, the file " + std::to_string(f.header.invalid_count) + ": not the file's source");
  const uint64_t windows = uint64_t(1) << f.header.window_bits;
  for (uint64_t w = 0; w < windows; ++w)
    if (g.bucket_size(size_t(w)) != table_count(v, w))
      return fail(UVC_ERROR_ARGUMENT, "the reference's vectors fall into other windows than the file's (window " + std::to_string(w) + "): not the file's source");
  for_each_batch(in, g, false, [&](int c, size_t i0, int len, const Normalized&, const uint32_t* keys) {
    uint64_t* cur = g.cursor[size_t(c)].data();
    for (int i = 0; i < len; ++i) permutation[cur[keys[i]]++] = i0 + size_t(i);
  });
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
  const bool mapping = (h.required_flags & kFlagMapping) != 0;
  char* out = reinterpret_cast<char*>(xyz);

  with_quantizer(h.quantizer, h.bits, [&](const auto q) {
#pragma omp parallel num_threads(team())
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
  return Status::success();
}

}  // namespace

const SetCodec kFixedRateSet = {bound_fixed, encode_fixed, decode_fixed, order_fixed};

}  // namespace uvc::detail
