// uvc_angular_errors: the encoder's own error measure for callers (uvc stat, the bench, tests),
// so that what they measure is what the file declares, bit for bit. The reference vectors go
// through the encoder's normalization (load_normalized) and its exact error (error_deg, which the
// cloud codec checks and declares too).
#include "uvc/uvc.h"

#include "internal/kernels.hpp"
#include "internal/sphere.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

using namespace uvc::detail;

namespace {

uvc_code fail(uvc_status* status, uvc_code code, const char* message) {
  if (status) {
    status->code = code;
    std::snprintf(status->message, sizeof status->message, "%s", message);
  }
  return code;
}

const float* at(const float* base, size_t stride, uint64_t i) {
  return reinterpret_cast<const float*>(reinterpret_cast<const char*>(base) + i * stride);
}

// errors[j] for j in [j0, j0 + n), n <= kBatch: the references gathered packed, then read exactly
// as the encoder reads its input.
void batch_errors(const float* decoded, size_t dstride, const float* reference, size_t rstride, const uint64_t* perm, uint64_t j0, int n,
                  double* errors) {
  float packed[3 * kBatch] = {};
  for (int i = 0; i < n; ++i) std::memcpy(packed + 3 * i, at(reference, rstride, perm ? perm[j0 + uint64_t(i)] : j0 + uint64_t(i)), 12);
  Normalized v;
  load_normalized(packed, 12, n, v);
  for (int i = 0; i < n; ++i) errors[i] = error_deg(v, i, at(decoded, dstride, j0 + uint64_t(i)));
}

}  // namespace

extern "C" {

uvc_code uvc_angular_errors(const float* decoded, size_t decoded_stride, const float* reference, size_t reference_stride, size_t count,
                            const uint64_t* permutation, uint32_t threads, double* errors_deg, uvc_error_stats* stats, uvc_status* status) {
  if ((!decoded || !reference) && count) return fail(status, UVC_ERROR_ARGUMENT, "decoded or reference is NULL");
  if (decoded_stride < 12 || reference_stride < 12) return fail(status, UVC_ERROR_ARGUMENT, "a stride is below 12 bytes");
  if (stats && stats->struct_size < sizeof(uvc_error_stats)) return fail(status, UVC_ERROR_ARGUMENT, "stats->struct_size is too small");
  std::vector<double> own;
  double* err = errors_deg;
  try {
    if (!err) {
      own.resize(count);
      err = own.data();
    }
    const int64_t batches = int64_t((count + kBatch - 1) / kBatch);
#ifdef _OPENMP
    const int team = count < 32768 ? 1 : threads ? int(threads) : omp_get_max_threads();  // a team costs more than small jobs take
#pragma omp parallel for schedule(static) num_threads(team)
#else
    (void)threads;
#endif
    for (int64_t b = 0; b < batches; ++b) {
      const uint64_t j0 = uint64_t(b) * kBatch;
      const int n = int(std::min<uint64_t>(kBatch, count - j0));
      batch_errors(decoded, decoded_stride, reference, reference_stride, permutation, j0, n, err + j0);
    }
    if (stats) {
      const uint32_t size = stats->struct_size;
      *stats = uvc_error_stats{};
      stats->struct_size = size;
      double sum = 0, sum2 = 0;
      for (size_t j = 0; j < count; ++j) {
        const double e = err[j];
        if (e < 0) continue;
        ++stats->count;
        sum += e;
        sum2 += e * e;
        if (e > stats->max_deg) {
          stats->max_deg = e;
          stats->max_index = j;
        }
      }
      if (stats->count) {
        stats->mean_deg = sum / double(stats->count);
        stats->rms_deg = std::sqrt(sum2 / double(stats->count));
        std::vector<double> v;
        v.reserve(size_t(stats->count));
        for (size_t j = 0; j < count; ++j)
          if (err[j] >= 0) v.push_back(err[j]);
        const size_t rank = size_t(std::ceil(0.99 * double(v.size()))) - 1;  // nearest rank
        std::nth_element(v.begin(), v.begin() + long(rank), v.end());
        stats->p99_deg = v[rank];
      }
    }
  } catch (const std::bad_alloc&) {
    return fail(status, UVC_ERROR_MEMORY, "out of memory for the errors");
  }
  if (status) {
    status->code = UVC_OK;
    status->message[0] = '\0';
  }
  return UVC_OK;
}

}  // extern "C"
