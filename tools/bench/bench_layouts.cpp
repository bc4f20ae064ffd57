// uvc bench --images / --clouds: the image and cloud layouts (format 1.1) against their peers, on
// the same inputs, in one run, through the public C API only (uvc_image_*, uvc_cloud_*,
// uvc_angular_errors).
//
// Images (per image, per bound): uvc's file (bits per pixel of the whole file, measured max error,
// encode and decode Mpx/s with one thread and all threads) against octahedral codes in PNG: oct8
// (8 bits a component) and oct12 (12 bits in 16-bit samples; the stand-in for JPEG XL lossless,
// whose development package is not installed here), libpng at level 9, one thread.
// Clouds (per cloud): uvc in both orders, positions lossless and within Draco's qp14 step, at each
// bound and at each Draco configuration's measured max error, against Draco (-cl 0 and -cl 7,
// qn 8/10/12, qp 14) through the library.
// Inputs: generated (uvc-datagen's tangent map and render pass, its scanner cloud) and files.
#include "bench.hpp"
#include "bench_peers.hpp"
#include "bench_report.hpp"
#include "cloud_data.hpp"
#include "clouds.hpp"
#include "image_io.hpp"
#include "normal_maps.hpp"
#include "vector_io.hpp"

#include <nlohmann/json.hpp>
#include <omp.h>

