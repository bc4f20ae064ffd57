// The cloud layout (SPEC.md section 24): the description chunk, the stream tables, their checks
// in the order the spec gives, and the whole file's writer. The streams are the cloud codec's.
#include "cloud/cloud_layout.hpp"

#include "cloud/cloud_codec.hpp"
#include "cloud/streams.hpp"
#include "internal/bytes.hpp"

#include <cmath>
#include <cstring>
#include <set>

namespace uvc::detail::cloud {

bool is_cloud_tag(uint32_t tag) {
  return tag == kTagCloud || tag == kTagPositions || tag == kTagNormals || tag == kTagProperties || tag == kTagFaces;
}

size_t scalar_size(uint32_t type) {
  static const uint8_t sizes[8] = {1, 1, 2, 2, 4, 4, 4, 8};
  return type < 8 ? sizes[type] : 0;
}

namespace {

Status corrupt(const std::string& chunk, const std::string& what) { return fail(UVC_ERROR_CORRUPT, "chunk '" + chunk + "': " + what); }

// Reads a chunk body front to back; running past its end is a corrupt description (the chunk's
// check passed, so the writer made it so).
struct Reader {
  const uint8_t* p;
  uint64_t left;
  const char* chunk;
  bool take(uint64_t n, const uint8_t*& at) {
    if (n > left) return false;
    at = p;
    p += n;
    left -= n;
    return true;
  }
  bool u(int n, uint64_t& v) {
    const uint8_t* at;
    if (!take(uint64_t(n), at)) return false;
    v = load_le(at, n);
    return true;
  }
  bool f64(double& v) {
    const uint8_t* at;
    if (!take(8, at)) return false;
    v = load_f64(at);
    return true;
  }
  bool name(std::string& s) {
    uint64_t len;
    const uint8_t* at;
    if (!u(1, len) || len == 0 || !take(len, at)) return false;
    s.assign(reinterpret_cast<const char*>(at), size_t(len));
    return s.find('\0') == std::string::npos;
  }
};

void put(std::vector<uint8_t>& o, uint64_t v, int n) {
  const size_t at = o.size();
  o.resize(at + size_t(n));
  store_le(o.data() + at, v, n);
}
void put_f64(std::vector<uint8_t>& o, double v) {
  const size_t at = o.size();
  o.resize(at + 8);
  store_f64(o.data() + at, v);
}
void put_name(std::vector<uint8_t>& o, const std::string& s) {
  put(o, s.size(), 1);
  o.insert(o.end(), s.begin(), s.end());
}

bool integer_type(uint32_t t) { return t <= 5; }

Status parse_description(const Chunk& c, Description& d) {
  Reader r{c.body, c.size, "PCLD"};
  const std::string tag = "PCLD";
  uint64_t pt, nt, keep, reserved, ncol;
  if (!r.u(1, pt) || !r.u(1, nt) || !r.u(1, keep) || !r.u(1, reserved)) return corrupt(tag, "shorter than its fixed fields");
  if (pt != 6 && pt != 7) return corrupt(tag, "position type " + std::to_string(pt) + " is not float32 (6) or float64 (7)");
  if (nt != 6 && nt != 7) return corrupt(tag, "normal type " + std::to_string(nt) + " is not float32 (6) or float64 (7)");
  if (keep > 1) return corrupt(tag, "order flag " + std::to_string(keep) + " is not 0 or 1");
  if (reserved) return corrupt(tag, "reserved byte 3 is not zero");
  d.position_type = uint8_t(pt);
  d.normal_type = uint8_t(nt);
  d.keep_order = uint8_t(keep);
  if (!r.f64(d.requested_max_error_deg) || !r.f64(d.requested_position_error) || !r.f64(d.max_position_error) || !r.u(4, ncol))
    return corrupt(tag, "shorter than its fixed fields");
  if (!(d.requested_max_error_deg > 0 && d.requested_max_error_deg <= 180)) return corrupt(tag, "requested max error out of (0, 180] degrees");
  if (!(d.requested_position_error >= 0 && d.requested_position_error <= 1e300)) return corrupt(tag, "requested position error is negative or not finite");
  if (!(d.max_position_error >= 0 && d.max_position_error <= d.requested_position_error))
    return corrupt(tag, "measured position error is negative or above the requested one");
  if (ncol < 6 || ncol > 6 + 65535) return corrupt(tag, "column count " + std::to_string(ncol) + " is not in 6..65541");
  if (ncol > r.left / 3) return corrupt(tag, "its " + std::to_string(ncol) + " columns do not fit the chunk");
  d.columns.resize(size_t(ncol));
  std::set<std::string> names;
  int roles[6] = {0, 0, 0, 0, 0, 0};
  for (uint64_t i = 0; i < ncol; ++i) {
    Column& col = d.columns[size_t(i)];
    uint64_t role, type;
    if (!r.u(1, role) || !r.u(1, type) || !r.name(col.name)) return corrupt(tag, "column " + std::to_string(i) + " is cut short or has an empty name");
    const std::string where = "column " + std::to_string(i) + " ('" + col.name + "')";
    if (role > 6) return corrupt(tag, where + " has role " + std::to_string(role) + " (0..6)");
    if (type > 7) return corrupt(tag, where + " has type " + std::to_string(type) + " (0..7)");
    col.role = uint8_t(role);
    col.type = uint8_t(type);
    if (!names.insert(col.name).second) return corrupt(tag, where + ": the name appears twice");
    if (role < 6) {
      if (roles[role]++) return corrupt(tag, where + ": role " + std::to_string(role) + " appears twice");
      if (type != (role < 3 ? pt : nt)) return corrupt(tag, where + ": its type is not the " + (role < 3 ? "position" : "normal") + " type");
    }
  }
  for (int k = 0; k < 6; ++k)
    if (!roles[k]) return corrupt(tag, "no column has role " + std::to_string(k));
  uint64_t st, it;
  if (!r.u(8, d.face_count) || !r.u(1, st) || !r.u(1, it) || !r.name(d.face_property)) return corrupt(tag, "shorter than its face fields");
  if (d.face_count > 0xFFFFFFFFull) return corrupt(tag, "face count above 4294967295");
  if (!integer_type(uint32_t(st)) || !integer_type(uint32_t(it))) return corrupt(tag, "face list types must be integer types (0..5)");
  d.face_size_type = uint8_t(st);
  d.face_index_type = uint8_t(it);
  if (r.left) return corrupt(tag, std::to_string(r.left) + " bytes after its last field");
  return Status::success();
}

}  // namespace

std::vector<uint8_t> description_body(const Description& d) {
  std::vector<uint8_t> o;
  put(o, d.position_type, 1);
  put(o, d.normal_type, 1);
  put(o, d.keep_order, 1);
  put(o, 0, 1);
  put_f64(o, d.requested_max_error_deg);
  put_f64(o, d.requested_position_error);
  put_f64(o, d.max_position_error);
  put(o, d.columns.size(), 4);
  for (const Column& c : d.columns) {
    put(o, c.role, 1);
    put(o, c.type, 1);
    put_name(o, c.name);
  }
  put(o, d.face_count, 8);
  put(o, d.face_size_type, 1);
  put(o, d.face_index_type, 1);
  put_name(o, d.face_property);
  return o;
}

Status read_cloud(const ParsedFile& f, CloudFile& out) {
  out = CloudFile{};
  const Header& h = f.header;
  // 1. The header's fields for this layout.
  if (h.layout != kLayoutCloud) return fail(UVC_ERROR_UNSUPPORTED, "codec 3 (predictive cloud) with layout " + std::to_string(h.layout) + " (it needs layout 2)");
  if (h.minor < 1) return fail(UVC_ERROR_CORRUPT, "header: layout 2 in a file marked version 1.0 (clouds are 1.1)");
  if (h.quantizer != kQuantizerCloudGrid) return fail(UVC_ERROR_UNSUPPORTED, "quantizer " + std::to_string(h.quantizer) + " with codec 3 is unknown to this reader (4: the cloud residual grid)");
  if (h.bits || h.window_bits || h.required_flags || h.margin != 0.0)
    return fail(UVC_ERROR_CORRUPT, "header: bits, window bits, required flags and margin must be 0 in a cloud file");
  // 2. The chunks: each critical one once (the container checked), the required ones present.
  const Chunk* desc = f.find(kTagCloud);
  if (!desc) return fail(UVC_ERROR_CORRUPT, "the cloud description chunk 'PCLD' is missing");
  for (const Chunk& c : f.chunks)
    if (c.block_checks && is_cloud_tag(c.tag)) return corrupt(tag_name(c.tag), "must not be blocked");
  if (f.find(kTagWindows) || f.find(kTagData)) return fail(UVC_ERROR_CORRUPT, "a cloud file holds no 'WTAB' or 'DATA' chunk");
  // 3. The description.
  UVC_TRY(parse_description(*desc, out.d));
  const Description& d = out.d;
  if (h.max_error_deg > d.requested_max_error_deg) return fail(UVC_ERROR_CORRUPT, "header: declared max error above the requested bound of its description");
  out.positions = f.find(kTagPositions);
  out.normals = f.find(kTagNormals);
  out.faces = f.find(kTagFaces);
  out.text = f.find(kTagText);
  if (!out.positions) return fail(UVC_ERROR_CORRUPT, "the positions chunk 'POSN' is missing");
  if (out.positions->size && out.positions->body[0] >= kPositionsOctreeVersion && h.minor < 3)
    return corrupt("POSN", "a version 2 stream (the octree) in a file marked 1." + std::to_string(h.minor) + " (it is 1.3)");
  if (!out.normals) return fail(UVC_ERROR_CORRUPT, "the normals chunk 'PNRM' is missing");
  if (bool(out.faces) != (d.face_count > 0)) return fail(UVC_ERROR_CORRUPT, d.face_count ? "the faces chunk 'PFAC' is missing" : "a 'PFAC' chunk but no faces declared");
  // 4. The property table: one stream per property column, sizes adding up to the chunk.
  const Chunk* props = f.find(kTagProperties);
  const size_t np = d.property_count();
  if (bool(props) != (np > 0)) return fail(UVC_ERROR_CORRUPT, np ? "the properties chunk 'PROP' is missing" : "a 'PROP' chunk but no property declared");
  if (props) {
    Reader r{props->body, props->size, "PROP"};
    uint64_t n;
    if (!r.u(4, n) || n != np) return corrupt("PROP", "its stream count is not the description's " + std::to_string(np) + " properties");
    if (np > r.left / 8) return corrupt("PROP", "its size table does not fit");
    out.property_size.resize(np);
    for (size_t i = 0; i < np; ++i) r.u(8, out.property_size[i]);
    for (size_t i = 0; i < np; ++i) {
      const uint8_t* at;
      if (!r.take(out.property_size[i], at)) return corrupt("PROP", "stream " + std::to_string(i) + " runs past the chunk");
      out.property_data.push_back(at);
    }
    if (r.left) return corrupt("PROP", std::to_string(r.left) + " bytes after its last stream");
  }
  if (out.faces && out.faces->size < 16) return corrupt("PFAC", "shorter than its two counts");
  if (out.faces && load_le(out.faces->body + 8, 8) > out.faces->size - 16) return corrupt("PFAC", "its sizes stream runs past the chunk");
  return Status::success();
}

Status check_cloud(const ParsedFile& f) {
  CloudFile c;
  return read_cloud(f, c);
}

bool valid_normal(const float* n) {
  const double x = n[0], y = n[1], z = n[2], l = x * x + y * y + z * z;
  return std::isfinite(l) && l > 0;
}

Status decode_points(const ParsedFile& f, const CloudFile& c, int threads, Decoded& dec) {
  const size_t n = size_t(f.header.count);
  UVC_TRY(decode(c.positions->body, size_t(c.positions->size), c.normals->body, size_t(c.normals->size), n, threads, dec));
  if (dec.count != n || dec.normals.size() != 3 * n) return fail(UVC_ERROR_CORRUPT, "the streams do not hold the header's point count");
  if (uint8_t(dec.position_type == PositionType::f32 ? 6 : 7) != c.d.position_type)
    return fail(UVC_ERROR_CORRUPT, "the positions stream's type is not the description's");
  if (dec.positions.size() != 3 * n * scalar_size(c.d.position_type)) return fail(UVC_ERROR_CORRUPT, "the positions stream does not hold the header's point count");
  uint64_t invalid = 0;
  for (size_t i = 0; i < n; ++i) invalid += valid_normal(dec.normals.data() + 3 * i) ? 0 : 1;
  if (invalid != f.header.invalid_count)
    return fail(UVC_ERROR_CORRUPT, "header: invalid count " + std::to_string(f.header.invalid_count) + ", but " + std::to_string(invalid) + " decoded normals are invalid");
  return Status::success();
}

Status decode_cloud_normals(const ParsedFile& f, float* xyz, size_t stride) {
  CloudFile c;
  UVC_TRY(read_cloud(f, c));
  Decoded dec;
  UVC_TRY(decode_points(f, c, 0, dec));
  for (size_t i = 0; i < size_t(f.header.count); ++i) std::memcpy(reinterpret_cast<char*>(xyz) + i * stride, dec.normals.data() + 3 * i, 12);
  return Status::success();
}

Status stats(const ParsedFile&, CodecStats&) { return Status::success(); }

Status file_order(const ParsedFile&, const VectorsIn&, uint64_t*) {
  return fail(UVC_ERROR_ARGUMENT, "a cloud file: its order comes from uvc_cloud_order");
}

}  // namespace uvc::detail::cloud
