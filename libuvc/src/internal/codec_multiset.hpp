// The order-free, error-bounded set codec (codec 1, format/SPEC.md): every vector is replaced by
// the representative of its ring-grid cell, the grid chosen as the coarsest whose cells all lie
// within the requested error; the multiset of cells is coded in sorted order, block by block, as
// gaps or per-cell counts (whichever is smaller) with static rANS. The order of the vectors, worth
// about log2(n!) bits, is not stored: the permutation goes to the caller.
#pragma once

#include "codec.hpp"
#include "container.hpp"

namespace uvc::detail {

enum : uint8_t { kCodecMultiset = 1 };
enum : uint8_t { kQuantizerRings = 2 };

struct MultisetConfig {
  double max_error_deg = 0.1;
  bool keep_invalid = false;
};

size_t multiset_encode_bound(uint64_t count);
// The smallest bound the codec accepts: its finest grid (2^23 rings) has cells of about
// 1.7e-5 degrees, and float32 output alone errs by up to 3e-6 degrees.
constexpr double kMinMaxErrorDeg = 2.5e-5;

Status encode_multiset(const VectorsIn& in, const MultisetConfig& cfg, uint8_t* dst, size_t capacity, size_t* written, uint64_t* permutation);
Status check_multiset(const ParsedFile& f);
Status decode_multiset(const ParsedFile& f, float* xyz, size_t stride);
Status order_multiset(const ParsedFile& f, const VectorsIn& in, uint64_t* permutation);
// The block count, for uvc_inspect: call after check_multiset (it skips the per-ring pass).
Status multiset_stats(const ParsedFile& f, uint64_t& blocks);

}  // namespace uvc::detail
