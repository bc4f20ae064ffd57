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

// Raw .f32 files and .npy '<f4' are little-endian and are copied as they are.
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

namespace {

const char kNpyMagic[] = "\x93NUMPY";

struct NpyHeader {
  std::string descr;
  bool fortran = false;
  std::vector<uint64_t> shape;
  size_t data_offset = 0;
};

std::string dict_value(const std::string& h, const std::string& key, const std::string& path) {
  const size_t k = h.find("'" + key + "'");
  if (k == std::string::npos) throw Error(path + ": .npy header has no '" + key + "'");
  size_t p = h.find(':', k);
  if (p == std::string::npos) throw Error(path + ": malformed .npy header");
  ++p;
  while (p < h.size() && h[p] == ' ') ++p;
  size_t e = p;
  if (p < h.size() && (h[p] == '\'' || h[p] == '"')) {
    e = h.find(h[p], p + 1);
    if (e == std::string::npos) throw Error(path + ": malformed .npy header");
    return h.substr(p + 1, e - p - 1);
  }
  if (p < h.size() && h[p] == '(') {
    e = h.find(')', p);
    if (e == std::string::npos) throw Error(path + ": malformed .npy header");
    return h.substr(p, e - p + 1);
  }
  while (e < h.size() && h[e] != ',' && h[e] != '}') ++e;
  return h.substr(p, e - p);
}

NpyHeader parse_npy(const std::vector<uint8_t>& d, const std::string& path) {
  if (d.size() < 10 || std::memcmp(d.data(), kNpyMagic, 6) != 0) throw Error(path + ": not a .npy file");
  const int major = d[6];
  size_t len, off;
  if (major == 1) {
    len = size_t(d[8]) | size_t(d[9]) << 8;
    off = 10;
  } else if (major == 2 || major == 3) {
    if (d.size() < 12) throw Error(path + ": truncated .npy header");
    len = size_t(d[8]) | size_t(d[9]) << 8 | size_t(d[10]) << 16 | size_t(d[11]) << 24;
    off = 12;
  } else {
    throw Error(path + ": .npy format version " + std::to_string(major) + " is not supported");
  }
  if (len > d.size() - off) throw Error(path + ": truncated .npy header");
  const std::string h(reinterpret_cast<const char*>(d.data() + off), len);
  NpyHeader r;
  r.descr = dict_value(h, "descr", path);
  r.fortran = dict_value(h, "fortran_order", path).find("True") != std::string::npos;
  const std::string shape = dict_value(h, "shape", path);
  size_t p = 1;
  while (p < shape.size()) {
    while (p < shape.size() && (shape[p] == ' ' || shape[p] == ',')) ++p;
    if (p >= shape.size() || shape[p] == ')') break;
    if (!std::isdigit((unsigned char)shape[p])) throw Error(path + ": malformed .npy shape " + shape);
    uint64_t v = 0;
    while (p < shape.size() && std::isdigit((unsigned char)shape[p])) {
      if (v > (uint64_t(1) << 50)) throw Error(path + ": .npy shape too large");
      v = v * 10 + uint64_t(shape[p++] - '0');
    }
    r.shape.push_back(v);
  }
  r.data_offset = off + len;
  return r;
}

Vectors read_npy(const std::vector<uint8_t>& d, const std::string& path) {
  const NpyHeader h = parse_npy(d, path);
  int width;
  if (h.descr == "<f4" || h.descr == "=f4") width = 4;
  else if (h.descr == "<f8" || h.descr == "=f8") width = 8;
  else throw Error(path + ": .npy dtype '" + h.descr + "' is not supported (use little-endian float32 '<f4' or float64 '<f8')");
  std::string shape_text = "(";
  for (size_t i = 0; i < h.shape.size(); ++i) shape_text += (i ? ", " : "") + std::to_string(h.shape[i]);
  shape_text += ")";
  if (h.shape.size() != 2 || h.shape[1] != 3) throw Error(path + ": .npy shape " + shape_text + " is not (N, 3)");
  const uint64_t n = h.shape[0];
  const uint64_t need = n * 3 * uint64_t(width);
  if (d.size() - h.data_offset < need)
    throw Error(path + ": truncated .npy data: " + std::to_string(d.size() - h.data_offset) + " bytes for shape " + shape_text + " needs " + std::to_string(need));
  if (d.size() - h.data_offset > need) throw Error(path + ": .npy has " + std::to_string(d.size() - h.data_offset - need) + " bytes after its data");
  Vectors v;
  v.xyz.resize(size_t(n) * 3);
  const uint8_t* p = d.data() + h.data_offset;
  for (uint64_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      const uint64_t src = h.fortran ? uint64_t(c) * n + i : i * 3 + uint64_t(c);
      if (width == 4) {
        float f;
        std::memcpy(&f, p + src * 4, 4);
        v.xyz[size_t(i * 3 + uint64_t(c))] = f;
      } else {
        double f;
        std::memcpy(&f, p + src * 8, 8);
        v.xyz[size_t(i * 3 + uint64_t(c))] = float(f);  // non-finite stays non-finite; the codec rejects it
      }
    }
  return v;
}

std::vector<uint8_t> npy_header(const std::string& descr, const std::string& shape) {
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  const size_t unpadded = 10 + dict.size() + 1;
  dict.append((64 - unpadded % 64) % 64, ' ');
  dict += '\n';
  std::vector<uint8_t> h(kNpyMagic, kNpyMagic + 6);
  h.push_back(1);
  h.push_back(0);
  h.push_back(uint8_t(dict.size() & 0xff));
  h.push_back(uint8_t(dict.size() >> 8));
  h.insert(h.end(), dict.begin(), dict.end());
  return h;
}

}  // namespace

