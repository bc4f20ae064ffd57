#include "image_io.hpp"

#include "vector_io.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>

namespace uvc::io {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower((unsigned char)c));
  return s;
}

std::string extension(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return lower(path.substr(dot + 1));
}

std::string join(const std::vector<std::string>& v) {
  std::string r;
  for (const std::string& s : v) r += (r.empty() ? "" : ", ") + s;
  return r.empty() ? "none" : r;
}

// Fails like read_file does for a missing file or a folder, before the image library is asked.
void check_readable(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) throw Error(path + ": cannot open: " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw Error(path + ": is a directory, not a file");
}

bool is_unsigned_int(PixelType t) { return t == PixelType::uint8 || t == PixelType::uint16 || t == PixelType::other_unsigned; }

double max_code(PixelType t) { return t == PixelType::uint8 ? 255.0 : t == PixelType::uint16 ? 65535.0 : 4294967295.0; }

struct Split {
  std::string layer, suffix;
};
Split split_name(const std::string& name) {
  const size_t dot = name.find_last_of('.');
  if (dot == std::string::npos) return {"", name};
  return {name.substr(0, dot), name.substr(dot + 1)};
}

bool normal_like(const std::string& layer) {
  const std::string l = lower(layer);
  const std::string last = lower(split_name(layer).suffix);
  return l.find("normal") != std::string::npos || last == "n";
}

}  // namespace

size_t NormalImage::masked() const {
  return size_t(std::count_if(state.begin(), state.end(), [](uint8_t s) { return s != kPixelNormal; }));
}

bool is_image_path(const std::string& path) {
  const std::string e = extension(path);
  return e == "exr" || e == "png" || e == "tif" || e == "tiff";
}

bool is_error_image_path(const std::string& path) {
  const std::string e = extension(path);
  return e == "exr" || e == "png";
}

