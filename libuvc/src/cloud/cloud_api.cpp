// The clouds' C API (uvc.h, "Clouds (layout 2)"): argument checks, the order moving every
// property and face with the points, the file assembled from the codec's streams.
#include "uvc/uvc.h"

#include "cloud/cloud_codec.hpp"
#include "cloud/cloud_layout.hpp"
#include "cloud/streams.hpp"
#include "internal/bytes.hpp"
#include "internal/c_api.hpp"
#include "internal/container.hpp"
#include "internal/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <set>
#include <stdexcept>
#include <utility>

using namespace uvc::detail;
using namespace uvc::detail::cloud;

namespace {

// Every entry point: its thread count, its status, no exception out (internal/c_api.hpp).
template <class F>
uvc_code guarded(uint32_t threads, uint64_t work, uvc_status* status, F&& f) noexcept {
  return report(with_threads(threads, work, std::forward<F>(f)), status);
}

std::string fixed_name(const char (&n)[16], const char* fallback) {
  const size_t len = strnlen(n, 16);
  return len ? std::string(n, len) : std::string(fallback);
}

void copy_name(char (&dst)[16], const std::string& s) {
  std::memset(dst, 0, sizeof dst);
  std::memcpy(dst, s.data(), std::min<size_t>(s.size(), 15));
}

bool integer_fits(uint64_t v, uint32_t type) {
  static const uint64_t max[6] = {127, 255, 32767, 65535, 2147483647, 4294967295ull};
  return type < 6 && v <= max[type];
}

void put(std::vector<uint8_t>& o, uint64_t v, int n) {
  const size_t at = o.size();
  o.resize(at + size_t(n));
  store_le(o.data() + at, v, n);
}

void append_chunk(std::vector<uint8_t>& file, uint32_t tag, const std::vector<uint8_t>& body) {
  const size_t at = file.size();
  file.resize(at + kChunkOverhead + body.size());
  if (!body.empty()) std::memcpy(file.data() + at + 12, body.data(), body.size());
  finish_chunk(file.data() + at, tag, body.size());
}

// The description of a caller's cloud: columns in the source's order, each checked.
Status describe(const uvc_cloud& c, const uvc_cloud_params& p, Description& d) {
  if (c.position_type != UVC_SCALAR_FLOAT32 && c.position_type != UVC_SCALAR_FLOAT64) return fail(UVC_ERROR_ARGUMENT, "position_type must be float32 or float64");
  if (c.normal_type != UVC_SCALAR_FLOAT32 && c.normal_type != UVC_SCALAR_FLOAT64) return fail(UVC_ERROR_ARGUMENT, "normal_type must be float32 or float64");
  if (c.property_count > 65535) return fail(UVC_ERROR_ARGUMENT, "at most 65535 properties");
  if (c.property_count && !c.properties) return fail(UVC_ERROR_ARGUMENT, "properties is NULL");
  d.position_type = uint8_t(c.position_type);
  d.normal_type = uint8_t(c.normal_type);
  d.keep_order = p.keep_order ? 1 : 0;
  d.requested_max_error_deg = p.max_error_deg;
  d.requested_position_error = p.position_error;
  const size_t ncol = 6 + size_t(c.property_count);
  bool all_zero = true;
  for (int k = 0; k < 3; ++k) all_zero = all_zero && c.position_columns[k] == 0 && c.normal_columns[k] == 0;
  for (uint32_t i = 0; i < c.property_count; ++i) all_zero = all_zero && c.properties[i].column == 0;
  std::vector<int64_t> slot(ncol, -1);  // column -> 0..5 roles, 6 + i property i
  static const char* pos_default[3] = {"x", "y", "z"};
  static const char* nrm_default[3] = {"nx", "ny", "nz"};
  for (size_t k = 0; k < ncol; ++k) {
    const uint32_t col = all_zero ? uint32_t(k) : k < 3 ? c.position_columns[k] : k < 6 ? c.normal_columns[k - 3] : c.properties[k - 6].column;
    if (col >= ncol || slot[col] >= 0) return fail(UVC_ERROR_ARGUMENT, "the columns are not a permutation of 0.." + std::to_string(ncol - 1));
    slot[col] = int64_t(k);
  }
  d.columns.resize(ncol);
  std::set<std::string> names;
  for (size_t col = 0; col < ncol; ++col) {
    const size_t k = size_t(slot[col]);
    Column& out = d.columns[col];
    if (k < 6) {
      out.role = uint8_t(k);
      out.type = uint8_t(k < 3 ? c.position_type : c.normal_type);
      out.name = k < 3 ? fixed_name(c.position_names[k], pos_default[k]) : fixed_name(c.normal_names[k - 3], nrm_default[k - 3]);
    } else {
      const uvc_cloud_property& pr = c.properties[k - 6];
      if (!pr.name || !pr.name[0] || std::strlen(pr.name) > 255) return fail(UVC_ERROR_ARGUMENT, "property " + std::to_string(k - 6) + ": name empty, NULL or over 255 bytes");
      if (pr.type > UVC_SCALAR_FLOAT64) return fail(UVC_ERROR_ARGUMENT, std::string("property '") + pr.name + "': unknown type " + std::to_string(pr.type));
      if (!pr.data && c.count) return fail(UVC_ERROR_ARGUMENT, std::string("property '") + pr.name + "': data is NULL");
      out.role = 6;
      out.type = uint8_t(pr.type);
      out.name = pr.name;
    }
    if (!names.insert(out.name).second) return fail(UVC_ERROR_ARGUMENT, "column name '" + out.name + "' appears twice");
  }
  d.face_count = c.face_count;
  if (c.face_count) {
    if (!c.face_sizes || !c.face_indices) return fail(UVC_ERROR_ARGUMENT, "face_sizes or face_indices is NULL");
    if (c.face_size_type > 5 || c.face_index_type > 5) return fail(UVC_ERROR_ARGUMENT, "face list types must be integer types");
    if (c.face_count > 0xFFFFFFFFull) return fail(UVC_ERROR_ARGUMENT, "at most 4294967295 faces");
  }
  d.face_size_type = uint8_t(c.face_size_type);
  d.face_index_type = uint8_t(c.face_index_type);
  d.face_property = c.face_property && c.face_property[0] ? c.face_property : "vertex_indices";
  if (d.face_property.size() > 255) return fail(UVC_ERROR_ARGUMENT, "face_property over 255 bytes");
  return Status::success();
}

Status encode_cloud(const uvc_cloud& c, const uvc_cloud_params& p, std::vector<uint8_t>& file, uint32_t* order_out) {
  if (c.count > 0xFFFFFFFFull) return fail(UVC_ERROR_ARGUMENT, "at most 4294967295 points per file");
  if (c.count && (!c.positions || !c.normals)) return fail(UVC_ERROR_ARGUMENT, "positions or normals is NULL");
  if (!(p.max_error_deg > 0 && p.max_error_deg <= 180)) return fail(UVC_ERROR_ARGUMENT, "max_error_deg must be in (0, 180]");
  if (!(p.position_error >= 0 && std::isfinite(p.position_error))) return fail(UVC_ERROR_ARGUMENT, "position_error must be finite and >= 0");
  Description d;
  UVC_TRY(describe(c, p, d));
  const size_t n = size_t(c.count);
  // Faces: sizes fit their list type, indices their type and the points.
  uint64_t index_count = 0;
  for (uint64_t f = 0; f < c.face_count; ++f) {
    if (!integer_fits(c.face_sizes[f], c.face_size_type)) return fail(UVC_ERROR_ARGUMENT, "face " + std::to_string(f) + ": its size does not fit the list's count type");
    index_count += c.face_sizes[f];
  }
  if (index_count > 0xFFFFFFFFull) return fail(UVC_ERROR_ARGUMENT, "at most 4294967295 face indices");
  for (uint64_t i = 0; i < index_count; ++i)
    if (c.face_indices[i] >= n || !integer_fits(c.face_indices[i], c.face_index_type))
      return fail(UVC_ERROR_ARGUMENT, "face index " + std::to_string(i) + " (" + std::to_string(c.face_indices[i]) + ") is not a point of the cloud or does not fit its type");

  Source src;
  src.count = n;
  src.position_type = c.position_type == UVC_SCALAR_FLOAT32 ? PositionType::f32 : PositionType::f64;
  src.positions = c.positions;
  src.normals = c.normals;
  Params cp;
  cp.max_error_deg = p.max_error_deg;
  cp.position_error = p.position_error;
  cp.keep_order = p.keep_order != 0;
  cp.threads = int(team());
  Encoded enc;
  UVC_TRY(encode(src, cp, enc));
  if (enc.order.size() != n) return fail(UVC_ERROR_MEMORY, "internal error: the codec's order has the wrong size");
  d.max_position_error = enc.max_position_error;
  // The codec checks and declares each normal's error as uvc_angular_errors measures it (the
  // shared error_deg on the decoded float32 values), so the header's figure is what uvc stat
  // --check and every caller measure, bit for bit.
  const double declared = enc.max_error_deg;
  if (declared > p.max_error_deg)
    return fail(UVC_ERROR_BOUND, "the decoded normals measure " + std::to_string(declared) + " degrees, above the bound of " + std::to_string(p.max_error_deg));
  uint64_t invalid = 0;
  for (size_t i = 0; i < n; ++i) invalid += valid_normal(c.normals + 3 * i) ? 0 : 1;

  // Every property in stored order, then coded; the streams go in column order.
  std::vector<uint8_t> props;
  std::vector<std::vector<uint8_t>> streams;
  for (const Column& col : d.columns) {
    if (col.role != 6) continue;
    const uvc_cloud_property* pr = nullptr;
    for (uint32_t i = 0; i < c.property_count; ++i)
      if (col.name == c.properties[i].name) pr = &c.properties[i];
    const size_t es = scalar_size(col.type);
    std::vector<uint8_t> stored(n * es);
    const auto* in = static_cast<const uint8_t*>(pr->data);
    for (size_t i = 0; i < n; ++i) std::memcpy(stored.data() + i * es, in + size_t(enc.order[i]) * es, es);
    streams.emplace_back();
    UVC_TRY(encode_property(stored.data(), n, es, streams.back()));
  }
  if (!streams.empty()) {
    put(props, streams.size(), 4);
    for (const auto& s : streams) put(props, s.size(), 8);
    for (const auto& s : streams) props.insert(props.end(), s.begin(), s.end());
  }
  // Faces, their indices remapped to the stored order.
  std::vector<uint8_t> faces;
  if (c.face_count) {
    std::vector<uint32_t> where(n);
    for (size_t i = 0; i < n; ++i) where[enc.order[i]] = uint32_t(i);
    std::vector<uint8_t> sizes(size_t(c.face_count) * 4), idx(size_t(index_count) * 4);
    for (uint64_t f = 0; f < c.face_count; ++f) store_le(sizes.data() + 4 * f, c.face_sizes[f], 4);
    for (uint64_t i = 0; i < index_count; ++i) store_le(idx.data() + 4 * i, where[c.face_indices[i]], 4);
    std::vector<uint8_t> s1, s2;
    UVC_TRY(encode_property(sizes.data(), size_t(c.face_count), 4, s1));
    UVC_TRY(encode_property(idx.data(), size_t(index_count), 4, s2));
    put(faces, index_count, 8);
    put(faces, s1.size(), 8);
    faces.insert(faces.end(), s1.begin(), s1.end());
    faces.insert(faces.end(), s2.begin(), s2.end());
  }

  Header h;
  // 1.3: the positions stream's version 2 (the octree, docs/cloud-codec.md); else a 1.1 file
  h.minor = !enc.positions.empty() && enc.positions[0] >= kPositionsOctreeVersion ? 3 : 1;
  h.layout = kLayoutCloud;
  h.codec = kCodecCloud;
  h.quantizer = kQuantizerCloudGrid;
  h.bits = 0;
  h.count = c.count;
  h.invalid_count = invalid;
  h.max_error_deg = declared;
  file.assign(kHeaderSize, 0);
  append_chunk(file, kTagCloud, description_body(d));
  append_chunk(file, kTagPositions, enc.positions);
  append_chunk(file, kTagNormals, enc.normals);
  uint32_t chunks = 3;
  if (!props.empty()) append_chunk(file, kTagProperties, props), ++chunks;
  if (!faces.empty()) append_chunk(file, kTagFaces, faces), ++chunks;
  if (c.comments && c.comments[0]) {
    const std::string t = c.comments;
    append_chunk(file, kTagText, std::vector<uint8_t>(t.begin(), t.end()));
    ++chunks;
  }
  h.chunk_count = chunks;
  h.file_size = file.size();
  write_header(h, file.data());
  if (order_out) std::copy(enc.order.begin(), enc.order.end(), order_out);
  return Status::success();
}

Status open_cloud(const void* src, size_t size, ParsedFile& f, CloudFile& c) {
  if (!src && size) return fail(UVC_ERROR_ARGUMENT, "src is NULL");
  UVC_TRY(parse_file(static_cast<const uint8_t*>(src), size, f));
  if (f.header.layout != kLayoutCloud || f.header.codec != kCodecCloud)
    return fail(UVC_ERROR_UNSUPPORTED, "not a cloud file (layout " + std::to_string(f.header.layout) + ", codec " + std::to_string(f.header.codec) + ")");
  return read_cloud(f, c);
}

// The output limit (max_count) on what a file declares, before anything sized by it is
// allocated: points, faces and face indices each.
Status check_limit(const ParsedFile& f, const CloudFile& c, uint64_t max_count) {
  if (!max_count) return Status::success();
  const uint64_t indices = c.faces ? load_le(c.faces->body, 8) : 0;
  const struct { uint64_t n; const char* what; } declared[3] = {{f.header.count, "points"}, {c.d.face_count, "faces"}, {indices, "face indices"}};
  for (const auto& k : declared)
    if (k.n > max_count)
      return fail(UVC_ERROR_LIMIT, "the cloud declares " + std::to_string(k.n) + " " + k.what + ", more than the limit (max_count) of " + std::to_string(max_count));
  return Status::success();
}

void write_comments(const CloudFile& c, char* comments) {
  if (!comments) return;
  if (c.text && c.text->size) std::memcpy(comments, c.text->body, size_t(c.text->size));
  comments[c.text ? size_t(c.text->size) : 0] = '\0';
}

void fill_property(const CloudFile& c, uint32_t index, uvc_cloud_property_info* info) {
  uint32_t seen = 0;
  for (uint32_t col = 0; col < c.d.columns.size(); ++col) {
    const Column& k = c.d.columns[col];
    if (k.role != 6 || seen++ != index) continue;
    std::memset(info, 0, sizeof *info);
    info->struct_size = sizeof *info;
    info->type = k.type;
    info->column = col;
    info->bytes = c.property_size[index];
    std::snprintf(info->name, sizeof info->name, "%s", k.name.c_str());
    return;
  }
}

}  // namespace

