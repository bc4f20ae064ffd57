// uvc_file_order: a .uvc file and candidate source vectors, both untrusted. The input is a u32
// (little-endian) file length, the file (resealed, common.hpp) and float32 xyz triplets; seeds
// pair each golden file with its source. An accepted order must be a permutation of the count.
#include "common.hpp"

#include <algorithm>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 4) return 0;
  const size_t len = std::min<size_t>(size_t(uvc_fuzz::get_le(data, 4)), size - 4);
  std::vector<uint8_t> file(data + 4, data + 4 + len);
  uvc_fuzz::reseal(file);
  const size_t count = (size - 4 - len) / 12;
  std::vector<float> xyz(count * 3 + 1);  // + 1: never a null pointer
  if (count) std::memcpy(xyz.data(), data + 4 + len, count * 12);
  std::vector<uint64_t> perm(count + 1, ~uint64_t(0));
  uvc_status st;
  const uvc_code c = uvc_file_order(file.data(), file.size(), xyz.data(), count, 12, perm.data(), &st);
  uvc_fuzz::last_code = c;
  uvc_info info;
  std::memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  const uvc_code ci = uvc_inspect(file.data(), file.size(), &info, nullptr);
  if (c != UVC_OK) {
    FUZZ_CHECK(st.code == c && std::strlen(st.message) > 0, "refused without a message");
    // A count that differs from the header's is refused before the file is checked further.
    const bool other_count = file.size() < 40 || uvc_fuzz::get_le(file.data() + 32, 8) != count;
    FUZZ_CHECK(c == (ci != UVC_OK ? ci : UVC_ERROR_ARGUMENT) || (c == UVC_ERROR_ARGUMENT && other_count), "file_order says %s (%s), inspect %s",
               uvc_code_string(c), st.message, uvc_code_string(ci));
    return 0;
  }
  FUZZ_CHECK(ci == UVC_OK && info.count == count, "an order for %zu vectors of a file of %llu", count, (unsigned long long)info.count);
  std::vector<uint8_t> seen(count, 0);
  for (size_t j = 0; j < count; ++j) {
    FUZZ_CHECK(perm[j] < count && !seen[perm[j]], "position %zu: index %llu repeated or out of range", j, (unsigned long long)perm[j]);
    seen[perm[j]] = 1;
  }
  FUZZ_CHECK(perm[count] == ~uint64_t(0), "wrote past count entries");
  return 0;
}