ChannelChoice choose_channels(const std::vector<std::string>& names, const ImageOptions& o, const std::string& what) {
  const size_t need = o.reconstruct_z ? 2 : 3;
  ChannelChoice r;
  auto alpha_of = [&](const std::string& layer) {
    for (size_t i = 0; i < names.size(); ++i) {
      const Split s = split_name(names[i]);
      if (s.layer == layer && (s.suffix == "A" || lower(s.suffix) == "alpha")) return int(i);
    }
    return -1;
  };
  if (!o.channels.empty()) {
    std::vector<std::string> want;
    size_t p = 0;
    while (p <= o.channels.size()) {
      size_t e = o.channels.find(',', p);
      if (e == std::string::npos) e = o.channels.size();
      std::string n = o.channels.substr(p, e - p);
      while (!n.empty() && n.front() == ' ') n.erase(n.begin());
      while (!n.empty() && n.back() == ' ') n.pop_back();
      want.push_back(n);
      p = e + 1;
    }
    if (want.size() != need) {
      std::string hint;
      if (want.size() == 2 && !o.reconstruct_z) hint = " (for a two-channel map add --reconstruct-z)";
      if (want.size() == 3 && o.reconstruct_z) hint = " (--reconstruct-z reads two channels)";
      throw Error("--channels '" + o.channels + "': expected " + std::to_string(need) + " comma-separated channel names, got " +
                  std::to_string(want.size()) + hint);
    }
    int idx[3] = {-1, -1, -1};
    for (size_t k = 0; k < want.size(); ++k) {
      if (want[k].empty()) throw Error("--channels '" + o.channels + "': an empty channel name");
      for (size_t j = 0; j < k; ++j)
        if (want[j] == want[k]) throw Error("--channels '" + o.channels + "': channel " + want[k] + " named twice");
      const auto it = std::find(names.begin(), names.end(), want[k]);
      if (it == names.end()) throw Error(what + ": has no channel '" + want[k] + "' (its channels: " + join(names) + ")");
      idx[k] = int(it - names.begin());
    }
    r.x = idx[0];
    r.y = idx[1];
    r.z = idx[2];
    r.alpha = alpha_of(split_name(want[0]).layer);
    return r;
  }

  // Layers in order of first appearance.
  std::vector<std::string> layers;
  for (const std::string& n : names) {
    const std::string l = split_name(n).layer;
    if (std::find(layers.begin(), layers.end(), l) == layers.end()) layers.push_back(l);
  }
  static const char* const kSets[3][3] = {{"R", "G", "B"}, {"X", "Y", "Z"}, {"x", "y", "z"}};
  struct Candidate {
    std::string layer;
    int idx[3];
  };
  auto find_in = [&](const std::string& layer, size_t count, bool fold, Candidate& c) {
    for (const auto& set : kSets) {
      bool all = true;
      for (size_t k = 0; k < count && all; ++k) {
        c.idx[k] = -1;
        for (size_t i = 0; i < names.size(); ++i) {
          const Split s = split_name(names[i]);
          if (s.layer == layer && (fold ? lower(s.suffix) == lower(set[k]) : s.suffix == set[k])) {
            c.idx[k] = int(i);
            break;
          }
        }
        all = c.idx[k] >= 0;
      }
      if (all) {
        c.layer = layer;
        if (count == 2) c.idx[2] = -1;
        return true;
      }
    }
    return false;
  };
  auto candidates_for = [&](size_t count) {
    std::vector<Candidate> found;
    for (const std::string& l : layers) {
      Candidate c;
      if (find_in(l, count, false, c) || find_in(l, count, true, c)) found.push_back(c);
    }
    return found;
  };
  const std::vector<Candidate> found = candidates_for(need);
  if (found.empty()) {
    if (!o.reconstruct_z) {
      const std::vector<Candidate> two = candidates_for(2);
      if (!two.empty())
        throw Error(what + ": only two channels (" + names[size_t(two[0].idx[0])] + ", " + names[size_t(two[0].idx[1])] +
                    ") to read normals from: for a two-channel tangent-space map add --reconstruct-z");
    }
    throw Error(what + ": no " + std::to_string(need) + " channels to read normals from (its channels: " + join(names) +
                "); name them with --channels");
  }
  const Candidate* pick = nullptr;
  std::vector<const Candidate*> normals;
  for (const Candidate& c : found)
    if (normal_like(c.layer)) normals.push_back(&c);
  if (normals.size() == 1) {
    pick = normals[0];
  } else if (normals.empty()) {
    for (const Candidate& c : found)
      if (c.layer.empty()) pick = &c;
    if (!pick && found.size() == 1) pick = &found[0];
  }
  if (!pick) {
    std::vector<std::string> ls;
    for (const Candidate& c : found)
      if (normals.empty() || normal_like(c.layer)) ls.push_back(c.layer.empty() ? "(unnamed)" : c.layer);
    const Candidate& e = normals.empty() ? found[0] : *normals[0];
    std::string example = names[size_t(e.idx[0])] + "," + names[size_t(e.idx[1])];
    if (need == 3) example += "," + names[size_t(e.idx[2])];
    throw Error(what + ": several layers could hold the normals (" + join(ls) + "): choose with --channels, e.g. --channels " + example);
  }
  r.x = pick->idx[0];
  r.y = pick->idx[1];
  r.z = need == 3 ? pick->idx[2] : -1;
  r.alpha = alpha_of(pick->layer);
  return r;
}

RawImage read_raw_image(const std::string& path, int part) {
  check_readable(path);
  RawImage img;
  std::string why;
  if (!image_formats(path).read_image(path, part, img, why)) throw Error(path + ": cannot read the image: " + why);
  return img;
}

