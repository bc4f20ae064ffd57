// The uvc subcommands. Each parses nothing (main.cpp owns the command line) and prints only:
// the work happens in libuvc and the converters.
#pragma once

#include <cstdint>
#include <string>

namespace uvc::tools {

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
};
int run_encode(const EncodeArgs& a);

struct DecodeArgs {
  std::string input, output;
  int threads = 0;
};
int run_decode(const DecodeArgs& a);

struct StatArgs {
  std::string input, reference, permutation;
  bool json = false, check = false;
  int threads = 0;
};
int run_stat(const StatArgs& a);

}  // namespace uvc::tools
