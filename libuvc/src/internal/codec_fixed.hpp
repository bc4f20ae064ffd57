// The fixed-rate set codec (codec 0, paper Sec. 2): windows by Morton key, uniform mapping,
// quantizer, bit-packed codes. Reached through its table entry (codecs.cpp).
#pragma once

#include "codec.hpp"

namespace uvc::detail {

Status check_fixed(const ParsedFile& f);  // the window table, the payload size, the block checks
Status fixed_stats(const ParsedFile& f, CodecStats& out);  // the window table's windows
extern const SetCodec kFixedRateSet;  // bound, encode, decode, file order

}  // namespace uvc::detail