namespace {

std::string part_text(const std::vector<ImagePart>& parts, size_t k) {
  return std::to_string(k) + (parts[k].name.empty() ? "" : " '" + parts[k].name + "'");
}

std::string parts_text(const std::vector<ImagePart>& parts) {
  std::string s;
  for (size_t k = 0; k < parts.size(); ++k) s += (k ? "; " : "") + part_text(parts, k) + ": " + join(parts[k].channels);
  return s;
}

// The part the options ask for, or the one that holds normals (image_io.hpp, "Parts").
size_t choose_part(const std::string& path, const std::vector<ImagePart>& parts, const ImageOptions& o, std::string& note) {
  const std::string n = std::to_string(parts.size()) + " parts (" + parts_text(parts) + ")";
  auto check = [&](size_t k) {  // the part's channels, with the part named in the error
    choose_channels(parts[k].channels, o, path + " part " + part_text(parts, k));
    return k;
  };
  if (!o.part.empty()) {
    for (size_t k = 0; k < parts.size(); ++k)
      if (parts[k].name == o.part) return note = "part " + part_text(parts, k) + " of " + std::to_string(parts.size()) + " (--part)", check(k);
    const bool digits = o.part.find_first_not_of("0123456789") == std::string::npos && o.part.size() < 10;
    if (!digits || std::stoul(o.part) >= parts.size())
      throw Error(path + ": has no part '" + o.part + "': its " + n + "; --part takes an index or a name");
    const size_t k = std::stoul(o.part);
    if (parts.size() > 1) note = "part " + part_text(parts, k) + " of " + std::to_string(parts.size()) + " (--part)";
    return check(k);
  }
  if (parts.size() <= 1) return 0;
  std::vector<size_t> usable, named;
  for (size_t k = 0; k < parts.size(); ++k) {
    ChannelChoice c;
    try {
      c = choose_channels(parts[k].channels, o, path);
    } catch (const Error&) {
      continue;
    }
    usable.push_back(k);
    if (normal_like(parts[k].name) || normal_like(split_name(parts[k].channels[size_t(c.x)]).layer)) named.push_back(k);
  }
  if (usable.size() == 1)
    return note = "part " + part_text(parts, usable[0]) + " of " + std::to_string(parts.size()) + " (the only one with normal channels)", usable[0];
  if (named.size() == 1)
    return note = "part " + part_text(parts, named[0]) + " of " + std::to_string(parts.size()) + " (the only one named for normals)", named[0];
  if (usable.empty()) throw Error(path + ": none of its " + n + " has channels to read normals from; name them with --part and --channels");
  throw Error(path + ": several of its " + n + " could hold the normals: choose one with --part (an index or a name)");
}

}  // namespace

RawImage read_raw_image(const std::string& path, const ImageOptions& o, std::string* note) {
  std::string why;
  const size_t k = choose_part(path, read_raw_image(path, -1).parts, o, why);  // the headers, then the part's pixels
  if (note) *note = why;
  return read_raw_image(path, int(k));
}

void write_raw_image(const std::string& path, const ImageWrite& request, const std::vector<std::string>& inputs) {
  refuse_overwrite(path, inputs);
  std::vector<uint8_t> bytes;
  std::string why;
  if (!image_formats(path).write_image(request, bytes, why)) throw Error(path + ": cannot write the image: " + why);
  write_file_atomic(path, bytes.data(), bytes.size(), inputs);
}

