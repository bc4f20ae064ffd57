// The exact PLY reader (tools/convert/cloud_data.hpp, parse_ply_cloud) and its writer: a file it
// reads must be refused with io::Error or come back, through ply_cloud_bytes binary and ascii
// and a second parse, with the same columns, values (bit for bit; a NaN as a NaN in ascii),
// faces and comments in the same places. Any other exception escapes and is a finding.
#include "common.hpp"

#include "cloud_data.hpp"
#include "formats_api.hpp"
#include "vector_io.hpp"

#include <cmath>
#include <cstring>

// What cloud_data.cpp calls besides the parser and the writer (files, Open3D): not reached here.
namespace uvc::io {
std::vector<uint8_t> read_file(const std::string& path) { throw Error(path + ": no files in the fuzz target"); }
bool ends_with(const std::string& s, const std::string& suffix) { return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0; }
const CloudFormatsApi& cloud_formats(const std::string& for_file) { throw Error(for_file + ": no Open3D in the fuzz target"); }
}  // namespace uvc::io

namespace {

bool same_value(const uint8_t* a, const uint8_t* b, uint8_t type, bool ascii) {
  const size_t n = uvc::io::scalar_bytes(type);
  if (std::memcmp(a, b, n) == 0) return true;
  if (!ascii) return false;
  if (type == uvc::io::kFloat32) {  // ascii keeps a NaN's sign, not its payload
    float x, y;
    std::memcpy(&x, a, 4), std::memcpy(&y, b, 4);
    return std::isnan(x) && std::isnan(y) && std::signbit(x) == std::signbit(y);
  }
  if (type == uvc::io::kFloat64) {
    double x, y;
    std::memcpy(&x, a, 8), std::memcpy(&y, b, 8);
    return std::isnan(x) && std::isnan(y) && std::signbit(x) == std::signbit(y);
  }
  return false;
}

void check_same(const uvc::io::CloudData& a, const uvc::io::CloudData& b, bool ascii) {
  FUZZ_CHECK(a.count == b.count && a.columns.size() == b.columns.size(), "%llu points, %zu columns back; %llu, %zu read",
             (unsigned long long)b.count, b.columns.size(), (unsigned long long)a.count, a.columns.size());
  for (size_t k = 0; k < a.columns.size(); ++k) {
    const uvc::io::CloudColumn &x = a.columns[k], &y = b.columns[k];
    FUZZ_CHECK(x.name == y.name && x.type == y.type && x.values.size() == y.values.size(), "column %zu", k);
    const size_t n = uvc::io::scalar_bytes(x.type);
    for (size_t i = 0; i < size_t(a.count); ++i)
      FUZZ_CHECK(same_value(x.values.data() + i * n, y.values.data() + i * n, x.type, ascii), "column %s, point %zu (%s)", x.name.c_str(), i,
                 ascii ? "ascii" : "binary");
  }
  FUZZ_CHECK(a.has_faces == b.has_faces && a.face_sizes == b.face_sizes && a.face_indices == b.face_indices, "faces");
  FUZZ_CHECK(a.face_size_type == b.face_size_type && a.face_index_type == b.face_index_type && a.face_property == b.face_property, "face types");
  FUZZ_CHECK(a.comments == b.comments && a.comment_places == b.comment_places, "comments");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  uvc_fuzz::last_code = UVC_OK;
  uvc::io::CloudData c;
  try {
    c = uvc::io::parse_ply_cloud(data, size, "fuzz.ply");
  } catch (const uvc::io::Error&) {
    uvc_fuzz::last_code = UVC_ERROR_INPUT;
    return 0;
  }
  for (const bool ascii : {false, true}) {
    const std::vector<uint8_t> bytes = uvc::io::ply_cloud_bytes(c, ascii);
    uvc::io::CloudData back;
    try {
      back = uvc::io::parse_ply_cloud(bytes.data(), bytes.size(), "back.ply");
    } catch (const uvc::io::Error& e) {
      FUZZ_CHECK(false, "what was written does not read back (%s): %s", ascii ? "ascii" : "binary", e.what());
    }
    check_same(c, back, ascii);
  }
  return 0;
}
