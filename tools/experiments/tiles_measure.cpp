// Fixed-rate tiles (codec 4, SPEC.md section 25) against plain per-pixel oct codes at the same
// bits, on data-gen's normal maps: the tables of SPEC.md 25.7. Per map, bits B and tile size T:
// mean and max error (degrees, every valid pixel as written in the map's own pixel type) and
// bits per pixel (the whole file for tiles; B for plain oct, codes only). Then the margin sweep.
//   uvc_tiles_measure [--threads N]
#include "image/half.hpp"
#include "image/tiles.hpp"
#include "internal/quantizer.hpp"
#include "normal_maps.hpp"

#include <uvc/uvc.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

using uvc::detail::dvec3;
using uvc::detail::image::float_to_half;
using uvc::detail::image::half_to_float;

struct Map {
  std::string name;
  uvc_image_desc d;
  std::vector<uint8_t> values, mask;  // 3 values of the pixel type per pixel
  std::vector<dvec3> ref;             // the source normalized in double (valid pixels)
};

size_t vsize(uint32_t t) { return t == UVC_PIXEL_F32 ? 4 : t == UVC_PIXEL_U8 ? 1 : 2; }

double component(const uint8_t* p, uint32_t t) {
  if (t == UVC_PIXEL_U8) return 2.0 * p[0] / 255.0 - 1.0;
  if (t == UVC_PIXEL_F16) return half_to_float(uint16_t(p[0] | p[1] << 8));
  float f;
  std::memcpy(&f, p, 4);
  return f;
}

void finish(Map& m) {
  const size_t n = m.mask.size(), vb = vsize(m.d.pixel_type);
  m.ref.assign(n, dvec3(0.0));
  for (size_t p = 0; p < n; ++p) {
    if (!m.mask[p]) continue;
    dvec3 v(component(&m.values[3 * vb * p], m.d.pixel_type), component(&m.values[3 * vb * p + vb], m.d.pixel_type),
            component(&m.values[3 * vb * p + 2 * vb], m.d.pixel_type));
    m.ref[p] = v / std::sqrt(glm::dot(v, v));
  }
}

Map tangent(uint32_t type) {
  Map m;
  uvc::datagen::TangentMap tp;
  const std::vector<uint8_t> rgb = uvc::datagen::tangent_map(1, tp);
  uvc_image_desc_init(&m.d);
  m.d.width = tp.width, m.d.height = tp.height, m.d.pixel_type = type;
  m.mask.assign(size_t(tp.width) * tp.height, 1);
  m.name = std::string("tangent 512x512 ") + (type == UVC_PIXEL_U8 ? "u8" : "f32");
  if (type == UVC_PIXEL_U8) m.values = rgb;
  else {
    m.values.resize(rgb.size() * 4);
    for (size_t i = 0; i < rgb.size(); ++i) {
      const float f = float(2.0 * rgb[i] / 255.0 - 1.0);
      std::memcpy(&m.values[4 * i], &f, 4);
    }
  }
  finish(m);
  return m;
}

Map render(uint32_t type) {
  Map m;
  uvc::datagen::RenderPass rp;
  const uvc::datagen::RenderPassImage img = uvc::datagen::render_pass(1, rp);
  uvc_image_desc_init(&m.d);
  m.d.width = rp.width, m.d.height = rp.height, m.d.pixel_type = type;
  m.mask = img.mask;
  m.name = std::string("render 640x360 ") + (type == UVC_PIXEL_F16 ? "f16" : "f32");
  const size_t vb = vsize(type);
  m.values.assign(img.xyz.size() * vb, 0);
  for (size_t i = 0; i < img.xyz.size(); ++i) {
    if (type == UVC_PIXEL_F16) {
      const uint16_t h = float_to_half(img.xyz[i]);
      m.values[2 * i] = uint8_t(h), m.values[2 * i + 1] = uint8_t(h >> 8);
    } else {
      std::memcpy(&m.values[4 * i], &img.xyz[i], 4);
    }
  }
  finish(m);
  return m;
}

struct Result {
  double mean = 0, max = 0, bpp = 0;
};

// Errors of what a decoder writes (values of the pixel type) against the source.
void measure(const Map& m, const std::vector<uint8_t>& values, Result& r) {
  const size_t vb = vsize(m.d.pixel_type);
  double sum = 0;
  size_t k = 0;
  for (size_t p = 0; p < m.mask.size(); ++p) {
    if (!m.mask[p]) continue;
    const dvec3 g(component(&values[3 * vb * p], m.d.pixel_type), component(&values[3 * vb * p + vb], m.d.pixel_type),
                  component(&values[3 * vb * p + 2 * vb], m.d.pixel_type));
    const double e = std::atan2(glm::length(glm::cross(m.ref[p], g)), glm::dot(m.ref[p], g)) * (180.0 / M_PI);
    sum += e, ++k, r.max = std::max(r.max, e);
  }
  r.mean = k ? sum / double(k) : 0;
}

