// The C API: argument checks, status plumbing, thread-count policy; the work is in the codecs.
#include "uvc/uvc.h"

#include "cloud/cloud_layout.hpp"  // is_cloud_tag (P0)
#include "internal/codec.hpp"
#include "internal/c_api.hpp"  // report, with_threads: every entry point
#include "internal/container.hpp"
#include "internal/limits.hpp"
#include "internal/parallel.hpp"

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstring>
#include <limits>
#include <new>
#include <stdexcept>

using namespace uvc::detail;

namespace {

// What every set codec's parameters share; each codec checks the rest (SetCodec::bound, encode).
Status check_params(const uvc_encode_params* p) {
  if (!p) return fail(UVC_ERROR_ARGUMENT, "params is NULL");
  if (p->struct_size < sizeof(uvc_encode_params)) return fail(UVC_ERROR_ARGUMENT, "params->struct_size is too small: call uvc_encode_params_init");
  if (p->invalid_policy > UVC_INVALID_KEEP) return fail(UVC_ERROR_ARGUMENT, "unknown invalid-vector policy");
  if (!(p->max_error_deg >= 0.0 && p->max_error_deg <= kMaxErrorMaxDeg)) return fail(UVC_ERROR_ARGUMENT, "max_error_deg out of range (0 for fixed rate, or (0, 180] degrees)");
  return Status::success();
}

Status parse(const void* src, size_t size, ParsedFile& f) {
  if (!src && size) return fail(UVC_ERROR_ARGUMENT, "src is NULL");
  return parse_file(static_cast<const uint8_t*>(src), size, f);
}

// The codec's checks and the payload blocks of ancillary chunks, after parse().
Status check_parsed(const ParsedFile& f, const Codec*& codec) {
  if (f.header.codec != cloud::kCodecCloud)  // SPEC.md P0: the cloud's critical chunks belong to codec 3 only
    for (const Chunk& c : f.chunks)
      if (cloud::is_cloud_tag(c.tag)) return fail(UVC_ERROR_CORRUPT, "critical chunk '" + tag_name(c.tag) + "' belongs to cloud files (codec 3) only");
  UVC_TRY(find_codec(f.header, codec));
  UVC_TRY(codec->check(f));
  // Blocked chunks the codec does not read (ancillary ones) are verified too: damage anywhere fails.
  for (const Chunk& c : f.chunks)
    if (c.block_checks && c.tag != kTagData) {
      const int64_t bad = first_bad_block(c);
      if (bad >= 0) return fail(UVC_ERROR_CORRUPT, "checksum mismatch in payload block " + std::to_string(bad) + " of chunk '" + tag_name(c.tag) + "'");
    }
  return Status::success();
}

Status parse_and_check(const void* src, size_t size, ParsedFile& f, const Codec*& codec) {
  UVC_TRY(parse(src, size, f));
  return check_parsed(f, codec);
}

// The set operations of a checked file's codec (uvc_decode and uvc_file_order read sets only).
Status set_ops(const Codec& codec, const SetCodec*& set) {
  set = codec.set;
  if (!set) return fail(UVC_ERROR_UNSUPPORTED, "layout " + std::to_string(codec.layout) + " is not a set of vectors: this call reads sets (layout 0) and the normals of images and clouds");
  return Status::success();
}

}  // namespace

