// uvc encode / decode / stat for the image layout (format/SPEC.md section 23): a normal map as one
// self-contained .uvc file. commands.cpp hands these the calls that concern image files.
#pragma once

#include "commands.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace uvc::tools {

// Whether encode stores this input with the image layout: an image input, error-bounded
// (--max-error or --lossless), neither --as-set nor --permutation (which ask for a set). A
// --reconstruct-z map is stored with its z and decodes to its two channels. why: the reason, for -v.
bool encode_as_image(const EncodeArgs& a, std::string& why);
int run_encode_image(const EncodeArgs& a);

// Whether the bytes are an image file (layout 1, read from the header only).
bool is_image_file(const std::vector<uint8_t>& bytes);
int run_decode_image(const DecodeArgs& a, const std::vector<uint8_t>& bytes);
int run_stat_image(const StatArgs& a, const std::vector<uint8_t>& bytes);

// The `imta` chunk's contents (SPEC.md 23.5): the source's attributes.
std::vector<uint8_t> pack_attributes(const std::vector<io::ImageAttribute>& attributes);
bool unpack_attributes(const uint8_t* data, size_t size, std::vector<io::ImageAttribute>& out);

}  // namespace uvc::tools
