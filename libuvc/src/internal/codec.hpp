// The fixed-rate set codec (paper Sec. 2): windows by Morton key, uniform mapping, quantizer,
// bit-packed codes. encode_fixed/decode_fixed implement uvc_encode/uvc_decode for codec 0.
#pragma once

#include "container.hpp"
#include "sphere.hpp"
#include "status.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace uvc::detail {

struct FixedConfig {
  int quantizer = UVC_QUANTIZER_OCT;
  int bits = 16;
  int window_bits = 13;
  bool mapping = true;
  bool precise = false;
  double margin = 0.75;
  bool keep_invalid = false;
};

struct VectorsIn {
  const float* xyz;
  size_t count;
  size_t stride;  // bytes
  const float* at(size_t i) const { return reinterpret_cast<const float*>(reinterpret_cast<const char*>(xyz) + i * stride); }
};

// Bits per quantizer limits and the default margin per quantizer and depth (measured, see SPEC).
bool quantizer_known(int quantizer);
int quantizer_min_bits(int quantizer);
int quantizer_max_bits(int quantizer);
const char* quantizer_name(int quantizer);
double default_margin(int quantizer, int bits);
int default_window_bits(uint64_t count);

// Pass 1 of the encoder's stable counting sort (codec_fixed.cpp): per input chunk and window,
// the first file position; invalid vectors form the last bucket.
struct WindowCounts {
  int window_bits = 0;
  int chunks = 1;
  std::vector<std::vector<uint64_t>> cursor;  // [chunk][bucket]
  std::vector<uint64_t> window_start;         // windows + 2: each window's start, the invalid run's, the end
  uint64_t invalid = 0, first_invalid = 0;
};
Status count_windows(const VectorsIn& in, int window_bits, WindowCounts& wc);

size_t fixed_encode_bound(uint64_t count, const FixedConfig& cfg);

Status encode_fixed(const VectorsIn& in, const FixedConfig& cfg, uint8_t* dst, size_t capacity, size_t* written,
                    uint64_t* permutation);

// Validates the codec-specific part of a parsed file (window table, payload size, block checksums).
Status check_fixed(const ParsedFile& f);
// Recomputes the permutation the encoder produced, from the original vectors.
Status order_fixed(const ParsedFile& f, const VectorsIn& in, uint64_t* permutation);
// Decodes a file that check_fixed accepted.
Status decode_fixed(const ParsedFile& f, float* xyz, size_t stride);

// Counts of the window table, for uvc_inspect (nonempty windows).
Status fixed_window_stats(const ParsedFile& f, uint64_t& windows, uint64_t& nonempty);

}  // namespace uvc::detail
