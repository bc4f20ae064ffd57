// uvc_image_speed: decode speed of image files (uvc_image_decode, 1 and 2 threads) against libpng
// decoding the oct8 PNG of the same image (what issue 8's decode goal names), on data-gen's maps.
// docs/image-codec.md's speed table comes from here (tools/experiments/image_speed_ab.py alternates
// two builds of it, before and after a change).
//
//   uvc_image_speed [repeat=N] [only=NAME] [save=DIR] [bounds=0.94,0.06]
//   uvc_image_speed decode=FILE.uvc [repeat=N] [threads=N]   (decode only: for a profiler)
//
// Images: bumps (tangent 1024^2, seed 3), grain (tangent 512^2, grain 0.8, seed 4), render
// (960 x 540 world-space pass, seed 5) as half and as float; bounds 0.94 and 0.06 degrees and
// lossless for the 8-bit maps. Per row: a hash of the file (1 thread; 2 and 7 threads are checked
// to give the same bytes), a hash of the decoded xyz and values, and the median over interleaved
// repeats of process CPU time and wall time for uvc 1 thread, uvc 2 threads, libpng + oct
// decoding to float (as uvc bench times it) and libpng alone (the rows read, CPU time only).
// save=DIR writes the files.
#include "image/half.hpp"
#include "normal_maps.hpp"
#include "uvc/uvc.h"

#include <png.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

struct Image {
  std::string name;
  uint32_t width = 0, height = 0, type = UVC_PIXEL_U8;
  std::vector<uint8_t> pixels;  // in the pixel type, 3 components
  std::vector<float> xyz;       // reference, for the oct8 PNG
  std::vector<uint8_t> mask;    // empty: all valid
};

uint64_t fnv(const void* p, size_t n, uint64_t h = 1469598103934665603ull) {
  const uint8_t* b = static_cast<const uint8_t*>(p);
  for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

std::vector<Image> images() {
  using namespace uvc::datagen;
  std::vector<Image> out;
  auto tangent = [&](const char* name, uint32_t side, double grain, uint64_t seed) {
    TangentMap t;
    t.width = t.height = side;
    t.grain_steps = grain;
    Image im;
    im.name = name, im.width = im.height = side, im.type = UVC_PIXEL_U8;
    im.pixels = tangent_map(seed, t);
    im.xyz.resize(im.pixels.size());
    for (size_t i = 0; i < im.pixels.size(); ++i) im.xyz[i] = float(2.0 * im.pixels[i] / 255.0 - 1.0);
    out.push_back(std::move(im));
  };
  tangent("bumps", 1024, 0, 3);
  tangent("grain", 512, 0.8, 4);
  RenderPass r;
  r.width = 960, r.height = 540;
  RenderPassImage p = render_pass(5, r);
  for (uint32_t type : {uint32_t(UVC_PIXEL_F16), uint32_t(UVC_PIXEL_F32)}) {
    Image im;
    im.name = type == UVC_PIXEL_F16 ? "render-f16" : "render-f32";
    im.width = r.width, im.height = r.height, im.type = type;
    im.xyz = p.xyz;
    im.mask = p.mask;
    if (type == UVC_PIXEL_F16) {
      im.pixels.resize(p.xyz.size() * 2);
      for (size_t i = 0; i < p.xyz.size(); ++i) {
        const uint16_t h = uvc::detail::image::float_to_half(p.xyz[i]);
        std::memcpy(&im.pixels[2 * i], &h, 2);
      }
    } else {
      im.pixels.resize(p.xyz.size() * 4);
      std::memcpy(im.pixels.data(), p.xyz.data(), im.pixels.size());
    }
    out.push_back(std::move(im));
  }
  return out;
}

// ---- oct8 codes in PNG, as uvc bench writes them (tools/bench/bench_layouts.cpp) ----

void oct_encode(const float* n, uint32_t* c) {
  double x = n[0], y = n[1], z = n[2];
  const double l1 = std::fabs(x) + std::fabs(y) + std::fabs(z);
  x /= l1, y /= l1, z /= l1;
  if (z < 0) {
    const double ox = (1 - std::fabs(y)) * (x >= 0 ? 1 : -1), oy = (1 - std::fabs(x)) * (y >= 0 ? 1 : -1);
    x = ox, y = oy;
  }
  c[0] = uint32_t(std::lround((x * 0.5 + 0.5) * 255.0));
  c[1] = uint32_t(std::lround((y * 0.5 + 0.5) * 255.0));
}

void oct_decode(const uint32_t* c, float* n) {
  double x = c[0] / 255.0 * 2 - 1, y = c[1] / 255.0 * 2 - 1;
  const double z = 1 - std::fabs(x) - std::fabs(y);
  if (z < 0) {
    const double ox = (1 - std::fabs(y)) * (x >= 0 ? 1 : -1), oy = (1 - std::fabs(x)) * (y >= 0 ? 1 : -1);
    x = ox, y = oy;
  }
  const double l = std::sqrt(x * x + y * y + z * z);
  n[0] = float(x / l), n[1] = float(y / l), n[2] = float(z / l);
}

void png_write_raw(const uint8_t* raw, uint32_t w, uint32_t h, int ch, std::vector<uint8_t>& file);

void png_write(const Image& im, std::vector<uint8_t>& file) {
  const bool masked = !im.mask.empty();
  const int ch = masked ? 3 : 2;
  const size_t px = size_t(im.width) * im.height;
  std::vector<uint8_t> raw(px * size_t(ch), 0);
  for (size_t i = 0; i < px; ++i) {
    uint32_t c[3] = {0, 0, 0};
    if (!masked || im.mask[i]) oct_encode(&im.xyz[3 * i], c), c[2] = 255;
    for (int k = 0; k < ch; ++k) raw[i * size_t(ch) + size_t(k)] = uint8_t(c[k]);
  }
  png_write_raw(raw.data(), im.width, im.height, ch, file);
}

// (its own frame: nothing live across its setjmp but its arguments, which it never changes)
void png_write_raw(const uint8_t* raw, uint32_t w, uint32_t h, int ch, std::vector<uint8_t>& file) {
  file.clear();
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("libpng: encoding failed");
  }
  png_set_write_fn(
      png, &file,
      [](png_structp p, png_bytep d, png_size_t n) {
        auto* f = static_cast<std::vector<uint8_t>*>(png_get_io_ptr(p));
        f->insert(f->end(), d, d + n);
      },
      nullptr);
  png_set_IHDR(png, info, w, h, 8, ch == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY_ALPHA, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 9);
  png_write_info(png, info);
  for (uint32_t y = 0; y < h; ++y) png_write_row(png, raw + size_t(y) * w * size_t(ch));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
}

