// The point-cloud reader, on Open3D: the module uvc_clouds.so (see formats_api.hpp). Nothing here
// knows about normals beyond fetching them; pointcloud_io.cpp does the rest.
#include "formats_api.hpp"

#include <open3d/Open3DConfig.h>
#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/io/PointCloudIO.h>
#include <open3d/io/TriangleMeshIO.h>
#include <open3d/t/geometry/PointCloud.h>
#include <open3d/t/io/PointCloudIO.h>
#include <open3d/utility/Logging.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <mutex>
#include <sstream>

#ifndef UVC_FORMATS_TAG
#error "UVC_FORMATS_TAG must be defined by the build"
#endif

namespace uvc::io {
namespace {

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

// Open3D reports through its logger (to stdout by default): route it into the message.
std::mutex g_cloud_mutex;
std::string g_cloud_log;

std::string without_escapes(const std::string& s) {
  std::string r;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\x1b') {
      while (i < s.size() && s[i] != 'm') ++i;
      continue;
    }
    r += s[i];
  }
  for (const char* prefix : {"[Open3D WARNING] ", "[Open3D ERROR] ", "[Open3D INFO] "}) {
    size_t p;
    while ((p = r.find(prefix)) != std::string::npos) r.erase(p, std::char_traits<char>::length(prefix));
  }
  return trimmed(r);
}

// Open3D's PLY reader (RPly) reports the detail of a failure with fprintf(stderr): catch it for
// the message. Only while a read runs (under g_cloud_mutex); uvc writes nothing else meanwhile.
class StderrCapture {
 public:
  StderrCapture() {
    std::fflush(stderr);
    file_ = std::tmpfile();
    saved_ = file_ ? ::dup(2) : -1;
    if (saved_ >= 0 && ::dup2(::fileno(file_), 2) < 0) {
      ::close(saved_);
      saved_ = -1;
    }
  }
  // Restores stderr; returns what was written meanwhile.
  std::string finish() {
    std::string text;
    if (saved_ >= 0) {
      std::fflush(stderr);
      ::dup2(saved_, 2);
      ::close(saved_);
      saved_ = -1;
      std::rewind(file_);
      char buf[512];
      size_t got;
      while ((got = std::fread(buf, 1, sizeof buf, file_)) > 0 && text.size() < 4096) text.append(buf, got);
    }
    if (file_) std::fclose(file_);
    file_ = nullptr;
    return trimmed(text);
  }
  ~StderrCapture() { finish(); }

 private:
  std::FILE* file_ = nullptr;
  int saved_ = -1;
};

// Open3D's log into g_cloud_log (cleared), set up on first use; under g_cloud_mutex.
void route_log() {
  static const bool logger_set = [] {
    open3d::utility::Logger::GetInstance().SetPrintFunction([](const std::string& m) {
      if (!g_cloud_log.empty()) g_cloud_log += "; ";
      g_cloud_log += m;
    });
    open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Warning);
    return true;
  }();
  (void)logger_set;
  g_cloud_log.clear();
}

// A PCD header's FIELDS and COUNT lines (Open3D's tensor map forgets the order; it keeps only
// the first value of a field whose COUNT is above 1, so such a field is refused).
bool pcd_fields(const std::string& path, std::vector<std::string>& fields, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::vector<std::string> counts;
  for (int n = 0; n < 64 && std::getline(in, line); ++n) {
    std::istringstream w(line);
    std::string key, v;
    w >> key;
    if (key == "FIELDS") {
      while (w >> v) fields.push_back(v);
    } else if (key == "COUNT") {
      while (w >> v) counts.push_back(v);
    } else if (key == "DATA") {
      break;
    }
  }
  for (size_t i = 0; i < counts.size() && i < fields.size(); ++i)
    if (counts[i] != "1") {
      error = "field '" + fields[i] + "' has COUNT " + counts[i] + ": Open3D 0.16 reads only its first value (not supported)";
      return false;
    }
  return true;
}

// Open3D's dtypes in the order of the PLY scalar types (cloud_data.hpp's ScalarType).
const open3d::core::Dtype* dtypes() {
  using open3d::core::Dtype;
  static const Dtype kinds[8] = {Dtype::Int8, Dtype::UInt8, Dtype::Int16, Dtype::UInt16, Dtype::Int32, Dtype::UInt32, Dtype::Float32, Dtype::Float64};
  return kinds;
}

bool scalar_of(const open3d::core::Dtype& t, uint8_t& type) {
  for (uint8_t k = 0; k < 8; ++k)
    if (t == dtypes()[k]) return type = k, true;
  return false;
}

std::vector<double> as_doubles(const open3d::core::Tensor& t) {
  const open3d::core::Tensor d = t.To(open3d::core::Dtype::Float64).Contiguous();
  const double* p = d.GetDataPtr<double>();
  return std::vector<double>(p, p + d.NumElements());
}

