// The cloud experiments' inputs: raw little-endian float32 arrays (xyz interleaved) as a script
// dumps them, and a wall clock.
#pragma once

#include <chrono>
#include <cstdio>
#include <vector>

namespace uvc_experiments {

// The file's floats, or none when it cannot be read.
inline std::vector<float> read_floats(const char* path) {
  std::vector<float> v;
  FILE* f = std::fopen(path, "rb");
  if (!f) return v;
  std::fseek(f, 0, SEEK_END);
  const long n = std::ftell(f);
  std::fseek(f, 0, SEEK_SET);
  v.resize(size_t(n) / 4);
  if (std::fread(v.data(), 4, v.size(), f) != v.size()) v.clear();
  std::fclose(f);
  return v;
}

inline double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

}  // namespace uvc_experiments
