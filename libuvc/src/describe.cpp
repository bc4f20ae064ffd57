// What callers may ask about the library: its version, the names of the values a file reports
// and the ranges uvc_encode accepts. Each answer comes from the table or constant the codecs use.
#include "uvc/uvc.h"

#include "cloud/cloud_layout.hpp"  // layout hook: cloud
#include "internal/codec.hpp"
#include "internal/codec_multiset.hpp"
#include "internal/container.hpp"
#include "internal/limits.hpp"

using namespace uvc::detail;

#define UVC_STR2(x) #x
#define UVC_STR(x) UVC_STR2(x)

namespace {
bool known(uint32_t q) { return q <= 0xFF && quantizer_known(int(q)); }
}  // namespace

extern "C" {

const char* uvc_version(void) { return UVC_STR(UVC_VERSION_MAJOR) "." UVC_STR(UVC_VERSION_MINOR) "." UVC_STR(UVC_VERSION_PATCH); }
const char* uvc_format_version(void) { return UVC_STR(UVC_FORMAT_MAJOR) "." UVC_STR(UVC_FORMAT_MINOR); }

uvc_code uvc_get_limits(uvc_limits* l) {
  if (!l || l->struct_size < sizeof(uvc_limits)) return UVC_ERROR_ARGUMENT;
  const uint32_t size = l->struct_size;
  *l = uvc_limits{};
  l->struct_size = size;
  uint32_t n = 0;
  while (known(n)) ++n;
  l->quantizers = n;
  l->window_bits_min = 0;
  l->window_bits_max = kMaxWindowBits;
  l->margin_max = kMaxMargin;
  l->max_error_min_deg = kMinMaxErrorDeg;
  l->max_error_max_deg = kMaxErrorMaxDeg;
  l->max_count = kMaxCount;
  return UVC_OK;
}

uint32_t uvc_quantizer_min_bits(uint32_t q) { return known(q) ? uint32_t(quantizer_min_bits(int(q))) : 0; }
uint32_t uvc_quantizer_max_bits(uint32_t q) { return known(q) ? uint32_t(quantizer_max_bits(int(q))) : 0; }

const char* uvc_quantizer_name(uint32_t q) {
  if (q == UVC_QUANTIZER_RINGS) return "rings";
  if (q == UVC_QUANTIZER_CLOUD_GRID) return "cloud-grid";  // layout hook: cloud
  return known(q) ? quantizer_name(int(q)) : nullptr;
}

const char* uvc_codec_name(uint32_t codec) {
  switch (codec) {
    case kCodecFixedRate: return "fixed-rate";
    case kCodecMultiset: return "order-free";
    case cloud::kCodecCloud: return "predictive-cloud";  // layout hook: cloud
  }
  return nullptr;
}

const char* uvc_layout_name(uint32_t layout) {
  if (layout == cloud::kLayoutCloud) return "cloud";  // layout hook: cloud
  return layout == kLayoutSet ? "set" : nullptr;
}

}  // extern "C"
