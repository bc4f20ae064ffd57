// Normal maps in and out: EXR (half or float), PNG and TIFF (8 or 16 bits), through OpenImageIO.
//
// Reading. The vectors are one per pixel, rows from the top, left to right ("pixel index"
// y * width + x of the data window). Which channels hold x, y, z:
//   * --channels A,B,C names them (two names with --reconstruct-z);
//   * else, per layer (the part of a channel name before its last '.', "" for plain names), the
//     first complete set of R,G,B / X,Y,Z / x,y,z (then the same, ignoring case). A layer whose
//     name contains "normal" (or is "N") wins over the others, then the unnamed layer; any other
//     choice between several layers is an error that asks for --channels.
// Values. Float and half pixels (and signed integers) are the components themselves. Unsigned
// integer pixels v of b bits hold c = v / (2^b - 1) in [0, 1] and decode as n = 2c - 1, blue (z)
// exactly like red and green: the flat tangent-space normal (0, 0, 1) is stored as (128, 128, 255)
// in 8 bits. --flip-y negates y after decoding (green pointing down, the DirectX convention).
// --reconstruct-z reads only x and y (two-channel maps, e.g. BC5/RG) and sets
// z = sqrt(max(0, 1 - x^2 - y^2)). --color-encoded: float or half channels hold c = (n + 1) / 2,
// as some renderers write their normal pass, and decode as n = 2c - 1.
// Parts. A multi-part EXR (or multi-page TIFF) is read one part at a time: --part names it (an
// index or a name); else the only part with channels to read normals from, or among several the
// only one whose part or layer name says normal (as for layers); any other case is an error that
// lists the parts.
// Mask. A pixel has no normal when the selected layer's alpha channel ("A") is 0, when a
// component is NaN or infinite, or when all three components are 0 (float images; with
// --reconstruct-z x = y = 0 is the flat normal, not a hole; with --color-encoded c = 0 or n = 0).
//
// Writing. Channels R, G, B. EXR stores the components (half or float); masked pixels are written
// as the vectors given (0, or NaN). PNG and TIFF store v = round((n + 1) / 2 * (2^b - 1)),
// clamped, and get an alpha channel A (0 on masked pixels, whose colour is 0, else full) when any
// pixel is masked. Output goes to memory and then through write_file_atomic.
#pragma once

#include "formats_api.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace uvc::io {

// The data and display windows from one image description to another (NormalImage, RawImage,
// ImageLayout, uvc_image_desc); a display window of size 0 is the data window.
template <class To, class From>
void copy_windows(To& t, const From& f) {
  using Size = decltype(t.width);
  using Full = decltype(t.full_width);
  t.width = Size(f.width);
  t.height = Size(f.height);
  t.x = f.x;
  t.y = f.y;
  t.full_x = f.full_x;
  t.full_y = f.full_y;
  t.full_width = Full(f.full_width > 0 ? f.full_width : f.width);
  t.full_height = Full(f.full_height > 0 ? f.full_height : f.height);
}


struct ImageOptions {
  std::string channels;       // "N.x,N.y,N.z"; empty: chosen by name
  bool reconstruct_z = false; // two channels, z reconstructed
  bool flip_y = false;        // y = -y on reading (and on writing)
  std::string part;           // a part (subimage) by index or name; empty: the one part that holds normals
  bool color_encoded = false; // float channels hold c = (n + 1) / 2: n = 2c - 1 (the image layout)
};

// Why a pixel holds no normal; 0 when it holds one.
enum PixelState : uint8_t { kPixelNormal = 0, kPixelZero = 1, kPixelNotFinite = 2, kPixelAlpha = 3 };

struct ImageLayout {
  int width = 0, height = 0;
  int x = 0, y = 0, full_x = 0, full_y = 0, full_width = 0, full_height = 0;
  PixelType type = PixelType::unknown;
  std::string format;                  // OpenImageIO's name: "openexr", "png", "tiff"
  std::vector<std::string> channels;   // the channels the vectors come from (x, y[, z])
  std::string alpha;                   // the alpha channel of the mask, or ""
  size_t pixels() const { return size_t(width) * size_t(height); }
  std::string size_text() const { return std::to_string(width) + "x" + std::to_string(height); }
};

struct NormalImage {
  ImageLayout layout;
  std::vector<float> xyz;      // 3 per pixel; masked pixels hold (0, 0, 0), or NaN where not finite
  std::vector<uint8_t> state;  // a PixelState per pixel
  size_t masked() const;
};

// .exr, .png, .tif, .tiff (any case).
bool is_image_path(const std::string& path);

// Throws io::Error naming the file: missing, unreadable, no usable channels, ambiguous layers.
NormalImage read_normal_image(const std::string& path, const ImageOptions& options);

// The channel choice on its own (x, y, z indices; z = -1 with reconstruct_z; alpha or -1), for
// messages and tests. `what` names the file in errors.
struct ChannelChoice {
  int x = -1, y = -1, z = -1, alpha = -1;
};
ChannelChoice choose_channels(const std::vector<std::string>& names, const ImageOptions& options, const std::string& what);

// The pixel types an output file can take, and the default for it given the source's type.
PixelType output_pixel_type(const std::string& path, PixelType requested, PixelType like);
PixelType parse_pixel_type(const std::string& name);  // "uint8", "uint16", "half", "float"; throws

// One vector per pixel of `layout` (only its size and origin are used). state (may be null):
// non-zero marks a pixel without a vector. flip_y negates y as written.
void write_normal_image(const std::string& path, const ImageLayout& layout, const float* xyz, const uint8_t* state, PixelType type, bool flip_y,
                        const std::vector<std::string>& inputs = {});

// The angular-error image, from errors in degrees per pixel (negative: no vector there).
//   .exr: one float channel "Y" holding the error in degrees; NaN where there is no vector.
//   .png: 8-bit heat map: t = min(error / scale_deg, 1) coloured black (0) -> red (1/3) ->
//         yellow (2/3) -> white (1): R = 3t, G = 3t - 1, B = 3t - 2, each clamped to [0, 1] and
//         scaled to 0..255; with an alpha channel (0 where there is no vector) when any pixel has none.
void write_error_image(const std::string& path, const ImageLayout& layout, const double* error_deg, double scale_deg,
                       const std::vector<std::string>& inputs = {});
void heat_color(double t, uint8_t rgb[3]);
bool is_error_image_path(const std::string& path);  // .exr or .png

// Raw access to the image files, as the module reads and writes them (tests make their inputs
// with these; the normal-map functions above are built on them).
RawImage read_raw_image(const std::string& path, int part = 0);
// The part that options pick (see "Parts" above), read; note (may be null) says which and why
// for a file of several parts, "" for one.
RawImage read_raw_image(const std::string& path, const ImageOptions& options, std::string* note);
void write_raw_image(const std::string& path, const ImageWrite& request, const std::vector<std::string>& inputs = {});

}  // namespace uvc::io
