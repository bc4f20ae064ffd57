// Whole clouds (cloud_data.hpp's CloudData) to libuvc's cloud layout and back: the glue between
// the converters and uvc_cloud_encode / uvc_cloud_decode, shared by `uvc` (cloud_commands.cpp)
// and the installed library uvc::convert (convert.cpp). Errors are io::Error naming `file`.
#pragma once

#include "cloud_data.hpp"

#include <uvc/uvc.h>

#include <cstdint>
#include <string>
#include <vector>

namespace uvc::io {

// The C API's view of a CloudData: interleaved positions, float normals, one property per other
// column, every column's place kept. Points into the CloudData it was filled from.
struct CloudView {
  uvc_cloud c;
  std::vector<uint8_t> positions;
  std::vector<float> normals;
  std::vector<uvc_cloud_property> props;
};
// r must have positions and normals (cloud_roles, then estimate_cloud_normals when it has none).
void fill_view(const CloudData& d, const CloudRoles& r, CloudView& v);

// The bytes of a cloud file (layout 2) of d; `file` names the source in errors.
std::vector<uint8_t> encode_cloud(const CloudData& d, const CloudRoles& r, const uvc_cloud_params& params, const std::string& file);

// A decoded cloud file, in stored order, as a CloudData (its columns in the source's order, with
// their names and types).
struct DecodedCloud {
  uvc_cloud_info info;
  std::vector<uvc_cloud_property_info> props;
  CloudData data;
  std::vector<float> normals;  // 3 per point, stored order
  std::vector<uint8_t> positions;
};

// The description and every property's, in one read of the file, under the output limit of
// params (may be null) before anything is allocated.
std::vector<uvc_cloud_property_info> inspect_cloud(const std::vector<uint8_t>& bytes, const std::string& file, const uvc_decode_params* params,
                                                   uvc_cloud_info& info);
// max_count 0: no limit. A cloud too large for this machine's memory is refused with the file's name.
DecodedCloud decode_cloud(const std::vector<uint8_t>& bytes, const std::string& file, int threads, uint64_t max_count);

}  // namespace uvc::io
