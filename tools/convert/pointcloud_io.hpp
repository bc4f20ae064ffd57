// Point-cloud normals in and out.
//
// Reading goes through Open3D's readers (PLY ascii and binary, either endianness; PCD ascii,
// binary and binary_compressed): a PLY's normals are the vertex properties nx, ny, nz, a PCD's the
// fields normal_x, normal_y, normal_z. A cloud without normals, or without points, is an error.
//
// Writing is a small binary little-endian PLY written here (so that it goes through
// write_file_atomic like every other output): x, y, z as double when positions are given (Open3D
// reads every cloud as double) or float zeros otherwise, and nx, ny, nz as float, the decoded
// vectors exactly.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace uvc::io {

// .ply or .pcd (any case).
bool is_pointcloud_path(const std::string& path);

struct CloudNormals {
  std::vector<double> positions;  // 3 per point
  std::vector<float> normals;     // 3 per point
  size_t count() const { return normals.size() / 3; }
};

CloudNormals read_cloud_normals(const std::string& path);

// positions may be null (zeros are written).
void write_ply(const std::string& path, const double* positions, const float* normals, size_t count, const std::vector<std::string>& inputs = {});

}  // namespace uvc::io
