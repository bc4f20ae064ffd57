#include "sources.hpp"

#include <limits>

namespace uvc::io {

FileKind file_kind(const std::string& path) {
  if (is_image_path(path)) return FileKind::image;
  if (is_pointcloud_path(path)) return FileKind::pointcloud;
  return FileKind::vectors;
}

std::string Source::describe() const {
  switch (kind) {
    case FileKind::image: return image.size_text() + " image";
    case FileKind::pointcloud: return std::to_string(slots_) + "-point cloud";
    default: return std::to_string(slots_) + " vectors";
  }
}

Source read_source(const std::string& path, const ImageOptions& o) {
  Source s;
  s.path = path;
  s.kind = file_kind(path);
  switch (s.kind) {
    case FileKind::vectors: {
      s.mapped_ = std::make_unique<VectorSource>(path);
      s.slots_ = s.mapped_->count();
      break;
    }
    case FileKind::pointcloud: {
      CloudNormals c = read_cloud_normals(path);
      s.slots_ = c.count();
      s.xyz_ = std::move(c.normals);
      s.positions = std::move(c.positions);
      break;
    }
    case FileKind::image: {
      NormalImage img = read_normal_image(path, o);
      s.slots_ = img.layout.pixels();
      s.image = std::move(img.layout);
      s.xyz_ = std::move(img.xyz);
      s.state = std::move(img.state);
      size_t masked = 0;
      for (uint8_t st : s.state) masked += st != kPixelNormal;
      if (masked) {
        s.subset_ = true;
        s.kept_.reserve(s.slots_ - masked);
        s.packed_.reserve(3 * (s.slots_ - masked));
        for (size_t p = 0; p < s.slots_; ++p)
          if (s.state[p] == kPixelNormal) {
            s.kept_.push_back(p);
            s.packed_.insert(s.packed_.end(), s.xyz_.begin() + long(3 * p), s.xyz_.begin() + long(3 * p + 3));
          }
      }
      break;
    }
  }
  return s;
}

void check_positions(const std::vector<uint64_t>& pos, const Source* like, const std::string& perm_name) {
  const uint64_t n = like ? like->positions_count() : pos.size();
  const std::string what = like ? like->path + " (" + like->describe() + ")" : std::to_string(pos.size()) + " vectors";
  std::vector<uint8_t> seen(size_t(n), 0);
  for (size_t j = 0; j < pos.size(); ++j) {
    const uint64_t p = pos[j];
    if (p >= n)
      throw Error(perm_name + ": not a permutation of " + what + ": entry " + std::to_string(j) + " is " + std::to_string(p) + ", past the last position " +
                  (n ? std::to_string(n - 1) : std::string("(none)")) + (like ? "" : " (decoding into a source's positions needs --like)"));
    if (seen[size_t(p)]) throw Error(perm_name + ": not a permutation of " + what + ": position " + std::to_string(p) + " appears twice");
    seen[size_t(p)] = 1;
    if (like && !like->holds_vector(p))
      throw Error(perm_name + ": not a permutation of " + what + ": entry " + std::to_string(j) + " names pixel " + std::to_string(p) +
                  ", which has no normal there");
  }
}

void place(const float* decoded, size_t count, const uint64_t* positions, const Source* like, std::vector<float>& xyz, std::vector<uint8_t>& state) {
  const size_t n = like ? like->positions_count() : count;
  xyz.assign(3 * n, 0.0f);
  state.assign(n, kPixelNormal);
  if (like && !like->state.empty()) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (size_t p = 0; p < n; ++p) {
      state[p] = like->state[p];
      if (state[p] == kPixelNotFinite) xyz[3 * p] = xyz[3 * p + 1] = xyz[3 * p + 2] = nan;
    }
  }
  for (size_t j = 0; j < count; ++j) {
    const size_t p = positions ? size_t(positions[j]) : j;
    for (int c = 0; c < 3; ++c) xyz[3 * p + size_t(c)] = decoded[3 * j + size_t(c)];
    state[p] = kPixelNormal;
  }
}

void write_output(const std::string& path, const float* xyz, const uint8_t* state, size_t count, const Source* like, const OutputOptions& o,
                  const std::vector<std::string>& inputs) {
  switch (file_kind(path)) {
    case FileKind::image: {
      if (!like || like->kind != FileKind::image)
        throw Error(path + ": writing an image needs --like <the source image> (for its size and its pixels without a normal)");
      const PixelType type = output_pixel_type(path, o.pixel_type, like->image.type);
      write_normal_image(path, like->image, xyz, state, type, o.flip_y, inputs);
      return;
    }
    case FileKind::pointcloud: {
      if (!ends_with(path, ".ply")) throw Error(path + ": point clouds are written as .ply only");
      const bool pos = like && like->kind == FileKind::pointcloud && like->positions.size() == 3 * count;
      write_ply(path, pos ? like->positions.data() : nullptr, xyz, count, inputs);
      return;
    }
    case FileKind::vectors: {
      refuse_overwrite(path, inputs);
      static const float kNone[3] = {0, 0, 0};
      write_vectors(path, count ? xyz : kNone, count);
      return;
    }
  }
}

}  // namespace uvc::io
