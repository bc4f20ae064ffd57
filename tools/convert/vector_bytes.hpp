// Vector and index files parsed from bytes already in memory: raw little-endian float32 xyz and
// NumPy .npy. No file system here, so the parsers can be fed untrusted bytes directly (the fuzz
// targets in tests/fuzz do); vector_io.hpp reads the files and calls these.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace uvc::io {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Vectors {
  std::vector<float> xyz;  // count * 3
  size_t count() const { return xyz.size() / 3; }
};

struct NpyHeader {
  std::string descr;
  bool fortran = false;
  std::vector<uint64_t> shape;
  size_t data_offset = 0;
};

// Whether the bytes start with the .npy magic.
bool is_npy(const uint8_t* d, size_t size);
// The header of a .npy (versions 1 to 3). path only names the file in messages.
NpyHeader parse_npy(const uint8_t* d, size_t size, const std::string& path);
// A (N, 3) float32 or float64 .npy, either memory order.
Vectors vectors_from_npy(const uint8_t* d, size_t size, const std::string& path);
// Raw little-endian float32 xyz: size must be a multiple of 12.
Vectors vectors_from_raw(const uint8_t* d, size_t size, const std::string& path);
// Indices: a one-dimensional uint32/uint64 .npy, or raw uint32 or uint64 told apart by the size;
// there must be exactly `expected` of them.
std::vector<uint64_t> indices_from_bytes(const uint8_t* d, size_t size, const std::string& path, uint64_t expected);
// A version 1.0 .npy header for dtype descr and shape text "(N, 3)", padded to 64 bytes.
std::vector<uint8_t> npy_header(const std::string& descr, const std::string& shape);

}  // namespace uvc::io
