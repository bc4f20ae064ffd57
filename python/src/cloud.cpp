// uvcodec._core's clouds (layout 2; uvc.h, "Clouds (layout 2)"): positions, normals, named
// per-point properties and faces in, the bytes of a cloud file out, and back. uvcodec/__init__.py
// converts the array-likes and builds the dict; the arrays are checked here and read in place.
#include "core.hpp"

#include <cstring>
#include <memory>
#include <string>
#include <vector>

using namespace uvcodec_py;

namespace {

// uvc_scalar_type by index: numpy's names, and the PLY names `uvc stat` prints.
const char* dtype_name(uint32_t t) {
  static const char* n[8] = {"int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  return t < 8 ? n[t] : "unknown";
}
const char* ply_name(uint32_t t) {
  static const char* n[8] = {"char", "uchar", "short", "ushort", "int", "uint", "float", "double"};
  return t < 8 ? n[t] : "?";
}

// The uvc_scalar_type of a native array's dtype; -1 for a dtype that is none.
int scalar_type_of(const py::array& a) {
  for (uint32_t t = 0; t < 8; ++t)
    if (a.dtype().equal(py::dtype(dtype_name(t)))) return int(t);
  return -1;
}

// A C-contiguous array of the given shape (n rows of `columns`, or (n,) when columns is 0).
void check_packed(const py::array& a, size_t n, py::ssize_t columns, const std::string& what) {
  const bool shape = columns ? a.ndim() == 2 && a.shape(1) == columns : a.ndim() == 1;
  if (!shape || size_t(a.shape(0)) != n || !(a.flags() & py::array::c_style))
    raise(UVC_ERROR_ARGUMENT, what + " must be a contiguous array of shape (" + std::to_string(n) + (columns ? ", " + std::to_string(columns) : std::string(",")) + ")");
}

const uint32_t* uint32s_of(const py::object& o, const std::string& what) {
  const py::array a = py::reinterpret_borrow<py::array>(o);
  if (!py::isinstance<py::array_t<uint32_t>>(o) || a.ndim() != 1 || !(a.flags() & py::array::c_style))
    raise(UVC_ERROR_ARGUMENT, what + " must be a contiguous uint32 array");
  return static_cast<const uint32_t*>(a.data());
}

struct FreeFile {
  void operator()(void* p) const { uvc_free(p); }
};

// properties: a list of (name, 1-D array) in column order; options: the dict uvcodec.encode_cloud builds.
py::bytes encode_cloud(const py::array& positions, const py::array& normals, const py::list& properties, const py::dict& options,
                       const py::object& order) {
  uvc_cloud c;
  uvc_cloud_init(&c);
  const int pt = scalar_type_of(positions);
  if (pt != UVC_SCALAR_FLOAT32 && pt != UVC_SCALAR_FLOAT64) raise(UVC_ERROR_ARGUMENT, "positions must be float32 or float64");
  if (positions.ndim() != 2) raise(UVC_ERROR_ARGUMENT, "positions must have shape (N, 3)");
  const size_t n = size_t(positions.shape(0));
  check_packed(positions, n, 3, "positions");
  if (!py::isinstance<py::array_t<float>>(normals)) raise(UVC_ERROR_ARGUMENT, "normals must be float32");
  check_packed(normals, n, 3, "normals");
  c.count = n;
  c.position_type = uint32_t(pt);
  c.positions = positions.data();
  c.normals = static_cast<const float*>(normals.data());
  c.normal_type = options["normal_type"].cast<uint32_t>();
  if (properties.size() > 65535) raise(UVC_ERROR_ARGUMENT, "at most 65535 attributes");
  std::vector<std::string> names;
  std::vector<uvc_cloud_property> props;
  names.reserve(properties.size());  // no reallocation: props keep pointers to the names
  for (const py::handle item : properties) {
    const py::tuple t = py::reinterpret_borrow<py::tuple>(item);
    names.push_back(t[0].cast<std::string>());
    if (names.back().find('\0') != std::string::npos) raise(UVC_ERROR_ARGUMENT, "attribute names cannot hold a NUL");
    const py::array a = py::reinterpret_borrow<py::array>(t[1]);
    const int type = scalar_type_of(a);
    if (type < 0) raise(UVC_ERROR_ARGUMENT, "attribute '" + names.back() + "': not a PLY scalar type");
    check_packed(a, n, 0, "attribute '" + names.back() + "'");
    props.push_back({names.back().c_str(), uint32_t(type), 0, a.data()});
  }
  c.properties = props.data();
  c.property_count = uint32_t(props.size());
  const py::object sizes = options["face_sizes"];
  if (!sizes.is_none()) {
    c.face_sizes = uint32s_of(sizes, "face sizes");
    c.face_count = uint64_t(py::len(sizes));
    c.face_indices = uint32s_of(options["face_indices"], "face indices");
    c.face_size_type = options["face_size_type"].cast<uint32_t>();
    c.face_index_type = options["face_index_type"].cast<uint32_t>();
    uint64_t sum = 0;  // the library reads this many indices
    for (uint64_t f = 0; f < c.face_count; ++f) sum += c.face_sizes[f];
    if (sum != uint64_t(py::len(options["face_indices"]))) raise(UVC_ERROR_ARGUMENT, "the face sizes do not add up to the face indices");
  }
  const py::object comments_obj = options["comments"];
  std::string comments = comments_obj.is_none() ? std::string() : comments_obj.cast<std::string>();
  if (comments.find('\0') != std::string::npos) raise(UVC_ERROR_ARGUMENT, "the comments cannot hold a NUL");
  c.comments = comments.empty() ? nullptr : comments.c_str();
  uvc_cloud_params p;
  uvc_cloud_params_init(&p);
  p.keep_order = options["keep_order"].cast<bool>() ? 1 : 0;
  p.threads = effective_threads(options["threads"].cast<uint32_t>());
  p.max_error_deg = options["max_error"].cast<double>();
  p.position_error = options["position_error"].cast<double>();
  uint32_t* ord = nullptr;
  if (!order.is_none()) {
    py::array a = py::reinterpret_borrow<py::array>(order);
    if (!py::isinstance<py::array_t<uint32_t>>(order) || a.ndim() != 1 || size_t(a.shape(0)) != n || !(a.flags() & py::array::c_style) || !a.writeable())
      raise(UVC_ERROR_ARGUMENT, "the order must be a writable contiguous uint32 array of one entry per point");
    ord = static_cast<uint32_t*>(a.mutable_data());
  }
  void* out = nullptr;
  size_t size = 0;
  uvc_status st;
  uvc_code code;
  {
    CCall call;
    code = uvc_cloud_encode(&c, &p, &out, &size, ord, &st);
  }
  const std::unique_ptr<void, FreeFile> file(out);
  check(code, st);
  return py::bytes(static_cast<const char*>(out), size);
}

// The description and every property's, in one read of the file (uvc_cloud_inspect_with_params),
// under the output limit max_count (0: none).
struct CloudDesc {
  uvc_cloud_info info;
  std::vector<uvc_cloud_property_info> props;
};

CloudDesc inspect_cloud(const Bytes& src, uint64_t max_count) {
  CloudDesc c;
  c.info.struct_size = sizeof c.info;
  uvc_decode_params dp;
  uvc_decode_params_init(&dp);
  dp.max_count = max_count;
  uvc_status st;
  uvc_code code;
  c.props.resize(16);  // most clouds have a few properties: one call; more take a second
  for (int attempt = 0; attempt < 2; ++attempt) {
    for (uvc_cloud_property_info& p : c.props) p.struct_size = sizeof p;
    {
      CCall call;
      ThreadCount t(0);
      code = uvc_cloud_inspect_with_params(src.data, src.size, &dp, &c.info, c.props.data(), uint32_t(c.props.size()), &st);
    }
    check(code, st);
    if (c.info.property_count <= c.props.size()) break;
    c.props.resize(c.info.property_count);
  }
  c.props.resize(c.info.property_count);
  return c;
}

// (positions (N, 3) of the file's type, normals (N, 3) float32, [(name, values (N,))] in column
// order, face sizes and indices (uint32) or None), all in the file's stored order.
py::tuple decode_cloud(const py::array& data, uint32_t threads, uint64_t max_count) {
  const Bytes src = bytes_of(data);
  const CloudDesc desc = inspect_cloud(src, max_count);
  const uvc_cloud_info& info = desc.info;
  const std::vector<uvc_cloud_property_info>& pinfo = desc.props;
  const py::ssize_t n = py::ssize_t(info.count);
  py::array positions(py::dtype(dtype_name(info.position_type)), {n, py::ssize_t(3)});
  py::array_t<float> normals({n, py::ssize_t(3)});
  py::list props;
  std::vector<uvc_cloud_property> out_props(pinfo.size());
  for (size_t i = 0; i < pinfo.size(); ++i) {
    py::array a(py::dtype(dtype_name(pinfo[i].type)), py::array::ShapeContainer{n});
    out_props[i] = {nullptr, pinfo[i].type, pinfo[i].column, a.mutable_data()};
    props.append(py::make_tuple(std::string(pinfo[i].name), a));
  }
  py::object sizes = py::none(), indices = py::none();
  uvc_cloud_out o{};
  o.struct_size = sizeof o;
  o.threads = effective_threads(threads);
  o.positions = positions.mutable_data();
  o.normals = normals.mutable_data();
  o.properties = out_props.data();
  o.property_count = uint32_t(out_props.size());
  if (info.face_count) {
    py::array_t<uint32_t> s({py::ssize_t(info.face_count)}), x({py::ssize_t(info.face_index_count)});
    o.face_sizes = s.mutable_data();
    o.face_indices = x.mutable_data();
    sizes = s;
    indices = x;
  }
  uvc_status st;
  uvc_code code;
  {
    CCall call;
    uvc_decode_params dp;
    uvc_decode_params_init(&dp);
    dp.threads = o.threads;
    dp.max_count = max_count;
    code = uvc_cloud_decode_with_params(src.data, src.size, &o, &dp, &st);
  }
  check(code, st);
  return py::make_tuple(positions, normals, props, sizes, indices);
}

std::string cloud_comments(const Bytes& src, const uvc_cloud_info& info) {
  if (!info.comments_bytes) return {};
  std::string text(size_t(info.comments_bytes) + 1, '\0');
  uvc_cloud_out o{};
  o.struct_size = sizeof o;
  o.comments = &text[0];
  uvc_status st;
  uvc_code code;
  {
    CCall call;
    code = uvc_cloud_decode(src.data, src.size, &o, &st);
  }
  check(code, st);
  text.resize(size_t(info.comments_bytes));
  return text;
}

}  // namespace

namespace uvcodec_py {

// `uvc stat --json` of a cloud file ("file" aside), then "cloud": the columns, the attributes'
// types, the faces' list types and the comments.
py::dict cloud_info(const Bytes& src, const uvc_info& i) {
  const CloudDesc desc = inspect_cloud(src, 0);
  const uvc_cloud_info& info = desc.info;
  const std::vector<uvc_cloud_property_info>& pinfo = desc.props;
  const double n = info.count ? double(info.count) : 1.0;
  py::dict j;
  j["format_version"] = format_version(i);
  j["layout"] = name_or_unknown(uvc_layout_name(i.layout));
  j["codec"] = name_or_unknown(uvc_codec_name(i.codec));
  j["count"] = info.count;
  j["invalid_count"] = info.invalid_count;
  j["order"] = info.keep_order ? "input" : "coding";
  j["position_type"] = ply_name(info.position_type);
  j["properties"] = info.property_count;
  j["faces"] = info.face_count;
  j["file_bytes"] = i.file_size;
  j["bits_per_vector"] = i.bits_per_vector;
  j["bits_per_normal"] = double(info.normals_bytes) * 8 / n;
  j["bits_per_position"] = double(info.positions_bytes) * 8 / n;
  j["declared_max_error_deg"] = info.max_error_deg;
  j["max_error_deg"] = info.max_error_deg;
  j["requested_max_error_deg"] = info.requested_max_error_deg;
  j["position_error"] = info.requested_position_error;
  j["max_position_error"] = info.max_position_error;
  py::dict streams;
  streams["positions"] = info.positions_bytes;
  streams["normals"] = info.normals_bytes;
  for (const uvc_cloud_property_info& p : pinfo) {
    const std::string name = streams.contains(p.name) ? std::string("property:") + p.name : std::string(p.name);
    streams[py::str(name)] = p.bytes;
  }
  if (info.face_count) streams[streams.contains("faces") ? "mesh:faces" : "faces"] = info.faces_bytes;
  j["streams"] = streams;
  py::dict e;
  py::list columns(6 + pinfo.size()), attributes;
  for (int k = 0; k < 3; ++k) {
    columns[info.position_columns[k]] = std::string(info.position_names[k], strnlen(info.position_names[k], 16));
    columns[info.normal_columns[k]] = std::string(info.normal_names[k], strnlen(info.normal_names[k], 16));
  }
  for (const uvc_cloud_property_info& p : pinfo) {
    columns[p.column] = std::string(p.name);
    py::dict a;
    a["name"] = std::string(p.name);
    a["dtype"] = dtype_name(p.type);
    a["column"] = p.column;
    attributes.append(a);
  }
  e["position_dtype"] = dtype_name(info.position_type);
  e["normal_dtype"] = dtype_name(info.normal_type);
  e["columns"] = columns;
  e["attributes"] = attributes;
  e["face_index_count"] = info.face_index_count;
  e["face_property"] = std::string(info.face_property);
  e["face_size_dtype"] = dtype_name(info.face_size_type);
  e["face_index_dtype"] = dtype_name(info.face_index_type);
  const std::string text = cloud_comments(src, info);
  // Bytes that are not UTF-8 survive as surrogates: encode_cloud writes them back ("surrogateescape").
  PyObject* comments = PyUnicode_DecodeUTF8(text.data(), Py_ssize_t(text.size()), "surrogateescape");
  if (!comments) throw py::error_already_set();
  e["comments"] = py::reinterpret_steal<py::str>(comments);
  j["cloud"] = e;
  return j;
}

void bind_clouds(py::module_& m) {
  py::dict types;
  for (uint32_t t = 0; t < 8; ++t) types[dtype_name(t)] = t;
  m.attr("SCALAR_TYPES") = types;
  m.def("encode_cloud", &encode_cloud, py::arg("positions"), py::arg("normals"), py::arg("attributes"), py::arg("options"),
        py::arg("order").none(true));
  m.def("decode_cloud", &decode_cloud, py::arg("data"), py::arg("threads"), py::arg("max_count"));
}

}  // namespace uvcodec_py
