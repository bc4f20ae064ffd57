// The boundary between the converters and the packages that read images and point clouds.
// Behind it are two loadable modules: uvc_images.so (formats_images.cpp, on OpenImageIO) and
// uvc_clouds.so (formats_clouds.cpp, on Open3D). OpenImageIO pulls in some 260 shared libraries,
// all bound at load time (Debian links them with BIND_NOW), which costs about 0.3 s at every
// process start; Open3D about 0.04 s. So the tools load each module only when a file needs it
// (formats_loader.cpp), and vector files never pay for either. With -DUVC_CONVERT_MODULE=OFF the
// same code is linked in instead.
//
// Internal to uvc_convert: the modules are built with the same compiler and standard library as
// the tools (a version tag and the struct sizes are checked on load), so C++ types cross freely;
// nothing throws across (errors come back as text).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace uvc::io {

// Pixel types of image files as the converters see them.
enum class PixelType : uint8_t { unknown = 0, uint8, uint16, half, float32, other_unsigned, other_signed };
const char* pixel_type_name(PixelType t);

// A header attribute (EXR attribute, PNG text, TIFF tag) as OpenImageIO names it: its name, its
// type's name ("string", "int", "float[2]", "matrix", ...) and its value: a string's text, else the
// values' little-endian bytes. Only single values of plain types travel (no string arrays).
struct ImageAttribute {
  std::string name, type, value;
};

// One part (subimage) of an image file, as its header gives it.
struct ImagePart {
  std::string name;                    // "" when the file names none
  std::vector<std::string> channels;
};

// An image as its file holds it: every channel of one part (subimage), as float.
struct RawImage {
  int width = 0, height = 0;                               // the data window
  int x = 0, y = 0, full_x = 0, full_y = 0, full_width = 0, full_height = 0;  // its origin; the display window
  std::vector<std::string> channels;                       // names, in file order
  std::vector<float> pixels;                               // width * height * channels.size(), rows from the top;
                                                           // unsigned integers scaled to [0, 1] (v / (2^bits - 1))
  PixelType type = PixelType::unknown;                     // the widest channel type
  int alpha_channel = -1;                                  // the reader's alpha channel, or -1
  std::string format;                                      // "openexr", "png", "tiff", ...
  std::vector<PixelType> channel_types;                    // per channel, in file order
  std::vector<ImageAttribute> attributes;                  // the header's, but OpenImageIO's own ("oiio:*")
  int tile_width = 0, tile_height = 0;                     // 0: scanlines
  int part = 0;                                            // the part read
  std::vector<ImagePart> parts;                            // every part of the file (one but for multi-part EXR, multi-page TIFF)
};

// A request to write an image into memory.
struct ImageWrite {
  std::string format;                    // a format or extension OpenImageIO knows: "exr", "png", "tif"
  int width = 0, height = 0;
  int x = 0, y = 0, full_x = 0, full_y = 0, full_width = 0, full_height = 0;
  std::vector<std::string> channels;
  PixelType file_type = PixelType::float32;  // the pixel type stored in the file
  const float* pixels = nullptr;             // width * height * channels.size(); integer types are given as
                                             // exact values v / (2^bits - 1)
  int alpha_channel = -1;                    // -1: the channel named "A", if any
  std::vector<ImageAttribute> attributes;    // written after the writer's own ("Software": uvc)
  int tile_width = 0, tile_height = 0;       // 0: scanlines
  std::string part_name;                     // EXR: the part's name, "" none
  std::vector<ImageWrite> more_parts;        // EXR: further parts after this one (a multi-part file)
};

// A per-point field besides positions and normals (a PCD's intensity, label, colour, ...): its
// name, its type (cloud_data.hpp's ScalarType, uvc_scalar_type) and count little-endian values.
struct RawColumn {
  std::string name;
  uint8_t type = 0;
  std::vector<uint8_t> values;
};

struct RawCloud {
  std::vector<double> positions;  // 3 per point
  std::vector<double> normals;    // 3 per point, or empty when the file has none
  std::vector<uint32_t> triangles;  // a mesh's (format "obj"): 3 vertex indices each
  std::vector<RawColumn> columns;   // PCD: every other field, in the file's order
};

struct ImageFormatsApi {
  uint32_t struct_size;
  uint32_t version;
  const char* tag;        // UVC_FORMATS_TAG of the build: loader and module must agree
  const char* package;    // "OpenImageIO x.y.z"
  uint32_t sizes[3];      // sizeof RawImage, ImageWrite, std::string
  // part >= 0: that part's pixels (and every part's header in out.parts); part < 0: out.parts only.
  bool (*read_image)(const std::string& path, int part, RawImage& out, std::string& error);
  bool (*write_image)(const ImageWrite& request, std::vector<uint8_t>& bytes, std::string& error);
};

struct CloudFormatsApi {
  uint32_t struct_size;
  uint32_t version;
  const char* tag;
  const char* package;    // "Open3D x.y.z"
  uint32_t sizes[3];      // sizeof RawCloud, std::string, std::vector<double>
  bool (*read_cloud)(const std::string& path, const std::string& format, RawCloud& out, std::string& error);
  // Normals of the k nearest points' plane (3 per point, oriented towards +z), for clouds without.
  bool (*estimate_normals)(const std::vector<double>& positions, int k, std::vector<double>& normals, std::string& error);
  // A binary PCD of count points through Open3D's tensor writer: columns x y z, nx ny nz (or
  // normal_*), red green blue (uint8) and any others, each of its type.
  bool (*write_pcd)(const std::vector<RawColumn>& columns, uint64_t count, std::vector<uint8_t>& bytes, std::string& error);
};

constexpr uint32_t kFormatsApiVersion = 5;  // 2: attributes, channel types, tiles; 3: raw cloud properties, normal estimation;
                                            // 4: parts; 5: a PCD's other fields (RawCloud::columns), write_pcd

}  // namespace uvc::io

// The modules' entry points.
extern "C" const uvc::io::ImageFormatsApi* uvc_image_formats_api();
extern "C" const uvc::io::CloudFormatsApi* uvc_cloud_formats_api();

namespace uvc::io {
// The loaded modules' functions; throw io::Error (naming `for_file`) when they cannot be loaded.
const ImageFormatsApi& image_formats(const std::string& for_file);
const CloudFormatsApi& cloud_formats(const std::string& for_file);
// "OpenImageIO 2.4.7 (<the module's path>)", loading it first: what serves the files, for messages.
std::string image_formats_origin(const std::string& for_file);
std::string cloud_formats_origin(const std::string& for_file);
}  // namespace uvc::io
