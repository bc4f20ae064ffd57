// Angular error between decoded vectors and their originals, as users are promised it: the angle
// in degrees between the original normalized in double and the decoded vector.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace uvc::tools {

struct ErrorStats {
  uint64_t count = 0;       // vectors compared (invalid originals are skipped)
  double mean_deg = 0, rms_deg = 0, p99_deg = 0, max_deg = 0;
  uint64_t max_index = 0;   // file position of the largest error
};

// decoded[j] is compared with reference[perm ? perm[j] : j]. errors_out (optional) receives the
// error of every file position in degrees (-1 for invalid references).
ErrorStats angular_errors(const float* decoded, const float* reference, size_t count, const uint64_t* perm,
                          std::vector<double>* errors_out = nullptr);

}  // namespace uvc::tools
