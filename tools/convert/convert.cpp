// uvc::convert (include/uvc/convert.hpp): the installed face of the converters. Each function
// maps its public types onto the converters' own (image_io, cloud_data, cloud_codec) and turns
// their io::Error into convert::Error; the rules themselves live there.
#include <uvc/convert.hpp>

#include "cloud_codec.hpp"
#include "cloud_data.hpp"
#include "image_io.hpp"
#include "vector_io.hpp"

#include <uvc/uvc.h>

#include <cmath>
#include <cstring>
#include <new>

namespace uvc::convert {

namespace {

template <class F>
auto guarded(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const io::Error& e) {
    throw Error(e.what());
  } catch (const std::bad_alloc&) {
    throw Error("out of memory");
  }
}

io::PixelType io_type(PixelType t) {
  switch (t) {
    case PixelType::uint8: return io::PixelType::uint8;
    case PixelType::uint16: return io::PixelType::uint16;
    case PixelType::half: return io::PixelType::half;
    case PixelType::float32: return io::PixelType::float32;
    default: return io::PixelType::unknown;
  }
}

// Wider integer and signed pixels are read as float components (image_io.hpp).
PixelType public_type(io::PixelType t) {
  switch (t) {
    case io::PixelType::uint8: return PixelType::uint8;
    case io::PixelType::uint16: return PixelType::uint16;
    case io::PixelType::half: return PixelType::half;
    case io::PixelType::unknown: return PixelType::unknown;
    default: return PixelType::float32;
  }
}

io::ImageLayout layout_of(const NormalImage& m) {
  io::ImageLayout l;
  io::copy_windows(l, m);
  l.type = io_type(m.type);
  l.format = m.format;
  l.channels = m.channels;
  return l;
}

void check_arrays(const NormalImage& m, const std::string& what) {
  if (m.width <= 0 || m.height <= 0) throw Error(what + ": the image has no pixels (" + std::to_string(m.width) + "x" + std::to_string(m.height) + ")");
  if (m.xyz.size() != 3 * m.pixels() || m.valid.size() != m.pixels())
    throw Error(what + ": xyz must hold 3 floats and valid 1 byte per pixel of the " + std::to_string(m.width) + "x" + std::to_string(m.height) + " image");
}

// Cloud <-> io::CloudData: the same fields, the scalar types as an enum or a byte.
template <class To, class From>
To copy_cloud(const From& c) {
  To d;
  d.count = c.count;
  for (const auto& col : c.columns) {
    d.columns.emplace_back();
    d.columns.back().name = col.name;
    d.columns.back().type = decltype(d.columns.back().type)(col.type);
    d.columns.back().values = col.values;
  }
  d.has_faces = c.has_faces;
  d.face_sizes = c.face_sizes;
  d.face_indices = c.face_indices;
  d.face_size_type = decltype(d.face_size_type)(c.face_size_type);
  d.face_index_type = decltype(d.face_index_type)(c.face_index_type);
  d.face_property = c.face_property;
  d.comments = c.comments;
  d.comment_places = c.comment_places;
  d.format = c.format;
  return d;
}

void check_cloud(const Cloud& c, const std::string& what) {
  for (const Column& col : c.columns) {
    if (uint8_t(col.type) > uint8_t(Scalar::float64)) throw Error(what + ": column '" + col.name + "' has no scalar type");
    if (col.values.size() != size_t(c.count) * scalar_size(col.type))
      throw Error(what + ": column '" + col.name + "' holds " + std::to_string(col.values.size()) + " bytes, not count * " + std::to_string(scalar_size(col.type)));
  }
  if (c.has_faces) {
    uint64_t total = 0;
    for (uint32_t s : c.face_sizes) total += s;
    if (total != c.face_indices.size()) throw Error(what + ": face_sizes add up to " + std::to_string(total) + " indices, face_indices holds " + std::to_string(c.face_indices.size()));
  }
}

}  // namespace

size_t scalar_size(Scalar t) { return io::scalar_bytes(uint8_t(t)); }

int Cloud::find(const std::string& name) const {
  for (size_t i = 0; i < columns.size(); ++i)
    if (columns[i].name == name) return int(i);
  return -1;
}

