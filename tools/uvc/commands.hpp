// The uvc subcommands. Each parses nothing (main.cpp owns the command line) and prints only:
// the work happens in libuvc and the converters.
#pragma once

#include "image_io.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace uvc::tools {

// The quantizer parameters by name, as the library names them ("oct", "sf").
std::vector<std::string> quantizer_names();
bool parse_quantizer(const std::string& name, uint32_t& quantizer);
std::string join(const std::vector<std::string>& parts, const std::string& sep);

struct EncodeArgs {
  std::string input, output, permutation;
  std::string quantizer = "oct";
  int bits = 16;
  int window_bits = -1;
  bool no_mapping = false, precise = false, keep_invalid = false, quiet = false;
  double margin = -1.0;
  double max_error_deg = 0.0;
  int permutation_width = 0;  // 0: 32 bits when the count allows, else 64
  int threads = 0;
  io::ImageOptions image;     // normal-map inputs: channels, --reconstruct-z, --flip-y
};
int run_encode(const EncodeArgs& a);

struct DecodeArgs {
  std::string input, output;
  int threads = 0;
  // Back to the input positions: --permutation from encode, else the order recomputed from --like;
  // --like is the encoded file (image size and masked pixels, cloud positions).
  std::string permutation, like;
  io::ImageOptions image;     // how --like is read (as encode read it); flip_y also applies to images written
  std::string pixel_type;     // images written: uint8, uint16, half, float ("": like --like, else uint8/float)
};
int run_decode(const DecodeArgs& a);

struct StatArgs {
  std::string input, reference, permutation;
  bool json = false, check = false;
  int threads = 0;
  io::ImageOptions image;     // an image reference is read as encode read it
  std::string error_image;    // per-pixel error: .exr (degrees) or .png (heat map); needs an image reference
  double error_scale = 0.0;   // the heat map's full scale in degrees; 0: the file's declared bound
};
int run_stat(const StatArgs& a);

}  // namespace uvc::tools
