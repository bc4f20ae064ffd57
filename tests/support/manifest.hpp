// The golden folders' MANIFEST.tsv files: rows of tab-separated fields (lines starting with '#'
// are comments), and the uvc_code names they give as expected results.
#pragma once

#include <uvc/uvc.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace uvc::test {

// Each row's first `fields` fields; the last one takes the rest of the line.
inline std::vector<std::vector<std::string>> read_manifest_rows(const std::filesystem::path& path, size_t fields) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "missing " << path;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::vector<std::string> row(fields);
    for (size_t i = 0; i < fields; ++i) std::getline(ss, row[i], i + 1 < fields ? '\t' : '\n');
    rows.push_back(row);
  }
  return rows;
}

inline uvc_code code_from_name(const std::string& s) {
  static const std::map<std::string, uvc_code> m = {
      {"UVC_OK", UVC_OK},
      {"UVC_ERROR_ARGUMENT", UVC_ERROR_ARGUMENT},
      {"UVC_ERROR_INPUT", UVC_ERROR_INPUT},
      {"UVC_ERROR_BUFFER_TOO_SMALL", UVC_ERROR_BUFFER_TOO_SMALL},
      {"UVC_ERROR_NOT_UVC", UVC_ERROR_NOT_UVC},
      {"UVC_ERROR_TRUNCATED", UVC_ERROR_TRUNCATED},
      {"UVC_ERROR_CORRUPT", UVC_ERROR_CORRUPT},
      {"UVC_ERROR_VERSION", UVC_ERROR_VERSION},
      {"UVC_ERROR_UNSUPPORTED", UVC_ERROR_UNSUPPORTED},
      {"UVC_ERROR_BOUND", UVC_ERROR_BOUND},
      {"UVC_ERROR_MEMORY", UVC_ERROR_MEMORY},
      {"UVC_ERROR_LIMIT", UVC_ERROR_LIMIT},
  };
  const auto it = m.find(s);
  EXPECT_NE(it, m.end()) << "unknown code name " << s;
  return it == m.end() ? UVC_OK : it->second;
}

}  // namespace uvc::test
