// Reading and writing vector files for the tools: raw little-endian float32 xyz (.f32, .bin) and
// NumPy .npy (float32 or float64, shape (N, 3), either memory order). Errors are io::Error with a
// message that names the file and the problem. Outputs go through a temporary file that is renamed
// into place on success, so a failure never leaves a partial file and an input is never clobbered.
// Normal maps and point clouds: image_io.hpp, pointcloud_io.hpp, and sources.hpp for all inputs.
#pragma once

#include "vector_bytes.hpp"  // Error, Vectors and the parsers of bytes in memory

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace uvc::io {

// Reads .npy by its magic or extension, normal maps (.exr, .png, .tif) and point clouds (.ply,
// .pcd) by their extension with the default options of sources.hpp (an image's masked pixels left
// out), anything else as raw float32 xyz.
Vectors read_vectors(const std::string& path);

// The same vectors without a copy where the file already holds packed little-endian float32
// (raw files, C-order '<f4' .npy): the file is memory-mapped. Other layouts are read and converted.
class VectorSource {
 public:
  explicit VectorSource(const std::string& path);
  ~VectorSource();
  VectorSource(const VectorSource&) = delete;
  VectorSource& operator=(const VectorSource&) = delete;
  const float* data() const { return data_; }
  size_t count() const { return count_; }

 private:
  void* map_ = nullptr;
  size_t map_size_ = 0;
  Vectors owned_;
  const float* data_ = nullptr;
  size_t count_ = 0;
};

// Writes .npy when the path ends in .npy, raw float32 xyz otherwise.
void write_vectors(const std::string& path, const float* xyz, size_t count);

std::vector<uint8_t> read_file(const std::string& path);

// Writes data to path through path.tmp-XXXX and rename(). Refuses to write onto any of the given
// input paths (same file, by device and inode, not just by name). A symbolic link is followed (its
// target is replaced, the link kept; a dangling link is refused); an existing node that is not a
// regular file (/dev/null, a device, a FIFO) is written through, never replaced.
void write_file_atomic(const std::string& path, const void* data, size_t size, const std::vector<std::string>& inputs = {});

// Throws if path names the same file as one of the inputs.
void refuse_overwrite(const std::string& path, const std::vector<std::string>& inputs);

// Integer arrays for permutations: raw little-endian uint32 or uint64 (by width), or .npy.
void write_indices(const std::string& path, const uint64_t* idx, size_t count, int width_bits, const std::vector<std::string>& inputs = {});
// Reads expected indices: .npy (uint32/uint64) or raw, whose width follows from the file size.
std::vector<uint64_t> read_indices(const std::string& path, uint64_t expected);

bool ends_with(const std::string& s, const std::string& suffix);

}  // namespace uvc::io
