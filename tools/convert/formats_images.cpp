// The image reader and writer, on OpenImageIO: the module uvc_images.so (see formats_api.hpp).
// Nothing here knows about normals: it moves channels in and out of files; image_io.cpp does the rest.
#include "formats_api.hpp"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/oiioversion.h>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <iterator>

#ifndef UVC_FORMATS_TAG
#error "UVC_FORMATS_TAG must be defined by the build"
#endif

namespace uvc::io {
namespace {

// OpenImageIO's error text, on one line (it may hold several, one per layer that saw the problem).
std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  std::string out;
  for (char c : s) {
    if (c == '\r') continue;
    if (c == '\n') out += "; ";
    else out += c;
  }
  return out;
}

PixelType pixel_type(OIIO::TypeDesc t) {
  switch (t.basetype) {
    case OIIO::TypeDesc::UINT8: return PixelType::uint8;
    case OIIO::TypeDesc::UINT16: return PixelType::uint16;
    case OIIO::TypeDesc::HALF: return PixelType::half;
    case OIIO::TypeDesc::FLOAT:
    case OIIO::TypeDesc::DOUBLE: return PixelType::float32;
    case OIIO::TypeDesc::UINT32:
    case OIIO::TypeDesc::UINT64: return PixelType::other_unsigned;
    case OIIO::TypeDesc::INT8:
    case OIIO::TypeDesc::INT16:
    case OIIO::TypeDesc::INT32:
    case OIIO::TypeDesc::INT64: return PixelType::other_signed;
    default: return PixelType::unknown;
  }
}

// Ordering for "the widest channel type": any float beats any integer.
int rank(PixelType t) {
  switch (t) {
    case PixelType::uint8: return 1;
    case PixelType::uint16: return 2;
    case PixelType::other_unsigned: return 3;
    case PixelType::other_signed: return 4;
    case PixelType::half: return 5;
    case PixelType::float32: return 6;
    default: return 0;
  }
}

OIIO::TypeDesc type_desc(PixelType t) {
  switch (t) {
    case PixelType::uint8: return OIIO::TypeDesc::UINT8;
    case PixelType::uint16: return OIIO::TypeDesc::UINT16;
    case PixelType::half: return OIIO::TypeDesc::HALF;
    default: return OIIO::TypeDesc::FLOAT;
  }
}

// Silences the process's stderr while it lives. OpenImageIO's PNG reader leaves libpng's default
// error handler in place, which prints "libpng error: ..." before OpenImageIO reports the same
// problem through geterror(); the caller's message, which includes it, must be the only one. The
// CLI reads images on one thread, before any other output.
class QuietStderr {
 public:
  QuietStderr() {
    std::fflush(stderr);
    saved_ = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ >= 0 && null >= 0) ::dup2(null, 2);
    if (null >= 0) ::close(null);
  }
  ~QuietStderr() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, 2);
      ::close(saved_);
    }
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};

// A header attribute as text (strings) or bytes (plain values); OpenImageIO's own and string
// arrays are left out (ImageAttribute).
void out_attribute(const OIIO::ParamValue& p, std::vector<ImageAttribute>& out) {
  const std::string name = p.name().string();
  if (name.rfind("oiio:", 0) == 0 || p.nvalues() != 1) return;
  const OIIO::TypeDesc t = p.type();
  ImageAttribute a;
  a.name = name;
  a.type = t.c_str();
  if (t == OIIO::TypeDesc::STRING) {
    a.value = p.get_ustring().string();
  } else if (t.basetype == OIIO::TypeDesc::STRING || t.basetype == OIIO::TypeDesc::PTR || t.basetype == OIIO::TypeDesc::UNKNOWN ||
             t.basetype == OIIO::TypeDesc::NONE) {
    return;
  } else {
    a.value.assign(static_cast<const char*>(p.data()), t.size());
  }
  out.push_back(std::move(a));
}

// The part's name as OpenImageIO reports it (EXR parts; "" for files without names).
std::string part_name(const OIIO::ImageSpec& s) { return s.get_string_attribute("oiio:subimagename"); }