extern "C" {

uint32_t uvc_scalar_size(uint32_t type) { return uint32_t(scalar_size(type)); }

void uvc_cloud_init(uvc_cloud* c) {
  if (!c) return;
  std::memset(c, 0, sizeof *c);
  c->struct_size = sizeof *c;
  c->position_type = UVC_SCALAR_FLOAT32;
  c->normal_type = UVC_SCALAR_FLOAT32;
  c->face_size_type = UVC_SCALAR_UINT8;
  c->face_index_type = UVC_SCALAR_INT32;
}

void uvc_cloud_params_init(uvc_cloud_params* p) {
  if (!p) return;
  std::memset(p, 0, sizeof *p);
  p->struct_size = sizeof *p;
  p->max_error_deg = 0.5;
}

void uvc_free(void* p) { std::free(p); }

uvc_code uvc_cloud_encode(const uvc_cloud* cloud, const uvc_cloud_params* params, void** out, size_t* out_size, uint32_t* order, uvc_status* status) {
  if (out) *out = nullptr;
  if (out_size) *out_size = 0;
  return guarded(params ? params->threads : 0, cloud ? cloud->count : 0, status, [&]() -> Status {
    if (!cloud || cloud->struct_size < sizeof(uvc_cloud)) return fail(UVC_ERROR_ARGUMENT, "cloud is NULL or cloud->struct_size is too small: call uvc_cloud_init");
    if (!params || params->struct_size < sizeof(uvc_cloud_params)) return fail(UVC_ERROR_ARGUMENT, "params is NULL or too small: call uvc_cloud_params_init");
    if (!out || !out_size) return fail(UVC_ERROR_ARGUMENT, "out or out_size is NULL");
    std::vector<uint8_t> file;
    UVC_TRY(encode_cloud(*cloud, *params, file, order));
    void* mem = std::malloc(file.size());
    if (!mem) return fail(UVC_ERROR_MEMORY, "out of memory");
    std::memcpy(mem, file.data(), file.size());
    *out = mem;
    *out_size = file.size();
    return Status::success();
  });
}

uvc_code uvc_cloud_inspect(const void* src, size_t size, uvc_cloud_info* info, uvc_status* status) {
  return uvc_cloud_inspect_with_params(src, size, nullptr, info, nullptr, 0, status);
}

uvc_code uvc_cloud_inspect_with_params(const void* src, size_t size, const uvc_decode_params* params, uvc_cloud_info* info,
                                       uvc_cloud_property_info* properties, uint32_t property_capacity, uvc_status* status) {
  return guarded(0, size / 2, status, [&]() -> Status {
    if (!info || info->struct_size < sizeof(uvc_cloud_info)) return fail(UVC_ERROR_ARGUMENT, "info is NULL or info->struct_size is too small");
    if (properties)
      for (uint32_t i = 0; i < property_capacity; ++i)
        if (properties[i].struct_size < sizeof(uvc_cloud_property_info))
          return fail(UVC_ERROR_ARGUMENT, "properties[" + std::to_string(i) + "].struct_size is too small");
    UVC_TRY(decode_params_check(params));
    ParsedFile f;
    CloudFile c;
    UVC_TRY(open_cloud(src, size, f, c));
    UVC_TRY(check_limit(f, c, decode_params_max_count(params)));
    const Description& d = c.d;
    std::memset(info, 0, sizeof *info);
    info->struct_size = sizeof *info;
    info->position_type = d.position_type;
    info->normal_type = d.normal_type;
    info->count = f.header.count;
    info->invalid_count = f.header.invalid_count;
    info->keep_order = d.keep_order;
    info->property_count = uint32_t(d.property_count());
    info->face_size_type = d.face_size_type;
    info->face_index_type = d.face_index_type;
    info->face_count = d.face_count;
    info->face_index_count = c.faces ? load_le(c.faces->body, 8) : 0;
    info->max_error_deg = f.header.max_error_deg;
    info->max_position_error = d.max_position_error;
    info->requested_max_error_deg = d.requested_max_error_deg;
    info->requested_position_error = d.requested_position_error;
    info->positions_bytes = c.positions->size;
    info->normals_bytes = c.normals->size;
    info->faces_bytes = c.faces ? c.faces->size : 0;
    info->comments_bytes = c.text ? c.text->size : 0;
    for (uint32_t col = 0; col < d.columns.size(); ++col) {
      const Column& k = d.columns[col];
      if (k.role < 3) info->position_columns[k.role] = col, copy_name(info->position_names[k.role], k.name);
      else if (k.role < 6) info->normal_columns[k.role - 3] = col, copy_name(info->normal_names[k.role - 3], k.name);
    }
    std::snprintf(info->face_property, sizeof info->face_property, "%s", d.face_property.c_str());
    if (properties)
      for (uint32_t i = 0; i < property_capacity && i < info->property_count; ++i) fill_property(c, i, &properties[i]);
    return Status::success();
  });
}

uvc_code uvc_cloud_property_at(const void* src, size_t size, uint32_t index, uvc_cloud_property_info* info, uvc_status* status) {
  return guarded(0, size / 2, status, [&]() -> Status {
    if (!info || info->struct_size < sizeof(uvc_cloud_property_info)) return fail(UVC_ERROR_ARGUMENT, "info is NULL or info->struct_size is too small");
    ParsedFile f;
    CloudFile c;
    UVC_TRY(open_cloud(src, size, f, c));
    if (index >= c.d.property_count()) return fail(UVC_ERROR_ARGUMENT, "property " + std::to_string(index) + ": the file has " + std::to_string(c.d.property_count()));
    fill_property(c, index, info);
    return Status::success();
  });
}

uvc_code uvc_cloud_decode(const void* src, size_t size, uvc_cloud_out* out, uvc_status* status) {
  return uvc_cloud_decode_with_params(src, size, out, nullptr, status);
}

uvc_code uvc_cloud_decode_with_params(const void* src, size_t size, uvc_cloud_out* out, const uvc_decode_params* params, uvc_status* status) {
  return guarded(decode_params_threads(params, out ? out->threads : 0), size, status, [&]() -> Status {
    if (!out || out->struct_size < sizeof(uvc_cloud_out)) return fail(UVC_ERROR_ARGUMENT, "out is NULL or out->struct_size is too small");
    UVC_TRY(decode_params_check(params));
    ParsedFile f;
    CloudFile c;
    UVC_TRY(open_cloud(src, size, f, c));
    UVC_TRY(check_limit(f, c, decode_params_max_count(params)));
    const size_t n = size_t(f.header.count), np = c.d.property_count();
    if (out->properties && out->property_count != np)
      return fail(UVC_ERROR_ARGUMENT, "property_count is " + std::to_string(out->property_count) + ", the file has " + std::to_string(np));
    bool arrays = out->positions || out->normals || out->face_sizes || out->face_indices;
    for (size_t i = 0; out->properties && i < np; ++i) arrays = arrays || out->properties[i].data;
    if (!arrays) {  // the comments alone: their chunk's checksum is checked, no stream is decoded
      write_comments(c, out->comments);
      return Status::success();
    }
    // Everything decoded and checked before anything is written.
    Decoded dec;
    UVC_TRY(decode_points(f, c, int(team()), dec));
    std::vector<std::vector<uint8_t>> props(np);
    size_t pi = 0;
    for (const Column& k : c.d.columns) {
      if (k.role != 6) continue;
      UVC_TRY(decode_property(c.property_data[pi], size_t(c.property_size[pi]), n, scalar_size(k.type), props[pi]));
      if (props[pi].size() != n * scalar_size(k.type)) return fail(UVC_ERROR_CORRUPT, "property '" + k.name + "': its stream does not hold the point count");
      ++pi;
    }
    std::vector<uint8_t> sizes, idx;
    uint64_t index_count = 0;
    if (c.faces) {
      const uint8_t* b = c.faces->body;
      index_count = load_le(b, 8);
      const uint64_t s1 = load_le(b + 8, 8);
      if (index_count > 0xFFFFFFFFull) return fail(UVC_ERROR_CORRUPT, "chunk 'PFAC': more than 4294967295 indices");
      UVC_TRY(decode_property(b + 16, size_t(s1), size_t(c.d.face_count), 4, sizes));
      UVC_TRY(decode_property(b + 16 + s1, size_t(c.faces->size - 16 - s1), size_t(index_count), 4, idx));
      if (sizes.size() != 4 * c.d.face_count || idx.size() != 4 * index_count) return fail(UVC_ERROR_CORRUPT, "chunk 'PFAC': streams of the wrong size");
      uint64_t sum = 0;
      for (uint64_t k = 0; k < c.d.face_count; ++k) {
        const uint64_t s = load_le(sizes.data() + 4 * k, 4);
        if (!integer_fits(s, c.d.face_size_type)) return fail(UVC_ERROR_CORRUPT, "chunk 'PFAC': face " + std::to_string(k) + "'s size does not fit its type");
        sum += s;
      }
      if (sum != index_count) return fail(UVC_ERROR_CORRUPT, "chunk 'PFAC': the face sizes do not add up to its index count");
      for (uint64_t k = 0; k < index_count; ++k)
        if (load_le(idx.data() + 4 * k, 4) >= n) return fail(UVC_ERROR_CORRUPT, "chunk 'PFAC': index " + std::to_string(k) + " is not a point");
    }
    if (out->positions && n) std::memcpy(out->positions, dec.positions.data(), dec.positions.size());
    if (out->normals && n) std::memcpy(out->normals, dec.normals.data(), 12 * n);
    if (out->properties)
      for (size_t i = 0; i < np; ++i)
        if (out->properties[i].data && n) std::memcpy(const_cast<void*>(out->properties[i].data), props[i].data(), props[i].size());
    if (out->face_sizes) std::memcpy(out->face_sizes, sizes.data(), sizes.size());
    if (out->face_indices) std::memcpy(out->face_indices, idx.data(), idx.size());
    write_comments(c, out->comments);
    return Status::success();
  });
}

uvc_code uvc_cloud_order(const void* src, size_t size, const void* positions, uint32_t position_type, const float* normals, size_t count,
                         uint32_t* order, uvc_status* status) {
  return guarded(0, count, status, [&]() -> Status {
    ParsedFile f;
    CloudFile c;
    UVC_TRY(open_cloud(src, size, f, c));
    if (count != f.header.count)
      return fail(UVC_ERROR_ARGUMENT, "the reference holds " + std::to_string(count) + " points, the file " + std::to_string(f.header.count));
    if (count && (!positions || !normals || !order)) return fail(UVC_ERROR_ARGUMENT, "positions, normals or order is NULL");
    if (position_type != c.d.position_type) return fail(UVC_ERROR_ARGUMENT, "the reference's position type is not the file's");
    Source s;
    s.count = count;
    s.position_type = position_type == UVC_SCALAR_FLOAT32 ? PositionType::f32 : PositionType::f64;
    s.positions = positions;
    s.normals = normals;
    Params p;
    p.max_error_deg = c.d.requested_max_error_deg;
    p.position_error = c.d.requested_position_error;
    p.keep_order = c.d.keep_order != 0;
    p.threads = int(team());
    // a version 1 positions stream (files before 1.3) holds a reordered grid as differences
    if (c.positions->size && c.positions->body[0] == kPositionsVersion) p.position_coder = 1;
    Encoded enc;
    UVC_TRY(encode(s, p, enc));
    const bool same = enc.positions.size() == c.positions->size && std::equal(enc.positions.begin(), enc.positions.end(), c.positions->body) &&
                      enc.normals.size() == c.normals->size && std::equal(enc.normals.begin(), enc.normals.end(), c.normals->body);
    if (!same) return fail(UVC_ERROR_ARGUMENT, "the reference is not the source of this file (encoded again with the file's parameters, its streams differ)");
    std::copy(enc.order.begin(), enc.order.end(), order);
    return Status::success();
  });
}

}  // extern "C"
