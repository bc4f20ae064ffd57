// The C API of the image layout (uvc.h, "Images (layout 1)"): argument checks and status
// plumbing around image_file.cpp.
#include "image/image_file.hpp"

#include "internal/c_api.hpp"
#include "internal/parallel.hpp"

#include <cstdio>
#include <cstring>
#include <new>
#include <stdexcept>
#include <utility>

using namespace uvc::detail;
using namespace uvc::detail::image;

namespace {

// c_api.hpp's plumbing: a code and a message, no exception out of the C API, the call's thread
// count fixed once.
template <class F>
uvc_code guarded_call(uint32_t threads, uint64_t work, uvc_status* status, F&& f) noexcept {
  return report(with_threads(threads, work, std::forward<F>(f)), status);
}

Status parse_image(const void* src, size_t size, ParsedFile& f) {
  if (!src && size) return fail(UVC_ERROR_ARGUMENT, "src is NULL");
  UVC_TRY(parse_file(static_cast<const uint8_t*>(src), size, f));
  if (f.header.layout != kLayoutImage)
    return fail(UVC_ERROR_UNSUPPORTED, "layout " + std::to_string(f.header.layout) + ": not an image file (layout 1)");
  if (f.header.codec != kCodecImage && f.header.codec != tiles::kCodecTiles)
    return fail(UVC_ERROR_UNSUPPORTED, "codec " + std::to_string(f.header.codec) + " is not an image codec (2, or 4: tiles)");
  UVC_TRY(check_file(f));
  for (const Chunk& c : f.chunks)  // C41: the payload blocks of the chunks this reader skips
    if (c.block_checks && c.tag != kTagData && first_bad_block(c) >= 0)
      return fail(UVC_ERROR_CORRUPT, "checksum mismatch in a payload block of chunk '" + tag_name(c.tag) + "'");
  return Status::success();
}

// The output limit on the pixels a file declares (header count = width * height, check_file),
// before anything sized by it is allocated.
Status check_limit(const ParsedFile& f, uint64_t max_count) {
  if (max_count && f.header.count > max_count)
    return fail(UVC_ERROR_LIMIT, "the image has " + std::to_string(f.header.count) + " pixels, more than the limit (max_count) of " + std::to_string(max_count));
  return Status::success();
}

// The description and the metadata of uvc_image_inspect and uvc_image_describe; decode_max as
// inspect_file's (0: the payload's header only).
Status describe_image(const void* src, size_t size, uint64_t max_count, uint64_t decode_max, uvc_image_desc* desc, void* metadata,
                      size_t metadata_capacity, size_t* metadata_size) {
  if (!desc || desc->struct_size < sizeof(uvc_image_desc)) return fail(UVC_ERROR_ARGUMENT, "desc is NULL or desc->struct_size is too small");
  ParsedFile f;
  UVC_TRY(parse_image(src, size, f));
  UVC_TRY(check_limit(f, max_count));
  FileDesc fd;
  const Chunk* meta = nullptr;
  UVC_TRY(inspect_file(f, team(), fd, meta, decode_max));
  const uint64_t msize = meta ? meta->size : 0;
  if (metadata_size) *metadata_size = size_t(msize);
  if (metadata && msize > metadata_capacity)
    return fail(UVC_ERROR_BUFFER_TOO_SMALL, "the metadata has " + std::to_string(msize) + " bytes, the buffer " + std::to_string(metadata_capacity));
  if (metadata && msize) std::memcpy(metadata, meta->body, size_t(msize));
  *desc = fd.d;
  return Status::success();
}

// uvc_image_decode's values: the decoded components, the constant alpha after them, and at pixels
// without a normal their values as held. The constant parts are converted to the pixel type once.
void write_values(const DecodedFile& df, uint8_t* o) {
  const uvc_image_desc& d = df.desc.d;
  const int nb = df.desc.components();
  const size_t vb = size_t(pixel_bytes(PixelType(d.pixel_type))), pb = vb * size_t(nb), n = df.img.mask.size();
  const uint8_t* typed = df.img.typed.data();
  const uint8_t* mask = df.img.mask.data();
  uint8_t alpha[4], bg[16];
  store_value(alpha, d.alpha_value, d.pixel_type);
  for (int c = 0; c < nb; ++c) store_value(bg + size_t(c) * vb, d.background_value[c], d.pixel_type);
  if (d.alpha) {
    for (size_t p = 0; p < n; ++p)
      if (mask[p]) std::memcpy(o + p * pb, typed + p * 3 * vb, 3 * vb), std::memcpy(o + p * pb + 3 * vb, alpha, vb);
  } else {
    std::memcpy(o, typed, n * pb);  // invalid pixels are overwritten below
  }
  size_t k = 0;  // the next per-pixel background value
  for (size_t p = 0; p < n; ++p) {
    if (mask[p]) continue;
    if (d.background)
      for (int c = 0; c < nb; ++c) store_value(o + p * pb + size_t(c) * vb, df.desc.background[k++], d.pixel_type);
    else
      std::memcpy(o + p * pb, bg, pb);
  }
}

}  // namespace

