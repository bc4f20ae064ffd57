// The raw readers (tools/convert/vector_bytes.hpp): float32 xyz, and uint32/uint64 indices told
// apart by size, with an expected count taken from the input's first 8 bytes (it comes from a
// .uvc header in the tools, so it is untrusted too) or from the size.
#include "common.hpp"

#include "vector_bytes.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  uvc_fuzz::last_code = UVC_OK;
  try {
    const uvc::io::Vectors v = uvc::io::vectors_from_raw(data, size, "fuzz.f32");
    FUZZ_CHECK(v.xyz.size() * 4 == size, "%zu floats from %zu bytes", v.xyz.size(), size);
  } catch (const uvc::io::Error&) {
    FUZZ_CHECK(size % 12 != 0, "%zu bytes refused", size);
    uvc_fuzz::last_code = UVC_ERROR_INPUT;
  }
  const uint64_t expected[] = {size >= 8 ? uvc_fuzz::get_le(data, 8) : 0, size / 4, size / 8};
  for (uint64_t e : expected) {
    try {
      const std::vector<uint64_t> idx = uvc::io::indices_from_bytes(data, size, "fuzz.perm", e);
      FUZZ_CHECK(idx.size() == e, "%zu indices, %llu expected", idx.size(), (unsigned long long)e);
    } catch (const uvc::io::Error&) {
    }
  }
  return 0;
}
