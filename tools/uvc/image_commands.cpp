#include "image_commands.hpp"
#include "report.hpp"

#include "heatmap.hpp"
#include "image_io.hpp"
#include "sources.hpp"
#include "vector_io.hpp"

#include <uvc/uvc.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>
#include <iostream>
#include <limits>

namespace uvc::tools {

namespace {

using io::Error;

// --- pixel types -----------------------------------------------------------------------------

uint32_t file_type_of(io::PixelType t) {
  switch (t) {
    case io::PixelType::uint8: return UVC_PIXEL_U8;
    case io::PixelType::uint16: return UVC_PIXEL_U16;
    case io::PixelType::half: return UVC_PIXEL_F16;
    default: return UVC_PIXEL_F32;  // float, and wider or signed integers read as float
  }
}

io::PixelType io_type_of(uint32_t t) {
  switch (t) {
    case UVC_PIXEL_U8: return io::PixelType::uint8;
    case UVC_PIXEL_U16: return io::PixelType::uint16;
    case UVC_PIXEL_F16: return io::PixelType::half;
    default: return io::PixelType::float32;
  }
}

bool is_code(uint32_t t) { return t == UVC_PIXEL_U8 || t == UVC_PIXEL_U16; }
double code_max(uint32_t t) { return t == UVC_PIXEL_U8 ? 255.0 : 65535.0; }
size_t value_size(uint32_t t) { return t == UVC_PIXEL_F32 ? 4 : t == UVC_PIXEL_U8 ? 1 : 2; }
const char* type_name(uint32_t t) { return io::pixel_type_name(io_type_of(t)); }

// IEEE half from and to float, by value (libuvc keeps its own conversions internal; the command
// line uses the public API only). NaN and infinity keep their sign and payload bits; finite values
// round to nearest, ties to even (nearbyint in the default rounding mode). The values read from a
// half channel convert exactly both ways.
uint16_t to_half(float f) {
  uint32_t x;
  std::memcpy(&x, &f, 4);
  const uint16_t sign = uint16_t((x >> 16) & 0x8000u);
  if ((x & 0x7f800000u) == 0x7f800000u) {  // NaN (its top payload bits; a NaN still) or infinity
    const uint32_t m = (x & 0x007fffffu) >> 13;
    return uint16_t(sign | 0x7c00u | ((x & 0x007fffffu) ? (m ? m : 0x200u) : 0u));
  }
  const double a = std::fabs(double(f));
  if (a >= 65520.0) return uint16_t(sign | 0x7c00u);  // rounds past the largest half
  if (a < std::ldexp(1.0, -14)) return uint16_t(sign | uint16_t(std::nearbyint(std::ldexp(a, 24))));  // subnormal (1024: the smallest normal)
  int e = 0;
  const double frac = std::frexp(a, &e);                                    // a = frac 2^e, frac in [0.5, 1)
  const uint32_t m = uint32_t(std::nearbyint(std::ldexp(frac, 11)));       // 1024 .. 2048 (2048: a carry)
  const uint32_t bits = (uint32_t(e + 14) << 10) + (m - 1024);             // the carry moves into the exponent
  return uint16_t(sign | bits);
}
float from_half(uint16_t h) {
  const uint32_t e = (h >> 10) & 0x1fu, m = h & 0x3ffu;
  float f;
  if (e == 31) {
    const uint32_t x = (uint32_t(h & 0x8000u) << 16) | 0x7f800000u | (m << 13);
    std::memcpy(&f, &x, 4);
    return f;
  }
  f = float(e == 0 ? std::ldexp(double(m), -24) : std::ldexp(double(m + 1024), int(e) - 25));
  return (h & 0x8000u) ? -f : f;
}

// One value of the file's pixel type from what OpenImageIO gave (codes scaled to [0, 1]), and back.
void put_value(uint8_t* o, double v, uint32_t t) {
  switch (t) {
    case UVC_PIXEL_U8: o[0] = uint8_t(std::nearbyint(std::min(1.0, std::max(0.0, v)) * 255.0)); break;
    case UVC_PIXEL_U16: {
      const uint16_t c = uint16_t(std::nearbyint(std::min(1.0, std::max(0.0, v)) * 65535.0));
      std::memcpy(o, &c, 2);
      break;
    }
    case UVC_PIXEL_F16: {
      const uint16_t h = to_half(float(v));
      std::memcpy(o, &h, 2);
      break;
    }
    default: {
      const float f = float(v);
      std::memcpy(o, &f, 4);
    }
  }
}
// The raw value: a code (0..M), or the float.
double get_value(const uint8_t* p, uint32_t t) {
  switch (t) {
    case UVC_PIXEL_U8: return p[0];
    case UVC_PIXEL_U16: {
      uint16_t c;
      std::memcpy(&c, p, 2);
      return c;
    }
    case UVC_PIXEL_F16: {
      uint16_t h;
      std::memcpy(&h, p, 2);
      return from_half(h);
    }
    default: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
  }
}
// A component of the normal from a stored value: n = 2 v / M - 1 for codes, the value itself else.
double component(const uint8_t* p, uint32_t t) {
  const double v = get_value(p, t);
  return is_code(t) ? 2.0 * v / code_max(t) - 1.0 : v;  // as the codec computes it
}
// The value that negates a component: M - v for codes, -v (the sign bit) for floats.
void negate_value(uint8_t* p, uint32_t t) {
  switch (t) {
    case UVC_PIXEL_U8: p[0] = uint8_t(255 - p[0]); break;
    case UVC_PIXEL_U16: {
      uint16_t c;
      std::memcpy(&c, p, 2);
      c = uint16_t(65535 - c);
      std::memcpy(p, &c, 2);
      break;
    }
    case UVC_PIXEL_F16: p[1] ^= 0x80; break;
    default: p[3] ^= 0x80;
  }
}

// The angle between a reference and a decoded value, degrees, computed as the encoder measures
// its bound (the reference normalized in double, atan of |a x b| / <a, b>), so that the largest of
// them equals the declared maximum bit for bit but for its 4e-12 headroom.
double angle_deg(double a[3], const double b[3]) {
  const double l = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  for (int k = 0; k < 3; ++k) a[k] /= l;
  const double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const double cx = a[1] * b[2] - b[1] * a[2], cy = a[2] * b[0] - b[2] * a[0], cz = a[0] * b[1] - b[0] * a[1];
  const double c = std::sqrt(cx * cx + cy * cy + cz * cz);
  return (d > 0 ? std::atan(c / d) : std::atan2(c, d)) * (180.0 / M_PI);  // 90 degrees or more: beyond any bound
}

// A colour-encoded float value, c = (n + 1) / 2 in the pixel type (half: rounded here, so that
// OpenImageIO writes it as given). What `uvc decode` writes and the encoder checks.
double colour_value(double n, uint32_t t) {
  const float c = float((n + 1.0) * 0.5);
  return t == UVC_PIXEL_F16 ? double(from_half(to_half(c))) : double(c);
}

// The normal a reader takes from what `uvc decode` writes of a pixel with a normal, in the file's
// own pixel type, from its stored values v (y-up; flip-y applied here, as decode does): the
// components, colour-decoded, or x and y with z reconstructed.
void written_normal(const uint8_t* stored, uint32_t t, uint32_t flags, bool reconstruct_z, double w[3]) {
  const size_t vb = value_size(t);
  uint8_t v[12];
  std::memcpy(v, stored, 3 * vb);
  if (flags & UVC_IMAGE_FLIP_Y) negate_value(v + vb, t);
  for (int k = 0; k < 3; ++k) {
    w[k] = component(v + size_t(k) * vb, t);
    if (flags & UVC_IMAGE_COLOR_ENCODED) w[k] = 2.0 * colour_value(w[k], t) - 1.0;
  }
  if (reconstruct_z) w[2] = std::sqrt(std::max(0.0, 1.0 - w[0] * w[0] - w[1] * w[1]));
}

// --- the source image as the image layout reads it ------------------------------------------

struct ImageInput {
  io::RawImage raw;
  uvc_image_desc desc;
  std::vector<uint8_t> values;  // components() values of desc.pixel_type per pixel
  std::vector<uint8_t> mask;    // 1: holds a normal
  size_t invalid = 0;
  std::vector<std::string> notes;  // what was picked, for -v
  int idx[4] = {-1, -1, -1, -1};   // the source channels of x, y, z (-1: reconstructed) and alpha
  bool reconstruct_z = false;
  int components() const { return 3 + int(desc.alpha); }
  // Whether what `uvc decode` writes differs from the stored components (colour, or x and y
  // alone), so that the encoder checks it (run_encode_image).
  bool written_differs() const { return reconstruct_z || (desc.flags & UVC_IMAGE_COLOR_ENCODED); }
};

std::string layer_of(const std::string& channel) {
  const size_t dot = channel.find_last_of('.');
  return dot == std::string::npos ? "" : channel.substr(0, dot);
}

void copy_name(char* dst, size_t cap, const std::string& s, const std::string& what) {
  if (s.empty() || s.size() >= cap) throw Error(what + ": the name '" + s + "' is empty or longer than " + std::to_string(cap - 1) + " bytes");
  std::memcpy(dst, s.data(), s.size());
  dst[s.size()] = 0;
}

// The source's normal at pixel p, in double, as the file holds it (y not flipped): codes
// 2 v / M - 1, colour 2c - 1, z reconstructed; false without one (image_io.hpp's rule: alpha 0,
// a component not finite, or, float images, all three 0; colour-encoded also c all 0).
bool source_normal(const ImageInput& in, size_t p, double v[3]) {
  const float* px = in.raw.pixels.data() + p * in.raw.channels.size();
  const uint32_t t = in.desc.pixel_type;
  if (in.idx[3] >= 0 && px[in.idx[3]] == 0.0f) return false;
  const bool colour = (in.desc.flags & UVC_IMAGE_COLOR_ENCODED) != 0;
  bool zero = true, black = true;
  for (int k = 0; k < 3; ++k) {
    if (in.idx[k] < 0) continue;
    const double c = px[in.idx[k]];
    v[k] = is_code(t) ? 2.0 * std::nearbyint(std::min(1.0, std::max(0.0, c)) * code_max(t)) / code_max(t) - 1.0 : colour ? 2.0 * c - 1.0 : c;
    if (!std::isfinite(v[k])) return false;
    zero = zero && v[k] == 0;
    black = black && c == 0;
  }
  if (in.reconstruct_z) return v[2] = std::sqrt(std::max(0.0, 1.0 - v[0] * v[0] - v[1] * v[1])), true;  // x = y = 0: the flat normal
  return is_code(t) || !(zero || (colour && black));
}

// Pixels without a normal keep their values as held (a reconstructed z: 0); the others hold the
// normal in the pixel type (as read, colour decoded, z reconstructed) and take the conventions
// (--flip-y) so that the codec sees y-up normals.
ImageInput read_image_input(const std::string& path, const io::ImageOptions& o) {
  ImageInput in;
  std::string part_note;
  in.raw = io::read_raw_image(path, o, &part_note);
  if (!part_note.empty()) in.notes.push_back(part_note);
  const io::RawImage& raw = in.raw;
  const io::ChannelChoice ch = io::choose_channels(raw.channels, o, path);
  in.reconstruct_z = ch.z < 0;
  const int* idx = in.idx;
  in.idx[0] = ch.x, in.idx[1] = ch.y, in.idx[2] = ch.z, in.idx[3] = ch.alpha;
  io::PixelType widest = io::PixelType::unknown;
  for (int k = 0; k < 3; ++k) {
    if (idx[k] < 0) continue;
    const io::PixelType t = size_t(idx[k]) < raw.channel_types.size() ? raw.channel_types[size_t(idx[k])] : raw.type;
    if (widest == io::PixelType::unknown || int(t) > int(widest)) widest = t;  // the enum runs from narrow to wide
  }
  uvc_image_desc& d = in.desc;
  uvc_image_desc_init(&d);
  d.pixel_type = file_type_of(widest);
  if (widest == io::PixelType::other_signed || widest == io::PixelType::other_unsigned)
    in.notes.push_back(std::string("its ") + io::pixel_type_name(widest) + " channels are stored as float");
  if (o.color_encoded && is_code(d.pixel_type))
    throw Error(path + ": --color-encoded is for float and half channels; " + type_name(d.pixel_type) + " codes are colour already");
  io::copy_windows(d, raw);
  d.space = is_code(d.pixel_type) || in.reconstruct_z ? UVC_SPACE_TANGENT : UVC_SPACE_UNKNOWN;
  d.flags = (o.flip_y ? UVC_IMAGE_FLIP_Y : 0) | (o.color_encoded ? UVC_IMAGE_COLOR_ENCODED : 0);
  d.part = uint32_t(raw.part);
  d.alpha = ch.alpha >= 0 ? 1 : 0;
  for (int k = 0; k < 3 + int(d.alpha); ++k) copy_name(d.channels[k], UVC_IMAGE_NAME_MAX, idx[k] < 0 ? std::string("(z)") : raw.channels[size_t(idx[k])], path);
  // The layer, or for a file of several parts the part's name (IMAG's layer field holds either).
  const std::string part_name = raw.parts.size() > 1 ? raw.parts[size_t(raw.part)].name : "";
  const std::string layer = part_name.empty() ? layer_of(raw.channels[size_t(ch.x)]) : part_name;
  if (layer.size() < UVC_IMAGE_LAYER_MAX) std::memcpy(d.layer, layer.c_str(), layer.size() + 1);

  const size_t n = size_t(raw.width) * size_t(raw.height), nc = raw.channels.size();
  const uint32_t t = d.pixel_type;
  const size_t vb = value_size(t);
  const bool store_normal = in.written_differs();  // the values read are not the normal's components
  size_t looks_colour = 0, looks_unit = 0;  // float pixels in [0, 1]: unit as 2c - 1, unit as they are
  auto fill = [&](int nb) {
    in.values.assign(n * size_t(nb) * vb, 0);
    in.mask.assign(n, 1);
    in.invalid = 0;
    looks_colour = looks_unit = 0;
    for (size_t p = 0; p < n; ++p) {
      const float* px = raw.pixels.data() + p * nc;
      uint8_t* o8 = in.values.data() + p * size_t(nb) * vb;
      // Codes: OpenImageIO gives v / M; floats as they are.
      for (int k = 0; k < nb; ++k)
        if (idx[k] >= 0) put_value(o8 + size_t(k) * vb, px[idx[k]], t);
      double v[3];
      if (!source_normal(in, p, v)) {
        in.mask[p] = 0;
        ++in.invalid;
        continue;
      }
      if (!is_code(t) && !o.color_encoded) {
        bool unit01 = true;
        for (int k = 0; k < 3; ++k) unit01 = unit01 && v[k] >= 0 && v[k] <= 1;
        const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        const double c0 = 2 * v[0] - 1, c1 = 2 * v[1] - 1, c2 = 2 * v[2] - 1;
        looks_unit += std::fabs(l - 1) < 0.01 ? 1 : 0;
        looks_colour += unit01 && std::fabs(std::sqrt(c0 * c0 + c1 * c1 + c2 * c2) - 1) < 0.01 ? 1 : 0;
      }
      for (int k = 0; k < 3 && store_normal; ++k)
        if (!is_code(t) || idx[k] < 0) put_value(o8 + size_t(k) * vb, is_code(t) ? (v[k] + 1.0) * 0.5 : v[k], t);
      if (o.flip_y) negate_value(o8 + vb, t);
    }
  };
  fill(3 + int(d.alpha));
  if (d.alpha) {  // a constant alpha over the pixels with a normal travels; any other is dropped
    const size_t step = 4 * vb;
    const uint8_t* first = nullptr;
    bool constant = true;
    for (size_t p = 0; p < n && constant; ++p)
      if (in.mask[p]) {
        const uint8_t* a = in.values.data() + p * step + 3 * vb;
        if (!first) first = a;
        else constant = std::memcmp(a, first, vb) == 0;
      }
    if (!constant) {
      std::fprintf(stderr, "uvc: warning: %s: alpha channel %s varies over the pixels with a normal: it is not stored (only the mask it makes)\n",
                   path.c_str(), d.channels[3]);
      // The mask stays alpha's (source_normal reads it); the values are read again without it.
      d.alpha = 0;
      d.channels[3][0] = 0;
      fill(3);
    }
  }
  const size_t valid = n - in.invalid;
  if (valid && looks_unit == 0 && looks_colour == valid)  // a hint, never a guess
    std::fprintf(stderr, "uvc: warning: %s: every normal lies in [0, 1] and is unit length as 2c - 1, none as it is: if the channels hold (n + 1) / 2, add --color-encoded\n",
                 path.c_str());
  return in;
}

// The file's description: checked in full (uvc_image_inspect) for stat; for a decode (limit not
// NULL), read without its stripes under the output limit (uvc_image_describe), since the decode
// checks every stripe before it writes anything.
uvc_image_desc inspect_image(const std::vector<uint8_t>& bytes, const std::string& file, std::vector<uint8_t>* meta,
                             const uvc_decode_params* limit = nullptr) {
  uvc_image_desc d;
  uvc_image_desc_init(&d);
  uvc_status st;
  size_t msize = 0;
  auto call = [&](void* m, size_t cap) {
    const uvc_code c = limit ? uvc_image_describe(bytes.data(), bytes.size(), limit, &d, m, cap, &msize, &st)
                             : uvc_image_inspect(bytes.data(), bytes.size(), &d, m, cap, &msize, &st);
    if (c == UVC_ERROR_LIMIT) throw Error(file + ": " + st.message + "; to decode it anyway, raise --max-count (0: no limit)");
    if (c != UVC_OK) throw Error(file + ": " + st.message);
  };
  call(nullptr, 0);
  if (meta) {
    meta->resize(msize);
    if (msize) call(meta->data(), msize);
  }
  return d;
}

// Leaves the elements of a resize uninitialized: the decoder writes every one of them or none,
// so a file that declares a large image and fails its decode touches no page of these arrays.
template <class T>
struct Uninitialized : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = Uninitialized<U>;
  };
  Uninitialized() = default;
  template <class U>
  Uninitialized(const Uninitialized<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
};

struct DecodedImage {
  std::vector<float, Uninitialized<float>> xyz;
  std::vector<uint8_t, Uninitialized<uint8_t>> values, mask;
};

DecodedImage decode_image(const std::vector<uint8_t>& bytes, const uvc_image_desc& d, int threads, const std::string& file,
                          uint64_t max_count = 0) {
  DecodedImage r;
  const size_t n = size_t(d.width) * d.height;
  try {
    r.xyz.resize(n * 3);
    r.values.resize(n * (3 + d.alpha) * value_size(d.pixel_type));
    r.mask.resize(n);
  } catch (const std::bad_alloc&) {
    throw Error(file + ": out of memory for the arrays of a " + std::to_string(d.width) + "x" + std::to_string(d.height) + " image");
  }
  uvc_status st;
  uvc_decode_params dp;
  uvc_decode_params_init(&dp);
  dp.threads = uint32_t(threads);
  dp.max_count = max_count;
  if (uvc_image_decode_with_params(bytes.data(), bytes.size(), r.xyz.data(), r.values.data(), r.mask.data(), n, &dp, &st) != UVC_OK)
    throw Error(file + ": " + st.message);
  return r;
}


std::string window_text(const uvc_image_desc& d) {
  std::string s = std::to_string(d.width) + "x" + std::to_string(d.height);
  if (d.x || d.y || d.full_width != d.width || d.full_height != d.height || d.full_x != d.x || d.full_y != d.y)
    s += " at " + std::to_string(d.x) + "," + std::to_string(d.y) + " (display " + std::to_string(d.full_width) + "x" + std::to_string(d.full_height) +
         " at " + std::to_string(d.full_x) + "," + std::to_string(d.full_y) + ")";
  return s;
}

std::string channels_text(const uvc_image_desc& d) {
  std::string s;
  for (uint32_t k = 0; k < 3 + d.alpha; ++k) s += std::string(k ? "," : "") + d.channels[k];
  return s;
}

std::string format_of_extension(const std::string& path) {
  std::string e = path.substr(path.find_last_of('.') == std::string::npos ? path.size() : path.find_last_of('.') + 1);
  for (char& c : e) c = char(std::tolower((unsigned char)c));
  if (e == "exr") return "openexr";
  if (e == "tif") return "tiff";
  return e;
}

void put32(std::vector<uint8_t>& o, size_t v) {
  for (int i = 0; i < 4; ++i) o.push_back(uint8_t(v >> (8 * i)));
}

}  // namespace