extern "C" {

void uvc_image_desc_init(uvc_image_desc* d) {
  if (!d) return;
  std::memset(d, 0, sizeof *d);
  d->struct_size = sizeof *d;
  d->pixel_type = UVC_PIXEL_F32;
  const char* names[4] = {"R", "G", "B", "A"};
  for (int c = 0; c < 4; ++c) std::snprintf(d->channels[c], UVC_IMAGE_NAME_MAX, "%s", names[c]);
}

void uvc_image_params_init(uvc_image_params* p) {
  if (!p) return;
  std::memset(p, 0, sizeof *p);
  p->struct_size = sizeof *p;
  p->max_error_deg = 0.5;
  p->bits = 16;
  p->quantizer = UVC_QUANTIZER_OCT;
}

uvc_code uvc_image_encode(const uvc_image_desc* desc, const void* pixels, size_t pixel_stride, size_t row_stride, const uint8_t* mask,
                          const uvc_image_params* params, const void* metadata, size_t metadata_size, void* dst, size_t capacity,
                          size_t* written, uvc_status* status) {
  const uint64_t work = desc ? uint64_t(desc->width) * desc->height : 0;
  return guarded_call(params ? params->threads : 0, work, status, [&]() -> Status {
    if (!written) return fail(UVC_ERROR_ARGUMENT, "written is NULL");
    *written = 0;
    if (!params || params->struct_size < UVC_IMAGE_PARAMS_SIZE_1_1) return fail(UVC_ERROR_ARGUMENT, "params is NULL or params->struct_size is too small: call uvc_image_params_init");
    uvc_image_params prm;  // the fields of the caller's version; the others at their defaults
    uvc_image_params_init(&prm);
    const uint32_t ss = params->struct_size;
    std::memcpy(&prm, params, ss >= sizeof prm ? sizeof prm : ss >= UVC_IMAGE_PARAMS_SIZE_1_2 ? UVC_IMAGE_PARAMS_SIZE_1_2 : UVC_IMAGE_PARAMS_SIZE_1_1);
    prm.struct_size = uint32_t(sizeof prm);
    if (!metadata && metadata_size) return fail(UVC_ERROR_ARGUMENT, "metadata is NULL but metadata_size is not 0");
    uvc_image_desc d;
    UVC_TRY(check_desc(desc, d));
    std::vector<uint8_t> file;
    UVC_TRY(encode_file(d, static_cast<const uint8_t*>(pixels), pixel_stride, row_stride, mask, prm,
                        static_cast<const uint8_t*>(metadata), metadata_size, team(), file));
    *written = file.size();
    if (!dst || capacity < file.size())
      return fail(UVC_ERROR_BUFFER_TOO_SMALL, "the file needs " + std::to_string(file.size()) + " bytes, the buffer holds " + std::to_string(dst ? capacity : 0));
    std::memcpy(dst, file.data(), file.size());
    return Status::success();
  });
}

uvc_code uvc_image_inspect(const void* src, size_t size, uvc_image_desc* desc, void* metadata, size_t metadata_capacity, size_t* metadata_size,
                           uvc_status* status) {
  return guarded_call(0, size / 2, status, [&]() -> Status {
    return describe_image(src, size, 0, kInspectDecodeMax, desc, metadata, metadata_capacity, metadata_size);
  });
}

uvc_code uvc_image_describe(const void* src, size_t size, const uvc_decode_params* params, uvc_image_desc* desc, void* metadata,
                            size_t metadata_capacity, size_t* metadata_size, uvc_status* status) {
  return guarded_call(0, size / 2, status, [&]() -> Status {
    UVC_TRY(decode_params_check(params));
    return describe_image(src, size, decode_params_max_count(params), 0, desc, metadata, metadata_capacity, metadata_size);
  });
}

uvc_code uvc_image_decode(const void* src, size_t size, float* xyz, void* values, uint8_t* mask, size_t capacity, uint32_t threads,
                          uvc_status* status) {
  uvc_decode_params p;
  uvc_decode_params_init(&p);
  p.threads = threads;
  return uvc_image_decode_with_params(src, size, xyz, values, mask, capacity, &p, status);
}

uvc_code uvc_image_decode_with_params(const void* src, size_t size, float* xyz, void* values, uint8_t* mask, size_t capacity,
                                      const uvc_decode_params* params, uvc_status* status) {
  const uint32_t threads = decode_params_threads(params, 0);
  return guarded_call(threads, size / 2 > capacity ? size / 2 : capacity, status, [&]() -> Status {
    UVC_TRY(decode_params_check(params));
    ParsedFile f;
    UVC_TRY(parse_image(src, size, f));
    UVC_TRY(check_limit(f, decode_params_max_count(params)));
    if (f.header.count > capacity)
      return fail(UVC_ERROR_BUFFER_TOO_SMALL, "the image has " + std::to_string(f.header.count) + " pixels, the buffers " + std::to_string(capacity));
    DecodedFile df;
    UVC_TRY(decode_file(f, team(), df));
    const size_t n = df.img.mask.size();
    if (xyz) std::memcpy(xyz, df.img.xyz.data(), n * 12);
    if (mask) std::memcpy(mask, df.img.mask.data(), n);
    if (values) write_values(df, static_cast<uint8_t*>(values));
    return Status::success();
  });
}

uvc_code uvc_image_decode_tile(const void* src, size_t size, uint32_t tile_x, uint32_t tile_y, float* xyz, void* values, uint8_t* mask,
                               size_t capacity, uvc_status* status) {
  return guarded_call(1, 0, status, [&]() -> Status {
    if (!src && size) return fail(UVC_ERROR_ARGUMENT, "src is NULL");
    ParsedFile f;
    UVC_TRY(parse_file(static_cast<const uint8_t*>(src), size, f));
    if (f.header.layout != kLayoutImage || f.header.codec != tiles::kCodecTiles)
      return fail(UVC_ERROR_UNSUPPORTED, "layout " + std::to_string(f.header.layout) + ", codec " + std::to_string(f.header.codec) + ": not a tiled image file (layout 1, codec 4)");
    // What uvc_image_inspect checks but the payload blocks, then the blocks this tile reads only.
    UVC_TRY(check_structure(f));
    for (const Chunk& c : f.chunks)
      if (c.block_checks && c.tag != kTagData && first_bad_block(c) >= 0)
        return fail(UVC_ERROR_CORRUPT, "checksum mismatch in a payload block of chunk '" + tag_name(c.tag) + "'");
    const Chunk* data = f.find(kTagData);
    tiles::Layout L;
    if (data->payload_size < tiles::kPayloadHeader) return fail(UVC_ERROR_CORRUPT, "tiled image payload: shorter than its 24-byte header");
    UVC_TRY(check_blocks(*data, 0, tiles::kPayloadHeader));
    UVC_TRY(tiles_match(f, data, &L));
    if (tile_x >= L.tiles_x || tile_y >= L.tiles_y)
      return fail(UVC_ERROR_ARGUMENT, "tile " + std::to_string(tile_x) + "," + std::to_string(tile_y) + " is outside the image's " + std::to_string(L.tiles_x) + " x " +
                                          std::to_string(L.tiles_y) + " tiles");
    const uint32_t w = L.tile_width(tile_x), h = L.tile_height(tile_y);
    const size_t n = size_t(w) * h;
    if (capacity < n) return fail(UVC_ERROR_BUFFER_TOO_SMALL, "the tile has " + std::to_string(n) + " pixels, the buffers " + std::to_string(capacity));
    const uint64_t at = L.offset(tile_x, tile_y);
    UVC_TRY(check_blocks(*data, at, at + L.record_bytes(w, h)));
    FileDesc fd;
    UVC_TRY(parse_desc(f, fd));
    const uvc_image_desc& d = fd.d;
    const int nb = fd.components();
    const size_t vb = size_t(pixel_bytes(PixelType(d.pixel_type)));
    std::vector<float> txyz(3 * n);
    std::vector<uint8_t> typed(3 * vb * n), tmask(n);
    uint64_t invalid = 0;
    UVC_TRY(tiles::decode_tile(data->payload, L, tile_x, tile_y, txyz.data(), typed.data(), tmask.data(), w, invalid));
    if (xyz) std::memcpy(xyz, txyz.data(), 12 * n);
    if (mask) std::memcpy(mask, tmask.data(), n);
    if (values) {
      uint8_t* o = static_cast<uint8_t*>(values);
      for (size_t p = 0; p < n; ++p, o += vb * size_t(nb)) {
        if (tmask[p]) std::memcpy(o, typed.data() + p * 3 * vb, 3 * vb);
        for (int c = tmask[p] ? 3 : 0; c < nb; ++c)
          store_value(o + size_t(c) * vb, c == 3 && tmask[p] ? d.alpha_value : d.background ? 0.0f : d.background_value[c], d.pixel_type);
      }
    }
    return Status::success();
  });
}

}  // extern "C"
