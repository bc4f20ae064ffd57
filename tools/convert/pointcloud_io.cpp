#include "pointcloud_io.hpp"

#include "formats_api.hpp"
#include "vector_io.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace uvc::io {

bool is_pointcloud_path(const std::string& path) { return ends_with(path, ".ply") || ends_with(path, ".pcd"); }

CloudNormals read_cloud_normals(const std::string& path) {
  // Open the file here first: a missing or unreadable file gets the usual message, and the PLY
  // magic is checked before Open3D's reader (whose own complaints go to stderr) sees the file.
  const bool ply = ends_with(path, ".ply");
  {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) throw Error(path + ": cannot open: " + std::strerror(errno));
    if (S_ISDIR(st.st_mode)) throw Error(path + ": is a directory, not a file");
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw Error(path + ": cannot open: " + std::strerror(errno));
    char head[4] = {0, 0, 0, 0};
    const size_t got = std::fread(head, 1, sizeof head, f);
    std::fclose(f);
    if (got == 0) throw Error(path + ": the file is empty");
    if (ply && (got < 4 || std::memcmp(head, "ply", 3) != 0 || (head[3] != '\n' && head[3] != '\r')))
      throw Error(path + ": not a PLY file (it does not start with 'ply')");
  }
  RawCloud raw;
  std::string why;
  if (!cloud_formats(path).read_cloud(path, ply ? "ply" : "pcd", raw, why)) throw Error(path + ": cannot read the point cloud: " + why);
  if (raw.positions.empty()) throw Error(path + ": the point cloud has no points");
  if (raw.normals.empty())
    throw Error(path + (ply ? ": the point cloud has no normals (no vertex properties nx, ny, nz)"
                            : ": the point cloud has no normals (no fields normal_x, normal_y, normal_z)"));
  CloudNormals c;
  c.positions = std::move(raw.positions);
  c.normals.resize(raw.normals.size());
  for (size_t i = 0; i < raw.normals.size(); ++i) c.normals[i] = float(raw.normals[i]);
  return c;
}

void write_ply(const std::string& path, const double* positions, const float* normals, size_t count, const std::vector<std::string>& inputs) {
  const char* pt = positions ? "double" : "float";
  std::string h = "ply\nformat binary_little_endian 1.0\ncomment written by uvc\nelement vertex " + std::to_string(count) + "\n";
  for (const char* c : {"x", "y", "z"}) h += std::string("property ") + pt + " " + c + "\n";
  h += "property float nx\nproperty float ny\nproperty float nz\nend_header\n";
  const size_t row = (positions ? 24 : 12) + 12;
  std::vector<uint8_t> out(h.begin(), h.end());
  const size_t base = out.size();
  out.resize(base + row * count, 0);
  for (size_t i = 0; i < count; ++i) {
    uint8_t* p = out.data() + base + row * i;
    if (positions) std::memcpy(p, positions + 3 * i, 24);
    std::memcpy(p + (positions ? 24 : 12), normals + 3 * i, 12);
  }
  write_file_atomic(path, out.data(), out.size(), inputs);
}

}  // namespace uvc::io
