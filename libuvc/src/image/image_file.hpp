// The image layout in the container (format/SPEC.md section 23): layout 1, codec 2, quantizer 3.
// A file is the header, an `IMAG` chunk (the description: windows, pixel type, conventions,
// channel names, how the pixels without a normal are restored), a blocked `DATA` chunk (the image
// codec's payload, image_codec.hpp) and optionally an ancillary `imta` chunk (the source's
// attributes, opaque here). This file is the glue between the codec and the container; the C API
// (image_api.cpp) and api.cpp's layout hooks call it.
#pragma once

#include "image/image_codec.hpp"
#include "image/tiles.hpp"
#include "internal/codec.hpp"
#include "internal/container.hpp"
#include "uvc/uvc.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace uvc::detail::image {

enum : uint8_t { kLayoutImage = 1, kCodecImage = 2, kQuantizerImageGrid = 3 };
constexpr uint32_t kTagImage = chunk_tag("IMAG");
constexpr uint32_t kTagImageMeta = chunk_tag("imta");

// The description as the file holds it (uvc_image_desc's fields) plus the per-pixel background.
struct FileDesc {
  uvc_image_desc d{};
  std::vector<float> background;  // background 1: components() values per pixel without a normal, raster order
  int components() const { return 3 + (d.alpha ? 1 : 0); }
};

// One value of a pixel type at p (codes as their integer value, half exactly), and back.
float load_value(const uint8_t* p, uint32_t type);
void store_value(uint8_t* p, float v, uint32_t type);

// Checks and fills a caller's description for encoding (defaults: display window = data window).
Status check_desc(const uvc_image_desc* in, uvc_image_desc& out);

// Encodes a whole file into out. Errors as uvc_image_encode's (but BUFFER_TOO_SMALL, the caller's).
Status encode_file(const uvc_image_desc& desc, const uint8_t* pixels, size_t pixel_stride, size_t row_stride, const uint8_t* mask,
                   const uvc_image_params& params, const uint8_t* meta, size_t meta_size, int threads, std::vector<uint8_t>& out);

// The checks that need no decoding (SPEC.md 23.6, I1..I8): header fields, chunks, the IMAG body,
// the DATA payload blocks. The codec table's check for codec 2.
Status check_file(const ParsedFile& f);
// check_file without the DATA payload blocks (uvc_image_decode_tile checks the ones it reads).
Status check_structure(const ParsedFile& f);
// The payload blocks of c that hold payload bytes [begin, end): CORRUPT naming the first damaged one.
Status check_blocks(const Chunk& c, uint64_t begin, uint64_t end);
// Codec 4 (tiles.hpp): the payload's header against IMAG's and the file header's (SPEC.md 25.5, T3).
Status tiles_match(const ParsedFile& f, const Chunk* data, tiles::Layout* layout = nullptr);
Status parse_desc(const ParsedFile& f, FileDesc& out);

// A checked file decoded (I9, I10 after check_file): the description, the codec's output and
// the metadata chunk (null when absent).
struct DecodedFile {
  FileDesc desc;
  Decoded img;
  const Chunk* meta = nullptr;
};
Status decode_file(const ParsedFile& f, int threads, DecodedFile& out);

// What uvc_inspect and uvc_image_inspect check after check_file: I9 and I10 for images of up to
// kInspectDecodeMax pixels (their decode takes up to 25 bytes a pixel); above it the payload's
// header only, so that inspecting a small file declaring a huge image costs no more than its
// bytes (SPEC.md 23.6). meta: the imta chunk or null.
constexpr uint64_t kInspectDecodeMax = uint64_t(1) << 24;
Status inspect_file(const ParsedFile& f, int threads, FileDesc& out, const Chunk*& meta, uint64_t decode_max = kInspectDecodeMax);

// uvc_decode of an image file: one vector per pixel, row-major, as uvc_image_decode's xyz.
Status decode_vectors(const ParsedFile& f, float* xyz, size_t stride);

// The codec table's entry (codecs.cpp): uvc_inspect's figures, and uvc_file_order (pixel order:
// the identity).
Status stats(const ParsedFile& f, CodecStats& out);
Status file_order(const ParsedFile& f, const VectorsIn& in, uint64_t* permutation);

}  // namespace uvc::detail::image