#ifdef UVC_BENCH_PNG
#include <png.h>
#endif
#ifdef UVC_BENCH_OPENEXR
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <half.h>
#endif
#ifdef UVC_BENCH_DRACO
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/point_cloud/point_cloud_builder.h>
#endif

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace uvc::tools {

namespace {

double mps(uint64_t n, double s) { return s > 0 ? double(n) / s / 1e6 : 0.0; }

// Max angular error of decoded against reference (invalid references skipped), through the C API.
double max_error(const float* decoded, const float* reference, size_t count, const uint64_t* perm = nullptr) {
  uvc_error_stats s;
  s.struct_size = sizeof s;
  if (uvc_angular_errors(decoded, 12, reference, 12, count, perm, 0, nullptr, &s, nullptr) != UVC_OK)
    throw std::runtime_error("measuring the errors failed");
  return s.max_deg;
}

std::vector<double> parse_bounds(const std::string& s) {
  std::vector<double> out;
  size_t pos = 0;
  while (pos <= s.size()) {
    const size_t comma = s.find(',', pos);
    const std::string part = s.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    pos = comma == std::string::npos ? s.size() + 1 : comma + 1;
    if (part.empty()) continue;
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (!end || *end || !(v > 0 && v < 90)) throw std::invalid_argument("--bounds: '" + part + "' is not a bound in (0, 90) degrees");
    out.push_back(v);
  }
  if (out.empty()) throw std::invalid_argument("--bounds: empty list");
  return out;
}

// A row of either table: one method on one input.
struct Row {
  std::string input, method, family;
  bool cloud = false;
  double bound = 0;           // the bound asked for (0: none, a peer)
  uint64_t count = 0;         // pixels or points
  double bits_per_unit = 0;   // images: per pixel (the whole file); clouds: per point (the whole file)
  double bits_per_normal = -1, bits_per_position = -1;  // clouds
  double max_deg = 0, max_position_error = -1;
  double enc_1t = 0, enc_nt = 0, dec_1t = 0, dec_nt = 0;  // seconds, medians
  int threads_nt = 1;
  std::string note;
};

nlohmann::ordered_json row_json(const Row& r) {
  nlohmann::ordered_json j = {{"input", r.input}, {"method", r.method}, {"family", r.family}, {"bound_deg", r.bound}, {"count", r.count}};
  j[r.cloud ? "bits_per_point" : "bits_per_pixel"] = r.bits_per_unit;
  if (r.cloud) {
    j["bits_per_normal"] = r.bits_per_normal;
    j["bits_per_position"] = r.bits_per_position;
    j["max_position_error"] = r.max_position_error;
  }
  j["max_error_deg"] = r.max_deg;
  j["threads_nt"] = r.threads_nt;
  const char* unit = r.cloud ? "mpts" : "mpx";
  j[std::string("encode_") + unit + "_s_1t"] = mps(r.count, r.enc_1t);
  j[std::string("encode_") + unit + "_s_nt"] = mps(r.count, r.enc_nt);
  j[std::string("decode_") + unit + "_s_1t"] = mps(r.count, r.dec_1t);
  j[std::string("decode_") + unit + "_s_nt"] = mps(r.count, r.dec_nt);
  if (!r.note.empty()) j["note"] = r.note;
  return j;
}

// The table as CSV and as markdown, from the rows' JSON (the same columns in both).
void write_tables(const std::string& dir, const std::string& name, const std::vector<Row>& rows, const nlohmann::ordered_json& head) {
  std::filesystem::create_directories(dir);  // only now: a failed run leaves nothing behind
  nlohmann::ordered_json all = head;
  all["rows"] = nlohmann::ordered_json::array();
  std::string csv, md;
  for (const Row& r : rows) {
    const nlohmann::ordered_json j = row_json(r);
    if (csv.empty()) {
      std::string sep;
      for (auto it = j.begin(); it != j.end(); ++it) {
        csv += (it == j.begin() ? "" : ",") + it.key();
        md += "| " + it.key() + " ";
        sep += "|---";
      }
      if (!j.contains("note")) csv += ",note", md += "| note ", sep += "|---";
      csv += "\n";
      md += "|\n" + sep + "|\n";
    }
    std::string line, mline;
    for (auto it = j.begin(); it != j.end(); ++it) {
      std::string v;
      if (it->is_string()) {
        v = it->get<std::string>();
        for (char& c : v)
          if (c == ',' || c == '|' || c == '\n') c = ';';
      } else if (it->is_number_float()) {
        char b[32];
        std::snprintf(b, sizeof b, "%.4g", it->get<double>());
        v = b;
      } else {
        v = it->dump();
      }
      line += (it == j.begin() ? "" : ",") + v;
      mline += "| " + v + " ";
    }
    if (!j.contains("note")) line += ",", mline += "| ";
    csv += line + "\n";
    md += mline + "|\n";
    all["rows"].push_back(j);
  }
  write_text(dir + "/" + name + ".csv", csv);
  write_text(dir + "/" + name + ".md", md);
  write_text(dir + "/" + name + ".json", all.dump(2) + "\n");
  std::printf("\n%s", md.c_str());
}

// ---- octahedral codes (the image peers) --------------------------------------------------------

// n -> two codes of `bits` bits each (rounded to the nearest grid point of the octahedral square).
void oct_encode(const float* n, int bits, uint32_t* c) {
  double x = n[0], y = n[1], z = n[2];
  const double l1 = std::fabs(x) + std::fabs(y) + std::fabs(z);
  x /= l1, y /= l1, z /= l1;
  if (z < 0) {
    const double ox = (1 - std::fabs(y)) * (x >= 0 ? 1 : -1), oy = (1 - std::fabs(x)) * (y >= 0 ? 1 : -1);
    x = ox, y = oy;
  }
  const double m = double((1u << bits) - 1);
  c[0] = uint32_t(std::lround((x * 0.5 + 0.5) * m));
  c[1] = uint32_t(std::lround((y * 0.5 + 0.5) * m));
}

void oct_decode(const uint32_t* c, int bits, float* n) {
  const double m = double((1u << bits) - 1);
  double x = c[0] / m * 2 - 1, y = c[1] / m * 2 - 1;
  const double z = 1 - std::fabs(x) - std::fabs(y);
  if (z < 0) {
    const double ox = (1 - std::fabs(y)) * (x >= 0 ? 1 : -1), oy = (1 - std::fabs(x)) * (y >= 0 ? 1 : -1);
    x = ox, y = oy;
  }
  const double l = std::sqrt(x * x + y * y + z * z);
  n[0] = float(x / l), n[1] = float(y / l), n[2] = float(z / l);
}

struct ImageInput {
  std::string name;
  uint32_t width = 0, height = 0;
  std::vector<float> xyz;       // 3 per pixel, the reference (codes as 2 v / 255 - 1); 0 where masked
  std::vector<uint8_t> codes;   // u8 sources: the codes, given to uvc as U8
  std::vector<uint8_t> mask;    // empty: every pixel holds a normal
};

#ifdef UVC_BENCH_PNG
// Octahedral codes in PNG: 8-bit (bits <= 8) or 16-bit samples, two channels, a third holding the
// mask for images with a background (the codes alone cannot say "no normal").
struct PngOct {
  int bits;
  std::vector<uint8_t> file;

  // (its own frame, taking only what it never changes: nothing is live across its setjmp but those)
  static void write_png(const uint8_t* raw, uint32_t w, uint32_t h, int depth, int color, size_t stride, std::vector<uint8_t>* file) {
    file->clear();
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png))) {
      png_destroy_write_struct(&png, &info);
      throw std::runtime_error("libpng: encoding failed");
    }
    png_set_write_fn(
        png, file, [](png_structp p, png_bytep d, png_size_t n) { static_cast<std::vector<uint8_t>*>(png_get_io_ptr(p))->insert(
                                                                       static_cast<std::vector<uint8_t>*>(png_get_io_ptr(p))->end(), d, d + n); },
        nullptr);
    png_set_IHDR(png, info, w, h, depth, color, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 9);
    png_write_info(png, info);
    for (uint32_t y = 0; y < h; ++y) png_write_row(png, raw + size_t(y) * stride);
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
  }

  void encode(const ImageInput& im) {
    const bool wide = bits > 8, masked = !im.mask.empty();
    const int ch = masked ? 3 : 2, bps = wide ? 2 : 1;
    const size_t px = size_t(im.width) * im.height;
    std::vector<uint8_t> raw(px * size_t(ch * bps), 0);
    for (size_t i = 0; i < px; ++i) {
      uint32_t c[3] = {0, 0, 0};
      if (!masked || im.mask[i]) oct_encode(&im.xyz[3 * i], bits, c), c[2] = wide ? 65535 : 255;
      for (int k = 0; k < ch; ++k) {
        uint8_t* p = &raw[(i * size_t(ch) + size_t(k)) * size_t(bps)];
        if (wide) p[0] = uint8_t(c[k] >> 8), p[1] = uint8_t(c[k]);  // PNG is big-endian
        else p[0] = uint8_t(c[k]);
      }
    }
    write_png(raw.data(), im.width, im.height, wide ? 16 : 8, masked ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY_ALPHA, size_t(im.width) * size_t(ch * bps), &file);
  }

  // (its own frame: nothing here is live across the caller's setjmp)
  void read_rows(png_structp png, png_infop info, const ImageInput& im, std::vector<float>& out) const {
      const size_t ch = png_get_channels(png, info), bps = png_get_bit_depth(png, info) / 8;
      std::vector<uint8_t> row(size_t(im.width) * ch * bps);
      out.assign(size_t(im.width) * im.height * 3, 0.0f);
      for (uint32_t y = 0; y < im.height; ++y) {
        png_read_row(png, row.data(), nullptr);
        for (uint32_t x = 0; x < im.width; ++x) {
          uint32_t c[3];
          for (size_t k = 0; k < ch; ++k) c[k] = bps == 2 ? uint32_t(row[(x * ch + k) * 2]) << 8 | row[(x * ch + k) * 2 + 1] : row[x * ch + k];
          if (ch == 3 && c[2] == 0) continue;  // no normal
          oct_decode(c, bits, &out[3 * (size_t(y) * im.width + x)]);
        }
      }
  }

  void decode(const ImageInput& im, std::vector<float>& out) const {
    struct Reader {
      const std::vector<uint8_t>* f;
      size_t at;
    } rd{&file, 0};
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png))) {
      png_destroy_read_struct(&png, &info, nullptr);
      throw std::runtime_error("libpng: decoding failed");
    }
    png_set_read_fn(png, &rd, [](png_structp p, png_bytep d, png_size_t n) {
      Reader* r = static_cast<Reader*>(png_get_io_ptr(p));
      if (r->at + n > r->f->size()) png_error(p, "truncated");
      std::memcpy(d, r->f->data() + r->at, n);
      r->at += n;
    });
    png_read_info(png, info);
    read_rows(png, info, im, out);
    png_read_end(png, nullptr);
    png_destroy_read_struct(&png, &info, nullptr);
  }
};
#endif

