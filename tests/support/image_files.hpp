// Image files for the tests (test_image_file, test_image_tiles): decoded whole (the description,
// xyz, the typed values and the mask, each pre-filled with a pattern the decoder must overwrite),
// and a header byte rewritten with a valid checksum.
#pragma once

#include "internal/bytes.hpp"
#include "internal/container.hpp"
#include "uvc/uvc.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <vector>

namespace uvc_test {

inline size_t vsize(uint32_t t) { return t == UVC_PIXEL_F32 ? 4 : t == UVC_PIXEL_U8 ? 1 : 2; }  // bytes per component

struct Decoded {
  uvc_image_desc d;
  std::vector<float> xyz;
  std::vector<uint8_t> values, mask;
};

inline uvc_code decode(const std::vector<uint8_t>& f, Decoded& out, uint32_t threads = 1) {
  uvc_image_desc_init(&out.d);
  uvc_status st;
  const uvc_code c = uvc_image_inspect(f.data(), f.size(), &out.d, nullptr, 0, nullptr, &st);
  if (c != UVC_OK) return c;
  const size_t n = size_t(out.d.width) * out.d.height;
  out.xyz.assign(3 * n, -7.0f);
  out.values.assign(n * (3 + out.d.alpha) * vsize(out.d.pixel_type), 0xAB);
  out.mask.assign(n, 9);
  return uvc_image_decode(f.data(), f.size(), out.xyz.data(), out.values.data(), out.mask.data(), n, threads, &st);
}

// Rewrites header byte `at` and the header checksum.
inline std::vector<uint8_t> with_header_byte(std::vector<uint8_t> f, size_t at, uint8_t value) {
  f[at] = value;
  uvc::detail::store_le(f.data() + 64, uvc::detail::check32(f.data(), 64), 4);
  return f;
}

// A golden file's expected decode, after its description line: per pixel its mask bit and the
// bytes of its values in hex, one line each.
inline void write_pixels(std::ostringstream& o, const std::vector<uint8_t>& mask, const std::vector<uint8_t>& values, size_t step) {
  for (size_t p = 0; p < mask.size(); ++p) {
    o << int(mask[p]);
    char h[4];
    for (size_t k = 0; k < step; ++k) std::snprintf(h, sizeof h, " %02x", values[p * step + k]), o << h;
    o << "\n";
  }
}

}  // namespace uvc_test
