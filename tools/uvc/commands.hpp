// The uvc subcommands. Each parses nothing (main.cpp owns the command line) and prints only:
// the work happens in libuvc and the converters.
#pragma once

#include "image_io.hpp"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace uvc::tools {

// The quantizer parameters by name, as the library names them ("oct", "sf").
std::vector<std::string> quantizer_names();
bool parse_quantizer(const std::string& name, uint32_t& quantizer);
std::string join(const std::vector<std::string>& parts, const std::string& sep);
// Runs a subcommand: every failure becomes one line "uvc: error: ..." and exit status 1.
int run_guarded(const std::function<int()>& f);

struct EncodeArgs {
  std::string input, output, permutation;
  std::string quantizer = "oct";
  int bits = 16;
  int window_bits = -1;
  bool no_mapping = false, precise = false, keep_invalid = false, quiet = false;
  bool as_set = false, lossless = false, verbose = false;  // image inputs: the set layout; bit for bit; say what was picked
  double margin = -1.0;
  double max_error_deg = 0.0;
  int tile = 0;               // image inputs: fixed-rate tiles of tile x tile pixels (format 1.2); 0: none
  std::string format_version; // image inputs: write a file readers of this format version decode ("1.1".."1.4"); empty: the newest
  std::vector<std::string> set_options;  // the fixed-rate set codec's options given on the command line (--bits, ...):
                                         // refused where the layout picked does not take them, never silently ignored
  int permutation_width = 0;  // 0: 32 bits when the count allows, else 64
  int threads = 0;
  io::ImageOptions image;     // normal-map inputs: channels, --reconstruct-z, --flip-y
  // clouds (cloud_commands.cpp): the whole cloud in one file unless --as-set
  bool keep_order = false;  // as_set (above) also applies to clouds
  double position_error = 0.0;
  int estimate_normals = 0;   // > 0: k of Open3D's normal estimation, for clouds without normals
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
  int64_t max_count = -1;     // the most vectors decoded; -1: default_max_count(file size); 0: no limit
  bool verbose = false;       // image files: say what was written
  bool ply_ascii = false;     // cloud files written as .ply: ascii (else binary little-endian)
};
// uvc decode's default output limit for a file of `bytes` bytes: max(2^24, 64 * bytes) vectors.
// A file of codec 0 holds at least 8 bits per valid vector and codec 1 about 1 bit or more on real
// data, so files from an encoder pass; tiny crafted files declaring billions of vectors (codec 1's
// repeated cells and kept invalid vectors cost no bytes) do not. 2^24 vectors are 192 MiB of output.
uint64_t default_max_count(uint64_t bytes);
int run_decode(const DecodeArgs& a);

struct StatArgs {
  std::string input, reference, permutation;
  bool json = false, check = false;
  int threads = 0;
  io::ImageOptions image;     // an image reference is read as encode read it
  std::string error_image;    // per-pixel error: .exr (degrees) or .png (heat map); needs an image reference
  double error_scale = 0.0;   // the heat map's full scale in degrees; 0: the file's declared bound
  std::string heatmap;        // image files: a false-colour .png with its scale drawn in
  std::string error_cloud;    // clouds: a PLY of the reference with each point's error and a colour ramp
};
int run_stat(const StatArgs& a);

}  // namespace uvc::tools