NormalImage read_normal_image(const std::string& path, const ImageOptions& o) {
  const RawImage raw = read_raw_image(path, o, nullptr);
  const ChannelChoice ch = choose_channels(raw.channels, o, path);
  NormalImage img;
  ImageLayout& L = img.layout;
  L.width = raw.width;
  L.height = raw.height;
  L.x = raw.x;
  L.y = raw.y;
  L.full_x = raw.full_x;
  L.full_y = raw.full_y;
  L.full_width = raw.full_width;
  L.full_height = raw.full_height;
  L.type = raw.type;
  L.format = raw.format;
  L.channels.push_back(raw.channels[size_t(ch.x)]);
  L.channels.push_back(raw.channels[size_t(ch.y)]);
  if (ch.z >= 0) L.channels.push_back(raw.channels[size_t(ch.z)]);
  if (ch.alpha >= 0) L.alpha = raw.channels[size_t(ch.alpha)];

  const size_t n = L.pixels(), nc = raw.channels.size();
  img.xyz.assign(n * 3, 0.0f);
  img.state.assign(n, kPixelNormal);
  const bool unorm = is_unsigned_int(raw.type);
  const double top = max_code(raw.type);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (o.color_encoded && unorm) throw Error(path + ": --color-encoded is for float and half channels; " + pixel_type_name(raw.type) + " codes are colour already");
  auto component = [&](const float* px, int c) -> double {
    const double v = px[c];
    if (o.color_encoded) return 2.0 * v - 1.0;  // c = (n + 1) / 2
    if (!unorm || !std::isfinite(v)) return v;
    if (raw.type == PixelType::other_unsigned) return 2.0 * v - 1.0;
    const double code = std::nearbyint(v * top);  // the stored integer, exactly
    return (2.0 * code - top) / top;               // n = 2c - 1 with c = code / (2^b - 1)
  };
  for (size_t p = 0; p < n; ++p) {
    const float* px = raw.pixels.data() + p * nc;
    float* out = img.xyz.data() + 3 * p;
    if (ch.alpha >= 0 && px[ch.alpha] == 0.0f) {
      img.state[p] = kPixelAlpha;
      continue;
    }
    double x = component(px, ch.x), y = component(px, ch.y);
    double z = ch.z >= 0 ? component(px, ch.z) : 0.0;
    if (o.flip_y) y = -y;
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      img.state[p] = kPixelNotFinite;
      out[0] = out[1] = out[2] = nan;
      continue;
    }
    if (o.reconstruct_z) {
      z = std::sqrt(std::max(0.0, 1.0 - x * x - y * y));
    } else if ((x == 0.0 && y == 0.0 && z == 0.0) || (o.color_encoded && px[ch.x] == 0.0f && px[ch.y] == 0.0f && px[ch.z] == 0.0f)) {
      img.state[p] = kPixelZero;
      continue;
    }
    out[0] = float(x);
    out[1] = float(y);
    out[2] = float(z);
  }
  return img;
}

PixelType parse_pixel_type(const std::string& name) {
  const std::string n = lower(name);
  if (n == "uint8" || n == "8") return PixelType::uint8;
  if (n == "uint16" || n == "16") return PixelType::uint16;
  if (n == "half") return PixelType::half;
  if (n == "float" || n == "float32") return PixelType::float32;
  throw Error("unknown pixel type '" + name + "' (uint8, uint16, half or float)");
}

PixelType output_pixel_type(const std::string& path, PixelType requested, PixelType like) {
  const std::string e = extension(path);
  if (e == "exr") {
    if (requested == PixelType::unknown) return like == PixelType::half ? PixelType::half : PixelType::float32;
    if (requested != PixelType::half && requested != PixelType::float32)
      throw Error(path + ": EXR pixels are half or float, not " + pixel_type_name(requested));
    return requested;
  }
  if (e == "png") {
    if (requested == PixelType::unknown) return like == PixelType::uint16 ? PixelType::uint16 : PixelType::uint8;
    if (requested != PixelType::uint8 && requested != PixelType::uint16)
      throw Error(path + ": PNG pixels are uint8 or uint16, not " + pixel_type_name(requested));
    return requested;
  }
  if (e == "tif" || e == "tiff") {
    if (requested == PixelType::unknown)
      return like == PixelType::uint16 ? PixelType::uint16 : (like == PixelType::half || like == PixelType::float32) ? PixelType::float32 : PixelType::uint8;
    if (requested != PixelType::uint8 && requested != PixelType::uint16 && requested != PixelType::float32)
      throw Error(path + ": TIFF pixels are written as uint8, uint16 or float, not " + pixel_type_name(requested));
    return requested;
  }
  throw Error(path + ": not an image file name (.exr, .png, .tif)");
}

// An image to write with the source's size and data window.
static ImageWrite image_write(const ImageLayout& layout, const std::string& format) {
  ImageWrite w;
  w.format = format;
  w.width = layout.width;
  w.height = layout.height;
  w.x = layout.x;
  w.y = layout.y;
  w.full_x = layout.full_x;
  w.full_y = layout.full_y;
  w.full_width = layout.full_width;
  w.full_height = layout.full_height;
  return w;
}

