// Internal error type: a uvc_code and a message that names the field, chunk, window or vector.
#pragma once

#include "uvc/uvc.h"

#include <string>

namespace uvc::detail {

struct Status {
  uvc_code code = UVC_OK;
  std::string message;
  bool ok() const { return code == UVC_OK; }
  static Status success() { return {}; }
};

inline Status fail(uvc_code code, std::string message) { return Status{code, std::move(message)}; }

#define UVC_TRY(expr)                 \
  do {                                \
    ::uvc::detail::Status s_ = (expr); \
    if (!s_.ok()) return s_;          \
  } while (0)

}  // namespace uvc::detail
