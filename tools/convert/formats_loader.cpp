// Finds and loads uvc_images.so / uvc_clouds.so on first use (see formats_api.hpp), from:
//   1. $UVC_MODULE_DIR, when set (the folder holding them);
//   2. beside an installed executable: <exe dir>/UVC_MODULE_INSTALL_REL (../lib/uvc);
//   3. beside the installed shared library uvc::convert (libuvcconvert.so), when this code is in
//      it: <its dir>/UVC_MODULE_LIB_REL (uvc), so a pipeline linking it finds them wherever the
//      package was installed or moved;
//   4. the build tree, UVC_MODULE_BUILD_DIR.
#include "formats_api.hpp"
#include "vector_io.hpp"

#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#if UVC_CONVERT_MODULE
#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <climits>
#endif

namespace uvc::io {

const char* pixel_type_name(PixelType t) {
  switch (t) {
    case PixelType::uint8: return "uint8";
    case PixelType::uint16: return "uint16";
    case PixelType::half: return "half";
    case PixelType::float32: return "float";
    case PixelType::other_unsigned: return "unsigned integer";
    case PixelType::other_signed: return "signed integer";
    default: return "unknown";
  }
}

namespace {

template <class Api>
std::string check_api(const Api* api, const uint32_t (&sizes)[3], const std::string& where) {
  if (!api) return where + ": returned no interface";
  if (api->struct_size != sizeof(Api) || api->version != kFormatsApiVersion || std::strcmp(api->tag, UVC_FORMATS_TAG) != 0 ||
      std::memcmp(api->sizes, sizes, sizeof sizes) != 0)
    return where + ": built for another version of uvc (" + std::string(api->tag) + ", interface " + std::to_string(api->version) + "; this is " UVC_FORMATS_TAG +
           ", interface " + std::to_string(kFormatsApiVersion) + ")";
  return "";
}

// The file each module was loaded from ("linked in" without modules), for messages.
template <class Api>
std::string& loaded_from() {
  static std::string path;
  return path;
}

#if UVC_CONVERT_MODULE
std::string dir_of(const std::string& p) {
  const size_t slash = p.rfind('/');
  return slash == std::string::npos ? "" : p.substr(0, slash);
}

std::string exe_path() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  return n <= 0 ? "" : std::string(buf, size_t(n));
}

#ifdef UVC_MODULE_LIB_REL
// The shared object holding this code, when it is not the executable (libuvcconvert.so).
std::string library_path() {
  Dl_info info;
  if (::dladdr(reinterpret_cast<void*>(&exe_path), &info) == 0 || !info.dli_fname || !std::strchr(info.dli_fname, '/')) return "";
  char real[PATH_MAX];
  if (!::realpath(info.dli_fname, real)) return "";
  return std::string(real) == exe_path() ? "" : std::string(real);
}
#endif

bool exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

template <class Api>
const Api* load(const char* file, const char* entry_name, const uint32_t (&sizes)[3], std::string& why) {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("UVC_MODULE_DIR"); env && *env) {
    dirs.push_back(env);
  } else {
    const std::string dir = dir_of(exe_path());
    if (!dir.empty()) dirs.push_back(dir + "/" UVC_MODULE_INSTALL_REL);
#ifdef UVC_MODULE_LIB_REL
    const std::string lib = dir_of(library_path());
    if (!lib.empty()) dirs.push_back(lib + "/" UVC_MODULE_LIB_REL);
#endif
    dirs.push_back(UVC_MODULE_BUILD_DIR);
  }
  std::string tried;
  for (const std::string& d : dirs) {
    const std::string c = d + "/" + file;
    if (!exists(c)) {
      tried += (tried.empty() ? "" : ", ") + c;
      continue;
    }
    void* h = ::dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      const char* e = ::dlerror();
      why = "cannot load " + c + ": " + (e ? e : "dlopen failed");
      return nullptr;
    }
    auto entry = reinterpret_cast<const Api* (*)()>(::dlsym(h, entry_name));
    if (!entry) {
      why = c + " has no " + entry_name;
      return nullptr;
    }
    const Api* api = entry();
    why = check_api(api, sizes, c);
    loaded_from<Api>() = c;
    return why.empty() ? api : nullptr;  // the module stays loaded for the life of the process
  }
  why = std::string(file) + " was not found (looked for " + tried + "; set UVC_MODULE_DIR to its folder)";
  return nullptr;
}
#endif

template <class Api>
const Api& get(const std::string& for_file, const char* what, const char* file, const char* entry_name, const Api* (*linked)(),
               const uint32_t (&sizes)[3]) {
  static std::mutex m;
  static const Api* api = nullptr;
  static std::string why;
  const std::lock_guard<std::mutex> lock(m);
#if UVC_CONVERT_MODULE
  (void)linked;
  if (!api && why.empty()) api = load<Api>(file, entry_name, sizes, why);
#else
  (void)file;
  (void)entry_name;
  if (!api && why.empty()) {
    api = linked();
    why = check_api(api, sizes, "the linked-in formats code");
    loaded_from<Api>() = "linked in";
    if (!why.empty()) api = nullptr;
  }
#endif
  if (!api) throw Error(for_file + ": " + what + " could not be loaded: " + why);
  return *api;
}

}  // namespace

std::string image_formats_origin(const std::string& for_file) {
  const ImageFormatsApi& api = image_formats(for_file);
  return std::string(api.package) + " (" + loaded_from<ImageFormatsApi>() + ")";
}

std::string cloud_formats_origin(const std::string& for_file) {
  const CloudFormatsApi& api = cloud_formats(for_file);
  return std::string(api.package) + " (" + loaded_from<CloudFormatsApi>() + ")";
}

const ImageFormatsApi& image_formats(const std::string& for_file) {
  static const uint32_t sizes[3] = {uint32_t(sizeof(RawImage)), uint32_t(sizeof(ImageWrite)), uint32_t(sizeof(std::string))};
#if UVC_CONVERT_MODULE
  const auto linked = static_cast<const ImageFormatsApi* (*)()>(nullptr);
#else
  const auto linked = &uvc_image_formats_api;
#endif
  return get<ImageFormatsApi>(for_file, "image support (OpenImageIO)", "uvc_images.so", "uvc_image_formats_api", linked, sizes);
}

const CloudFormatsApi& cloud_formats(const std::string& for_file) {
  static const uint32_t sizes[3] = {uint32_t(sizeof(RawCloud)), uint32_t(sizeof(std::string)), uint32_t(sizeof(std::vector<double>))};
#if UVC_CONVERT_MODULE
  const auto linked = static_cast<const CloudFormatsApi* (*)()>(nullptr);
#else
  const auto linked = &uvc_cloud_formats_api;
#endif
  return get<CloudFormatsApi>(for_file, "point-cloud support (Open3D)", "uvc_clouds.so", "uvc_cloud_formats_api", linked, sizes);
}

}  // namespace uvc::io