NormalImage read_normal_image(const std::string& path, const ImageOptions& options) {
  return guarded([&] {
    io::ImageOptions o;
    o.channels = options.channels;
    o.reconstruct_z = options.reconstruct_z;
    o.flip_y = options.flip_y;
    io::NormalImage src = io::read_normal_image(path, o);
    const io::ImageLayout& l = src.layout;
    NormalImage m;
    io::copy_windows(m, l);
    m.type = public_type(l.type);
    m.format = l.format;
    m.channels = l.channels;
    m.flip_y = options.flip_y;
    m.xyz = std::move(src.xyz);
    m.valid.resize(src.state.size());
    for (size_t p = 0; p < src.state.size(); ++p) m.valid[p] = src.state[p] == io::kPixelNormal ? 1 : 0;
    return m;
  });
}

void write_normal_image(const std::string& path, const NormalImage& image, PixelType type) {
  guarded([&] {
    check_arrays(image, path);
    const io::ImageLayout l = layout_of(image);
    std::vector<uint8_t> state(image.pixels());
    for (size_t p = 0; p < state.size(); ++p) state[p] = image.valid[p] ? io::kPixelNormal : io::kPixelZero;
    const io::PixelType t = io::output_pixel_type(path, io_type(type), l.type);
    io::write_normal_image(path, l, image.xyz.data(), state.data(), t, image.flip_y);
  });
}

Cloud read_cloud(const std::string& path) {
  return guarded([&] { return copy_cloud<Cloud>(io::read_cloud_data(path)); });
}

void write_cloud(const std::string& path, const Cloud& cloud, PlyEncoding encoding) {
  guarded([&] {
    const bool pcd = io::ends_with(path, ".pcd");
    if (!pcd && !io::ends_with(path, ".ply")) throw Error(path + ": clouds are written as .ply or .pcd");
    check_cloud(cloud, path);
    const bool ascii = encoding == PlyEncoding::ascii || (encoding == PlyEncoding::like_source && cloud.format == "ascii");
    const io::CloudData d = copy_cloud<io::CloudData>(cloud);
    const std::vector<uint8_t> bytes = pcd ? io::pcd_cloud_bytes(d, path) : io::ply_cloud_bytes(d, ascii);
    io::write_file_atomic(path, bytes.data(), bytes.size());
  });
}

std::vector<uint8_t> encode_image(const NormalImage& image, const EncodeOptions& options) {
  return guarded([&] {
    const std::string what = "image (" + (image.format.empty() ? std::string("in memory") : image.format) + ")";
    check_arrays(image, what);
    if (image.channels.size() == 2) throw Error(what + ": a two-channel (reconstruct_z) map is stored as a set of vectors (uvc_encode)");
    uvc_image_desc d;
    uvc_image_desc_init(&d);
    const bool codes = image.type == PixelType::uint8 || image.type == PixelType::uint16;
    d.pixel_type = image.type == PixelType::uint8 ? UVC_PIXEL_U8 : image.type == PixelType::uint16 ? UVC_PIXEL_U16 : UVC_PIXEL_F32;
    io::copy_windows(d, image);
    d.space = codes ? UVC_SPACE_TANGENT : UVC_SPACE_UNKNOWN;
    d.flags = image.flip_y ? UVC_IMAGE_FLIP_Y : 0;
    for (size_t k = 0; k < 3 && k < image.channels.size(); ++k) {
      if (image.channels[k].size() >= UVC_IMAGE_NAME_MAX) throw Error(what + ": channel name '" + image.channels[k] + "' is longer than 63 bytes");
      std::memcpy(d.channels[k], image.channels[k].c_str(), image.channels[k].size() + 1);
    }
    const size_t n = image.pixels();
    std::vector<float> f32;
    std::vector<uint16_t> u16;
    std::vector<uint8_t> u8;
    const void* values = image.xyz.data();
    size_t stride = 12;
    if (codes) {  // the codes back from n = 2 v / M - 1 (exact: the float's error is far below 1 / (2 M))
      const double m = image.type == PixelType::uint8 ? 255.0 : 65535.0;
      auto code = [&](size_t i) {
        const float v = image.xyz[i];
        return std::isfinite(v) ? std::fmin(m, std::fmax(0.0, std::nearbyint((double(v) + 1.0) * 0.5 * m))) : 0.0;
      };
      if (image.type == PixelType::uint8) {
        u8.resize(3 * n);
        for (size_t i = 0; i < 3 * n; ++i) u8[i] = uint8_t(code(i));
        values = u8.data();
        stride = 3;
      } else {
        u16.resize(3 * n);
        for (size_t i = 0; i < 3 * n; ++i) u16[i] = uint16_t(code(i));
        values = u16.data();
        stride = 6;
      }
    }
    uvc_image_params p;
    uvc_image_params_init(&p);
    p.lossless = options.lossless ? 1 : 0;
    p.max_error_deg = options.max_error_deg;
    p.threads = uint32_t(options.threads < 0 ? 0 : options.threads);
    std::vector<uint8_t> out(n * stride + 65536);
    size_t written = 0;
    uvc_status st;
    uvc_code rc = UVC_OK;
    for (int attempt = 0; attempt < 2; ++attempt) {
      rc = uvc_image_encode(&d, values, stride, 0, image.valid.data(), &p, nullptr, 0, out.data(), out.size(), &written, &st);
      if (rc != UVC_ERROR_BUFFER_TOO_SMALL) break;
      out.resize(written);
    }
    if (rc != UVC_OK) throw Error(what + ": " + st.message);
    out.resize(written);
    return out;
  });
}

