// The corpus replay without libFuzzer: runs a target's LLVMFuzzerTestOneInput on every file given
// and every file under the directories given (ctest runs the committed corpus and findings of each target this way,
// under the normal compiler and under ASan + UBSan). With --manifest FILE, each row of FILE
// (tab-separated: target, file relative to FILE's folder, expected code, what it is) naming this
// target also checks the target's result code. A directory that does not exist is reported and
// skipped (a target without findings has no findings folder); no input at all is a failure.
#include "common.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

std::vector<uint8_t> read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) {
    std::cerr << p.string() << ": cannot open\n";
    std::exit(2);
  }
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

int run(const fs::path& p) {
  const std::vector<uint8_t> d = read_all(p);
  // A copy of exactly the file's size, so ASan sees any read past its end.
  std::vector<uint8_t> exact(d);
  LLVMFuzzerTestOneInput(exact.empty() ? nullptr : exact.data(), exact.size());
  return uvc_fuzz::last_code;
}

int code_by_name(const std::string& name) {
  for (int c = UVC_OK; c <= UVC_ERROR_LIMIT; ++c) {
    static const char* const names[] = {"UVC_OK", "UVC_ERROR_ARGUMENT", "UVC_ERROR_INPUT", "UVC_ERROR_BUFFER_TOO_SMALL",
                                        "UVC_ERROR_NOT_UVC", "UVC_ERROR_TRUNCATED", "UVC_ERROR_CORRUPT", "UVC_ERROR_VERSION",
                                        "UVC_ERROR_UNSUPPORTED", "UVC_ERROR_BOUND", "UVC_ERROR_MEMORY", "UVC_ERROR_LIMIT"};
    if (name == names[c]) return c;
  }
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  size_t total = 0, failures = 0;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--manifest" && a + 1 < argc) {
      const fs::path manifest = argv[++a];
      std::ifstream in(manifest);
      if (!in) {
        std::cerr << manifest.string() << ": cannot open\n";
        return 2;
      }
      size_t rows = 0;
      for (std::string line; std::getline(in, line);) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream f(line);
        std::string target, file, code;
        std::getline(f, target, '\t');
        std::getline(f, file, '\t');
        std::getline(f, code, '\t');
        if (target != UVC_FUZZ_TARGET) continue;
        const int want = code_by_name(code);
        if (want < 0) {
          std::cerr << manifest.string() << ": unknown code '" << code << "' for " << file << "\n";
          return 2;
        }
        const int got = run(manifest.parent_path() / file);
        ++rows;
        ++total;
        if (got != want) {
          std::cerr << file << ": " << uvc_code_string(uvc_code(got)) << ", expected " << uvc_code_string(uvc_code(want)) << "\n";
          ++failures;
        }
      }
      std::cout << manifest.string() << ": " << rows << " rows for " << UVC_FUZZ_TARGET << "\n";
      continue;
    }
    const fs::path dir = arg;
    if (fs::is_regular_file(dir)) {  // one input
      run(dir);
      ++total;
      continue;
    }
    if (!fs::is_directory(dir)) {
      std::cout << dir.string() << ": none\n";
      continue;
    }
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(dir))
      if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& p : files) run(p);
    std::cout << dir.string() << ": " << files.size() << " inputs\n";
    total += files.size();
  }
  if (total == 0) {
    std::cerr << "no inputs replayed\n";
    return 1;
  }
  std::cout << "replayed " << total << " inputs through " << UVC_FUZZ_TARGET << (failures ? ", with wrong codes" : ", all clean") << "\n";
  return failures ? 1 : 0;
}
