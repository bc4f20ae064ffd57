// uvcodec._core's images (layout 1; uvc.h, "Images (layout 1)"): an (H, W, 3) array of one pixel
// type (or (H, W, 4) with alpha) and a mask in, the bytes of an image file out, and back.
// uvcodec/__init__.py converts the array-likes; the arrays are checked here and read in place.
#include "core.hpp"

#include <pybind11/stl.h>

#include <cstring>
#include <vector>

using namespace uvcodec_py;

namespace {

size_t value_size(uint32_t t) { return t == UVC_PIXEL_F32 ? 4 : t == UVC_PIXEL_U8 ? 1 : 2; }

// numpy's names of the pixel types, and `uvc stat`'s.
const char* dtype_name(uint32_t t) {
  static const char* n[4] = {"float32", "float16", "uint8", "uint16"};
  return t < 4 ? n[t] : "unknown";
}
const char* stat_type_name(uint32_t t) {
  static const char* n[4] = {"float", "half", "uint8", "uint16"};
  return t < 4 ? n[t] : "unknown";
}
const char* space_name(uint32_t s) { return s == UVC_SPACE_TANGENT ? "tangent" : s == UVC_SPACE_WORLD ? "world" : "unknown"; }

// The pixel array: components packed (a[..., :3] of a wider array is fine), pixels and rows any
// non-overlapping stride apart, the very dtype of `type`.
struct Pixels {
  const void* data;
  uint32_t width, height, components;
  size_t pixel_stride, row_stride;
};

Pixels pixels_of(const py::array& a, uint32_t type) {
  if (a.ndim() != 3 || (a.shape(2) != 3 && a.shape(2) != 4)) raise(UVC_ERROR_ARGUMENT, "normals must be an (H, W, 3) or (H, W, 4) array");
  if (!a.dtype().equal(py::dtype(dtype_name(type)))) raise(UVC_ERROR_ARGUMENT, std::string("normals must be a native ") + dtype_name(type) + " array");
  if (a.shape(0) < 1 || a.shape(1) < 1 || a.shape(0) > (1 << 24) || a.shape(1) > (1 << 24))
    raise(UVC_ERROR_ARGUMENT, "an image is 1 to 16777216 pixels wide and high");
  const py::ssize_t vb = py::ssize_t(value_size(type)), nc = a.shape(2), w = a.shape(1), h = a.shape(0);
  const py::ssize_t ps = w > 1 ? a.strides(1) : nc * vb, rs = h > 1 ? a.strides(0) : w * ps;
  const bool packed = a.strides(2) == vb && ps >= nc * vb && rs >= (w - 1) * ps + nc * vb && ps % vb == 0 && rs % vb == 0;
  if (!packed || reinterpret_cast<uintptr_t>(a.data()) % size_t(vb) != 0)
    raise(UVC_ERROR_ARGUMENT, "each pixel of the normals must hold its components packed, rows and pixels apart");
  return {a.data(), uint32_t(w), uint32_t(h), uint32_t(nc), size_t(ps), size_t(rs)};
}

void copy_name(char* dst, size_t capacity, const std::string& s, const char* what) {
  if (s.size() >= capacity || s.find('\0') != std::string::npos)
    raise(UVC_ERROR_ARGUMENT, std::string(what) + " '" + s + "' is longer than " + std::to_string(capacity - 1) + " bytes or holds a NUL");
  std::memcpy(dst, s.c_str(), s.size() + 1);
}

// The description from the options dict built by uvcodec.encode_image.
uvc_image_desc desc_from(const Pixels& px, uint32_t type, const py::dict& o) {
  uvc_image_desc d;
  uvc_image_desc_init(&d);
  d.width = px.width;
  d.height = px.height;
  d.pixel_type = type;
  d.alpha = px.components == 4 ? 1 : 0;
  d.x = o["x"].cast<int32_t>();
  d.y = o["y"].cast<int32_t>();
  d.full_x = o["full_x"].cast<int32_t>();
  d.full_y = o["full_y"].cast<int32_t>();
  d.full_width = o["full_width"].cast<uint32_t>();
  d.full_height = o["full_height"].cast<uint32_t>();
  d.space = o["space"].cast<uint32_t>();
  d.flags = o["flags"].cast<uint32_t>();
  d.part = o["part"].cast<uint32_t>();
  copy_name(d.layer, sizeof d.layer, o["layer"].cast<std::string>(), "the layer name");
  const py::object channels = o["channels"];  // None: the library's R, G, B (and A)
  if (!channels.is_none()) {
    const auto names = channels.cast<std::vector<std::string>>();
    if (names.size() != px.components)
      raise(UVC_ERROR_ARGUMENT, "channels must name " + std::to_string(px.components) + " channels, one per component");
    for (size_t k = 0; k < names.size(); ++k) copy_name(d.channels[k], sizeof d.channels[k], names[k], "the channel name");
  }
  return d;
}

py::bytes encode_image(const py::array& pixels, const py::object& mask, const py::dict& options) {
  const uint32_t type = options["pixel_type"].cast<uint32_t>();
  const Pixels px = pixels_of(pixels, type);
  const uvc_image_desc d = desc_from(px, type, options);
  const uint8_t* m = nullptr;
  if (!mask.is_none()) {
    const py::array a = py::reinterpret_borrow<py::array>(mask);
    if (!py::isinstance<py::array>(mask) || a.itemsize() != 1 || a.ndim() != 2 || a.shape(0) != py::ssize_t(px.height) ||
        a.shape(1) != py::ssize_t(px.width) || !(a.flags() & py::array::c_style))
      raise(UVC_ERROR_ARGUMENT, "the mask must be a contiguous (H, W) array of one byte per pixel");
    m = static_cast<const uint8_t*>(a.data());
  }
  uvc_image_params p;
  uvc_image_params_init(&p);
  p.lossless = options["lossless"].cast<bool>() ? 1 : 0;
  p.max_error_deg = options["max_error"].cast<double>();
  p.threads = effective_threads(options["threads"].cast<uint32_t>());
  p.tile_size = options["tile"].cast<uint32_t>();  // 0: the predictive codec
  p.bits = options["bits"].cast<uint32_t>();
  p.quantizer = options["quantizer"].cast<uint32_t>();
  p.format_minor = options["format_minor"].cast<uint32_t>();  // 0: the newest
  const py::object meta_obj = options["metadata"];
  const Bytes meta = meta_obj.is_none() ? Bytes{nullptr, 0} : bytes_of(meta_obj);
  // The raw pixels and some room, as the command line sizes it; the exact size on a second try.
  size_t capacity = size_t(px.width) * px.height * px.components * value_size(type) + meta.size + 65536;
  for (int attempt = 0;; ++attempt) {
    OutBytes out(capacity);
    size_t written = 0;
    uvc_status st;
    uvc_code code;
    {
      CCall call;
      code = uvc_image_encode(&d, px.data, px.pixel_stride, px.row_stride, m, &p, meta.data, meta.size, out.data(), capacity, &written, &st);
    }
    if (code == UVC_ERROR_BUFFER_TOO_SMALL && attempt == 0 && written > capacity) {
      capacity = written;
      continue;
    }
    check(code, st);
    return out.finish(written);
  }
}

// The file's description without decoding its stripes (uvc_image_describe), under the output
// limit max_count (0: none): all that sizing the arrays needs; the decode checks the rest.
uvc_image_desc describe_image(const Bytes& src, uint64_t max_count, std::vector<uint8_t>* metadata, size_t* metadata_size) {
  uvc_image_desc d;
  uvc_image_desc_init(&d);
  uvc_decode_params dp;
  uvc_decode_params_init(&dp);
  dp.max_count = max_count;
  uvc_status st;
  uvc_code code;
  {
    CCall call;
    code = uvc_image_describe(src.data, src.size, &dp, &d, metadata ? metadata->data() : nullptr, metadata ? metadata->size() : 0, metadata_size, &st);
  }
  check(code, st);
  return d;
}

// (the file's pixels: (H, W, 3 or 4) of its pixel type, or (H, W, 3) float32 with floats; the mask (H, W) bool).
py::tuple decode_image(const py::array& data, bool floats, uint32_t threads, uint64_t max_count) {
  const Bytes src = bytes_of(data);
  const uvc_image_desc d = describe_image(src, max_count, nullptr, nullptr);
  const py::ssize_t h = d.height, w = d.width, nc = floats ? 3 : 3 + d.alpha;
  py::array values(floats ? py::dtype::of<float>() : py::dtype(dtype_name(d.pixel_type)), {h, w, nc});
  py::array_t<bool> mask({h, w});
  static_assert(sizeof(bool) == 1, "the mask is written as one byte per pixel");
  uvc_status st;
  uvc_code code;
  {
    CCall call;
    void* v = values.mutable_data();
    uvc_decode_params dp;
    uvc_decode_params_init(&dp);
    dp.threads = effective_threads(threads);
    dp.max_count = max_count;
    code = uvc_image_decode_with_params(src.data, src.size, floats ? static_cast<float*>(v) : nullptr, floats ? nullptr : v,
                                        reinterpret_cast<uint8_t*>(mask.mutable_data()), size_t(h) * size_t(w), &dp, &st);
  }
  check(code, st);
  return py::make_tuple(values, mask);
}

// One tile of a tiled file (codec 4) alone: (values of the file's pixel type, or float32 with
// floats; its mask), each (h, w, ...) for the tile's own size (the last row and column of tiles
// may be smaller).
py::tuple decode_image_tile(const py::array& data, uint32_t tile_x, uint32_t tile_y, bool floats, uint64_t max_count) {
  const Bytes src = bytes_of(data);
  const uvc_image_desc d = describe_image(src, max_count, nullptr, nullptr);
  uvc_info i;
  i.struct_size = sizeof i;
  uvc_status st;
  check(uvc_inspect(src.data, src.size, &i, &st), st);
  if (i.codec != UVC_CODEC_IMAGE_TILES) raise(UVC_ERROR_UNSUPPORTED, "decode_image_tile: the file is an image file without tiles (use decode_image)");
  const uint64_t t = uint64_t(1) << i.window_bits;
  if (tile_x >= (d.width + t - 1) / t || tile_y >= (d.height + t - 1) / t)
    raise(UVC_ERROR_ARGUMENT, "decode_image_tile: tile (" + std::to_string(tile_x) + ", " + std::to_string(tile_y) + ") lies outside the image's " +
                                  std::to_string((d.width + t - 1) / t) + " x " + std::to_string((d.height + t - 1) / t) + " tiles");
  const py::ssize_t w = py::ssize_t(std::min<uint64_t>(t, d.width - tile_x * t)), h = py::ssize_t(std::min<uint64_t>(t, d.height - tile_y * t));
  const py::ssize_t nc = floats ? 3 : 3 + d.alpha;
  py::array values(floats ? py::dtype::of<float>() : py::dtype(dtype_name(d.pixel_type)), {h, w, nc});
  py::array_t<bool> mask({h, w});
  uvc_code code;
  {
    CCall call;
    void* v = values.mutable_data();
    code = uvc_image_decode_tile(src.data, src.size, tile_x, tile_y, floats ? static_cast<float*>(v) : nullptr, floats ? nullptr : v,
                                 reinterpret_cast<uint8_t*>(mask.mutable_data()), size_t(h) * size_t(w), &st);
  }
  check(code, st);
  return py::make_tuple(values, mask);
}

}  // namespace

