#include "vector_io.hpp"

#include "sources.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>

// Raw .f32 files and .npy '<f4' are little-endian and are mapped as they are.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "vector_io assumes a little-endian host");

namespace uvc::io {

bool ends_with(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  return std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(), [](char a, char b) { return std::tolower((unsigned char)a) == std::tolower((unsigned char)b); });
}

std::vector<uint8_t> read_file(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) throw Error(path + ": cannot open: " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw Error(path + ": is a directory, not a file");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw Error(path + ": cannot open: " + std::strerror(errno));
  std::vector<uint8_t> data;
  uint8_t buf[1 << 16];
  if (S_ISREG(st.st_mode)) data.reserve(size_t(st.st_size));
  for (;;) {
    const size_t got = std::fread(buf, 1, sizeof buf, f);
    data.insert(data.end(), buf, buf + got);
    if (got < sizeof buf) break;
  }
  const bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (bad) throw Error(path + ": read error");
  return data;
}

void refuse_overwrite(const std::string& path, const std::vector<std::string>& inputs) {
  struct stat out;
  if (::stat(path.c_str(), &out) != 0) return;  // does not exist yet
  for (const std::string& in : inputs) {
    struct stat st;
    if (::stat(in.c_str(), &st) == 0 && st.st_dev == out.st_dev && st.st_ino == out.st_ino)
      throw Error(path + ": refusing to overwrite the input file " + in);
  }
}

namespace {
// Writes all of data to an existing node that is not a regular file (a device, a FIFO): through
// it, as a shell redirection would; a rename would replace the node with a regular file.
void write_through(const std::string& path, const void* data, size_t size) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) throw Error(path + ": cannot open for writing: " + std::strerror(errno));
  const char* p = static_cast<const char*>(data);
  size_t left = size;
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = n < 0 ? std::strerror(errno) : "no progress";
      ::close(fd);
      throw Error(path + ": write failed: " + why);
    }
    p += n;
    left -= size_t(n);
  }
  if (::close(fd) != 0) throw Error(path + ": write failed: " + std::strerror(errno));
}
}  // namespace

void write_file_atomic(const std::string& path_in, const void* data, size_t size, const std::vector<std::string>& inputs) {
  refuse_overwrite(path_in, inputs);
  // A node that is not a regular file, reached through links or not (/dev/null, /dev/stdout on a
  // pipe), is written through.
  struct stat st;
  if (::stat(path_in.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    if (S_ISDIR(st.st_mode)) throw Error(path_in + ": is a directory");
    write_through(path_in, data, size);
    return;
  }
  // A symbolic link is followed: its target is replaced and the link kept (a dangling one is refused).
  std::string path = path_in;
  struct stat ls;
  if (::lstat(path.c_str(), &ls) == 0 && S_ISLNK(ls.st_mode)) {
    char* real = ::realpath(path.c_str(), nullptr);
    if (!real) throw Error(path + ": a symbolic link whose target cannot be resolved (" + std::strerror(errno) + "); refusing to replace the link");
    path = real;
    std::free(real);
  }
  std::random_device rd;
  char suffix[32];
  std::snprintf(suffix, sizeof suffix, ".tmp-%08x", unsigned(rd()));
  const std::string tmp = path + suffix;
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw Error(path_in + ": cannot create: " + std::strerror(errno));
  const bool ok = (size == 0 || std::fwrite(data, 1, size, f) == size) && std::fflush(f) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw Error(path_in + ": write failed: " + why);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw Error(path_in + ": cannot rename the finished file into place: " + why);
  }
}

Vectors read_vectors(const std::string& path) {
  if (file_kind(path) != FileKind::vectors) {  // normal maps and point clouds, with the default options
    const Source s = read_source(path);
    Vectors v;
    v.xyz.assign(s.vectors(), s.vectors() + 3 * s.count());
    return v;
  }
  const std::vector<uint8_t> d = read_file(path);
  if (is_npy(d.data(), d.size()) || ends_with(path, ".npy")) return vectors_from_npy(d.data(), d.size(), path);
  return vectors_from_raw(d.data(), d.size(), path);
}

