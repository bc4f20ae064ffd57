// TEMPORARY stand-in for the cloud codec (branch cloudcodec writes the real one): raw streams,
// so the container glue can be tested. Deleted when cloudcodec lands.
#include "cloud/cloud_codec.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

namespace uvc::detail::cloud {

Status encode(const Source& src, const Params& params, Encoded& out) {
  if (src.count > 0xFFFFFFFFull) return fail(UVC_ERROR_ARGUMENT, "too many points");
  if (src.count && (!src.positions || !src.normals)) return fail(UVC_ERROR_ARGUMENT, "null arrays");
  const size_t ps = src.position_type == PositionType::f32 ? 4 : 8;
  out = Encoded{};
  out.order.resize(src.count);
  std::iota(out.order.begin(), out.order.end(), 0u);
  const auto* p = static_cast<const uint8_t*>(src.positions);
  if (!params.keep_order)
    std::stable_sort(out.order.begin(), out.order.end(), [&](uint32_t a, uint32_t b) { return std::memcmp(p + 3 * ps * a, p + 3 * ps * b, 3 * ps) < 0; });
  out.positions.resize(src.count * 3 * ps);
  out.normals.resize(src.count * 12);
  for (size_t i = 0; i < src.count; ++i) {
    std::memcpy(out.positions.data() + 3 * ps * i, p + 3 * ps * out.order[i], 3 * ps);
    std::memcpy(out.normals.data() + 12 * i, src.normals + 3 * size_t(out.order[i]), 12);
  }
  out.positions.insert(out.positions.begin(), uint8_t(src.position_type));
  for (size_t i = 0; i < src.count; ++i) {  // the decoded float against the source normalized in double
    const float* a = src.normals + 3 * size_t(out.order[i]);
    const double l = std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2]);
    if (!(l > 0) || !std::isfinite(l)) continue;
    const double x = a[0] / l, y = a[1] / l, z = a[2] / l;
    const double cx = y * a[2] - z * a[1], cy = z * a[0] - x * a[2], cz = x * a[1] - y * a[0];
    const double e = std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), x * a[0] + y * a[1] + z * a[2]) * 180.0 / 3.14159265358979323846;
    out.max_error_deg = std::max(out.max_error_deg, e);
  }
  return Status::success();
}

Status decode(const uint8_t* positions, size_t positions_size, const uint8_t* normals, size_t normals_size, size_t count, int, Decoded& out) {
  out = Decoded{};
  if (positions_size < 1) return fail(UVC_ERROR_TRUNCATED, "positions stream empty");
  if (positions[0] > 1) return fail(UVC_ERROR_CORRUPT, "positions stream: bad type");
  out.position_type = PositionType(positions[0]);
  const size_t ps = positions[0] ? 8 : 4;
  if (positions_size - 1 != count * 3 * ps) return fail(UVC_ERROR_CORRUPT, "positions stream: size");
  if (normals_size != count * 12) return fail(UVC_ERROR_CORRUPT, "normals stream: size");
  out.count = count;
  out.positions.assign(positions + 1, positions + positions_size);
  out.normals.resize(count * 3);
  if (count) std::memcpy(out.normals.data(), normals, normals_size);
  return Status::success();
}

Status encode_property(const uint8_t* bytes, size_t count, size_t elem_bytes, std::vector<uint8_t>& out) {
  out.assign(bytes, bytes + count * elem_bytes);
  return Status::success();
}
Status decode_property(const uint8_t* data, size_t size, size_t count, size_t elem_bytes, std::vector<uint8_t>& out) {
  if (size != count * elem_bytes) return fail(UVC_ERROR_CORRUPT, "property stream: size");
  out.assign(data, data + size);
  return Status::success();
}

}  // namespace uvc::detail::cloud
