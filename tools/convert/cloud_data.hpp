// Whole point clouds and meshes for the cloud layout (issue 9): every per-point column with its
// name and exact type and bytes, the faces, the comments. The PLY reader and writer here are exact
// (every property of any PLY scalar type bit for bit, ascii and binary of either endianness); PCD
// and XYZN come through Open3D (positions and normals only). Errors are io::Error naming the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace uvc::io {

// PLY scalar types, numbered as uvc_scalar_type (uvc.h).
enum ScalarType : uint8_t { kInt8 = 0, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };
size_t scalar_bytes(uint8_t type);
const char* ply_type_name(uint8_t type);

struct CloudColumn {
  std::string name;
  uint8_t type = kFloat32;
  std::vector<uint8_t> values;  // count little-endian values
};

struct CloudData {
  uint64_t count = 0;
  std::vector<CloudColumn> columns;  // the source's per-point columns, in its order
  // Mesh faces: face_sizes[f] indices each, in face_indices.
  bool has_faces = false;
  std::vector<uint32_t> face_sizes, face_indices;
  uint8_t face_size_type = kUint8, face_index_type = kInt32;
  std::string face_property = "vertex_indices";
  std::string comments;              // the header's comment and obj_info lines, one a line
  // Per comment line, how many element/property lines came before it in the source's header, so
  // a PLY written back keeps each where it was; empty (a decoded .uvc, which stores the comments
  // only): all before the first element.
  std::vector<uint32_t> comment_places;
  std::string format = "binary_little_endian";  // of the source, for messages

  int find(const std::string& name) const;  // column index, or -1
};

// A PLY file's vertex element (every property a scalar) and face element (one list property).
CloudData read_ply_cloud(const std::string& path);
CloudData parse_ply_cloud(const uint8_t* data, size_t size, const std::string& path);  // bytes in memory
// A PLY of the cloud: its columns in order with their types, its faces, its comments (where
// comment_places puts them). Binary little-endian, or ascii: integers in decimal, float and double
// in the fewest digits that read back to the same value (%.9g, %.17g; a NaN comes back as a quiet
// NaN of its sign, its payload not kept).
std::vector<uint8_t> ply_cloud_bytes(const CloudData& c, bool ascii = false);

// A binary PCD of the cloud through Open3D's tensor writer (`path` names it in errors): x y z,
// the normals as normal_x normal_y normal_z, red green blue (uint8) as rgb, and every other column
// with its type; Open3D orders the fields itself and drops comments and faces (refused here).
std::vector<uint8_t> pcd_cloud_bytes(const CloudData& c, const std::string& path);

// .ply (exact), .pcd, .xyzn and .obj (a mesh: its triangles as faces) through Open3D (positions
// as float32 where every value is one, else float64, and normals as float32), by extension.
bool is_cloud_path(const std::string& path);
CloudData read_cloud_data(const std::string& path);

// The columns holding positions and normals: x y z, and nx ny nz (or normal_x normal_y normal_z).
struct CloudRoles {
  int position[3] = {-1, -1, -1};
  int normal[3] = {-1, -1, -1};
};
// Throws when positions are missing or not all float32 or all float64; normals may be missing
// (normal[0] == -1), else they are float32 or float64 all three.
CloudRoles cloud_roles(const CloudData& c, const std::string& path);

// Normals as float32 (double ones rounded), 3 per point.
std::vector<float> cloud_normals(const CloudData& c, const CloudRoles& r);

// Normals estimated with Open3D from the k nearest points (oriented towards +z, then
// consistently); appended as float32 columns nx ny nz.
void estimate_cloud_normals(CloudData& c, const CloudRoles& r, int k, const std::string& path);

}  // namespace uvc::io