struct Reader {
  const std::vector<uint8_t>* f;
  size_t at;
};

// oct: the codes decoded to float vectors (what uvc bench times), else the rows read only.
void png_rows(png_structp png, png_infop info, uint32_t w, uint32_t h, bool oct, std::vector<float>& out) {
  const size_t ch = png_get_channels(png, info);
  std::vector<uint8_t> row(size_t(w) * ch);
  out.assign(size_t(w) * h * 3, 0.0f);
  for (uint32_t y = 0; y < h; ++y) {
    png_read_row(png, row.data(), nullptr);
    if (!oct) continue;
    for (uint32_t x = 0; x < w; ++x) {
      uint32_t c[3];
      for (size_t k = 0; k < ch; ++k) c[k] = row[x * ch + k];
      if (ch == 3 && c[2] == 0) continue;
      oct_decode(c, &out[3 * (size_t(y) * w + x)]);
    }
  }
}

void png_read(const std::vector<uint8_t>& file, uint32_t w, uint32_t h, bool oct, std::vector<float>& out) {
  Reader rd{&file, 0};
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
  png_rows(png, info, w, h, oct, out);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
}

// ---- timing ----

struct Times {
  std::vector<double> cpu, wall;
  template <class F>
  void run(F&& f) {
    const double c0 = double(std::clock()) / CLOCKS_PER_SEC;
    const auto w0 = std::chrono::steady_clock::now();
    f();
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count());
    cpu.push_back(double(std::clock()) / CLOCKS_PER_SEC - c0);
  }
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

std::vector<uint8_t> encode(const Image& im, double bound, bool lossless, uint32_t threads) {
  uvc_image_desc d;
  uvc_image_desc_init(&d);
  d.width = im.width, d.height = im.height, d.pixel_type = im.type;
  uvc_image_params p;
  uvc_image_params_init(&p);
  p.max_error_deg = bound;
  p.lossless = lossless;
  p.threads = threads;
  const size_t vb = im.type == UVC_PIXEL_U8 ? 1 : im.type == UVC_PIXEL_F16 ? 2 : 4;
  std::vector<uint8_t> file(size_t(im.width) * im.height * 16 + 65536);
  size_t written = 0;
  uvc_status st;
  if (uvc_image_encode(&d, im.pixels.data(), 3 * vb, 0, im.mask.empty() ? nullptr : im.mask.data(), &p, nullptr, 0, file.data(), file.size(),
                       &written, &st) != UVC_OK)
    throw std::runtime_error(im.name + ": " + st.message);
  file.resize(written);
  return file;
}