std::vector<ImageInput> image_inputs(const BenchArgs& a) {
  std::vector<ImageInput> out;
  const uint32_t side = a.image_size ? a.image_size : (a.quick ? 512 : 1024);
  {
    datagen::TangentMap t;
    t.width = t.height = side;
    t.grain_steps = 0.8;
    ImageInput im;
    im.name = "tangent-" + std::to_string(side) + " (datagen, grain 0.8)";
    im.width = im.height = side;
    im.codes = datagen::tangent_map(a.seed, t);
    im.xyz.resize(im.codes.size());
    for (size_t i = 0; i < im.codes.size(); ++i) im.xyz[i] = float(2.0 * im.codes[i] / 255.0 - 1.0);
    out.push_back(std::move(im));
  }
  {
    datagen::RenderPass r;
    r.width = side;
    r.height = side * 9 / 16 ? side * 9 / 16 : 1;
    datagen::RenderPassImage p = datagen::render_pass(a.seed, r);
    ImageInput im;
    im.name = "render-" + std::to_string(r.width) + "x" + std::to_string(r.height) + " (datagen)";
    im.width = r.width, im.height = r.height;
    im.xyz = std::move(p.xyz);
    im.mask = std::move(p.mask);
    out.push_back(std::move(im));
  }
  for (const std::string& path : a.files) {
    if (!io::is_image_path(path)) {
      if (a.clouds && io::is_cloud_path(path)) continue;  // the clouds' run takes it
      throw io::Error(path + ": not a normal map uvc bench --images reads (.exr, .png, .tif, .tiff)");
    }
    io::NormalImage n = io::read_normal_image(path, io::ImageOptions());
    ImageInput im;
    im.name = std::filesystem::path(path).filename().string();
    im.width = uint32_t(n.layout.width), im.height = uint32_t(n.layout.height);
    im.xyz = std::move(n.xyz);
    im.mask.resize(n.state.size());
    bool any = false;
    for (size_t i = 0; i < n.state.size(); ++i) {
      im.mask[i] = n.state[i] == io::kPixelNormal;
      any |= !im.mask[i];
      if (!im.mask[i]) im.xyz[3 * i] = im.xyz[3 * i + 1] = im.xyz[3 * i + 2] = 0;
    }
    if (!any) im.mask.clear();
    out.push_back(std::move(im));
  }
  return out;
}