// A PCD through the tensor API, which keeps the fields besides x y z and the normals: each as a
// column of its type, in the FIELDS line's order; rgb / rgba (Open3D's colours) as red, green, blue.
bool read_pcd(const std::string& path, RawCloud& out, std::string& error) {
  std::vector<std::string> fields;
  if (!pcd_fields(path, fields, error)) return false;
  open3d::t::geometry::PointCloud pc;
  if (!open3d::t::io::ReadPointCloud(path, pc, open3d::io::ReadPointCloudOption("pcd", false, false, false))) return false;
  out = RawCloud{};
  if (!pc.HasPointPositions()) return true;  // no points
  out.positions = as_doubles(pc.GetPointPositions());
  const size_t n = out.positions.size() / 3;
  if (pc.HasPointNormals()) out.normals = as_doubles(pc.GetPointNormals());
  for (const std::string& f : fields) {
    const bool colour = f == "rgb" || f == "rgba";
    const std::string key = colour ? "colors" : f;
    if (key == "x" || key == "y" || key == "z" || key.rfind("normal_", 0) == 0 || !pc.HasPointAttr(key)) continue;
    const open3d::core::Tensor t = pc.GetPointAttr(key).Contiguous();
    uint8_t type;
    const int64_t width = t.NumDims() == 2 ? t.GetShape(1) : 1;
    if (!scalar_of(t.GetDtype(), type) || size_t(t.GetShape(0)) != n || (colour ? width != 3 : width != 1)) {
      error = "field '" + f + "': Open3D gave it as " + t.GetDtype().ToString() + " " + t.GetShape().ToString() + " (not supported)";
      return false;
    }
    const size_t es = t.GetDtype().ByteSize();
    const auto* p = static_cast<const uint8_t*>(t.GetDataPtr());
    static const char* const kColour[3] = {"red", "green", "blue"};
    for (int64_t c = 0; c < width; ++c) {
      RawColumn col{colour ? kColour[c] : f, type, std::vector<uint8_t>(n * es)};
      for (size_t i = 0; i < n; ++i) std::memcpy(col.values.data() + i * es, p + (i * size_t(width) + size_t(c)) * es, es);
      out.columns.push_back(std::move(col));
    }
  }
  return true;
}

bool read_cloud(const std::string& path, const std::string& format, RawCloud& out, std::string& error) {
  const std::lock_guard<std::mutex> lock(g_cloud_mutex);
  try {
    route_log();
    open3d::geometry::PointCloud pc;
    open3d::geometry::TriangleMesh mesh;
    const open3d::io::ReadPointCloudOption option(format, false, false, false);
    StderrCapture capture;
    // A mesh (OBJ) is read as one: its vertices, their normals and its triangles.
    // A PCD through the tensor API (its other fields); XYZN has none and OBJ's tensor reader
    // (0.16) gives one normal per face corner, not per vertex: both through the legacy readers.
    const bool is_mesh = format == "obj", is_pcd = format == "pcd";
    RawCloud pcd;
    const bool ok = is_pcd    ? read_pcd(path, pcd, error)
                    : is_mesh ? open3d::io::ReadTriangleMesh(path, mesh, open3d::io::ReadTriangleMeshOptions{})
                              : open3d::io::ReadPointCloud(path, pc, option);
    if (is_mesh) {
      pc.points_ = mesh.vertices_;
      pc.normals_ = mesh.vertex_normals_;
    }
    std::string printed = capture.finish();
    for (char& c : printed)
      if (c == '\n') c = ' ';
    const std::string log = without_escapes(g_cloud_log);
    g_cloud_log.clear();
    if (!ok) {
      if (error.empty()) error = log.empty() ? "cannot read the point cloud" : log;
      if (!printed.empty()) error += " (" + printed + ")";
      return false;
    }
    if (is_pcd) {
      out = std::move(pcd);
      return true;
    }
    out = RawCloud{};
    out.positions.resize(pc.points_.size() * 3);
    for (size_t i = 0; i < pc.points_.size(); ++i)
      for (int c = 0; c < 3; ++c) out.positions[3 * i + size_t(c)] = pc.points_[i][c];
    for (const Eigen::Vector3i& t : mesh.triangles_)
      for (int c = 0; c < 3; ++c) out.triangles.push_back(uint32_t(t[c]));
    if (pc.HasNormals()) {
      out.normals.resize(pc.normals_.size() * 3);
      for (size_t i = 0; i < pc.normals_.size(); ++i)
        for (int c = 0; c < 3; ++c) out.normals[3 * i + size_t(c)] = pc.normals_[i][c];
    }
    return true;
  } catch (const std::exception& e) {
    error = without_escapes(e.what());
    return false;
  }
}

bool estimate_normals(const std::vector<double>& positions, int k, std::vector<double>& normals, std::string& error) {
  const std::lock_guard<std::mutex> lock(g_cloud_mutex);
  try {
    open3d::geometry::PointCloud pc;
    const size_t n = positions.size() / 3;
    pc.points_.resize(n);
    for (size_t i = 0; i < n; ++i) pc.points_[i] = Eigen::Vector3d(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]);
    pc.EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(k), false);
    pc.OrientNormalsToAlignWithDirection(Eigen::Vector3d(0, 0, 1));
    if (pc.normals_.size() != n) {
      error = "Open3D returned no normals";
      return false;
    }
    normals.resize(3 * n);
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) normals[3 * i + size_t(c)] = pc.normals_[i][c];
    return true;
  } catch (const std::exception& e) {
    error = without_escapes(e.what());
    return false;
  }
}

