#include "heatmap.hpp"

#include "vector_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace uvc::io {

namespace {

// 3x5 glyphs, one row per 3 bits (top row first, the high bit on the left).
const char* glyph(char c) {
  static const char* const digits[10] = {"\7\5\5\5\7", "\2\6\2\2\7", "\7\1\7\4\7", "\7\1\7\1\7", "\5\5\7\1\1",
                                          "\7\4\7\1\7", "\7\4\7\5\7", "\7\1\1\1\1", "\7\5\7\5\7", "\7\5\7\1\7"};
  if (c >= '0' && c <= '9') return digits[c - '0'];
  switch (c) {
    case '.': return "\0\0\0\0\2";
    case '-': return "\0\0\7\0\0";
    case 'e': return "\0\7\7\4\7";
    case '+': return "\0\2\7\2\0";
    case 'd': return "\1\1\7\5\7";
    case 'g': return "\7\5\7\1\6";
    default: return "\0\0\0\0\0";
  }
}

constexpr int kScale = 2;           // font pixels per glyph pixel
constexpr int kGlyphW = 4 * kScale;  // 3 columns and a space

struct Canvas {
  int w, h;
  std::vector<float> px;  // RGBA in [0, 1]
  void set(int x, int y, const uint8_t rgb[3], float a) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    float* o = px.data() + (size_t(y) * size_t(w) + size_t(x)) * 4;
    for (int c = 0; c < 3; ++c) o[c] = float(rgb[c] / 255.0);
    o[3] = a;
  }
  void text(int x, int y, const std::string& s) {
    static const uint8_t white[3] = {255, 255, 255};
    for (char ch : s) {
      const char* g = glyph(ch);
      for (int r = 0; r < 5; ++r)
        for (int col = 0; col < 3; ++col)
          if (g[r] & (4 >> col))
            for (int dy = 0; dy < kScale; ++dy)
              for (int dx = 0; dx < kScale; ++dx) set(x + col * kScale + dx, y + r * kScale + dy, white, 1.0f);
      x += kGlyphW;
    }
  }
};

std::string label(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

}  // namespace

void write_heatmap(const std::string& path, int width, int height, const double* err, double scale_deg, const std::vector<std::string>& inputs) {
  if (!(scale_deg > 0.0) || !std::isfinite(scale_deg)) throw Error(path + ": the heat map's scale must be a positive number of degrees");
  const int band = 4 + 10 + 4 + 5 * kScale + 4;
  Canvas cv{std::max(width, 96), height + band, {}};
  cv.px.assign(size_t(cv.w) * size_t(cv.h) * 4, 0.0f);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double e = err[size_t(y) * size_t(width) + size_t(x)];
      if (e < 0) continue;  // no normal: transparent
      uint8_t rgb[3];
      heat_color(e / scale_deg, rgb);
      cv.set(x, y, rgb, 1.0f);
    }
  const uint8_t black[3] = {0, 0, 0};
  for (int y = height; y < cv.h; ++y)
    for (int x = 0; x < cv.w; ++x) cv.set(x, y, black, 1.0f);
  for (int x = 0; x < cv.w; ++x) {  // the bar: 0 at the left edge, the full scale at the right
    uint8_t rgb[3];
    heat_color(cv.w > 1 ? double(x) / double(cv.w - 1) : 1.0, rgb);
    for (int y = height + 4; y < height + 14; ++y) cv.set(x, y, rgb, 1.0f);
  }
  const int ty = height + 18;
  const std::string lo = "0", mid = label(scale_deg / 2), hi = label(scale_deg) + "deg";
  cv.text(1, ty, lo);
  cv.text(cv.w / 2 - int(mid.size()) * kGlyphW / 2, ty, mid);
  cv.text(cv.w - int(hi.size()) * kGlyphW, ty, hi);
  ImageWrite w;
  w.format = "png";
  w.width = cv.w;
  w.height = cv.h;
  w.channels = {"R", "G", "B", "A"};
  w.file_type = PixelType::uint8;
  w.pixels = cv.px.data();
  write_raw_image(path, w, inputs);
}

}  // namespace uvc::io
