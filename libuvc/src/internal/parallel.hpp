// Thread counts and exceptions around OpenMP regions.
//
// The C API fixes the thread count of a call once (ThreadScope, api.cpp) and every parallel region
// takes it as a num_threads(team()) clause: the caller's OpenMP state is never touched, and calls
// on other threads with other counts do not disturb each other. An exception must not leave an
// OpenMP region (it would end the process): loop bodies that may allocate run inside a
// RegionGuard, which keeps the first failure for the caller to report after the region.
#pragma once

#include <atomic>
#include <cstdint>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace uvc::detail {

// The current call's team size (>= 1); outside any ThreadScope, OpenMP's default.
inline thread_local int tls_team = 0;

inline int team() {
  if (tls_team > 0) return tls_team;
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

// Small jobs run on one thread: starting a team costs more than they take, and far more on a
// busy machine.
constexpr uint64_t kSmallJob = 32768;

class ThreadScope {
 public:
  ThreadScope(uint32_t requested, uint64_t work) : saved_(tls_team) {
#ifdef _OPENMP
    const int n = requested > 0 ? int(requested > 1024 ? 1024 : requested) : omp_get_max_threads();
#else
    const int n = 1;
    (void)requested;
#endif
    tls_team = work < kSmallJob ? 1 : (n > 0 ? n : 1);
  }
  ~ThreadScope() { tls_team = saved_; }
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

 private:
  int saved_;
};

// Runs loop bodies that may throw (allocation) inside a parallel region; failed() after it.
class RegionGuard {
 public:
  template <class F>
  void run(F&& f) noexcept {
    if (failed_.load(std::memory_order_relaxed)) return;
    try {
      f();
    } catch (...) {
      failed_.store(true, std::memory_order_relaxed);
    }
  }
  bool failed() const { return failed_.load(); }

 private:
  std::atomic<bool> failed_{false};
};

}  // namespace uvc::detail
