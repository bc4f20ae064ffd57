// What every C API entry point does around its work: the status reported, the call's thread
// count set, and no exception let out (the messages fit std::string's small buffer, so reporting
// an allocation failure allocates nothing).
#pragma once

#include "parallel.hpp"
#include "status.hpp"

#include <cstdio>
#include <new>
#include <stdexcept>

namespace uvc::detail {

inline uvc_code report(const Status& s, uvc_status* status) {
  if (status) {
    status->code = s.code;
    std::snprintf(status->message, sizeof status->message, "%s", s.message.c_str());
  }
  return s.code;
}

template <class F>
Status with_threads(uint32_t threads, uint64_t work, F&& f) noexcept {
  try {
    const ThreadScope scope(threads, work);
    return f();
  } catch (const std::bad_alloc&) {
    return fail(UVC_ERROR_MEMORY, "out of memory");
  } catch (const std::length_error&) {
    return fail(UVC_ERROR_MEMORY, "size too large");
  } catch (...) {
    return fail(UVC_ERROR_MEMORY, "internal error");
  }
}

// The options of the layouts' *_with_params decoders (uvc_decode_params: threads, max_count).
// NULL: the defaults (no limit); a struct_size too small is the caller's error.
inline Status decode_params_check(const uvc_decode_params* p) {
  if (p && p->struct_size < sizeof(uvc_decode_params)) return fail(UVC_ERROR_ARGUMENT, "params->struct_size is too small: call uvc_decode_params_init");
  return Status::success();
}
inline uint64_t decode_params_max_count(const uvc_decode_params* p) { return p && p->struct_size >= sizeof *p ? p->max_count : 0; }
inline uint32_t decode_params_threads(const uvc_decode_params* p, uint32_t fallback) {
  return p && p->struct_size >= sizeof *p ? p->threads : fallback;
}

}  // namespace uvc::detail