std::vector<uint8_t> pack_attributes(const std::vector<io::ImageAttribute>& attributes) {
  std::vector<uint8_t> o;
  put32(o, attributes.size());
  for (const io::ImageAttribute& a : attributes)
    for (const std::string* s : {&a.name, &a.type, &a.value}) {
      put32(o, s->size());
      o.insert(o.end(), s->begin(), s->end());
    }
  return o;
}

bool unpack_attributes(const uint8_t* p, size_t size, std::vector<io::ImageAttribute>& out) {
  out.clear();
  size_t pos = 0;
  auto u32 = [&](uint64_t& v) {
    if (size - pos < 4) return false;
    v = uint64_t(p[pos]) | uint64_t(p[pos + 1]) << 8 | uint64_t(p[pos + 2]) << 16 | uint64_t(p[pos + 3]) << 24;
    pos += 4;
    return true;
  };
  uint64_t count = 0;
  if (!u32(count) || count > (size - pos) / 12) return false;
  for (uint64_t i = 0; i < count; ++i) {
    io::ImageAttribute a;
    for (std::string* s : {&a.name, &a.type, &a.value}) {
      uint64_t len = 0;
      if (!u32(len) || len > size - pos) return false;
      s->assign(reinterpret_cast<const char*>(p + pos), size_t(len));
      pos += size_t(len);
    }
    out.push_back(std::move(a));
  }
  return pos == size;
}