Row bench_uvc_image(const ImageInput& im, double bound, const BenchArgs& a) {
  uvc_image_desc d;
  uvc_image_desc_init(&d);
  d.width = im.width, d.height = im.height;
  const bool u8 = !im.codes.empty();
  d.pixel_type = u8 ? UVC_PIXEL_U8 : UVC_PIXEL_F32;
  const void* pixels = u8 ? static_cast<const void*>(im.codes.data()) : static_cast<const void*>(im.xyz.data());
  const size_t pstride = u8 ? 3 : 12, px = size_t(im.width) * im.height;
  uvc_image_params p;
  uvc_image_params_init(&p);
  p.max_error_deg = bound;
  std::vector<uint8_t> file(px * 16 + 65536);
  size_t written = 0;
  uvc_status st;
  auto encode = [&](int threads) {
    p.threads = uint32_t(threads);
    if (uvc_image_encode(&d, pixels, pstride, 0, im.mask.empty() ? nullptr : im.mask.data(), &p, nullptr, 0, file.data(), file.size(), &written, &st) != UVC_OK)
      throw std::runtime_error(im.name + ": uvc_image_encode: " + st.message);
  };
  std::vector<float> dec(px * 3);
  auto decode = [&](int threads) {
    if (uvc_image_decode(file.data(), written, dec.data(), nullptr, nullptr, px, uint32_t(threads), &st) != UVC_OK)
      throw std::runtime_error(im.name + ": uvc_image_decode: " + st.message);
  };
  Row r;
  r.input = im.name, r.method = "uvc", r.family = "uvc", r.bound = bound, r.count = px;
  r.threads_nt = bench_threads(a.threads);
  r.enc_1t = median_seconds(a.runs, [&] { encode(1); });
  r.enc_nt = median_seconds(a.runs, [&] { encode(r.threads_nt); });
  r.dec_1t = median_seconds(a.runs, [&] { decode(1); });
  r.dec_nt = median_seconds(a.runs, [&] { decode(r.threads_nt); });
  r.bits_per_unit = 8.0 * double(written) / double(px);
  r.max_deg = max_error(dec.data(), im.xyz.data(), px);
  if (u8) r.note = "U8 codes";
  return r;
}

#ifdef UVC_BENCH_PNG
Row bench_png_oct(const ImageInput& im, int bits, const BenchArgs& a) {
  PngOct c{bits, {}};
  std::vector<float> dec;
  Row r;
  r.input = im.name, r.method = "oct" + std::to_string(bits) + "-png", r.family = "png", r.count = size_t(im.width) * im.height;
  r.enc_1t = r.enc_nt = median_seconds(a.runs, [&] { c.encode(im); });
  r.dec_1t = r.dec_nt = median_seconds(a.runs, [&] { c.decode(im, dec); });
  r.bits_per_unit = 8.0 * double(c.file.size()) / double(r.count);
  r.max_deg = max_error(dec.data(), im.xyz.data(), r.count);
  r.note = std::string("libpng level 9, one thread, ") + (bits > 8 ? "16-bit samples" : "8-bit samples") + (im.mask.empty() ? "" : ", mask as a 3rd channel");
  return r;
}
#endif

#ifdef UVC_BENCH_OPENEXR
// The normals as half floats in an OpenEXR file held in memory (channels R, G, B; 0 where there
// is no normal), with one of its lossless or lossy compressions, one thread.
class MemoryOut final : public Imf::OStream {
 public:
  MemoryOut() : Imf::OStream("memory") {}
  void write(const char c[], int n) override {
    if (at_ + size_t(n) > bytes.size()) bytes.resize(at_ + size_t(n));
    std::memcpy(bytes.data() + at_, c, size_t(n));
    at_ += size_t(n);
  }
  uint64_t tellp() override { return at_; }
  void seekp(uint64_t pos) override { at_ = size_t(pos); }
  std::vector<char> bytes;

 private:
  size_t at_ = 0;
};

