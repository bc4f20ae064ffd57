// The order-free, error-bounded set codec (codec 1, format/SPEC.md section 16): every vector is
// replaced by the representative of its ring-grid cell, the grid chosen as the coarsest whose
// cells all lie within the requested error; the multiset of cells is coded in sorted order, block
// by block, as gaps or per-cell counts (whichever is smaller) with static rANS. The order of the
// vectors, worth about log2(n!) bits, is not stored: the permutation goes to the caller. Reached
// through its table entry (codecs.cpp).
#pragma once

#include "codec.hpp"

namespace uvc::detail {

enum : uint8_t { kCodecOrderFree = UVC_CODEC_ORDER_FREE };

// The smallest bound the codec accepts: its finest grid (2^23 rings) has cells of about
// 1.7e-5 degrees, and float32 output alone errs by up to 3e-6 degrees.
constexpr double kMinMaxErrorDeg = 2.5e-5;

Status check_orderfree(const ParsedFile& f);  // SPEC.md checks M1..M16
Status orderfree_stats(const ParsedFile& f, CodecStats& out);  // the block count
extern const SetCodec kOrderFreeSet;  // bound, encode, decode, file order

}  // namespace uvc::detail