Vectors read_vectors(const std::string& path) {
  if (file_kind(path) != FileKind::vectors) {  // normal maps and point clouds, with the default options
    const Source s = read_source(path);
    Vectors v;
    v.xyz.assign(s.vectors(), s.vectors() + 3 * s.count());
    return v;
  }
  const std::vector<uint8_t> d = read_file(path);
  if ((d.size() >= 6 && std::memcmp(d.data(), kNpyMagic, 6) == 0) || ends_with(path, ".npy")) return read_npy(d, path);
  if (d.size() % 12 != 0)
    throw Error(path + ": " + std::to_string(d.size()) + " bytes is not a whole number of float32 xyz triplets (12 bytes each)");
  Vectors v;
  v.xyz.resize(d.size() / 4);
  if (!d.empty()) std::memcpy(v.xyz.data(), d.data(), d.size());
  return v;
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
      const bool npy = std::memcmp(b, kNpyMagic, 6) == 0 || ends_with(path, ".npy");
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
        std::vector<uint8_t> head(b, b + std::min<size_t>(map_size_, 65536));
        NpyHeader h;
        try {
          h = parse_npy(head, path);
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
  size_t off = 0, w = 0;
  uint64_t n = 0;
  if (d.size() >= 6 && std::memcmp(d.data(), kNpyMagic, 6) == 0) {
    const NpyHeader h = parse_npy(d, path);
    if (h.descr == "<u4" || h.descr == "<i4") w = 4;
    else if (h.descr == "<u8" || h.descr == "<i8") w = 8;
    else throw Error(path + ": .npy dtype '" + h.descr + "' is not an index type (<u4, <u8)");
    if (h.shape.size() != 1) throw Error(path + ": index .npy must be one-dimensional");
    n = h.shape[0];
    off = h.data_offset;
    if (d.size() - off != n * w) throw Error(path + ": index .npy size does not match its shape");
  } else if (d.size() == expected * 4 || d.size() == expected * 8) {
    w = d.size() == expected * 4 ? 4 : 8;  // raw little-endian uint32 or uint64, told apart by size
    n = expected;
  } else {
    throw Error(path + ": " + std::to_string(d.size()) + " bytes is neither " + std::to_string(expected) + " uint32 nor uint64 indices");
  }
  if (n != expected) throw Error(path + ": holds " + std::to_string(n) + " indices, expected " + std::to_string(expected));
  std::vector<uint64_t> r(static_cast<size_t>(n));
  for (size_t i = 0; i < r.size(); ++i) {
    uint64_t v = 0;
    for (size_t b = 0; b < w; ++b) v |= uint64_t(d[off + i * w + b]) << (8 * b);
    r[i] = v;
  }
  return r;
}

}  // namespace uvc::io