// --tile: fixed-rate tiles (codec 4), refused with what it cannot be combined with.
bool encode_as_tiles(const EncodeArgs& a) {
  if (a.tile == 0) return false;
  const std::string t = "--tile " + std::to_string(a.tile);
  if (a.tile < 8 || a.tile > 256 || (a.tile & (a.tile - 1))) throw Error(t + ": the tile size must be a power of two, 8..256");
  if (!io::is_image_path(a.input)) throw Error(a.input + ": " + t + " is for normal-map inputs (.exr, .png, .tif)");
  const char* other = a.max_error_deg > 0 ? "--max-error (the predictive codec: give one of them)" : a.lossless ? "--lossless" : a.as_set ? "--as-set"
                      : !a.permutation.empty() ? "--permutation" : a.image.reconstruct_z ? "--reconstruct-z" : a.window_bits >= 0 ? "--window-bits (the tile is the window)"
                      : a.no_mapping ? "--no-mapping" : a.precise ? "--precise" : a.margin >= 0 ? "--margin" : nullptr;
  if (other) throw Error(t + ": fixed-rate tiles do not take " + other);
  return true;
}

bool encode_as_image(const EncodeArgs& a, std::string& why) {
  if (encode_as_tiles(a)) return why = "an image input, fixed-rate tiles (--tile)", true;
  if (!io::is_image_path(a.input)) return why = "not an image input", false;
  if (a.as_set) return why = "--as-set", false;
  if (!a.permutation.empty()) return why = "--permutation asks for a set", false;
  if (!(a.max_error_deg > 0) && !a.lossless) return why = "fixed rate (no --max-error or --lossless) is the set codec's", false;
  why = "an image input, error-bounded";
  return true;
}