NormalImage decode_image(const std::vector<uint8_t>& bytes, const std::string& name, int threads) {
  return guarded([&] {
    uvc_image_desc d;
    uvc_image_desc_init(&d);
    uvc_status st;
    if (uvc_image_inspect(bytes.data(), bytes.size(), &d, nullptr, 0, nullptr, &st) != UVC_OK) throw Error(name + ": " + st.message);
    NormalImage m;
    io::copy_windows(m, d);
    m.type = d.pixel_type == UVC_PIXEL_U8 ? PixelType::uint8 : d.pixel_type == UVC_PIXEL_U16 ? PixelType::uint16 : d.pixel_type == UVC_PIXEL_F16 ? PixelType::half : PixelType::float32;
    m.flip_y = (d.flags & UVC_IMAGE_FLIP_Y) != 0;
    for (int k = 0; k < 3; ++k) m.channels.emplace_back(d.channels[k]);
    const size_t n = m.pixels();
    m.xyz.resize(3 * n);
    m.valid.resize(n);
    if (uvc_image_decode(bytes.data(), bytes.size(), m.xyz.data(), nullptr, m.valid.data(), n, uint32_t(threads < 0 ? 0 : threads), &st) != UVC_OK)
      throw Error(name + ": " + st.message);
    return m;
  });
}

std::vector<uint8_t> encode_cloud(const Cloud& cloud, const EncodeOptions& options) {
  return guarded([&] {
    const std::string what = "cloud (" + (cloud.format.empty() ? std::string("in memory") : cloud.format) + ")";
    check_cloud(cloud, what);
    const io::CloudData d = copy_cloud<io::CloudData>(cloud);
    const io::CloudRoles r = io::cloud_roles(d, what);
    if (r.normal[0] < 0) throw Error(what + ": the cloud has no normals (columns nx, ny, nz or normal_x, normal_y, normal_z)");
    uvc_cloud_params p;
    uvc_cloud_params_init(&p);
    p.max_error_deg = options.max_error_deg;
    p.position_error = options.position_error;
    p.keep_order = options.keep_order ? 1 : 0;
    p.threads = uint32_t(options.threads < 0 ? 0 : options.threads);
    return io::encode_cloud(d, r, p, what);
  });
}

Cloud decode_cloud(const std::vector<uint8_t>& bytes, const std::string& name, int threads) {
  return guarded([&] { return copy_cloud<Cloud>(io::decode_cloud(bytes, name, threads < 0 ? 0 : threads, 0).data); });
}

std::vector<uint8_t> read_file(const std::string& path) {
  return guarded([&] { return io::read_file(path); });
}

void write_file(const std::string& path, const std::vector<uint8_t>& bytes) {
  guarded([&] { io::write_file_atomic(path, bytes.data(), bytes.size()); });
}

std::string format_support(const std::string& which) {
  return guarded([&] {
    if (which == "images") return io::image_formats_origin("image support");
    if (which == "clouds") return io::cloud_formats_origin("point-cloud support");
    throw Error("format_support: '" + which + "' is not \"images\" or \"clouds\"");
  });
}

}  // namespace uvc::convert
