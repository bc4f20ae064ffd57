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

}  // namespace uvc::detail