int run_encode_image(const EncodeArgs& a) {
  if (!encode_as_tiles(a) && !a.set_options.empty())
    throw Error(a.input + ": " + a.set_options[0] + " is an option of the fixed-rate codecs: the image layout's predictive codec takes --max-error or --lossless; give --tile for fixed-rate tiles or --as-set for a set");
  io::refuse_overwrite(a.output, {a.input});
  ImageInput in = read_image_input(a.input, a.image);
  const uvc_image_desc& d = in.desc;
  if (a.lossless && !is_code(d.pixel_type))
    throw Error(a.input + ": --lossless is for 8- and 16-bit sources; its pixels are " + type_name(d.pixel_type) + " (use --max-error)");
  std::vector<io::ImageAttribute> attrs = in.raw.attributes;
  attrs.push_back({"uvc:format", "string", in.raw.format});
  if (in.raw.tile_width > 0 && in.raw.tile_height > 0) {
    const int32_t tiles[2] = {in.raw.tile_width, in.raw.tile_height};
    attrs.push_back({"uvc:tiles", "int[2]", std::string(reinterpret_cast<const char*>(tiles), 8)});
  }
  const int32_t one = 1, nparts = int32_t(in.raw.parts.size());
  if (nparts > 1) attrs.push_back({"uvc:parts", "int", std::string(reinterpret_cast<const char*>(&nparts), 4)});
  if (in.reconstruct_z) attrs.push_back({"uvc:reconstruct-z", "int", std::string(reinterpret_cast<const char*>(&one), 4)});
  const std::vector<uint8_t> meta = pack_attributes(attrs);
  uvc_image_params p;
  uvc_image_params_init(&p);
  p.lossless = a.lossless ? 1 : 0;
  p.max_error_deg = a.max_error_deg;
  p.threads = uint32_t(a.threads);
  if (a.tile && !parse_quantizer(a.quantizer, p.quantizer)) throw Error("unknown quantizer '" + a.quantizer + "'");
  p.tile_size = uint32_t(a.tile), p.bits = uint32_t(a.bits);
  if (!a.format_version.empty()) {
    p.format_minor = uint32_t(a.format_version[2] - '0');  // "1.N", checked by the option
    if (a.tile && p.format_minor < 2) throw Error("--format-version " + a.format_version + ": fixed-rate tiles (--tile) need format 1.2 or later");
  }
  const std::string codec = a.tile ? "fixed-rate tiles " + std::to_string(a.tile) + "x" + std::to_string(a.tile) + ", " + a.quantizer + std::to_string(a.bits)
                            : a.lossless ? "lossless" : "predictive image codec";
  const size_t nb = size_t(in.components()), vb = value_size(d.pixel_type);
  std::vector<uint8_t> out(in.values.size() + meta.size() + 65536);
  size_t written = 0;
  uvc_status st;
  // Colour-encoded values and two-channel maps: what decode writes is not what the codec checked
  // (the colour's rounding, z reconstructed from the decoded x and y). Each pixel of it is checked
  // against the source, and the codec's bound tightened until all are within --max-error (codes
  // fall back to lossless).
  double written_max = 0;
  for (int tries = 0;; ++tries) {
    uvc_code rc = UVC_OK;
    for (int attempt = 0; attempt < 2; ++attempt) {
      rc = uvc_image_encode(&d, in.values.data(), nb * vb, 0, in.mask.data(), &p, meta.data(), meta.size(), out.data(), out.size(), &written, &st);
      if (rc != UVC_ERROR_BUFFER_TOO_SMALL) break;
      out.resize(written);
    }
    if (rc != UVC_OK) throw Error(a.input + ": " + st.message);
    if (!in.written_differs() || p.lossless) break;
    const DecodedImage img = decode_image(std::vector<uint8_t>(out.begin(), out.begin() + std::ptrdiff_t(written)), d, a.threads, a.output);
    written_max = 0;
    for (size_t q = 0; q < in.mask.size(); ++q) {
      double s[3], w[3];
      if (!img.mask[q] || !source_normal(in, q, s)) continue;
      written_normal(img.values.data() + q * nb * vb, d.pixel_type, d.flags, in.reconstruct_z, w);
      written_max = std::max(written_max, angle_deg(s, w));
    }
    if (written_max <= a.max_error_deg) break;
    if (tries == 5 && !is_code(d.pixel_type))
      throw Error(a.input + ": what uvc decode writes (" + (in.reconstruct_z ? "x and y, z reconstructed" : "colour in " + std::string(type_name(d.pixel_type))) +
                  ") is still " + std::to_string(written_max) + " deg from the source with the codec's bound tightened to " + std::to_string(p.max_error_deg) +
                  " deg: ask for a larger --max-error");
    if (tries == 5) p.lossless = 1;
    p.max_error_deg *= 0.9 * a.max_error_deg / written_max;
  }
  if (in.written_differs() && !a.lossless)
    in.notes.push_back("what decode writes (" + std::string(in.reconstruct_z ? "x and y; z reconstructed" : "colour") + ") checked: max " +
                       std::to_string(written_max) + " deg" + (p.lossless && !a.lossless ? " (lossless: no lossy bound held it)" : "") +
                       (p.max_error_deg < a.max_error_deg ? ", the codec's bound tightened to " + std::to_string(p.max_error_deg) + " deg" : ""));
  io::write_file_atomic(a.output, out.data(), written, {a.input});
  if (!a.quiet) {
    uvc_info info;
    info.struct_size = sizeof info;
    if (uvc_inspect(out.data(), written, &info, &st) != UVC_OK) throw Error(a.output + ": " + st.message);
    if (a.verbose) {
      std::printf("uvc: %s: image layout (%s; --as-set stores a set)\n", a.input.c_str(), a.tile ? "an image input, fixed-rate tiles" : "an image input, error-bounded");
      std::printf("uvc:   %s %s image, channels %s%s%s, %zu attributes kept\n", in.raw.format.c_str(), window_text(d).c_str(), channels_text(d).c_str(),
                  d.flags & UVC_IMAGE_FLIP_Y ? ", y flipped" : "", d.alpha ? " (alpha constant over the normals)" : "", in.raw.attributes.size());
      for (const std::string& n : in.notes) std::printf("uvc:   %s\n", n.c_str());
    }
    std::printf("%s: %s image %s, %s, %llu pixels without a normal, %s, %.4f bits/pixel, max error %.6g deg\n", a.output.c_str(), type_name(d.pixel_type),
                window_text(d).c_str(), channels_text(d).c_str(), (unsigned long long)in.invalid, codec.c_str(),
                info.bits_per_vector, info.max_error_deg);
  }
  return 0;
}

