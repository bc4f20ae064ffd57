// The exact PLY reader and writer, and the Open3D formats behind read_cloud_data (cloud_data.hpp).
#include "cloud_data.hpp"

#include "formats_api.hpp"
#include "vector_io.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace uvc::io {

namespace {

struct TypeName {
  const char* name;
  uint8_t type;
};
const TypeName kTypeNames[] = {{"char", kInt8},    {"int8", kInt8},      {"uchar", kUint8},   {"uint8", kUint8},    {"short", kInt16},
                               {"int16", kInt16},  {"ushort", kUint16},  {"uint16", kUint16}, {"int", kInt32},      {"int32", kInt32},
                               {"uint", kUint32},  {"uint32", kUint32},  {"float", kFloat32}, {"float32", kFloat32}, {"double", kFloat64},
                               {"float64", kFloat64}};

bool parse_type(const std::string& s, uint8_t& t) {
  for (const TypeName& n : kTypeNames)
    if (s == n.name) {
      t = n.type;
      return true;
    }
  return false;
}

struct PlyProperty {
  std::string name;
  uint8_t type = 0;
  bool list = false;
  uint8_t count_type = 0;
};
struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> props;
};

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  std::string s;
  while (in >> s) w.push_back(s);
  return w;
}

// One value of a type from binary bytes (either endianness) into little-endian bytes.
void copy_value(const uint8_t* in, uint8_t* out, size_t n, bool big) {
  if (!big) {
    std::memcpy(out, in, n);
    return;
  }
  for (size_t i = 0; i < n; ++i) out[i] = in[n - 1 - i];
}

uint64_t unsigned_of(const uint8_t* le, uint8_t type, bool& negative) {
  negative = false;
  int64_t v = 0;
  switch (type) {
    case kInt8: v = int8_t(le[0]); break;
    case kUint8: return le[0];
    case kInt16: v = int16_t(uint16_t(le[0] | le[1] << 8)); break;
    case kUint16: return uint64_t(le[0] | le[1] << 8);
    case kInt32: v = int32_t(uint32_t(le[0]) | uint32_t(le[1]) << 8 | uint32_t(le[2]) << 16 | uint32_t(le[3]) << 24); break;
    case kUint32: return uint64_t(uint32_t(le[0]) | uint32_t(le[1]) << 8 | uint32_t(le[2]) << 16 | uint32_t(le[3]) << 24);
    default: negative = true; return 0;  // float list counts/indices are refused
  }
  if (v < 0) negative = true;
  return uint64_t(v);
}

// A value of the ascii body as little-endian bytes of its type.
bool ascii_value(const char*& p, const char* end, uint8_t type, uint8_t* out) {
  while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) ++p;
  if (p >= end) return false;
  const char* start = p;
  while (p < end && !(*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) ++p;
  const std::string tok(start, p);
  char* stop = nullptr;
  errno = 0;
  if (type == kFloat32 || type == kFloat64) {
    const double d = type == kFloat32 ? double(std::strtof(tok.c_str(), &stop)) : std::strtod(tok.c_str(), &stop);
    if (stop == tok.c_str() || *stop) return false;
    if (type == kFloat32) {
      const float f = std::strtof(tok.c_str(), nullptr);  // rounded once, from the text
      std::memcpy(out, &f, 4);
    } else {
      std::memcpy(out, &d, 8);
    }
    return true;
  }
  const bool is_signed = type == kInt8 || type == kInt16 || type == kInt32;
  const long long v = is_signed ? std::strtoll(tok.c_str(), &stop, 10) : (long long)std::strtoull(tok.c_str(), &stop, 10);
  if (stop == tok.c_str() || *stop || errno == ERANGE || (!is_signed && tok[0] == '-')) return false;
  const size_t n = scalar_bytes(type);
  const int bits = int(8 * n);
  if (is_signed ? (v < -(1LL << (bits - 1)) || v > (1LL << (bits - 1)) - 1) : (uint64_t(v) >> (bits - 1) >> 1) != 0) return false;
  for (size_t i = 0; i < n; ++i) out[i] = uint8_t(uint64_t(v) >> (8 * i));
  return true;
}

}  // namespace

