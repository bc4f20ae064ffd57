// The cloud codec's entry points (cloud_codec.hpp): arguments checked, the stored order chosen,
// then the positions stream and the normals stream predicted from its decoded values.
#include "cloud/cloud_codec.hpp"

#include "cloud/coder.hpp"
#include "cloud/streams.hpp"

#include <cmath>
#include <new>

namespace uvc::detail::cloud {

Status encode(const Source& src, const Params& params, Encoded& out) {
  out = Encoded();
  if (src.count > 0xFFFFFFFFull) return fail(UVC_ERROR_ARGUMENT, "cloud: more than 2^32 - 1 points");
  if (src.count > 0 && (src.positions == nullptr || src.normals == nullptr))
    return fail(UVC_ERROR_ARGUMENT, "cloud: positions or normals missing");
  if (src.position_type != PositionType::f32 && src.position_type != PositionType::f64)
    return fail(UVC_ERROR_ARGUMENT, "cloud: unknown position type");
  if (!(params.max_error_deg >= 1e-5 && params.max_error_deg <= 180))
    return fail(UVC_ERROR_ARGUMENT, "cloud: max error must be in [1e-5, 180] degrees");
  if (!(params.position_error >= 0) || !std::isfinite(params.position_error))
    return fail(UVC_ERROR_ARGUMENT, "cloud: position error must be finite and >= 0");
  try {
    const size_t n = src.count;
    std::vector<double> decoded;
    std::vector<uint8_t> usable;
    UVC_TRY(encode_positions(src, params, out.order, out.positions, decoded, usable, out.max_position_error));
    std::vector<float> normals(3 * n);
    for (size_t s = 0; s < n; ++s) {
      if (s + 16 < n) prefetch(src.normals + 3 * size_t(out.order[s + 16]));
      for (int c = 0; c < 3; ++c) normals[3 * s + size_t(c)] = src.normals[3 * size_t(out.order[s]) + size_t(c)];
    }
    UVC_TRY(encode_normals(normals.data(), n, decoded, usable, params, out.normals, out.max_error_deg));
  } catch (const std::bad_alloc&) {
    out = Encoded();
    return fail(UVC_ERROR_MEMORY, "cloud: out of memory while encoding");
  } catch (...) {
    out = Encoded();
    return fail(UVC_ERROR_MEMORY, "cloud: encoding failed");
  }
  return Status::success();
}

Status decode(const uint8_t* positions, size_t positions_size, const uint8_t* normals, size_t normals_size,
              size_t count, int threads, Decoded& out) {
  out = Decoded();
  if ((positions == nullptr && positions_size > 0) || (normals == nullptr && normals_size > 0))
    return fail(UVC_ERROR_ARGUMENT, "cloud: null stream");
  try {
    std::vector<double> decoded;
    std::vector<uint8_t> usable;
    Status st = decode_positions(positions, positions_size, count, out, decoded, usable);
    if (st.ok()) st = decode_normals(normals, normals_size, count, decoded, usable, threads, out.normals, out.max_error_deg);
    if (!st.ok()) {
      out = Decoded();
      return st;
    }
  } catch (...) {
    out = Decoded();
    return fail(UVC_ERROR_MEMORY, "cloud: out of memory while decoding");
  }
  return Status::success();
}

}  // namespace uvc::detail::cloud
