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
  // A tiled file (codec 4): its last tile decoded alone gives the full decode's pixels.
  uvc_info info;
  info.struct_size = sizeof info;
  if (uvc_inspect(data, size, &info, &st) == UVC_OK && info.codec == UVC_CODEC_IMAGE_TILES) {
    const uint32_t t = 1u << info.window_bits, tx = (d.width - 1) / t, ty = (d.height - 1) / t;
    const uint32_t w = d.width - tx * t, h = d.height - ty * t;
    std::vector<float> txyz(size_t(w) * h * 3);
    std::vector<uint8_t> tmask(size_t(w) * h);
    FUZZ_CHECK(uvc_image_decode_tile(data, size, tx, ty, txyz.data(), nullptr, tmask.data(), size_t(w) * h, &st) == UVC_OK,
               "decoded whole, its last tile alone: %s", st.message);
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w; ++x) {
        const size_t p = size_t(ty * t + y) * d.width + tx * t + x, q = size_t(y) * w + x;
        FUZZ_CHECK(tmask[q] == mask[p] && std::memcmp(&txyz[3 * q], &xyz[3 * p], 12) == 0, "tile pixel %u,%u differs", x, y);
      }
  }
  return 0;
}