namespace uvcodec_py {

// `uvc stat --json` of an image file ("file" aside), then "image": what encode_image's keywords
// set (the same names, so a file's description can be passed back) and what the file measured.
py::dict image_info(const Bytes& src, const uvc_info& i) {
  std::vector<uint8_t> meta(src.size);  // the metadata is a chunk of the file: never larger
  size_t meta_size = 0;
  const uvc_image_desc d = describe_image(src, 0, &meta, &meta_size);  // i: uvc_inspect has checked the file
  py::dict j;
  j["format_version"] = format_version(i);
  j["layout"] = name_or_unknown(uvc_layout_name(i.layout));
  j["codec"] = name_or_unknown(uvc_codec_name(i.codec));
  j["quantizer"] = name_or_unknown(uvc_quantizer_name(i.quantizer));
  j["count"] = i.count;
  j["invalid_count"] = i.invalid_count;
  j["width"] = d.width;
  j["height"] = d.height;
  j["data_window"] = py::list(py::make_tuple(d.x, d.y, d.width, d.height));  // JSON arrays
  j["display_window"] = py::list(py::make_tuple(d.full_x, d.full_y, d.full_width, d.full_height));
  j["pixel_type"] = stat_type_name(d.pixel_type);
  std::string channels;
  py::list names;
  for (uint32_t k = 0; k < 3 + d.alpha; ++k) {
    channels += std::string(k ? "," : "") + d.channels[k];
    names.append(std::string(d.channels[k]));
  }
  j["channels"] = channels;
  j["lossless"] = bool(d.lossless);
  j["file_bytes"] = i.file_size;
  j["bits_per_vector"] = i.bits_per_vector;
  j["bits_per_pixel"] = i.bits_per_vector;
  j["declared_max_error_deg"] = i.max_error_deg;
  j["max_error_deg"] = i.max_error_deg;
  if (i.codec == UVC_CODEC_IMAGE_TILES) {  // as uvc stat reports them
    j["tile_size"] = uint32_t(1) << i.window_bits;
    j["bits"] = i.bits;
  }
  py::dict e;
  e["dtype"] = dtype_name(d.pixel_type);
  e["space"] = space_name(d.space);
  e["flip_y"] = bool(d.flags & UVC_IMAGE_FLIP_Y);
  e["color_encoded"] = bool(d.flags & UVC_IMAGE_COLOR_ENCODED);
  e["channels"] = names;
  e["layer"] = std::string(d.layer);
  e["part"] = d.part;
  e["origin"] = py::make_tuple(d.x, d.y);
  e["display_window"] = py::make_tuple(d.full_x, d.full_y, d.full_width, d.full_height);
  e["metadata"] = py::bytes(reinterpret_cast<const char*>(meta.data()), meta_size);
  e["valid_count"] = d.valid_count;
  e["alpha"] = bool(d.alpha);
  e["alpha_value"] = d.alpha ? py::object(py::float_(d.alpha_value)) : py::object(py::none());
  e["background"] = d.background ? "per-pixel" : "constant";
  if (d.background) {
    e["background_value"] = py::none();
  } else {
    py::list b;
    for (uint32_t k = 0; k < 3 + d.alpha; ++k) b.append(d.background_value[k]);
    e["background_value"] = b;
  }
  j["image"] = e;
  return j;
}

void bind_images(py::module_& m) {
  py::dict types;
  for (uint32_t t = 0; t < 4; ++t) types[dtype_name(t)] = t;
  m.attr("PIXEL_TYPES") = types;
  py::dict spaces;
  spaces["unknown"] = int(UVC_SPACE_UNKNOWN);
  spaces["tangent"] = int(UVC_SPACE_TANGENT);
  spaces["world"] = int(UVC_SPACE_WORLD);
  m.attr("SPACES") = spaces;
  m.attr("IMAGE_FLIP_Y") = int(UVC_IMAGE_FLIP_Y);
  m.attr("IMAGE_COLOR_ENCODED") = int(UVC_IMAGE_COLOR_ENCODED);
  m.def("encode_image", &encode_image, py::arg("pixels"), py::arg("mask").none(true), py::arg("options"));
  m.def("decode_image", &decode_image, py::arg("data"), py::arg("floats"), py::arg("threads"), py::arg("max_count"));
  m.def("decode_image_tile", &decode_image_tile, py::arg("data"), py::arg("tile_x"), py::arg("tile_y"), py::arg("floats"), py::arg("max_count"));
}

}  // namespace uvcodec_py