size_t scalar_bytes(uint8_t type) {
  static const uint8_t sizes[8] = {1, 1, 2, 2, 4, 4, 4, 8};
  return type < 8 ? sizes[type] : 0;
}

const char* ply_type_name(uint8_t type) {
  static const char* names[8] = {"char", "uchar", "short", "ushort", "int", "uint", "float", "double"};
  return type < 8 ? names[type] : "?";
}

int CloudData::find(const std::string& name) const {
  for (size_t i = 0; i < columns.size(); ++i)
    if (columns[i].name == name) return int(i);
  return -1;
}

CloudData parse_ply_cloud(const uint8_t* data, size_t size, const std::string& path) {
  const auto bad = [&](const std::string& what) { return Error(path + ": " + what); };
  if (size < 4 || std::memcmp(data, "ply", 3) != 0 || (data[3] != '\n' && data[3] != '\r')) throw bad("not a PLY file (it does not start with 'ply')");
  // The header: lines up to end_header.
  size_t pos = 0;
  std::vector<PlyElement> elements;
  CloudData c;
  bool have_format = false, ended = false;
  bool binary = false, big = false;
  int line_no = 0;
  uint32_t header_lines = 0;  // element and property lines so far (where a comment sits)
  while (pos < size && !ended) {
    size_t eol = pos;
    while (eol < size && data[eol] != '\n') ++eol;
    if (eol == size) throw bad("the header has no end_header line");
    std::string line(reinterpret_cast<const char*>(data + pos), eol - pos);
    // CRLF (or more carriage returns) ends the line: all are dropped, so that a comment written
    // back with '\n' reads back the same (dropping one left "x\r\r" as "x\r": a fuzz finding).
    while (!line.empty() && line.back() == '\r') line.pop_back();
    pos = eol + 1;
    ++line_no;
    if (line_no == 1) continue;  // "ply"
    const std::vector<std::string> w = words(line);
    const std::string where = "header line " + std::to_string(line_no) + " ('" + line.substr(0, 60) + "')";
    if (w.empty()) continue;
    if (w[0] == "comment" || w[0] == "obj_info") {
      c.comments += line + "\n";
      c.comment_places.push_back(header_lines);
    } else if (w[0] == "format") {
      if (w.size() != 3 || w[2] != "1.0") throw bad(where + ": not 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
      if (w[1] == "ascii") binary = false;
      else if (w[1] == "binary_little_endian") binary = true, big = false;
      else if (w[1] == "binary_big_endian") binary = true, big = true;
      else throw bad(where + ": unknown format '" + w[1] + "'");
      c.format = w[1];
      have_format = true;
    } else if (w[0] == "element") {
      if (w.size() != 3) throw bad(where + ": not 'element <name> <count>'");
      PlyElement e;
      e.name = w[1];
      char* stop = nullptr;
      errno = 0;
      e.count = std::strtoull(w[2].c_str(), &stop, 10);
      if (*stop || errno || w[2][0] == '-') throw bad(where + ": bad element count");
      elements.push_back(e);
      ++header_lines;
    } else if (w[0] == "property") {
      if (elements.empty()) throw bad(where + ": a property before any element");
      PlyProperty p;
      if (w.size() == 5 && w[1] == "list") {
        p.list = true;
        if (!parse_type(w[2], p.count_type) || !parse_type(w[3], p.type)) throw bad(where + ": unknown list types");
        p.name = w[4];
      } else if (w.size() == 3) {
        if (!parse_type(w[1], p.type)) throw bad(where + ": unknown type '" + w[1] + "'");
        p.name = w[2];
      } else {
        throw bad(where + ": not 'property <type> <name>' or 'property list <type> <type> <name>'");
      }
      elements.back().props.push_back(p);
      ++header_lines;
    } else if (w[0] == "end_header") {
      ended = true;
    } else {
      throw bad(where + ": unknown header keyword '" + w[0] + "'");
    }
  }
  if (!ended) throw bad("the header has no end_header line");
  if (!have_format) throw bad("the header has no format line");
  const PlyElement* vertex = nullptr;
  const PlyElement* face = nullptr;
  for (const PlyElement& e : elements) {
    if (e.name == "vertex" && !vertex) vertex = &e;
    else if (e.name == "face" && !face) face = &e;
    else throw bad("element '" + e.name + "' is not supported (a cloud file keeps one vertex and one face element)");
  }
  if (!vertex) throw bad("no vertex element");
  if (face && vertex != &elements[0]) throw bad("the face element comes before the vertex element (not supported)");
  for (const PlyProperty& p : vertex->props)
    if (p.list) throw bad("vertex property '" + p.name + "' is a list (only scalar vertex properties are kept)");
  if (face && (face->props.size() != 1 || !face->props[0].list))
    throw bad("the face element must hold exactly one list property (its vertex indices)");
  if (face && (face->props[0].count_type > kUint32 || face->props[0].type > kUint32)) throw bad("face lists must have integer types");
  // Counts against what the body can hold, before anything is allocated.
  const size_t body = size - pos;
  size_t row = 0;
  for (const PlyProperty& p : vertex->props) row += scalar_bytes(p.type);
  if (vertex->count > 0xFFFFFFFFull) throw bad("more than 4294967295 vertices");
  if (binary ? (row && vertex->count > body / row) : vertex->count * std::max<size_t>(vertex->props.size(), 1) > body / 2 + 1)
    throw bad("the vertex element declares " + std::to_string(vertex->count) + " vertices, more than the file's " + std::to_string(body) + " bytes hold");
  if (face && face->count > body) throw bad("the face element declares more faces than the file holds");
  c.count = vertex->count;
  for (const PlyProperty& p : vertex->props) {
    if (c.find(p.name) >= 0) throw bad("vertex property '" + p.name + "' appears twice");
    CloudColumn col;
    col.name = p.name;
    col.type = p.type;
    col.values.resize(size_t(c.count) * scalar_bytes(p.type));
    c.columns.push_back(std::move(col));
  }
  const uint8_t* d = data + pos;
  const uint8_t* end = data + size;
  const char* a = reinterpret_cast<const char*>(d);
  const char* aend = reinterpret_cast<const char*>(end);
  for (uint64_t i = 0; i < c.count; ++i)
    for (size_t k = 0; k < c.columns.size(); ++k) {
      CloudColumn& col = c.columns[k];
      const size_t n = scalar_bytes(col.type);
      uint8_t* out = col.values.data() + size_t(i) * n;
      if (binary) {
        copy_value(d, out, n, big);
        d += n;
      } else if (!ascii_value(a, aend, col.type, out)) {
        throw bad("vertex " + std::to_string(i) + ", property '" + col.name + "': missing or not a " + ply_type_name(col.type));
      }
    }
  if (face) {
    const PlyProperty& lp = face->props[0];
    c.has_faces = true;
    c.face_property = lp.name;
    c.face_size_type = lp.count_type;
    c.face_index_type = lp.type;
    c.face_sizes.reserve(size_t(face->count));
    const size_t cn = scalar_bytes(lp.count_type), in = scalar_bytes(lp.type);
    uint8_t v[8];
    for (uint64_t f = 0; f < face->count; ++f) {
      bool neg = false;
      uint64_t len;
      if (binary) {
        if (size_t(end - d) < cn) throw bad("truncated in face " + std::to_string(f));
        copy_value(d, v, cn, big);
        d += cn;
      } else if (!ascii_value(a, aend, lp.count_type, v)) {
        throw bad("face " + std::to_string(f) + ": missing or bad index count");
      }
      len = unsigned_of(v, lp.count_type, neg);
      if (neg) throw bad("face " + std::to_string(f) + ": negative index count");
      if (binary && len > size_t(end - d) / in) throw bad("truncated in face " + std::to_string(f));
      c.face_sizes.push_back(uint32_t(len));
      for (uint64_t j = 0; j < len; ++j) {
        if (binary) {
          copy_value(d, v, in, big);
          d += in;
        } else if (!ascii_value(a, aend, lp.type, v)) {
          throw bad("face " + std::to_string(f) + ": missing or bad vertex index");
        }
        const uint64_t idx = unsigned_of(v, lp.type, neg);
        if (neg || idx >= c.count) throw bad("face " + std::to_string(f) + ": vertex index out of range");
        c.face_indices.push_back(uint32_t(idx));
      }
    }
  }
  if (binary && d != end) throw bad(std::to_string(end - d) + " bytes after the last element (or a header that does not match the body)");
  if (!binary) {
    while (a < aend && (*a == ' ' || *a == '\t' || *a == '\n' || *a == '\r')) ++a;
    if (a != aend) throw bad("values after the last element (or a header that does not match the body)");
  }
  return c;
}

CloudData read_ply_cloud(const std::string& path) {
  const std::vector<uint8_t> bytes = read_file(path);
  if (bytes.empty()) throw Error(path + ": the file is empty");
  return parse_ply_cloud(bytes.data(), bytes.size(), path);
}

namespace {

// One little-endian value of a PLY type as ascii text that reads back to the same value.
void append_ascii(std::string& o, const uint8_t* v, uint8_t type) {
  char buf[40];
  bool neg;
  if (type == kFloat32) {
    float f;
    std::memcpy(&f, v, 4);
    std::snprintf(buf, sizeof buf, "%.9g", double(f));
  } else if (type == kFloat64) {
    double d;
    std::memcpy(&d, v, 8);
    std::snprintf(buf, sizeof buf, "%.17g", d);
  } else {
    const uint64_t u = unsigned_of(v, type, neg);
    if (neg) {  // a negative integer: its two's complement back to a signed value
      const size_t n = scalar_bytes(type);
      uint64_t raw = 0;
      for (size_t b = 0; b < n; ++b) raw |= uint64_t(v[b]) << (8 * b);
      std::snprintf(buf, sizeof buf, "%lld", (long long)(int64_t(raw | (~uint64_t(0) << (8 * n - 1)))));
    } else {
      std::snprintf(buf, sizeof buf, "%llu", (unsigned long long)u);
    }
  }
  o += buf;
}

void append_le(std::vector<uint8_t>& o, uint64_t v, size_t n) {
  for (size_t b = 0; b < n; ++b) o.push_back(uint8_t(v >> (8 * b)));
}

}  // namespace

std::vector<uint8_t> ply_cloud_bytes(const CloudData& c, bool ascii) {
  // Comments at their places when there is one per comment line, else all before the elements.
  std::vector<std::string> lines;
  for (size_t a = 0, b; a < c.comments.size(); a = b + 1) {
    b = c.comments.find('\n', a);
    if (b == std::string::npos) b = c.comments.size();
    lines.push_back(c.comments.substr(a, b - a));
  }
  const bool placed = c.comment_places.size() == lines.size();
  std::string h = std::string("ply\nformat ") + (ascii ? "ascii" : "binary_little_endian") + " 1.0\n";
  uint32_t written = 0;  // element and property lines so far
  size_t next = 0;
  auto comments_here = [&] {
    while (next < lines.size() && (!placed || c.comment_places[next] <= written)) h += lines[next++] + "\n";
  };
  auto header_line = [&](const std::string& line) {
    comments_here();
    h += line + "\n";
    ++written;
  };
  header_line("element vertex " + std::to_string(c.count));
  for (const CloudColumn& col : c.columns) header_line(std::string("property ") + ply_type_name(col.type) + " " + col.name);
  if (c.has_faces) {
    header_line("element face " + std::to_string(c.face_sizes.size()));
    header_line(std::string("property list ") + ply_type_name(c.face_size_type) + " " + ply_type_name(c.face_index_type) + " " + c.face_property);
  }
  while (next < lines.size()) h += lines[next++] + "\n";  // those after the last property line
  h += "end_header\n";
  const size_t cn = scalar_bytes(c.face_size_type), in = scalar_bytes(c.face_index_type);
  if (ascii) {
    std::string body;
    for (size_t i = 0; i < size_t(c.count); ++i) {
      for (size_t k = 0; k < c.columns.size(); ++k) {
        if (k) body += ' ';
        const CloudColumn& col = c.columns[k];
        append_ascii(body, col.values.data() + i * scalar_bytes(col.type), col.type);
      }
      body += '\n';
    }
    size_t k = 0;
    for (uint32_t len : c.face_sizes) {
      body += std::to_string(len);
      for (uint32_t j = 0; j < len; ++j, ++k) body += " " + std::to_string(c.face_indices[k]);
      body += '\n';
    }
    h += body;
    return std::vector<uint8_t>(h.begin(), h.end());
  }
  size_t row = 0;
  for (const CloudColumn& col : c.columns) row += scalar_bytes(col.type);
  std::vector<uint8_t> out(h.begin(), h.end());
  size_t at = out.size();
  out.resize(at + row * size_t(c.count));
  for (size_t i = 0; i < size_t(c.count); ++i)
    for (const CloudColumn& col : c.columns) {
      const size_t n = scalar_bytes(col.type);
      std::memcpy(out.data() + at, col.values.data() + i * n, n);
      at += n;
    }
  if (c.has_faces) {
    size_t k = 0;
    for (uint32_t len : c.face_sizes) {
      append_le(out, len, cn);
      for (uint32_t j = 0; j < len; ++j, ++k) append_le(out, c.face_indices[k], in);
    }
  }
  return out;
}

std::vector<uint8_t> pcd_cloud_bytes(const CloudData& c, const std::string& path) {
  if (c.has_faces) throw Error(path + ": a PCD holds no faces; write the mesh as .ply");
  std::vector<RawColumn> cols;
  for (const CloudColumn& col : c.columns) cols.push_back(RawColumn{col.name, col.type, col.values});
  std::vector<uint8_t> bytes;
  std::string why;
  if (!cloud_formats(path).write_pcd(cols, c.count, bytes, why)) throw Error(path + ": cannot write the PCD: " + why);
  return bytes;
}

bool is_cloud_path(const std::string& path) {
  return ends_with(path, ".ply") || ends_with(path, ".pcd") || ends_with(path, ".xyzn") || ends_with(path, ".obj");
}

CloudData read_cloud_data(const std::string& path) {
  if (ends_with(path, ".ply")) return read_ply_cloud(path);
  (void)read_file(path);  // the usual messages for a missing or unreadable file
  RawCloud raw;
  std::string why;
  const std::string format = ends_with(path, ".pcd") ? "pcd" : ends_with(path, ".obj") ? "obj" : "xyzn";
  if (!cloud_formats(path).read_cloud(path, format, raw, why)) throw Error(path + ": cannot read the point cloud: " + why);
  CloudData c;
  c.count = raw.positions.size() / 3;
  c.format = format;
  if (raw.normals.size() != raw.positions.size()) raw.normals.clear();  // a mesh without a normal per vertex
  if (!raw.triangles.empty()) {
    c.has_faces = true;
    c.face_sizes.assign(raw.triangles.size() / 3, 3);
    c.face_indices = raw.triangles;
    for (uint32_t i : c.face_indices)
      if (i >= c.count) throw Error(path + ": a face names vertex " + std::to_string(i) + ", the mesh has " + std::to_string(c.count));
  }
  bool f32 = true;
  for (double v : raw.positions) f32 = f32 && (std::isnan(v) || double(float(v)) == v);
  const char* pn[3] = {"x", "y", "z"};
  const char* nn[3] = {"nx", "ny", "nz"};
  for (int k = 0; k < 3; ++k) {
    CloudColumn col;
    col.name = pn[k];
    col.type = f32 ? kFloat32 : kFloat64;
    col.values.resize(size_t(c.count) * (f32 ? 4 : 8));
    for (size_t i = 0; i < size_t(c.count); ++i) {
      const double v = raw.positions[3 * i + size_t(k)];
      if (f32) {
        const float f = float(v);
        std::memcpy(col.values.data() + 4 * i, &f, 4);
      } else {
        std::memcpy(col.values.data() + 8 * i, &v, 8);
      }
    }
    c.columns.push_back(std::move(col));
  }
  if (!raw.normals.empty())
    for (int k = 0; k < 3; ++k) {
      CloudColumn col;
      col.name = nn[k];
      col.type = kFloat32;
      col.values.resize(size_t(c.count) * 4);
      for (size_t i = 0; i < size_t(c.count); ++i) {
        const float f = float(raw.normals[3 * i + size_t(k)]);
        std::memcpy(col.values.data() + 4 * i, &f, 4);
      }
      c.columns.push_back(std::move(col));
    }
  for (RawColumn& r : raw.columns) {  // a PCD's other fields, after the positions and normals
    if (r.type > kFloat64 || r.values.size() != size_t(c.count) * scalar_bytes(r.type)) throw Error(path + ": field '" + r.name + "': bad values from Open3D");
    if (c.find(r.name) >= 0) throw Error(path + ": field '" + r.name + "' appears twice");
    c.columns.push_back(CloudColumn{std::move(r.name), r.type, std::move(r.values)});
  }
  return c;
}

CloudRoles cloud_roles(const CloudData& c, const std::string& path) {
  CloudRoles r;
  const char* pn[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) r.position[k] = c.find(pn[k]);
  if (r.position[0] < 0 || r.position[1] < 0 || r.position[2] < 0) throw Error(path + ": the cloud has no positions (vertex properties x, y, z)");
  const uint8_t pt = c.columns[size_t(r.position[0])].type;
  for (int k = 0; k < 3; ++k)
    if (c.columns[size_t(r.position[k])].type != pt || (pt != kFloat32 && pt != kFloat64))
      throw Error(path + ": positions x, y, z must be all float or all double (they are " + ply_type_name(c.columns[size_t(r.position[0])].type) + ", " +
                  ply_type_name(c.columns[size_t(r.position[1])].type) + ", " + ply_type_name(c.columns[size_t(r.position[2])].type) + ")");
  static const char* const kNormalNames[2][3] = {{"nx", "ny", "nz"}, {"normal_x", "normal_y", "normal_z"}};
  for (const auto& names : kNormalNames) {
    int n[3];
    for (int k = 0; k < 3; ++k) n[k] = c.find(names[k]);
    if (n[0] < 0 && n[1] < 0 && n[2] < 0) continue;
    if (n[0] < 0 || n[1] < 0 || n[2] < 0) throw Error(path + ": the cloud has only some of the normal properties " + names[0] + ", " + names[1] + ", " + names[2]);
    const uint8_t nt = c.columns[size_t(n[0])].type;
    for (int k = 0; k < 3; ++k)
      if (c.columns[size_t(n[k])].type != nt || (nt != kFloat32 && nt != kFloat64))
        throw Error(path + ": normals " + names[0] + ", " + names[1] + ", " + names[2] + " must be all float or all double");
    for (int k = 0; k < 3; ++k) r.normal[k] = n[k];
    break;
  }
  return r;
}

std::vector<float> cloud_normals(const CloudData& c, const CloudRoles& r) {
  std::vector<float> n(size_t(c.count) * 3);
  for (int k = 0; k < 3; ++k) {
    const CloudColumn& col = c.columns[size_t(r.normal[k])];
    for (size_t i = 0; i < size_t(c.count); ++i) {
      if (col.type == kFloat32) {
        std::memcpy(&n[3 * i + size_t(k)], col.values.data() + 4 * i, 4);
      } else {
        double d;
        std::memcpy(&d, col.values.data() + 8 * i, 8);
        n[3 * i + size_t(k)] = float(d);
      }
    }
  }
  return n;
}

void estimate_cloud_normals(CloudData& c, const CloudRoles& r, int k, const std::string& path) {
  std::vector<double> pos(size_t(c.count) * 3);
  for (int a = 0; a < 3; ++a) {
    const CloudColumn& col = c.columns[size_t(r.position[a])];
    for (size_t i = 0; i < size_t(c.count); ++i) {
      if (col.type == kFloat32) {
        float f;
        std::memcpy(&f, col.values.data() + 4 * i, 4);
        pos[3 * i + size_t(a)] = f;
      } else {
        std::memcpy(&pos[3 * i + size_t(a)], col.values.data() + 8 * i, 8);
      }
    }
  }
  std::vector<double> normals;
  std::string why;
  const CloudFormatsApi& api = cloud_formats(path);
  if (!api.estimate_normals(pos, k, normals, why)) throw Error(path + ": cannot estimate normals: " + why);
  const char* nn[3] = {"nx", "ny", "nz"};
  for (int a = 0; a < 3; ++a) {
    if (c.find(nn[a]) >= 0) throw Error(path + ": already has a property named " + nn[a]);
    CloudColumn col;
    col.name = nn[a];
    col.type = kFloat32;
    col.values.resize(size_t(c.count) * 4);
    for (size_t i = 0; i < size_t(c.count); ++i) {
      const float f = float(normals[3 * i + size_t(a)]);
      std::memcpy(col.values.data() + 4 * i, &f, 4);
    }
    c.columns.push_back(std::move(col));
  }
}

}  // namespace uvc::io
