// The cloud layout's glue (cloud_codec.hpp): CloudData <-> uvc_cloud / uvc_cloud_out.
#include "cloud_codec.hpp"

#include "vector_bytes.hpp"

#include <cstdio>
#include <cstring>
#include <memory>
#include <new>

namespace uvc::io {

namespace {

void check(uvc_code code, const uvc_status& st, const std::string& file) {
  if (code != UVC_OK) throw Error(file + ": " + st.message);
}

DecodedCloud decode_arrays(const std::vector<uint8_t>& bytes, const std::string& file, int threads, uint64_t max_count);

}  // namespace

void fill_view(const CloudData& d, const CloudRoles& r, CloudView& v) {
  uvc_cloud_init(&v.c);
  const uint8_t pt = d.columns[size_t(r.position[0])].type;
  const size_t ps = scalar_bytes(pt), n = size_t(d.count);
  v.positions.resize(n * 3 * ps);
  for (int k = 0; k < 3; ++k) {
    const CloudColumn& col = d.columns[size_t(r.position[k])];
    for (size_t i = 0; i < n; ++i) std::memcpy(v.positions.data() + (3 * i + size_t(k)) * ps, col.values.data() + i * ps, ps);
    v.c.position_columns[k] = uint32_t(r.position[k]);
    v.c.normal_columns[k] = uint32_t(r.normal[k]);
    std::snprintf(v.c.position_names[k], sizeof v.c.position_names[k], "%s", col.name.c_str());
    std::snprintf(v.c.normal_names[k], sizeof v.c.normal_names[k], "%s", d.columns[size_t(r.normal[k])].name.c_str());
  }
  v.normals = cloud_normals(d, r);
  v.c.position_type = pt;
  v.c.normal_type = d.columns[size_t(r.normal[0])].type;
  v.c.count = d.count;
  v.c.positions = v.positions.data();
  v.c.normals = v.normals.data();
  for (size_t k = 0; k < d.columns.size(); ++k) {
    bool role = false;
    for (int a = 0; a < 3; ++a) role = role || int(k) == r.position[a] || int(k) == r.normal[a];
    if (role) continue;
    const CloudColumn& col = d.columns[k];
    v.props.push_back(uvc_cloud_property{col.name.c_str(), col.type, uint32_t(k), col.values.data()});
  }
  v.c.properties = v.props.data();
  v.c.property_count = uint32_t(v.props.size());
  if (d.has_faces) {
    v.c.face_count = d.face_sizes.size();
    v.c.face_sizes = d.face_sizes.data();
    v.c.face_indices = d.face_indices.data();
    v.c.face_size_type = d.face_size_type;
    v.c.face_index_type = d.face_index_type;
    v.c.face_property = d.face_property.c_str();
  }
  v.c.comments = d.comments.c_str();
}

std::vector<uvc_cloud_property_info> inspect_cloud(const std::vector<uint8_t>& bytes, const std::string& file, const uvc_decode_params* params,
                                                   uvc_cloud_info& info) {
  std::vector<uvc_cloud_property_info> props(16);  // one call for most clouds, two for more properties
  uvc_status st;
  info.struct_size = sizeof info;
  for (int attempt = 0; attempt < 2; ++attempt) {
    for (uvc_cloud_property_info& p : props) p.struct_size = sizeof p;
    const uvc_code c = uvc_cloud_inspect_with_params(bytes.data(), bytes.size(), params, &info, props.data(), uint32_t(props.size()), &st);
    if (c == UVC_ERROR_LIMIT) throw Error(file + ": " + st.message + "; to decode it anyway, raise --max-count (0: no limit)");
    check(c, st, file);
    if (info.property_count <= props.size()) break;
    props.resize(info.property_count);
  }
  props.resize(info.property_count);
  return props;
}

std::vector<uint8_t> encode_cloud(const CloudData& d, const CloudRoles& r, const uvc_cloud_params& params, const std::string& file) {
  CloudView v;
  fill_view(d, r, v);
  void* out = nullptr;
  size_t size = 0;
  uvc_status st;
  check(uvc_cloud_encode(&v.c, &params, &out, &size, nullptr, &st), st, file);
  const std::unique_ptr<void, void (*)(void*)> hold(out, uvc_free);
  const auto* p = static_cast<const uint8_t*>(out);
  return std::vector<uint8_t>(p, p + size);
}

DecodedCloud decode_cloud(const std::vector<uint8_t>& bytes, const std::string& file, int threads, uint64_t max_count) {
  try {
    return decode_arrays(bytes, file, threads, max_count);
  } catch (const std::bad_alloc&) {
    throw Error(file + ": out of memory for the cloud's arrays");
  }
}

namespace {

DecodedCloud decode_arrays(const std::vector<uint8_t>& bytes, const std::string& file, int threads, uint64_t max_count) {
  DecodedCloud out;
  uvc_status st;
  out.info.struct_size = sizeof out.info;
  uvc_decode_params dp;
  uvc_decode_params_init(&dp);
  dp.threads = uint32_t(threads);
  dp.max_count = max_count;
  out.props = inspect_cloud(bytes, file, &dp, out.info);
  const uvc_cloud_info& info = out.info;
  const size_t n = size_t(info.count);
  CloudData& d = out.data;
  d.count = info.count;
  const size_t ncol = 6 + info.property_count;
  d.columns.resize(ncol);
  std::vector<uvc_cloud_property> dst(info.property_count);
  for (uint32_t i = 0; i < info.property_count; ++i) {
    CloudColumn& col = d.columns[out.props[i].column];
    col.name = out.props[i].name;
    col.type = uint8_t(out.props[i].type);
    col.values.resize(n * scalar_bytes(col.type));
    dst[i] = uvc_cloud_property{nullptr, col.type, out.props[i].column, col.values.data()};
  }
  const size_t ps = uvc_scalar_size(info.position_type);
  out.positions.resize(n * 3 * ps);
  out.normals.resize(n * 3);
  d.face_sizes.resize(size_t(info.face_count));
  d.face_indices.resize(size_t(info.face_index_count));
  std::vector<char> comments(size_t(info.comments_bytes) + 1);
  uvc_cloud_out o;
  std::memset(&o, 0, sizeof o);
  o.struct_size = sizeof o;
  o.threads = uint32_t(threads);
  o.positions = out.positions.data();
  o.normals = out.normals.data();
  o.properties = dst.data();
  o.property_count = info.property_count;
  o.face_sizes = d.face_sizes.data();
  o.face_indices = d.face_indices.data();
  o.comments = comments.data();
  check(uvc_cloud_decode_with_params(bytes.data(), bytes.size(), &o, &dp, &st), st, file);
  d.comments = comments.data();
  d.has_faces = info.face_count > 0;
  d.face_size_type = uint8_t(info.face_size_type);
  d.face_index_type = uint8_t(info.face_index_type);
  d.face_property = info.face_property;
  for (int k = 0; k < 3; ++k) {
    CloudColumn& pc = d.columns[info.position_columns[k]];
    pc.name = info.position_names[k];
    pc.type = uint8_t(info.position_type);
    pc.values.resize(n * ps);
    for (size_t i = 0; i < n; ++i) std::memcpy(pc.values.data() + i * ps, out.positions.data() + (3 * i + size_t(k)) * ps, ps);
    CloudColumn& nc = d.columns[info.normal_columns[k]];
    nc.name = info.normal_names[k];
    nc.type = uint8_t(info.normal_type);
    nc.values.resize(n * scalar_bytes(nc.type));
    for (size_t i = 0; i < n; ++i) {
      const float f = out.normals[3 * i + size_t(k)];
      if (nc.type == kFloat32) {
        std::memcpy(nc.values.data() + 4 * i, &f, 4);
      } else {
        const double v = f;
        std::memcpy(nc.values.data() + 8 * i, &v, 8);
      }
    }
  }
  return out;
}

}  // namespace

}  // namespace uvc::io