VectorSource::VectorSource(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) throw Error(path + ": cannot open: " + std::strerror(errno));
  bool mapped = false;
  if (S_ISREG(st.st_mode) && st.st_size >= 64 && file_kind(path) == FileKind::vectors) {
    const int fd = ::open(path.c_str(), O_RDONLY);
    if (fd < 0) throw Error(path + ": cannot open: " + std::strerror(errno));
    void* m = ::mmap(nullptr, size_t(st.st_size), PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    ::close(fd);
    if (m != MAP_FAILED) {
      map_ = m;
      map_size_ = size_t(st.st_size);
      const uint8_t* b = static_cast<const uint8_t*>(m);
      const bool npy = is_npy(b, map_size_) || ends_with(path, ".npy");
      if (!npy) {
        if (map_size_ % 12 != 0) {
          ::munmap(map_, map_size_);
          map_ = nullptr;
          throw Error(path + ": " + std::to_string(map_size_) + " bytes is not a whole number of float32 xyz triplets (12 bytes each)");
        }
        data_ = reinterpret_cast<const float*>(b);
        count_ = map_size_ / 12;
        mapped = true;
      } else {
        NpyHeader h;
        try {
          h = parse_npy(b, std::min<size_t>(map_size_, 65536), path);
        } catch (const Error&) {
          h.descr.clear();  // let the full reader produce the message
        }
        if ((h.descr == "<f4" || h.descr == "=f4") && !h.fortran && h.shape.size() == 2 && h.shape[1] == 3 && h.data_offset % 4 == 0 &&
            map_size_ - h.data_offset == h.shape[0] * 12) {
          data_ = reinterpret_cast<const float*>(b + h.data_offset);
          count_ = size_t(h.shape[0]);
          mapped = true;
        }
      }
    }
  }
  if (!mapped) {
    if (map_) ::munmap(map_, map_size_);
    map_ = nullptr;
    owned_ = read_vectors(path);
    data_ = owned_.xyz.data();
    count_ = owned_.count();
  }
}

VectorSource::~VectorSource() {
  if (map_) ::munmap(map_, map_size_);
}

void write_vectors(const std::string& path, const float* xyz, size_t count) {
  if (ends_with(path, ".npy")) {
    std::vector<uint8_t> out = npy_header("<f4", "(" + std::to_string(count) + ", 3)");
    const size_t h = out.size();
    out.resize(h + count * 12);
    if (count) std::memcpy(out.data() + h, xyz, count * 12);
    write_file_atomic(path, out.data(), out.size());
  } else {
    write_file_atomic(path, xyz, count * 12);
  }
}

void write_indices(const std::string& path, const uint64_t* idx, size_t count, int width_bits, const std::vector<std::string>& inputs) {
  if (width_bits != 32 && width_bits != 64) throw Error(path + ": index width must be 32 or 64 bits");
  std::vector<uint8_t> out;
  if (ends_with(path, ".npy")) out = npy_header(width_bits == 32 ? "<u4" : "<u8", "(" + std::to_string(count) + ",)");
  const size_t h = out.size(), w = size_t(width_bits / 8);
  out.resize(h + count * w);
  for (size_t i = 0; i < count; ++i) {
    if (width_bits == 32 && idx[i] > 0xFFFFFFFFull) throw Error(path + ": index " + std::to_string(idx[i]) + " does not fit 32 bits: use 64");
    for (size_t b = 0; b < w; ++b) out[h + i * w + b] = uint8_t(idx[i] >> (8 * b));
  }
  write_file_atomic(path, out.data(), out.size(), inputs);
}

std::vector<uint64_t> read_indices(const std::string& path, uint64_t expected) {
  const std::vector<uint8_t> d = read_file(path);
  return indices_from_bytes(d.data(), d.size(), path, expected);
}

}  // namespace uvc::io