class MemoryIn final : public Imf::IStream {
 public:
  explicit MemoryIn(const std::vector<char>& b) : Imf::IStream("memory"), b_(b) {}
  bool read(char c[], int n) override {
    if (at_ + size_t(n) > b_.size()) throw std::runtime_error("OpenEXR: read past the end");
    std::memcpy(c, b_.data() + at_, size_t(n));
    at_ += size_t(n);
    return at_ < b_.size();
  }
  uint64_t tellg() override { return at_; }
  void seekg(uint64_t pos) override { at_ = size_t(pos); }

 private:
  const std::vector<char>& b_;
  size_t at_ = 0;
};

Row bench_exr(const ImageInput& im, Imf::Compression comp, const char* name, const BenchArgs& a) {
  const size_t px = size_t(im.width) * im.height;
  std::vector<half> h(px * 3), back(px * 3);
  std::vector<char> file;
  static const char* ch[3] = {"R", "G", "B"};  // DWAA is lossy on colour-named channels only
  auto encode = [&] {
    for (size_t i = 0; i < 3 * px; ++i) h[i] = half(im.xyz[i]);
    Imf::Header hd(int(im.width), int(im.height));
    hd.compression() = comp;
    for (const char* c : ch) hd.channels().insert(c, Imf::Channel(Imf::HALF));
    Imf::FrameBuffer fb;
    for (int k = 0; k < 3; ++k) fb.insert(ch[k], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(h.data() + k), 6, 6 * size_t(im.width)));
    MemoryOut out;
    {
      Imf::OutputFile f(out, hd, 1);
      f.setFrameBuffer(fb);
      f.writePixels(int(im.height));
    }
    file = std::move(out.bytes);
  };
  std::vector<float> dec(px * 3);
  auto decode = [&] {
    MemoryIn in(file);
    Imf::InputFile f(in, 1);
    Imf::FrameBuffer fb;
    for (int k = 0; k < 3; ++k) fb.insert(ch[k], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(back.data() + k), 6, 6 * size_t(im.width)));
    f.setFrameBuffer(fb);
    f.readPixels(0, int(im.height) - 1);
    for (size_t i = 0; i < 3 * px; ++i) dec[i] = float(back[i]);
  };
  Row r;
  r.input = im.name, r.method = std::string("exr-half-") + name, r.family = "openexr", r.count = px;
  r.enc_1t = r.enc_nt = median_seconds(a.runs, encode);
  r.dec_1t = r.dec_nt = median_seconds(a.runs, decode);
  r.bits_per_unit = 8.0 * double(file.size()) / double(px);
  r.max_deg = max_error(dec.data(), im.xyz.data(), px);
  r.note = "OpenEXR; one thread; background as 0";
  return r;
}
#endif

// ---- clouds --------------------------------------------------------------------------------

struct CloudInput {
  std::string name;
  std::vector<float> positions, normals;
};

std::vector<CloudInput> cloud_inputs(const BenchArgs& a) {
  std::vector<CloudInput> out;
  datagen::ScanParams sp;
  sp.count = a.count ? a.count : (a.quick ? 50000 : 200000);
  datagen::ScanCloud sc = datagen::scan_cloud(a.seed, sp);
  out.push_back({"scan-" + std::to_string(sp.count) + " (datagen)", std::move(sc.positions), std::move(sc.normals)});
  for (const std::string& path : a.files) {
    if (!io::is_cloud_path(path)) {
      if (a.images && io::is_image_path(path)) continue;  // the images' run took it
      throw io::Error(path + ": not a cloud uvc bench --clouds reads (.ply, .pcd, .xyzn, .obj)");
    }
    const io::CloudData c = io::read_cloud_data(path);
    const io::CloudRoles roles = io::cloud_roles(c, path);
    if (roles.normal[0] < 0) throw io::Error(path + ": no normals to measure");
    if (c.count == 0) throw io::Error(path + ": no points to measure");
    CloudInput ci;
    ci.name = std::filesystem::path(path).filename().string();
    ci.normals = io::cloud_normals(c, roles);
    ci.positions.resize(size_t(c.count) * 3);
    for (int k = 0; k < 3; ++k) {
      const io::CloudColumn& col = c.columns[size_t(roles.position[k])];
      for (size_t i = 0; i < c.count; ++i) {
        double v;
        if (col.type == io::kFloat64) std::memcpy(&v, &col.values[8 * i], 8);
        else {
          float f;
          std::memcpy(&f, &col.values[4 * i], 4);
          v = f;
        }
        ci.positions[3 * i + size_t(k)] = float(v);  // float64 sources measured as float32
      }
    }
    out.push_back(std::move(ci));
  }
  return out;
}