void write_normal_image(const std::string& path, const ImageLayout& layout, const float* xyz, const uint8_t* state, PixelType type, bool flip_y,
                        const std::vector<std::string>& inputs) {
  type = output_pixel_type(path, type, type);
  const size_t n = layout.pixels();
  const bool unorm = is_unsigned_int(type);
  bool any_masked = false;
  if (state)
    for (size_t p = 0; p < n && !any_masked; ++p) any_masked = state[p] != kPixelNormal;
  const bool alpha = unorm && any_masked;
  const size_t nc = alpha ? 4 : 3;
  std::vector<float> px(n * nc);
  const double top = unorm ? max_code(type) : 1.0;
  for (size_t p = 0; p < n; ++p) {
    float* o = px.data() + p * nc;
    const bool masked = state && state[p] != kPixelNormal;
    for (int c = 0; c < 3; ++c) {
      float v = xyz[3 * p + size_t(c)];
      if (c == 1 && flip_y) v = -v;
      if (!unorm) {
        o[c] = v;
      } else if (masked || !std::isfinite(v)) {
        o[c] = 0.0f;
      } else {
        const double code = std::min(top, std::max(0.0, std::nearbyint((double(v) + 1.0) * 0.5 * top)));
        o[c] = float(code / top);  // OpenImageIO stores round(value * (2^b - 1)): exactly `code`
      }
    }
    if (alpha) o[3] = masked ? 0.0f : 1.0f;
  }
  ImageWrite w = image_write(layout, extension(path));
  w.channels = {"R", "G", "B"};
  if (alpha) w.channels.push_back("A");
  w.file_type = type;
  w.pixels = px.data();
  write_raw_image(path, w, inputs);
}

void heat_color(double t, uint8_t rgb[3]) {
  if (!(t > 0.0)) t = 0.0;  // NaN too
  if (t > 1.0) t = 1.0;
  for (int c = 0; c < 3; ++c) {
    const double v = std::min(1.0, std::max(0.0, 3.0 * t - double(c)));
    rgb[c] = uint8_t(std::nearbyint(v * 255.0));
  }
}

void write_error_image(const std::string& path, const ImageLayout& layout, const double* err, double scale_deg, const std::vector<std::string>& inputs) {
  const std::string e = extension(path);
  const size_t n = layout.pixels();
  ImageWrite w = image_write(layout, e);
  std::vector<float> px;
  if (e == "exr") {
    w.channels = {"Y"};
    w.file_type = PixelType::float32;
    px.resize(n);
    for (size_t p = 0; p < n; ++p) px[p] = err[p] < 0 ? std::numeric_limits<float>::quiet_NaN() : float(err[p]);
  } else if (e == "png") {
    if (!(scale_deg > 0.0) || !std::isfinite(scale_deg)) throw Error(path + ": the heat map's scale must be a positive number of degrees");
    bool any_missing = false;
    for (size_t p = 0; p < n && !any_missing; ++p) any_missing = err[p] < 0;
    const size_t nc = any_missing ? 4 : 3;
    w.channels = {"R", "G", "B"};
    if (any_missing) w.channels.push_back("A");
    w.file_type = PixelType::uint8;
    px.resize(n * nc);
    for (size_t p = 0; p < n; ++p) {
      float* o = px.data() + p * nc;
      if (err[p] < 0) {
        o[0] = o[1] = o[2] = o[3] = 0.0f;
        continue;
      }
      uint8_t rgb[3];
      heat_color(err[p] / scale_deg, rgb);
      for (int c = 0; c < 3; ++c) o[c] = float(rgb[c] / 255.0);
      if (any_missing) o[3] = 1.0f;
    }
  } else {
    throw Error(path + ": the error image must be .exr (degrees, float) or .png (heat map)");
  }
  w.pixels = px.data();
  write_raw_image(path, w, inputs);
}

}  // namespace uvc::io
