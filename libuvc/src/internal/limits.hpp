// The parameter ranges uvc_encode accepts: api.cpp checks them, uvc_get_limits reports them.
#pragma once

#include "codec_orderfree.hpp" // kMinMaxErrorDeg
#include "container.hpp"       // kMaxFileCount
#include "windows.hpp"         // kMaxWindowBits

#include <cstdint>

namespace uvc::detail {

constexpr double kMaxMargin = 1e6;
constexpr double kMaxErrorMaxDeg = 180.0;
constexpr uint64_t kMaxCount = kMaxFileCount;  // the header's count field (SPEC.md check C11)

}  // namespace uvc::detail
