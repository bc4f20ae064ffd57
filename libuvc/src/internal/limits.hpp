// The parameter ranges uvc_encode accepts: api.cpp checks them, uvc_get_limits reports them.
#pragma once

#include "codec_multiset.hpp"  // kMinMaxErrorDeg
#include "windows.hpp"         // kMaxWindowBits

#include <cstdint>

namespace uvc::detail {

constexpr double kMaxMargin = 1e6;
constexpr double kMaxErrorMaxDeg = 180.0;
constexpr uint64_t kMaxCount = 0xFFFFFFFFull;  // the header's count field

}  // namespace uvc::detail