bool is_image_file(const std::vector<uint8_t>& bytes) {
  static const uint8_t magic[8] = {0x89, 'U', 'V', 'C', 0x0D, 0x0A, 0x1A, 0x0A};
  return bytes.size() >= 14 && std::memcmp(bytes.data(), magic, 8) == 0 && bytes[8] == 1 && bytes[12] == UVC_LAYOUT_IMAGE;
}

int run_decode_image(const DecodeArgs& a, const std::vector<uint8_t>& bytes) {
  if (!a.like.empty() || !a.permutation.empty())
    throw Error(a.input + ": an image file decodes alone: --like and --permutation are for sets");
  std::vector<std::string> inputs = {a.input};
  io::refuse_overwrite(a.output, inputs);
  // The output limit before anything is allocated, as for sets (--max-count), and the description
  // without decoding the stripes (the decode below checks them).
  uvc_decode_params dp;
  uvc_decode_params_init(&dp);
  dp.max_count = a.max_count >= 0 ? uint64_t(a.max_count) : default_max_count(bytes.size());
  dp.threads = uint32_t(a.threads);
  std::vector<uint8_t> meta;
  const uvc_image_desc d = inspect_image(bytes, a.input, &meta, &dp);
  std::vector<io::ImageAttribute> attrs;
  if (!meta.empty() && !unpack_attributes(meta.data(), meta.size(), attrs)) {
    std::fprintf(stderr, "uvc: warning: %s: its attribute chunk (imta) is malformed: attributes not restored\n", a.input.c_str());
    attrs.clear();
  }
  const io::FileKind kind = io::file_kind(a.output);
  if (kind == io::FileKind::pointcloud) throw Error(a.output + ": an image file decodes to an image or to vectors, not to a point cloud");
  const size_t n = size_t(d.width) * d.height;
  const DecodedImage img = decode_image(bytes, d, a.threads, a.input, dp.max_count);
  if (kind == io::FileKind::vectors) {  // one vector per pixel, row-major, (0, 0, 0) without a normal
    io::write_vectors(a.output, img.xyz.data(), n);
    if (a.verbose) std::printf("uvc: %s: %zu vectors, one per pixel, row-major\n", a.output.c_str(), n);
    return 0;
  }
  io::OutputOptions oo;
  if (!a.pixel_type.empty()) oo.pixel_type = io::parse_pixel_type(a.pixel_type);
  const io::PixelType out_type = io::output_pixel_type(a.output, oo.pixel_type, io_type_of(d.pixel_type));
  const bool same = file_type_of(out_type) == d.pixel_type && out_type != io::PixelType::unknown;
  const uint32_t t = d.pixel_type;
  const size_t vb = value_size(t), nb = 3 + d.alpha;
  const bool flip = (d.flags & UVC_IMAGE_FLIP_Y) != 0, colour = (d.flags & UVC_IMAGE_COLOR_ENCODED) != 0;
  const bool out_codes = out_type == io::PixelType::uint8 || out_type == io::PixelType::uint16;
  bool recz = false;
  int32_t parts = 0;
  for (const io::ImageAttribute& at : attrs) {
    if (at.name == "uvc:reconstruct-z") recz = true;
    if (at.name == "uvc:parts" && at.value.size() == 4) std::memcpy(&parts, at.value.data(), 4);
  }
  // A reconstructed z is not written to an EXR; PNG and TIFF, whose two channels would read as
  // grey and alpha, get the stored z as their blue.
  recz = recz && format_of_extension(a.output) == "openexr";
  const size_t nw = nb - (recz ? 1 : 0);
  std::vector<float> px(n * nw);
  for (size_t p = 0; p < n; ++p) {
    uint8_t v[16];
    std::memcpy(v, img.values.data() + p * nb * vb, nb * vb);
    if (img.mask[p] && flip) negate_value(v + vb, t);  // back to the source's convention
    float* o = px.data() + p * nw;
    for (size_t k = 0; k < nb; ++k) {
      if (recz && k == 2) continue;
      float& out = o[k - (recz && k > 2 ? 1 : 0)];
      double x = get_value(v + k * vb, t);
      if (same && (!img.mask[p] || k == 3 || !colour)) {
        out = float(is_code(t) ? x / code_max(t) : x);  // codes as v / M: written back exactly
        continue;
      }
      if (same) {  // colour-encoded: c = (n + 1) / 2 in the pixel type, as the encoder checked it
        out = float(colour_value(x, t));
        continue;
      }
      // Another pixel type: the normal converted (the bound is the file's own type's).
      if (!img.mask[p]) {
        out = 0.0f;
        continue;
      }
      if (k == 3) {
        out = float(is_code(t) ? x / code_max(t) : x);
        if (is_code(t) != out_codes) out = 1.0f;
        continue;
      }
      const double c = component(v + k * vb, t);
      out = float(out_codes || colour ? (c + 1.0) * 0.5 : c);
    }
  }
  io::ImageWrite w;
  w.format = a.output.substr(a.output.find_last_of('.') + 1);
  io::copy_windows(w, d);
  for (size_t k = 0; k < nb; ++k)
    if (!(recz && k == 2)) w.channels.push_back(d.channels[k]);
  w.alpha_channel = d.alpha ? int(nw) - 1 : -1;
  w.file_type = out_type;
  w.pixels = px.data();
  std::string source_format;
  for (const io::ImageAttribute& at : attrs) {
    if (at.name == "uvc:format") source_format = at.value;
    if (at.name == "uvc:tiles" && at.value.size() == 8) {
      int32_t tiles[2];
      std::memcpy(tiles, at.value.data(), 8);
      w.tile_width = tiles[0];
      w.tile_height = tiles[1];
    }
  }
  const bool same_format = source_format == format_of_extension(a.output);
  if (same_format)
    for (const io::ImageAttribute& at : attrs)
      if (at.name.rfind("uvc:", 0) != 0) w.attributes.push_back(at);
  if (!same_format) w.tile_width = w.tile_height = 0;
  // One part of a multi-part source: written as a single-part file named as the part (the other
  // parts are not in the .uvc file).
  if (parts > 1 && format_of_extension(a.output) == "openexr") w.part_name = d.layer;
  io::write_raw_image(a.output, w, inputs);
  if (a.verbose) {
    std::string names;
    for (const std::string& c : w.channels) names += (names.empty() ? "" : ",") + c;
    std::printf("uvc: %s: %s image %s, channels %s, %s%s\n", a.output.c_str(), io::pixel_type_name(out_type), window_text(d).c_str(), names.c_str(),
                same ? "the file's own pixel type (the bound holds for what is written)" : "converted from the file's pixel type (the bound is the file's: add this type's rounding)",
                flip ? ", y flipped back" : "");
    if (colour) std::printf("uvc:   colour-encoded: (n + 1) / 2 written\n");
    if (recz) std::printf("uvc:   x and y written, z is the reader's to reconstruct\n");
    if (parts > 1) std::printf("uvc:   part %u '%s' of %d, written as a single-part file (the other parts are not stored)\n", d.part, d.layer, parts);
    std::printf("uvc:   %llu pixels without a normal, %s; %zu attributes %s\n", (unsigned long long)(n - d.valid_count),
                d.background ? "restored pixel by pixel" : "restored as one background value", same_format ? w.attributes.size() : size_t(0),
                same_format ? "restored" : ("left out (the source was " + (source_format.empty() ? std::string("unknown") : source_format) + ")").c_str());
  }
  return 0;
}