Result tiles(const Map& m, uint32_t bits, uint32_t tile, uint32_t threads) {
  uvc_image_params p;
  uvc_image_params_init(&p);
  p.tile_size = tile, p.bits = bits, p.threads = threads;
  std::vector<uint8_t> f(m.values.size() * 2 + 65536);
  size_t w = 0;
  uvc_status st;
  if (uvc_image_encode(&m.d, m.values.data(), 3 * vsize(m.d.pixel_type), 0, m.mask.data(), &p, nullptr, 0, f.data(), f.size(), &w, &st) != UVC_OK) {
    std::fprintf(stderr, "encode: %s\n", st.message);
    std::exit(1);
  }
  std::vector<uint8_t> values(m.values.size());
  if (uvc_image_decode(f.data(), w, nullptr, values.data(), nullptr, m.mask.size(), threads, &st) != UVC_OK) {
    std::fprintf(stderr, "decode: %s\n", st.message);
    std::exit(1);
  }
  Result r;
  measure(m, values, r);
  r.bpp = double(w) * 8.0 / double(m.mask.size());
  return r;
}

// Plain oct: each pixel's own B-bit code over the whole sphere, decoded to float32 and written in
// the pixel type as codec 4 writes it (SPEC.md 25.4).
Result plain_oct(const Map& m, int bits) {
  const uvc::detail::OctQuantizer q(bits);
  const uint32_t t = m.d.pixel_type;
  const size_t vb = vsize(t);
  std::vector<uint8_t> values(m.values.size(), 0);
  for (size_t p = 0; p < m.mask.size(); ++p) {
    if (!m.mask[p]) continue;
    const dvec3 d = q.decode(q.encode(m.ref[p]));
    const double c[3] = {d.x, d.y, d.z};
    for (int k = 0; k < 3; ++k) {
      const float f = float(c[k]);
      uint8_t* o = &values[3 * vb * p + size_t(k) * vb];
      if (t == UVC_PIXEL_U8) o[0] = uint8_t(std::min(255.0, std::max(0.0, std::floor((double(f) + 1.0) * 127.5 + 0.5))));
      else if (t == UVC_PIXEL_F16) {
        const uint16_t h = float_to_half(f);
        o[0] = uint8_t(h), o[1] = uint8_t(h >> 8);
      } else std::memcpy(o, &f, 4);
    }
  }
  Result r;
  measure(m, values, r);
  r.bpp = bits;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  uint32_t threads = 0;
  if (argc == 3 && std::strcmp(argv[1], "--threads") == 0) threads = uint32_t(std::atoi(argv[2]));
  const Map maps[] = {tangent(UVC_PIXEL_U8), tangent(UVC_PIXEL_F32), render(UVC_PIXEL_F16), render(UVC_PIXEL_F32)};
  if (argc == 2 && std::strcmp(argv[1], "--sweep-only") == 0) goto sweep;
  std::printf("| map | B | plain oct: mean / max deg (B b/px) | T = 8 | T = 16 | T = 32 | T = 64 |\n|---|---|---|---|---|---|---|\n");
  for (const Map& m : maps)
    for (int b : {12, 16, 20}) {
      const Result o = plain_oct(m, b);
      std::printf("| %s | %d | %.4g / %.4g |", m.name.c_str(), b, o.mean, o.max);
      for (uint32_t t : {8u, 16u, 32u, 64u}) {
        const Result r = tiles(m, uint32_t(b), t, threads);
        std::printf(" %.4g / %.4g (%.3f) |", r.mean, r.max, r.bpp);
      }
      std::printf("\n");
    }
  for (const Map& m : maps) {
    size_t valid = 0;
    for (uint8_t v : m.mask) valid += v;
    std::printf("%s: %.1f%% of pixels hold a normal\n", m.name.c_str(), 100.0 * double(valid) / double(m.mask.size()));
  }
sweep:
  // The margin on each tile's ratio (codec 0's reason: the cap's rim maps to the antipode).
  std::printf("\nmargin sweep, render f32 and tangent f32, B = 16, T = 16: mean / max deg\n");
  for (int iters : {0, 8, 32})
  for (double margin : {0.0, 0.1, 0.25, 0.5, 0.75, 1.0, 2.0}) {
    std::printf("cap steps %d, margin %.2f:", iters, margin);
    for (int mi : {3, 1}) {
      const Map& m = maps[mi];
      uvc::detail::image::Source s;
      s.width = m.d.width, s.height = m.d.height;
      s.xyz = reinterpret_cast<const float*>(m.values.data());
      s.mask = m.mask.data();
      uvc::detail::image::tiles::Params p;
      p.bits = 16, p.tile_log2 = 4, p.margin = margin, p.threads = 2, p.cap_iterations = iters;
      uvc::detail::image::Encoded e;
      uvc::detail::image::Decoded d;
      if (!uvc::detail::image::tiles::encode(s, p, e).ok() || !uvc::detail::image::tiles::decode(e.payload.data(), e.payload.size(), 2, d).ok()) return 1;
      Result r;
      measure(m, d.typed, r);
      std::printf("  %s %.4g / %.4g", m.name.c_str(), r.mean, r.max);
    }
    std::printf("\n");
  }
  return 0;
}
