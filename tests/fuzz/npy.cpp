// The .npy readers (tools/convert/vector_bytes.hpp): vectors, indices, and the header alone as
// VectorSource reads it from a file's first 64 KiB. Refusals are io::Error; any other exception
// escapes and is a finding.
#include "common.hpp"

#include "vector_bytes.hpp"

#include <algorithm>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  uvc_fuzz::last_code = UVC_OK;
  try {
    const uvc::io::Vectors v = uvc::io::vectors_from_npy(data, size, "fuzz.npy");
    const uvc::io::NpyHeader h = uvc::io::parse_npy(data, size, "fuzz.npy");
    const uint64_t width = h.descr.back() == '8' ? 8 : 4;
    FUZZ_CHECK(v.xyz.size() % 3 == 0 && size - h.data_offset == v.xyz.size() * width, "%zu floats from %zu data bytes", v.xyz.size(),
               size - h.data_offset);
  } catch (const uvc::io::Error&) {
    uvc_fuzz::last_code = UVC_ERROR_INPUT;
  }
  try {
    const uvc::io::NpyHeader h = uvc::io::parse_npy(data, std::min<size_t>(size, 65536), "fuzz.npy");
    FUZZ_CHECK(h.data_offset <= size, "data offset %zu past %zu bytes", h.data_offset, size);
    const uint64_t expected = h.shape.empty() ? 0 : h.shape[0];
    const std::vector<uint64_t> idx = uvc::io::indices_from_bytes(data, size, "fuzz.npy", expected);
    FUZZ_CHECK(idx.size() == expected, "%zu indices, %llu expected", idx.size(), (unsigned long long)expected);
  } catch (const uvc::io::Error&) {
  }
  return 0;
}
