// The image peers of uvc bench --images (bench_layouts.cpp), each through its library's public API,
// on the same pixels as uvc: octahedral codes in PNG (libpng) and in JPEG XL lossless (libjxl), the
// source's own values in PNG and JPEG XL lossless, OpenEXR half (ZIP, PXR24, B44, B44A, DWAA) and
// BC5 (nvtt). Each is optional at build time; image_peers_not_built() names those left out.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace uvc::tools {

struct ImageInput {
  std::string name;
  uint32_t width = 0, height = 0;
  std::vector<float> xyz;       // 3 per pixel, the reference (codes as 2 v / 255 - 1); 0 where masked
  std::vector<uint8_t> codes;   // u8 sources: the codes, given to uvc as U8
  std::vector<uint8_t> mask;    // empty: every pixel holds a normal
  size_t pixels() const { return size_t(width) * height; }
};

// One coder of whole images, in memory. encode() replaces its file; decode() writes 3 floats a
// pixel (anything where the source has no normal: the errors skip those pixels).
class ImageCoder {
 public:
  virtual ~ImageCoder() = default;
  virtual void encode(const ImageInput& im, int threads) = 0;
  virtual void decode(const ImageInput& im, std::vector<float>& xyz, int threads) = 0;
  virtual size_t bytes() const = 0;
  std::string method, family, note;
  bool threaded = false;  // uses the threads it is given (else one, whatever it is given)
};

// The peers built in, for this image, in the report's order.
std::vector<std::unique_ptr<ImageCoder>> image_peers(const ImageInput& im);
// The peers whose library was missing at configure time: the report gives each a row saying so.
struct MissingPeer {
  std::string method, family, why;
};
std::vector<MissingPeer> image_peers_not_built(const ImageInput& im);

// Octahedral codes of `bits` bits a component, rounded to nearest (ties to even, as the acceptance
// checks' numpy rint), and back.
void oct_encode(const float* n, int bits, uint32_t* c);
void oct_decode(const uint32_t* c, int bits, float* n);

}  // namespace uvc::tools