extern "C" {

const char* uvc_code_string(uvc_code code) {
  switch (code) {
    case UVC_OK: return "ok";
    case UVC_ERROR_ARGUMENT: return "invalid argument";
    case UVC_ERROR_INPUT: return "invalid input vectors";
    case UVC_ERROR_BUFFER_TOO_SMALL: return "buffer too small";
    case UVC_ERROR_NOT_UVC: return "not a uvc file";
    case UVC_ERROR_TRUNCATED: return "truncated";
    case UVC_ERROR_CORRUPT: return "corrupt";
    case UVC_ERROR_VERSION: return "unsupported container version";
    case UVC_ERROR_UNSUPPORTED: return "unsupported feature";
    case UVC_ERROR_BOUND: return "error bound cannot be met";
    case UVC_ERROR_MEMORY: return "out of memory";
    case UVC_ERROR_LIMIT: return "more vectors than the limit";
  }
  return "unknown error code";
}

void uvc_encode_params_init(uvc_encode_params* p) {
  if (!p) return;
  std::memset(p, 0, sizeof *p);
  p->struct_size = sizeof *p;
  p->quantizer = UVC_QUANTIZER_OCT;
  p->bits = 16;
  p->window_bits = -1;
  p->mapping = 1;
  p->precise = 0;
  p->margin = -1.0;
  p->invalid_policy = UVC_INVALID_REJECT;
  p->threads = 0;
  p->max_error_deg = 0.0;
}

size_t uvc_encode_bound(size_t count, const uvc_encode_params* params) {
  // Past what uvc_encode accepts the bound means nothing; below it, it cannot wrap (both codecs'
  // bounds are under 17 bytes a vector plus a table of at most 2^20 windows).
  if (uint64_t(count) > kMaxCount) return 0;
  size_t bound = 0;
  const Status s = with_threads(1, 0, [&]() -> Status {
    UVC_TRY(check_params(params));
    uint64_t b = 0;
    UVC_TRY(set_codec_for(*params).set->bound(*params, count, b));
    if (b <= std::numeric_limits<size_t>::max()) bound = size_t(b);
    return Status::success();
  });
  return s.ok() ? bound : 0;
}

uvc_code uvc_encode(const float* xyz, size_t count, size_t stride, const uvc_encode_params* params, void* dst, size_t capacity,
                    size_t* written, uint64_t* permutation, uvc_status* status) {
  const Status s = with_threads(params ? params->threads : 0, count, [&]() -> Status {
    if (!xyz && count) return fail(UVC_ERROR_ARGUMENT, "xyz is NULL");
    if (!dst || !written) return fail(UVC_ERROR_ARGUMENT, "dst or written is NULL");
    if (stride < 3 * sizeof(float)) return fail(UVC_ERROR_ARGUMENT, "stride " + std::to_string(stride) + " is below 12 bytes");
    if (uint64_t(count) > kMaxCount) return fail(UVC_ERROR_ARGUMENT, "at most 4294967295 vectors per file");
    UVC_TRY(check_params(params));
    return set_codec_for(*params).set->encode(VectorsIn{xyz, count, stride}, *params, static_cast<uint8_t*>(dst), capacity, written, permutation);
  });
  return report(s, status);
}

uvc_code uvc_inspect(const void* src, size_t size, uvc_info* info, uvc_status* status) {
  const Status s = with_threads(0, size / 2, [&]() -> Status {
    if (!info || info->struct_size < UVC_INFO_SIZE_0_1) return fail(UVC_ERROR_ARGUMENT, "info is NULL or info->struct_size is too small");
    ParsedFile f;
    const Codec* codec = nullptr;
    UVC_TRY(parse_and_check(src, size, f, codec));
    const Header& h = f.header;
    const uint32_t struct_size = info->struct_size;
    const bool v0_1 = struct_size < UVC_INFO_SIZE_1_0;  // a caller built against 0.1.0: no blocks field
    std::memset(info, 0, std::min<size_t>(struct_size, sizeof *info) / 4 * 4);
    info->struct_size = struct_size;
    info->format_major = h.major;
    info->format_minor = h.minor;
    info->layout = h.layout;
    info->codec = h.codec;
    info->quantizer = h.quantizer;
    info->bits = h.bits;
    info->window_bits = h.window_bits;
    info->mapping = (h.required_flags & kFlagMapping) ? 1 : 0;
    info->count = h.count;
    info->invalid_count = h.invalid_count;
    CodecStats st;
    UVC_TRY(codec->stats(f, st));
    info->windows = st.windows;
    info->nonempty_windows = st.nonempty_windows;
    if (st.has_blocks) {
      if (v0_1) info->windows = info->nonempty_windows = st.blocks;  // where 0.1.0 reported them
      else info->blocks = st.blocks;
    }
    if (struct_size >= sizeof *info) info->image_width = st.image_width, info->image_height = st.image_height;
    info->file_size = h.file_size;
    info->bits_per_vector = h.count ? double(h.file_size) * 8.0 / double(h.count) : 0.0;
    info->margin = h.margin;
    info->max_error_deg = h.max_error_deg;
    return Status::success();
  });
  return report(s, status);
}

void uvc_decode_params_init(uvc_decode_params* p) {
  if (!p) return;
  std::memset(p, 0, sizeof *p);
  p->struct_size = sizeof *p;
}

uvc_code uvc_decode_with_params(const void* src, size_t size, float* xyz, size_t stride, size_t capacity, const uvc_decode_params* params,
                                uvc_status* status) {
  uvc_decode_params p;
  uvc_decode_params_init(&p);
  if (params) {
    if (params->struct_size < sizeof p) return report(fail(UVC_ERROR_ARGUMENT, "params->struct_size is too small: call uvc_decode_params_init"), status);
    p = *params;
  }
  const Status s = with_threads(p.threads, std::max<size_t>(size / 2, capacity), [&]() -> Status {
    if (stride < 3 * sizeof(float)) return fail(UVC_ERROR_ARGUMENT, "stride " + std::to_string(stride) + " is below 12 bytes");
    ParsedFile f;
    UVC_TRY(parse(src, size, f));
    // The declared count against the limits first: what follows reads blocks in time that grows
    // with it (SPEC.md section 18.1).
    const uint64_t n = f.header.count;
    if (p.max_count > 0 && n > p.max_count)
      return fail(UVC_ERROR_LIMIT, "the file declares " + std::to_string(n) + " vectors, more than the limit of " + std::to_string(p.max_count));
    if (n > capacity) return fail(UVC_ERROR_BUFFER_TOO_SMALL, "the file holds " + std::to_string(n) + " vectors, the buffer " + std::to_string(capacity));
    const Codec* codec = nullptr;
    const SetCodec* set = nullptr;
    UVC_TRY(check_parsed(f, codec));
    if (codec->vectors) {  // another layout's normals, all `count` of them in file order
      if (!xyz && n) return fail(UVC_ERROR_ARGUMENT, "xyz is NULL");
      return codec->vectors(f, xyz, stride);
    }
    UVC_TRY(set_ops(*codec, set));
    if (!xyz && n) return fail(UVC_ERROR_ARGUMENT, "xyz is NULL");
    UVC_TRY(set->decode(f, xyz, stride));
    // Invalid vectors ("no vector") come last in file order, as (0, 0, 0).
    char* out = reinterpret_cast<char*>(xyz);
    for (uint64_t j = n - f.header.invalid_count; j < n; ++j) {
      float* o = reinterpret_cast<float*>(out + j * stride);
      o[0] = o[1] = o[2] = 0.0f;
    }
    return Status::success();
  });
  return report(s, status);
}

uvc_code uvc_decode(const void* src, size_t size, float* xyz, size_t stride, size_t capacity, uvc_status* status) {
  return uvc_decode_with_params(src, size, xyz, stride, capacity, nullptr, status);
}

uvc_code uvc_file_order(const void* src, size_t size, const float* xyz, size_t count, size_t stride, uint64_t* permutation,
                        uvc_status* status) {
  const Status s = with_threads(0, count, [&]() -> Status {
    if ((!xyz || !permutation) && count) return fail(UVC_ERROR_ARGUMENT, "xyz or permutation is NULL");
    if (!src && size) return fail(UVC_ERROR_ARGUMENT, "src is NULL");
    if (stride < 3 * sizeof(float)) return fail(UVC_ERROR_ARGUMENT, "stride " + std::to_string(stride) + " is below 12 bytes");
    ParsedFile f;
    UVC_TRY(parse(src, size, f));
    if (count != f.header.count)
      return fail(UVC_ERROR_ARGUMENT, "the reference holds " + std::to_string(count) + " vectors, the file " + std::to_string(f.header.count));
    const Codec* codec = nullptr;
    const SetCodec* set = nullptr;
    UVC_TRY(check_parsed(f, codec));
    if (codec->vectors_order) return codec->vectors_order(f, VectorsIn{xyz, count, stride}, permutation);
    UVC_TRY(set_ops(*codec, set));
    return set->order(f, VectorsIn{xyz, count, stride}, permutation);
  });
  return report(s, status);
}

}  // extern "C"
