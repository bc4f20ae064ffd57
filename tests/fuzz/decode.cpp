// uvc_decode on untrusted bytes (common.hpp: check_decode says what is checked).
//
// Built three ways (CMakeLists.txt): `decode` takes the bytes as they are, as an attacker who
// does not recompute checksums would send them (mutations mostly stop at a checksum: this covers
// the magic, version, size and checksum checks); `reseal_oct`, `reseal_sf` and `reseal_set` first
// set the header's codec and quantizer to fixed rate octahedral, fixed rate spherical Fibonacci or
// order-free ring grid and recompute every checksum, so mutations reach that codec's decoder.
#include "common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
#ifdef UVC_FUZZ_CODEC
  std::vector<uint8_t> file(data, data + size);
  uvc_fuzz::reseal(file, UVC_FUZZ_CODEC, UVC_FUZZ_QUANTIZER);
  uvc_fuzz::check_decode(file.data(), file.size());
#else
  uvc_fuzz::check_decode(data, size);
#endif
  return 0;
}