bool read_image(const std::string& path, int part, RawImage& out, std::string& error) {
  const QuietStderr quiet;
  try {
    OIIO::ImageSpec config;
    // PNG and TIFF readers premultiply colour by an unassociated alpha unless told not to; a
    // normal map's colour must come back as stored.
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
      error = trimmed(OIIO::geterror());
      if (error.empty()) error = "not an image file OpenImageIO can read";
      return false;
    }
    std::vector<ImagePart> parts;
    for (int i = 0; in->seek_subimage(i, 0); ++i) {
      const OIIO::ImageSpec& ps = in->spec();
      ImagePart p;
      p.name = part_name(ps);
      for (int c = 0; c < ps.nchannels; ++c) p.channels.push_back(ps.channel_name(c));
      parts.push_back(std::move(p));
    }
    (void)in->geterror();  // the failed seek past the last part
    out = RawImage{};
    out.parts = parts;
    if (part < 0) return true;
    if (size_t(part) >= parts.size() || !in->seek_subimage(part, 0)) {
      error = "has no part " + std::to_string(part) + " (it has " + std::to_string(parts.size()) + ")";
      return false;
    }
    const OIIO::ImageSpec s = in->spec();
    if (s.deep) {
      error = "deep images are not supported";
      return false;
    }
    if (s.depth > 1) {
      error = "volume images are not supported";
      return false;
    }
    if (s.width <= 0 || s.height <= 0 || s.nchannels <= 0) {
      error = "the image is empty";
      return false;
    }
    const uint64_t values = uint64_t(s.width) * uint64_t(s.height) * uint64_t(s.nchannels);
    if (values > (uint64_t(1) << 34)) {
      error = "the image is too large (" + std::to_string(s.width) + "x" + std::to_string(s.height) + ", " + std::to_string(s.nchannels) + " channels)";
      return false;
    }
    out.part = part;
    out.width = s.width;
    out.height = s.height;
    out.x = s.x;
    out.y = s.y;
    out.full_x = s.full_x;
    out.full_y = s.full_y;
    out.full_width = s.full_width;
    out.full_height = s.full_height;
    out.alpha_channel = s.alpha_channel;
    out.format = in->format_name();
    for (int c = 0; c < s.nchannels; ++c) {
      out.channels.push_back(s.channel_name(c));
      const PixelType t = pixel_type(s.channelformat(c));
      out.channel_types.push_back(t);
      if (rank(t) > rank(out.type)) out.type = t;
    }
    out.tile_width = s.tile_width;
    out.tile_height = s.tile_height;
    for (const OIIO::ParamValue& p : s.extra_attribs) out_attribute(p, out.attributes);
    out.pixels.resize(size_t(values));
    if (!in->read_image(part, 0, 0, s.nchannels, OIIO::TypeDesc::FLOAT, out.pixels.data())) {
      error = trimmed(in->geterror());
      if (error.empty()) error = "read error";
      out = RawImage{};
      return false;
    }
    in->close();
    (void)in->geterror();  // nothing left pending
    return true;
  } catch (const std::exception& e) {
    error = e.what();
    return false;
  }
}

// The header of one image (or part) to write.
OIIO::ImageSpec spec_of(const ImageWrite& r, const OIIO::ImageOutput& out) {
  OIIO::ImageSpec spec(r.width, r.height, int(r.channels.size()), type_desc(r.file_type));
  spec.x = r.x;
  spec.y = r.y;
  spec.full_x = r.full_x;
  spec.full_y = r.full_y;
  spec.full_width = r.full_width > 0 ? r.full_width : r.width;
  spec.full_height = r.full_height > 0 ? r.full_height : r.height;
  spec.channelnames = r.channels;
  spec.alpha_channel = r.alpha_channel;
  for (size_t c = 0; c < r.channels.size() && r.alpha_channel < 0; ++c)
    if (r.channels[c] == "A") spec.alpha_channel = int(c);
  if (r.tile_width > 0 && r.tile_height > 0 && out.supports("tiles")) {
    spec.tile_width = r.tile_width;
    spec.tile_height = r.tile_height;
  }
  if (spec.alpha_channel >= 0) spec.attribute("oiio:UnassociatedAlpha", 1);  // colour as given, not divided by alpha
  spec.attribute("Software", "uvc");
  if (!r.part_name.empty()) spec.attribute("oiio:subimagename", r.part_name);
  for (const ImageAttribute& a : r.attributes) {
    const OIIO::TypeDesc t(a.type);
    if (t == OIIO::TypeDesc::STRING) spec.attribute(a.name, a.value);
    else if (t.basetype != OIIO::TypeDesc::UNKNOWN && t.basetype != OIIO::TypeDesc::STRING && t.size() == a.value.size())
      spec.attribute(a.name, t, a.value.data());
  }
  return spec;
}

