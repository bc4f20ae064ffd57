// uvc::convert: normal maps and point clouds from files to arrays and back, and the glue to
// libuvc's image and cloud layouts, for pipelines that do what `uvc encode` / `uvc decode` do
// without the command line. Installed with libuvc in the same CMake package:
//
//   find_package(uvc CONFIG REQUIRED)
//   target_link_libraries(app PRIVATE uvc::convert)   # brings uvc::uvc (uvc/uvc.h) too
//
// A shared library (libuvcconvert.so). It loads the file-format code on first use from two
// modules installed beside it, <libdir>/uvc/uvc_images.so (OpenImageIO) and uvc_clouds.so
// (Open3D): a consumer compiles and links against neither package, and a process that reads no
// image never loads OpenImageIO. $UVC_MODULE_DIR overrides where they are looked for.
//
// Every function throws uvc::convert::Error with a message naming the file and the problem; none
// writes a partial file (outputs go to a temporary file renamed into place). Thread safe: calls
// may run at once (the format modules serialize what their packages need serialized).
// The rules (which channels, what a pixel without a normal is, PLY types) are
// tools/convert/README.md's; this header names them briefly.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#if defined(__GNUC__)
#define UVC_CONVERT_API __attribute__((visibility("default")))
#else
#define UVC_CONVERT_API
#endif

namespace uvc::convert {

struct UVC_CONVERT_API Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// ---- Normal maps (.exr, .png, .tif/.tiff) ---------------------------------------------------

enum class PixelType : uint8_t { unknown = 0, uint8, uint16, half, float32 };

struct ImageOptions {
  std::string channels;        // "N.x,N.y,N.z" (two names with reconstruct_z); empty: chosen by name
  bool reconstruct_z = false;  // two channels x, y; z = sqrt(max(0, 1 - x^2 - y^2))
  bool flip_y = false;         // y = -y on reading and on writing (green down, DirectX)
};

struct NormalImage {
  int width = 0, height = 0;                                                  // the data window
  int x = 0, y = 0, full_x = 0, full_y = 0, full_width = 0, full_height = 0;  // origin; display window
  PixelType type = PixelType::unknown;  // the source's (the widest of the three channels)
  std::string format;                   // "openexr", "png", "tiff"
  std::vector<std::string> channels;    // the channels read: x, y[, z]
  bool flip_y = false;                  // the map was read with flip_y: xyz is y-up
  std::vector<float> xyz;               // 3 per pixel, row-major from the top row
  std::vector<uint8_t> valid;           // 1 per pixel: 1 holds a normal; 0 none (alpha 0, NaN, or 0, 0, 0)
  size_t pixels() const { return size_t(width) * size_t(height); }
};

// 8/16-bit codes v give n = 2 v / (2^b - 1) - 1; float and half pixels are the components.
UVC_CONVERT_API NormalImage read_normal_image(const std::string& path, const ImageOptions& options = {});
// Channels R, G, B (and A, 0 where no normal, for 8/16-bit files with such pixels); the format by
// the name's extension; type unknown: the image's own where the format stores it, else uint8
// (PNG, TIFF) or float (EXR). image.flip_y negates y as written.
UVC_CONVERT_API void write_normal_image(const std::string& path, const NormalImage& image, PixelType type = PixelType::unknown);

// ---- Point clouds and meshes (.ply exact; .pcd, .xyzn, .obj through Open3D) -----------------

enum class Scalar : uint8_t { int8 = 0, uint8, int16, uint16, int32, uint32, float32, float64 };  // = uvc_scalar_type
UVC_CONVERT_API size_t scalar_size(Scalar t);

struct Column {
  std::string name;
  Scalar type = Scalar::float32;
  std::vector<uint8_t> values;  // count little-endian values, packed
};

struct UVC_CONVERT_API Cloud {
  uint64_t count = 0;
  std::vector<Column> columns;  // every per-point column, the source's order: x y z, nx ny nz, others
  bool has_faces = false;       // a mesh: face f has face_sizes[f] indices, in face_indices
  std::vector<uint32_t> face_sizes, face_indices;
  Scalar face_size_type = Scalar::uint8, face_index_type = Scalar::int32;
  std::string face_property = "vertex_indices";
  std::string comments;  // a PLY header's comment / obj_info lines, one a line
  std::vector<uint32_t> comment_places;  // per comment line, the element/property lines before it in
                                         // the source's header (empty: all before the first element)
  std::string format;    // the source's: "ascii", "binary_little_endian", "binary_big_endian", "pcd", ...
  int find(const std::string& name) const;  // a column's index, or -1
};

UVC_CONVERT_API Cloud read_cloud(const std::string& path);

enum class PlyEncoding : uint8_t { like_source = 0, binary, ascii };
// By the name: a PLY, every column with its type, the faces and comments (like_source: ascii when
// cloud.format is "ascii", else binary little-endian); or a binary PCD through Open3D, every
// column with its type, in Open3D's field order (no faces, no comments; encoding ignored).
UVC_CONVERT_API void write_cloud(const std::string& path, const Cloud& cloud, PlyEncoding encoding = PlyEncoding::like_source);

// ---- Encoding and decoding (libuvc's layouts 1 and 2) ---------------------------------------

struct EncodeOptions {
  double max_error_deg = 0.5;  // the bound on every normal, degrees
  bool lossless = false;       // images of 8/16-bit codes: bit for bit (max_error_deg ignored)
  double position_error = 0;   // clouds: > 0 quantizes positions within it per coordinate
  bool keep_order = false;     // clouds: the input's point order (else the order that codes best)
  int threads = 0;             // 0: OpenMP's default; the bytes do not depend on it
};

// An image file (layout 1) of the valid pixels' normals in the image's pixel type (8/16-bit
// codes as codes, half as half), its windows and channel names. The command line stores the
// source's header attributes too; this does not.
UVC_CONVERT_API std::vector<uint8_t> encode_image(const NormalImage& image, const EncodeOptions& options = {});
// xyz: what the file restores, as float (codes: 2 v / M - 1); type: the file's pixel type.
UVC_CONVERT_API NormalImage decode_image(const std::vector<uint8_t>& bytes, const std::string& name = "image file", int threads = 0);

// A cloud file (layout 2): needs normals (columns nx ny nz or normal_x ...).
UVC_CONVERT_API std::vector<uint8_t> encode_cloud(const Cloud& cloud, const EncodeOptions& options = {});
// Points in stored order, every column back with its name and type.
UVC_CONVERT_API Cloud decode_cloud(const std::vector<uint8_t>& bytes, const std::string& name = "cloud file", int threads = 0);

// ---- Files ----------------------------------------------------------------------------------

UVC_CONVERT_API std::vector<uint8_t> read_file(const std::string& path);
UVC_CONVERT_API void write_file(const std::string& path, const std::vector<uint8_t>& bytes);

// Which module serves "images" or "clouds" and from where: "OpenImageIO 2.4.7 (/usr/lib/uvc/
// uvc_images.so)", loading it if needed (throws when it cannot be loaded).
UVC_CONVERT_API std::string format_support(const std::string& which);

}  // namespace uvc::convert