// Draco's quantization step for qp bits over the cloud's largest extent (its max error: half that).
double draco_step(const std::vector<float>& pos, int qp) {
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < pos.size(); ++i) lo[i % 3] = std::min(lo[i % 3], double(pos[i])), hi[i % 3] = std::max(hi[i % 3], double(pos[i]));
  const double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  return ext / double((1 << qp) - 1);
}

Row bench_uvc_cloud(const CloudInput& c, double bound, bool keep, double position_error, const BenchArgs& a, const std::string& why) {
  const size_t n = c.normals.size() / 3;
  uvc_cloud cl;
  uvc_cloud_init(&cl);
  cl.count = n;
  cl.positions = c.positions.data();
  cl.normals = c.normals.data();
  uvc_cloud_params p;
  uvc_cloud_params_init(&p);
  p.keep_order = keep;
  p.max_error_deg = bound;
  p.position_error = position_error;
  void* file = nullptr;
  size_t size = 0;
  std::vector<uint32_t> order(n);
  uvc_status st;
  auto encode = [&](int threads) {
    uvc_free(file);
    file = nullptr;
    p.threads = uint32_t(threads);
    if (uvc_cloud_encode(&cl, &p, &file, &size, order.data(), &st) != UVC_OK) throw std::runtime_error(c.name + ": uvc_cloud_encode: " + st.message);
  };
  std::vector<float> pos(3 * n + 3), nrm(3 * n + 3);
  auto decode = [&](int threads) {
    uvc_cloud_out o;
    std::memset(&o, 0, sizeof o);
    o.struct_size = sizeof o;
    o.threads = uint32_t(threads);
    o.positions = pos.data();
    o.normals = nrm.data();
    if (uvc_cloud_decode(file, size, &o, &st) != UVC_OK) throw std::runtime_error(c.name + ": uvc_cloud_decode: " + st.message);
  };
  Row r;
  r.input = c.name, r.family = "uvc", r.cloud = true, r.bound = bound, r.count = n;
  r.method = std::string("uvc-") + (keep ? "keep" : "reordered") + (position_error > 0 ? "-qp14step" : "-lossless");
  r.threads_nt = bench_threads(a.threads);
  try {
    r.enc_1t = median_seconds(a.runs, [&] { encode(1); });
    r.enc_nt = median_seconds(a.runs, [&] { encode(r.threads_nt); });
    r.dec_1t = median_seconds(a.runs, [&] { decode(1); });
    r.dec_nt = median_seconds(a.runs, [&] { decode(r.threads_nt); });
    uvc_cloud_info info;
    info.struct_size = sizeof info;
    if (uvc_cloud_inspect(file, size, &info, &st) != UVC_OK) throw std::runtime_error(c.name + ": uvc_cloud_inspect: " + st.message);
    r.bits_per_unit = 8.0 * double(size) / double(n);
    r.bits_per_normal = 8.0 * double(info.normals_bytes) / double(n);
    r.bits_per_position = 8.0 * double(info.positions_bytes) / double(n);
    std::vector<uint64_t> perm(order.begin(), order.end());
    r.max_deg = max_error(nrm.data(), c.normals.data(), n, perm.data());
    double mp = 0;
    for (size_t s = 0; s < n; ++s)
      for (int k = 0; k < 3; ++k) mp = std::max(mp, std::fabs(double(pos[3 * s + size_t(k)]) - c.positions[3 * order[s] + size_t(k)]));
    r.max_position_error = mp;
  } catch (...) {
    uvc_free(file);
    throw;
  }
  uvc_free(file);
  r.note = why;
  return r;
}

#ifdef UVC_BENCH_DRACO
// Draco on positions (qp) and normals (qn) at compression level cl (speed 10 - cl). The file timed
// and sized holds only those two attributes; the errors come from a second file that adds each
// point's index as a generic attribute, so that decoded points (reordered by the k-d tree) can be
// matched to their sources; its normals and positions are quantized alike.
std::unique_ptr<draco::PointCloud> draco_cloud(const CloudInput& c, bool with_normals, bool with_index) {
  const size_t n = c.normals.size() / 3;
  draco::PointCloudBuilder b;
  b.Start(draco::PointIndex::ValueType(n));
  b.SetAttributeValuesForAllPoints(b.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32), c.positions.data(), 12);
  if (with_normals) b.SetAttributeValuesForAllPoints(b.AddAttribute(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32), c.normals.data(), 12);
  std::vector<uint32_t> idx(n);
  for (size_t i = 0; i < n; ++i) idx[i] = uint32_t(i);
  if (with_index) b.SetAttributeValuesForAllPoints(b.AddAttribute(draco::GeometryAttribute::GENERIC, 1, draco::DT_UINT32), idx.data(), 4);
  std::unique_ptr<draco::PointCloud> pc = b.Finalize(false);
  if (!pc) throw std::runtime_error("draco: building the point cloud failed");
  return pc;
}

