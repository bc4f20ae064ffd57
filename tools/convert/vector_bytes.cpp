#include "vector_bytes.hpp"

#include <cctype>
#include <cstring>

// Raw .f32 files and .npy '<f4' are little-endian and are copied as they are.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "vector_bytes assumes a little-endian host");

namespace uvc::io {

namespace {

const char kNpyMagic[] = "\x93NUMPY";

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

}  // namespace

bool is_npy(const uint8_t* d, size_t size) { return size >= 6 && std::memcmp(d, kNpyMagic, 6) == 0; }

NpyHeader parse_npy(const uint8_t* d, size_t size, const std::string& path) {
  if (size < 10 || !is_npy(d, size)) throw Error(path + ": not a .npy file");
  const int major = d[6];
  size_t len, off;
  if (major == 1) {
    len = size_t(d[8]) | size_t(d[9]) << 8;
    off = 10;
  } else if (major == 2 || major == 3) {
    if (size < 12) throw Error(path + ": truncated .npy header");
    len = size_t(d[8]) | size_t(d[9]) << 8 | size_t(d[10]) << 16 | size_t(d[11]) << 24;
    off = 12;
  } else {
    throw Error(path + ": .npy format version " + std::to_string(major) + " is not supported");
  }
  if (len > size - off) throw Error(path + ": truncated .npy header");
  const std::string h(reinterpret_cast<const char*>(d + off), len);
  NpyHeader r;
  r.descr = dict_value(h, "descr", path);
  r.fortran = dict_value(h, "fortran_order", path).find("True") != std::string::npos;
  const std::string shape = dict_value(h, "shape", path);
  // A shape is a tuple: without the '(' the loop below would silently drop its first digit.
  if (shape.empty() || shape[0] != '(') throw Error(path + ": malformed .npy shape " + shape);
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

Vectors vectors_from_npy(const uint8_t* d, size_t size, const std::string& path) {
  const NpyHeader h = parse_npy(d, size, path);
  int width;
  if (h.descr == "<f4" || h.descr == "=f4") width = 4;
  else if (h.descr == "<f8" || h.descr == "=f8") width = 8;
  else throw Error(path + ": .npy dtype '" + h.descr + "' is not supported (use little-endian float32 '<f4' or float64 '<f8')");
  std::string shape_text = "(";
  for (size_t i = 0; i < h.shape.size(); ++i) shape_text += (i ? ", " : "") + std::to_string(h.shape[i]);
  shape_text += ")";
  if (h.shape.size() != 2 || h.shape[1] != 3) throw Error(path + ": .npy shape " + shape_text + " is not (N, 3)");
  const uint64_t n = h.shape[0];  // below 2^54 (parse_npy): n * 3 * 8 cannot wrap
  const uint64_t need = n * 3 * uint64_t(width);
  const uint64_t have = size - h.data_offset;
  if (have < need)
    throw Error(path + ": truncated .npy data: " + std::to_string(have) + " bytes for shape " + shape_text + " needs " + std::to_string(need));
  if (have > need) throw Error(path + ": .npy has " + std::to_string(have - need) + " bytes after its data");
  Vectors v;
  v.xyz.resize(size_t(n) * 3);
  const uint8_t* p = d + h.data_offset;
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

Vectors vectors_from_raw(const uint8_t* d, size_t size, const std::string& path) {
  if (size % 12 != 0)
    throw Error(path + ": " + std::to_string(size) + " bytes is not a whole number of float32 xyz triplets (12 bytes each)");
  Vectors v;
  v.xyz.resize(size / 4);
  if (size) std::memcpy(v.xyz.data(), d, size);
  return v;
}

std::vector<uint64_t> indices_from_bytes(const uint8_t* d, size_t size, const std::string& path, uint64_t expected) {
  size_t off = 0, w = 0;
  uint64_t n = 0;
  if (is_npy(d, size)) {
    const NpyHeader h = parse_npy(d, size, path);
    if (h.descr == "<u4" || h.descr == "<i4") w = 4;
    else if (h.descr == "<u8" || h.descr == "<i8") w = 8;
    else throw Error(path + ": .npy dtype '" + h.descr + "' is not an index type (<u4, <u8)");
    if (h.shape.size() != 1) throw Error(path + ": index .npy must be one-dimensional");
    n = h.shape[0];
    off = h.data_offset;
    if (size - off != n * w) throw Error(path + ": index .npy size does not match its shape");
  } else if ((size % 4 == 0 && size / 4 == expected) || (size % 8 == 0 && size / 8 == expected)) {
    // Raw little-endian uint32 or uint64, told apart by size; divided, not multiplied, since expected
    // comes from a file's header and expected * 4 can wrap (2^62 vectors matched an empty file).
    w = size % 4 == 0 && size / 4 == expected ? 4 : 8;
    n = expected;
  } else {
    throw Error(path + ": " + std::to_string(size) + " bytes is neither " + std::to_string(expected) + " uint32 nor uint64 indices");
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

}  // namespace uvc::io