// Columns of one type side by side as an {n, k} tensor (k = idx.size()), or an error.
bool stack(const std::vector<RawColumn>& cols, const std::vector<int>& idx, uint64_t n, open3d::core::Tensor& out, std::string& error) {
  const uint8_t type = cols[size_t(idx[0])].type;
  for (int i : idx)
    if (cols[size_t(i)].type != type || type > 7) return error = "columns " + cols[size_t(idx[0])].name + " .. " + cols[size_t(i)].name + " differ in type", false;
  const size_t k = idx.size(), es = dtypes()[type].ByteSize();
  out = open3d::core::Tensor::Empty({int64_t(n), int64_t(k)}, dtypes()[type]);
  auto* p = static_cast<uint8_t*>(out.GetDataPtr());
  for (size_t c = 0; c < k; ++c)
    for (size_t i = 0; i < size_t(n); ++i) std::memcpy(p + (i * k + c) * es, cols[size_t(idx[c])].values.data() + i * es, es);
  return true;
}

bool write_pcd(const std::vector<RawColumn>& cols, uint64_t n, std::vector<uint8_t>& bytes, std::string& error) {
  const std::lock_guard<std::mutex> lock(g_cloud_mutex);
  try {
    auto find = [&](const char* name) {
      for (size_t i = 0; i < cols.size(); ++i)
        if (cols[i].name == name) return int(i);
      return -1;
    };
    auto group = [&](std::initializer_list<const char*> names, std::vector<int>& idx) {
      idx.clear();
      for (const char* nm : names) idx.push_back(find(nm));
      return idx[0] >= 0 && idx[1] >= 0 && idx[2] >= 0;
    };
    open3d::t::geometry::PointCloud pc;
    std::vector<int> pos, nrm, rgb, used;
    if (!group({"x", "y", "z"}, pos)) return error = "the cloud has no positions x, y, z", false;
    open3d::core::Tensor t;
    if (!stack(cols, pos, n, t, error)) return false;
    pc.SetPointPositions(t);
    used = pos;
    if (group({"nx", "ny", "nz"}, nrm) || group({"normal_x", "normal_y", "normal_z"}, nrm)) {
      if (!stack(cols, nrm, n, t, error)) return false;
      pc.SetPointNormals(t);
      used.insert(used.end(), nrm.begin(), nrm.end());
    }
    if (group({"red", "green", "blue"}, rgb) && cols[size_t(rgb[0])].type == 1 /* uint8 */) {
      if (!stack(cols, rgb, n, t, error)) return false;
      pc.SetPointColors(t);
      used.insert(used.end(), rgb.begin(), rgb.end());
    }
    for (size_t i = 0; i < cols.size(); ++i) {
      if (std::find(used.begin(), used.end(), int(i)) != used.end()) continue;
      const std::string& nm = cols[i].name;
      if (nm == "positions" || nm == "normals" || nm == "colors" || nm == "rgb" || nm == "rgba" || nm.rfind("normal_", 0) == 0 || nm == "x" || nm == "y" || nm == "z")
        return error = "column '" + nm + "' has a name Open3D's PCD writer reserves", false;
      if (!stack(cols, {int(i)}, n, t, error)) return false;
      pc.SetPointAttr(nm, t);
    }
    // Open3D writes to a named file only: a private temporary one, read back and removed.
    char name[] = "/tmp/uvc-pcd-XXXXXX.pcd";
    const int fd = ::mkstemps(name, 4);
    if (fd < 0) return error = "cannot make a temporary file", false;
    ::close(fd);
    route_log();
    const bool ok = open3d::t::io::WritePointCloud(name, pc, open3d::io::WritePointCloudOption(false, false, false));
    std::FILE* f = ok ? std::fopen(name, "rb") : nullptr;
    bytes.clear();
    if (f) {
      char buf[65536];
      size_t got;
      while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.insert(bytes.end(), buf, buf + got);
      std::fclose(f);
    }
    ::unlink(name);
    if (!ok || !f) {
      error = without_escapes(g_cloud_log);
      if (error.empty()) error = "Open3D could not write the PCD";
      return false;
    }
    return true;
  } catch (const std::exception& e) {
    error = without_escapes(e.what());
    return false;
  }
}

}  // namespace
}  // namespace uvc::io

extern "C" __attribute__((visibility("default"))) const uvc::io::CloudFormatsApi* uvc_cloud_formats_api() {
  using namespace uvc::io;
  static const CloudFormatsApi api = {
      sizeof(CloudFormatsApi),
      kFormatsApiVersion,
      UVC_FORMATS_TAG,
      "Open3D " OPEN3D_VERSION,
      {uint32_t(sizeof(RawCloud)), uint32_t(sizeof(std::string)), uint32_t(sizeof(std::vector<double>))},
      &read_cloud,
      &estimate_normals,
      &write_pcd,
  };
  return &api;
}