std::vector<uint8_t> draco_encode(const draco::PointCloud& pc, int cl, int qp, int qn) {
  draco::Encoder e;
  e.SetSpeedOptions(10 - cl, 10 - cl);
  e.SetAttributeQuantization(draco::GeometryAttribute::POSITION, qp);
  e.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, qn);
  draco::EncoderBuffer buf;
  const draco::Status st = e.EncodePointCloudToBuffer(pc, &buf);
  if (!st.ok()) throw std::runtime_error(std::string("draco: encoding failed: ") + st.error_msg());
  return std::vector<uint8_t>(buf.data(), buf.data() + buf.size());
}

std::unique_ptr<draco::PointCloud> draco_decode(const std::vector<uint8_t>& f) {
  draco::DecoderBuffer db;
  db.Init(reinterpret_cast<const char*>(f.data()), f.size());
  draco::Decoder d;
  auto r = d.DecodePointCloudFromBuffer(&db);
  if (!r.ok()) throw std::runtime_error(std::string("draco: decoding failed: ") + r.status().error_msg());
  return std::move(r).value();
}

Row bench_draco(const CloudInput& c, int cl, int qp, int qn, const BenchArgs& a) {
  const size_t n = c.normals.size() / 3;
  Row r;
  r.input = c.name, r.family = "draco", r.cloud = true, r.count = n;
  r.method = "draco-cl" + std::to_string(cl) + "-qn" + std::to_string(qn) + "-qp" + std::to_string(qp);
  std::vector<float> pos(3 * n), nrm(3 * n);
  std::vector<uint8_t> f;
  r.enc_1t = r.enc_nt = median_seconds(a.runs, [&] { f = draco_encode(*draco_cloud(c, true, false), cl, qp, qn); });
  r.dec_1t = r.dec_nt = median_seconds(a.runs, [&] {
    const std::unique_ptr<draco::PointCloud> pc = draco_decode(f);
    const draco::PointAttribute* pa = pc->GetNamedAttribute(draco::GeometryAttribute::POSITION);
    const draco::PointAttribute* na = pc->GetNamedAttribute(draco::GeometryAttribute::NORMAL);
    for (uint32_t i = 0; i < n; ++i) {
      pa->ConvertValue<float>(pa->mapped_index(draco::PointIndex(i)), 3, &pos[3 * i]);
      na->ConvertValue<float>(na->mapped_index(draco::PointIndex(i)), 3, &nrm[3 * i]);
    }
  });
  const size_t pos_only = draco_encode(*draco_cloud(c, false, false), cl, qp, qn).size();
  r.bits_per_unit = 8.0 * double(f.size()) / double(n);
  r.bits_per_position = 8.0 * double(pos_only) / double(n);
  r.bits_per_normal = r.bits_per_unit - r.bits_per_position;
  // errors: through the index attribute
  const std::unique_ptr<draco::PointCloud> pc = draco_decode(draco_encode(*draco_cloud(c, true, true), cl, qp, qn));
  const draco::PointAttribute* pa = pc->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  const draco::PointAttribute* na = pc->GetNamedAttribute(draco::GeometryAttribute::NORMAL);
  const draco::PointAttribute* ia = pc->GetNamedAttribute(draco::GeometryAttribute::GENERIC);
  if (!pa || !na || !ia || pc->num_points() != n) throw std::runtime_error("draco: the decoded cloud lacks points or attributes");
  std::vector<uint64_t> perm(n);
  double mp = 0;
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t src = 0;
    ia->ConvertValue<uint32_t>(ia->mapped_index(draco::PointIndex(i)), 1, &src);
    if (src >= n) throw std::runtime_error("draco: a decoded point index out of range");
    perm[i] = src;
    pa->ConvertValue<float>(pa->mapped_index(draco::PointIndex(i)), 3, &pos[3 * i]);
    na->ConvertValue<float>(na->mapped_index(draco::PointIndex(i)), 3, &nrm[3 * i]);
    for (int k = 0; k < 3; ++k) mp = std::max(mp, std::fabs(double(pos[3 * i + size_t(k)]) - c.positions[3 * src + size_t(k)]));
  }
  r.max_deg = max_error(nrm.data(), c.normals.data(), n, perm.data());
  r.max_position_error = mp;
  r.note = "bits per normal: the file less a positions-only file; one thread";
  return r;
}
#endif

