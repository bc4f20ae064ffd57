// Golden files: a file's bytes, and the write-or-compare step of a golden test (UVC_WRITE_GOLDEN=1
// rewrites them, as the make_golden.sh scripts do; otherwise the stored ones must match).
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace uvc_test {

inline std::vector<uint8_t> read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline bool writing_golden() { return std::getenv("UVC_WRITE_GOLDEN") != nullptr; }

// Writes name.uvc and name.<ext> (the expected decode as text) into dir.
inline void write_golden(const std::filesystem::path& dir, const std::string& name, const std::string& ext, const std::vector<uint8_t>& bytes,
                         const std::string& text) {
  std::ofstream(dir / (name + ".uvc"), std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), long(bytes.size()));
  std::ofstream(dir / (name + "." + ext)) << text;
}

}  // namespace uvc_test