// decode=FILE: the file decoded `repeat` times (for a profiler), its time per decode printed.
int decode_only(const std::string& path, int repeat, int threads) {
  std::ifstream f(path, std::ios::binary);
  const std::vector<uint8_t> file((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  uvc_image_desc d;
  uvc_image_desc_init(&d);
  uvc_status st;
  if (uvc_image_inspect(file.data(), file.size(), &d, nullptr, 0, nullptr, &st) != UVC_OK)
    return std::fprintf(stderr, "%s: %s\n", path.c_str(), st.message), 1;
  const size_t px = size_t(d.width) * d.height;
  std::vector<float> xyz(px * 3);
  std::vector<uint8_t> values(px * 12), mask(px);
  Times t;
  for (int r = 0; r < repeat; ++r)
    t.run([&] {
      if (uvc_image_decode(file.data(), file.size(), xyz.data(), values.data(), mask.data(), px, uint32_t(threads), &st) != UVC_OK)
        std::fprintf(stderr, "%s: %s\n", path.c_str(), st.message), std::exit(1);
    });
  std::printf("%s: %.2f Mpx/CPU-s, %.2f Mpx/s\n", path.c_str(), double(px) / 1e6 / median(t.cpu), double(px) / 1e6 / median(t.wall));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 9;
  std::string only, save, decode_path;
  std::vector<double> bound_list = {0.94, 0.06};
  int threads = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("repeat=", 0) == 0) repeat = std::max(1, std::atoi(a.c_str() + 7));
    else if (a.rfind("only=", 0) == 0) only = a.substr(5);
    else if (a.rfind("save=", 0) == 0) save = a.substr(5);
    else if (a.rfind("decode=", 0) == 0) decode_path = a.substr(7);
    else if (a.rfind("bounds=", 0) == 0) {
      bound_list.clear();
      for (size_t at = 7; at < a.size();) {
        const size_t comma = std::min(a.find(',', at), a.size());
        bound_list.push_back(std::atof(a.substr(at, comma - at).c_str()));
        at = comma + 1;
      }
    }
    else if (a.rfind("threads=", 0) == 0) threads = std::max(1, std::atoi(a.c_str() + 8));
    else return std::fprintf(stderr, "usage: %s [repeat=N] [only=NAME] [save=DIR]\n", argv[0]), 2;
  }
  if (!decode_path.empty()) return decode_only(decode_path, repeat, threads);
  try {
    for (const Image& im : images()) {
      if (!only.empty() && im.name.find(only) == std::string::npos) continue;
      const size_t px = size_t(im.width) * im.height;
      std::vector<uint8_t> png;
      png_write(im, png);
      std::vector<double> bounds = bound_list;
      if (im.type == UVC_PIXEL_U8) bounds.push_back(0);  // 0: lossless
      for (double bound : bounds) {
        const bool lossless = bound == 0;
        const std::vector<uint8_t> file = encode(im, lossless ? 0.5 : bound, lossless, 1);
        const bool same = encode(im, bound ? bound : 0.5, lossless, 2) == file && encode(im, bound ? bound : 0.5, lossless, 7) == file;
        const std::string tag = im.name + "-" + (lossless ? std::string("lossless") : std::to_string(bound).substr(0, 5));
        if (!save.empty()) std::ofstream(save + "/" + tag + ".uvc", std::ios::binary).write(reinterpret_cast<const char*>(file.data()), std::streamsize(file.size()));
        const size_t vb = im.type == UVC_PIXEL_U8 ? 1 : im.type == UVC_PIXEL_F16 ? 2 : 4;
        std::vector<float> xyz(px * 3);
        std::vector<uint8_t> values(px * 3 * vb), mask(px);
        std::vector<float> pngout;
        uvc_status st;
        auto dec = [&](uint32_t threads) {
          if (uvc_image_decode(file.data(), file.size(), xyz.data(), values.data(), mask.data(), px, threads, &st) != UVC_OK)
            throw std::runtime_error(tag + ": " + st.message);
        };
        dec(1);
        const uint64_t hash = fnv(mask.data(), mask.size(), fnv(values.data(), values.size(), fnv(xyz.data(), xyz.size() * 4)));
        Times t1, t2, tp, tr;
        for (int r = 0; r < repeat; ++r) {
          t1.run([&] { dec(1); });
          t2.run([&] { dec(2); });
          tp.run([&] { png_read(png, im.width, im.height, true, pngout); });
          tr.run([&] { png_read(png, im.width, im.height, false, pngout); });
        }
        const double mpx = double(px) / 1e6;
        std::printf("{\"image\": \"%s\", \"bound\": \"%s\", \"bpp\": %.4f, \"png_bpp\": %.4f, \"file\": \"%016llx\", \"same_bytes_2_7\": %s, "
                    "\"decoded\": \"%016llx\", \"uvc1_cpu\": %.2f, \"uvc1_wall\": %.2f, \"uvc2_cpu\": %.2f, \"uvc2_wall\": %.2f, "
                    "\"png_cpu\": %.2f, \"png_wall\": %.2f, \"png_raw_cpu\": %.2f}\n",
                    im.name.c_str(), lossless ? "lossless" : std::to_string(bound).substr(0, 5).c_str(), 8.0 * double(file.size()) / double(px),
                    8.0 * double(png.size()) / double(px), (unsigned long long)fnv(file.data(), file.size()), same ? "true" : "false",
                    (unsigned long long)hash, mpx / median(t1.cpu), mpx / median(t1.wall), mpx / median(t2.cpu), mpx / median(t2.wall),
                    mpx / median(tp.cpu), mpx / median(tp.wall), mpx / median(tr.cpu));
        std::fflush(stdout);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uvc_image_speed: %s\n", e.what());
    return 1;
  }
  return 0;
}