// meshoptimizer's octahedral filter on the normals alone (the sweep's peer, bench_peers.cpp): no
// positions, no vertex codec; the filter's chunks run on all threads.
Row bench_meshopt(const CloudInput& c, const PeerConfig& pc, const BenchArgs& a) {
  BenchOptions o;
  o.runs = a.runs;
  o.threads = a.threads;
  const Measurement m = measure_peer(pc, c.normals, o);
  Row r;
  r.input = c.name, r.method = pc.method, r.family = "meshopt", r.cloud = true, r.count = m.count;
  r.bits_per_unit = r.bits_per_normal = m.bits_per_vector;
  r.bits_per_position = 0;
  r.max_deg = m.max_deg;
  r.enc_1t = m.encode.seconds_1t * double(m.count) / double(m.timed_count);
  r.enc_nt = m.encode.seconds_nt * double(m.count) / double(m.timed_count);
  r.dec_1t = m.decode.seconds_1t * double(m.count) / double(m.timed_count);
  r.dec_nt = m.decode.seconds_nt * double(m.count) / double(m.timed_count);
  r.threads_nt = m.threads_nt;
  r.note = "the filter on the normals alone (no positions; no vertex codec)";
  return r;
}

nlohmann::ordered_json report_head(const BenchArgs& a) {
  return {{"machine", machine_description()}, {"threads_nt", bench_threads(a.threads)}, {"runs", a.runs}, {"seed", a.seed}};
}

// The subcommands' body: an error is one line on stderr and status 1 (nothing was written).
template <class F>
int guarded(F&& body) {
  try {
    body();
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uvc: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace

int run_bench_images(const BenchArgs& a) {
  return guarded([&] {
    const std::vector<double> bounds = parse_bounds(a.bounds);
    std::vector<Row> rows;
    for (const ImageInput& im : image_inputs(a)) {
      if (!a.no_progress) std::fprintf(stderr, "uvc bench --images: %s\n", im.name.c_str());
      for (double b : bounds) rows.push_back(bench_uvc_image(im, b, a));
#ifdef UVC_BENCH_PNG
      rows.push_back(bench_png_oct(im, 8, a));
      rows.push_back(bench_png_oct(im, 12, a));
#endif
#ifdef UVC_BENCH_OPENEXR
      rows.push_back(bench_exr(im, Imf::ZIP_COMPRESSION, "zip", a));
      rows.push_back(bench_exr(im, Imf::PXR24_COMPRESSION, "pxr24", a));
      rows.push_back(bench_exr(im, Imf::DWAA_COMPRESSION, "dwaa", a));
#endif
    }
    nlohmann::ordered_json head = report_head(a);
    head["left_out"] = {
#ifndef UVC_BENCH_PNG
        "oct codes in PNG (libpng not found at configure time)",
#endif
#ifndef UVC_BENCH_OPENEXR
        "OpenEXR half ZIP/PXR24/DWAA (OpenEXR not found at configure time)",
#endif
        "oct12 in JPEG XL lossless (libjxl-dev not installed; oct12 in 16-bit PNG stands in)", "OpenEXR B44", "BC5"};
    write_tables(a.out, "images", rows, head);
    if (!a.no_charts) run_charts(a.out, a.python, a.no_progress);
  });
}

int run_bench_clouds(const BenchArgs& a) {
  return guarded([&] {
    const std::vector<double> bounds = parse_bounds(a.bounds);
    std::vector<Row> rows;
    for (const CloudInput& c : cloud_inputs(a)) {
      if (!a.no_progress) std::fprintf(stderr, "uvc bench --clouds: %s\n", c.name.c_str());
      const double step = draco_step(c.positions, 14);
      std::vector<std::pair<double, std::string>> targets;
      for (double b : bounds) targets.push_back({b, ""});
#ifdef UVC_BENCH_DRACO
      for (int cl : {0, 7})
        for (int qn : {8, 10, 12}) {
          rows.push_back(bench_draco(c, cl, 14, qn, a));
          if (cl == 0) targets.push_back({rows.back().max_deg, "at " + rows.back().method + "'s max error"});
        }
#endif
      for (const PeerConfig& pc : peer_configs({16}, false))
        if (pc.family == "meshopt") rows.push_back(bench_meshopt(c, pc, a));
      for (const auto& t : targets)
        for (int keep = 0; keep < 2; ++keep)
          for (double pe : {0.0, step / 2})
            if (pe == 0 || step > 0)  // (a cloud of one point, or of one place, has no step)
              rows.push_back(bench_uvc_cloud(c, t.first, keep != 0, pe, a, t.second));
    }
    nlohmann::ordered_json head = report_head(a);
    head["left_out"] = {
#ifndef UVC_BENCH_DRACO
        "Draco (not found at configure time)",
#endif
        "meshoptimizer's vertex codec (with and without zstd)"};
    write_tables(a.out, "clouds", rows, head);
    if (!a.no_charts) run_charts(a.out, a.python, a.no_progress);
  });
}

}  // namespace uvc::tools
