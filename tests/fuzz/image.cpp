// The image layout's readers on arbitrary bytes (uvc_image_inspect, uvc_image_decode): no crash,
// no leak, a message with every refusal; a file they accept decodes consistently: its mask holds
// the description's valid pixels, pixels without a normal decode to (0, 0, 0), and a second decode
// on another thread count gives the same values.
#include "common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  uvc_image_desc d;
  uvc_image_desc_init(&d);
  uvc_status st;
  size_t meta = 0;
  const uvc_code c = uvc_image_inspect(data, size, &d, nullptr, 0, &meta, &st);
  uvc_fuzz::last_code = c;
  if (c != UVC_OK) {
    FUZZ_CHECK(st.code == c && std::strlen(st.message) > 0, "refused without a message");
    return 0;
  }
  const uint64_t n = uint64_t(d.width) * d.height;
  FUZZ_CHECK(d.width >= 1 && d.height >= 1 && d.pixel_type <= UVC_PIXEL_U16 && d.valid_count <= n && meta <= size, "description");
  if (n > (uint64_t(1) << 22)) return 0;  // a valid file may declare a large image in few bytes: not decoded here
  const size_t vb = d.pixel_type == UVC_PIXEL_F32 ? 4 : d.pixel_type == UVC_PIXEL_U8 ? 1 : 2;
  const size_t step = (3 + d.alpha) * vb;
  std::vector<float> xyz(size_t(n) * 3);
  std::vector<uint8_t> values(size_t(n) * step), again(size_t(n) * step), mask(static_cast<size_t>(n));
  FUZZ_CHECK(uvc_image_decode(data, size, xyz.data(), values.data(), mask.data(), size_t(n), 1, &st) == UVC_OK, "inspect passed, decode: %s", st.message);
  uint64_t valid = 0;
  for (size_t p = 0; p < size_t(n); ++p) {
    valid += mask[p] ? 1 : 0;
    if (!mask[p]) FUZZ_CHECK(xyz[3 * p] == 0 && xyz[3 * p + 1] == 0 && xyz[3 * p + 2] == 0, "pixel %zu without a normal is not 0", p);
  }
  FUZZ_CHECK(valid == d.valid_count, "%llu valid pixels, the description says %llu", (unsigned long long)valid, (unsigned long long)d.valid_count);
  FUZZ_CHECK(uvc_image_decode(data, size, nullptr, again.data(), nullptr, size_t(n), 2, &st) == UVC_OK && again == values, "second decode differs");
  return 0;
}