bool write_image(const ImageWrite& r, std::vector<uint8_t>& bytes, std::string& error) {
  try {
    OIIO::Filesystem::IOVecOutput proxy;
    const bool several = !r.more_parts.empty();  // to a temporary file (below)
    auto out = OIIO::ImageOutput::create(r.format, several ? nullptr : &proxy);
    if (!out) {
      error = trimmed(OIIO::geterror());
      if (error.empty()) error = "no writer for the format '" + r.format + "'";
      return false;
    }
    if (!several && !out->supports("ioproxy")) {
      error = std::string("the ") + out->format_name() + " writer cannot write to memory";
      return false;
    }
    if (several && !out->supports("multiimage")) {
      error = std::string("the ") + out->format_name() + " writer cannot write several parts";
      return false;
    }
    std::vector<const ImageWrite*> parts = {&r};
    for (const ImageWrite& p : r.more_parts) parts.push_back(&p);
    std::vector<OIIO::ImageSpec> specs;
    for (const ImageWrite* p : parts) specs.push_back(spec_of(*p, *out));
    // OpenImageIO 2.4 writes a multi-part EXR to the file named, never to a proxy: a temporary
    // file then, read back and removed.
    std::string name = "uvc-output." + r.format;
    if (several) {
      const char* tmp = std::getenv("TMPDIR");
      std::string tmpl = std::string(tmp && *tmp ? tmp : "/tmp") + "/uvc-parts-XXXXXX";
      const int fd = ::mkstemp(&tmpl[0]);
      if (fd < 0) {
        error = "cannot create a temporary file for the parts: " + std::string(std::strerror(errno));
        return false;
      }
      ::close(fd);
      name = tmpl;
    }
    struct Remove {
      const std::string& name;
      bool temporary;
      ~Remove() {
        if (temporary) ::unlink(name.c_str());
      }
    } remove{name, several};
    // Success is what the calls return, not a pending message: OpenImageIO 2.4's TIFF writer records
    // "failed TIFFWriteCustomDirectory() of the Exif data" on close() for files without EXIF
    // metadata, and the file is complete all the same.
    bool ok = parts.size() == 1 ? out->open(name, specs[0]) : out->open(name, int(specs.size()), specs.data());
    for (size_t i = 0; i < parts.size() && ok; ++i)
      ok = (i == 0 || out->open(name, specs[i], OIIO::ImageOutput::AppendSubimage)) && out->write_image(OIIO::TypeDesc::FLOAT, parts[i]->pixels);
    ok = ok && out->close();
    const std::string why = trimmed(out->geterror());  // retrieved either way, so nothing stays pending
    if (!ok) {
      error = why.empty() ? "write failed" : why;
      return false;
    }
    if (!several) {
      bytes = proxy.buffer();
      return true;
    }
    std::ifstream in(name, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof()) return error = "cannot read back the temporary file " + name, false;
    return true;
  } catch (const std::exception& e) {
    error = e.what();
    return false;
  }
}

}  // namespace
}  // namespace uvc::io

extern "C" __attribute__((visibility("default"))) const uvc::io::ImageFormatsApi* uvc_image_formats_api() {
  using namespace uvc::io;
  static const ImageFormatsApi api = {
      sizeof(ImageFormatsApi),
      kFormatsApiVersion,
      UVC_FORMATS_TAG,
      "OpenImageIO " OIIO_VERSION_STRING,
      {uint32_t(sizeof(RawImage)), uint32_t(sizeof(ImageWrite)), uint32_t(sizeof(std::string))},
      &read_image,
      &write_image,
  };
  return &api;
}
