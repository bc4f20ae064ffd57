// Any input the tools take, by its file name: vector files (.f32/.bin/.npy), normal maps
// (.exr/.png/.tif), point clouds (.ply/.pcd). A source has "input positions": the vectors of a
// vector file, the pixels of an image (row-major), the points of a cloud. The vectors an encode
// compresses are those of every position, except an image's masked pixels, which are left out; a
// permutation written by encode names input positions (file position j came from input position
// perm[j]), so a decode can put every vector back where it came from.
#pragma once

#include "image_io.hpp"
#include "pointcloud_io.hpp"
#include "vector_io.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace uvc::io {

enum class FileKind { vectors, image, pointcloud };
FileKind file_kind(const std::string& path);

class Source {
 public:
  FileKind kind = FileKind::vectors;
  std::string path;
  ImageLayout image;               // images: size, origin, pixel type, the channels used
  std::vector<uint8_t> state;      // images: a PixelState per pixel
  std::vector<double> positions;   // point clouds: 3 per point

  // Every input position's vector (3 floats each; an image's masked pixels hold 0 or NaN).
  size_t positions_count() const { return slots_; }
  const float* position_vectors() const { return mapped_ ? mapped_->data() : xyz_.data(); }
  // The vectors an encode compresses, in input order, and where vector i came from.
  size_t count() const { return subset_ ? kept_.size() : slots_; }
  const float* vectors() const { return subset_ ? packed_.data() : position_vectors(); }
  uint64_t position_of(size_t i) const { return subset_ ? kept_[i] : uint64_t(i); }
  // Whether a position holds a vector of the encode (false: a masked pixel).
  bool holds_vector(uint64_t position) const { return state.empty() || state[size_t(position)] == kPixelNormal; }
  // "64x48 image", "1000-point cloud", "1000 vectors": for messages.
  std::string describe() const;

 private:
  friend Source read_source(const std::string&, const ImageOptions&);
  size_t slots_ = 0;
  std::unique_ptr<VectorSource> mapped_;  // vector files, memory-mapped where possible
  std::vector<float> xyz_;
  bool subset_ = false;
  std::vector<uint64_t> kept_;
  std::vector<float> packed_;
};

// Reads any supported input; throws io::Error naming the file.
Source read_source(const std::string& path, const ImageOptions& image_options = {});

// Checks input positions (one per file position, from a permutation file or recomputed) against
// the source they index (like, or null: a plain permutation of 0..count-1): each in range,
// distinct, on a position that holds a vector. Throws "<perm_name>: not a permutation ...".
void check_positions(const std::vector<uint64_t>& positions, const Source* like, const std::string& perm_name);

// Decoded vectors (file order) spread to their input positions: out_xyz gets 3 floats per input
// position of like (or per vector when like is null), out_state a PixelState per position (0 where
// a vector came). Positions no vector comes to keep what the source had: (0, 0, 0), or NaN where
// its pixel was not finite.
void place(const float* decoded, size_t count, const uint64_t* positions, const Source* like, std::vector<float>& out_xyz,
           std::vector<uint8_t>& out_state);

struct OutputOptions {
  PixelType pixel_type = PixelType::unknown;  // images; unknown: like the source image, else uint8 / float
  bool flip_y = false;
};

// Writes vectors per input position by the output's file name: an image (needs an image like,
// for its size), a .ply (positions from a point-cloud like, else zeros) or a vector file.
void write_output(const std::string& path, const float* xyz, const uint8_t* state, size_t count, const Source* like, const OutputOptions& options,
                  const std::vector<std::string>& inputs);

}  // namespace uvc::io