int run_stat_image(const StatArgs& a, const std::vector<uint8_t>& bytes) {
  uvc_info info;
  info.struct_size = sizeof info;
  uvc_status st;
  if (uvc_inspect(bytes.data(), bytes.size(), &info, &st) != UVC_OK) throw Error(a.input + ": " + st.message);
  std::vector<uint8_t> meta;
  const uvc_image_desc d = inspect_image(bytes, a.input, &meta);
  std::vector<io::ImageAttribute> attrs;
  const bool recz = unpack_attributes(meta.data(), meta.size(), attrs) &&
                    std::any_of(attrs.begin(), attrs.end(), [](const io::ImageAttribute& at) { return at.name == "uvc:reconstruct-z"; });
  nlohmann::ordered_json j;
  j["file"] = a.input;
  j["format_version"] = std::to_string(info.format_major) + "." + std::to_string(info.format_minor);
  j["layout"] = uvc_layout_name(info.layout) ? uvc_layout_name(info.layout) : "unknown";
  j["codec"] = uvc_codec_name(info.codec) ? uvc_codec_name(info.codec) : "unknown";
  j["quantizer"] = uvc_quantizer_name(info.quantizer) ? uvc_quantizer_name(info.quantizer) : "unknown";
  if (info.codec == UVC_CODEC_IMAGE_TILES) j["tile_size"] = 1u << info.window_bits, j["bits"] = info.bits;  // format 1.2
  j["count"] = info.count;
  j["invalid_count"] = info.invalid_count;
  j["width"] = d.width;
  j["height"] = d.height;
  j["data_window"] = {d.x, d.y, d.width, d.height};
  j["display_window"] = {d.full_x, d.full_y, d.full_width, d.full_height};
  j["pixel_type"] = type_name(d.pixel_type);
  j["channels"] = channels_text(d);
  j["lossless"] = bool(d.lossless);
  j["file_bytes"] = info.file_size;
  j["bits_per_vector"] = info.bits_per_vector;
  j["bits_per_pixel"] = info.bits_per_vector;
  j["declared_max_error_deg"] = info.max_error_deg;
  j["max_error_deg"] = info.max_error_deg;  // the declared bound; with --reference, the measured maximum
  int rc = 0;
  const bool want_images = !a.error_image.empty() || !a.heatmap.empty();
  if (want_images && a.reference.empty()) throw Error("--error-image and --heatmap need --reference <the source image>");
  if (!a.error_image.empty() && !io::is_error_image_path(a.error_image)) throw Error(a.error_image + ": the error image must be .exr (degrees) or .png (heat map)");
  if (!a.heatmap.empty() && !io::ends_with(a.heatmap, ".png")) throw Error(a.heatmap + ": the heat map is a .png");
  if (!a.error_image.empty()) io::refuse_overwrite(a.error_image, {a.input, a.reference});
  if (!a.heatmap.empty()) io::refuse_overwrite(a.heatmap, {a.input, a.reference, a.error_image});
  if (a.check && a.reference.empty()) throw Error("--check needs --reference");
  if (!a.reference.empty()) {
    io::ImageOptions o = a.image;  // the file's channels and conventions unless the command line names others
    if (o.channels.empty()) o.channels = std::string(d.channels[0]) + "," + d.channels[1] + (recz ? "" : std::string(",") + d.channels[2]);
    if (o.part.empty()) o.part = std::to_string(d.part);
    o.flip_y = o.flip_y || (d.flags & UVC_IMAGE_FLIP_Y);
    o.color_encoded = o.color_encoded || (d.flags & UVC_IMAGE_COLOR_ENCODED);
    o.reconstruct_z = o.reconstruct_z || recz;
    const ImageInput ref = read_image_input(a.reference, o);
    if (ref.desc.width != d.width || ref.desc.height != d.height)
      throw Error(a.reference + ": a " + std::to_string(ref.desc.width) + "x" + std::to_string(ref.desc.height) + " image, " + a.input + " holds " +
                  std::to_string(d.width) + "x" + std::to_string(d.height));
    const DecodedImage img = decode_image(bytes, d, a.threads, a.input);
    const size_t n = size_t(d.width) * d.height;
    const uint32_t rt = ref.desc.pixel_type, ft = d.pixel_type;
    const size_t rstep = size_t(ref.components()) * value_size(rt), fstep = (3 + d.alpha) * value_size(ft);
    std::vector<double> err(n, -1.0), sorted;
    uint64_t mismatch = 0, over = 0;
    double sum = 0, sum2 = 0, mx = 0;
    nlohmann::json worst = nlohmann::json::array();
    for (size_t p = 0; p < n; ++p) {
      if (img.mask[p] != ref.mask[p]) ++mismatch;
      if (!img.mask[p] || !ref.mask[p]) continue;
      double r[3], g[3];
      for (int k = 0; k < 3; ++k) {
        r[k] = component(ref.values.data() + p * rstep + size_t(k) * value_size(rt), rt);
        g[k] = component(img.values.data() + p * fstep + size_t(k) * value_size(ft), ft);
      }
      const double e = angle_deg(r, g);
      err[p] = e;
      sorted.push_back(e);
      sum += e;
      sum2 += e * e;
      mx = std::max(mx, e);
      if (e > info.max_error_deg && over++ < 10) worst.push_back({{"x", p % d.width}, {"y", p / d.width}, {"error_deg", e}});
    }
    const size_t m = sorted.size();
    double p99 = 0;
    if (m) {
      const size_t rank = size_t(std::ceil(0.99 * double(m)));
      std::nth_element(sorted.begin(), sorted.begin() + (rank ? rank - 1 : 0), sorted.end());
      p99 = sorted[rank ? rank - 1 : 0];
    }
    j["reference"] = a.reference;
    j["compared"] = m;
    j["pixels_mask_differs"] = mismatch;
    j["mean_error_deg"] = m ? sum / double(m) : 0.0;
    j["rms_error_deg"] = m ? std::sqrt(sum2 / double(m)) : 0.0;
    j["p99_error_deg"] = p99;
    j["max_error_deg"] = mx;
    if (a.check) {
      const bool pass = over == 0 && mismatch == 0;
      j["check"] = pass ? "pass" : "fail";
      j["pixels_over_bound"] = over;
      if (over) j["first_over_bound"] = worst;
      if (!pass) {
        rc = 3;
        if (over) std::fprintf(stderr, "uvc: check failed: %llu pixels exceed the declared bound of %.9g deg\n", (unsigned long long)over, info.max_error_deg);
        if (mismatch)
          std::fprintf(stderr, "uvc: check failed: %llu pixels hold a normal in one of %s and %s but not in the other\n", (unsigned long long)mismatch,
                       a.input.c_str(), a.reference.c_str());
      }
    }
    double scale = a.error_scale > 0 ? a.error_scale : info.max_error_deg;
    if (!(scale > 0)) scale = mx > 0 ? mx : 1.0;
    if (!a.error_image.empty()) {
      io::ImageLayout L;
      io::copy_windows(L, d);
      io::write_error_image(a.error_image, L, err.data(), scale, {a.input, a.reference});
      j["error_image"] = a.error_image;
    }
    if (!a.heatmap.empty()) {
      io::write_heatmap(a.heatmap, int(d.width), int(d.height), err.data(), scale, {a.input, a.reference, a.error_image});
      j["heatmap"] = a.heatmap;
    }
    if (want_images) j["error_scale_deg"] = scale;
  }
  print_report(j, a.json);
  return rc;
}

}  // namespace uvc::tools
