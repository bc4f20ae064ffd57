#include "commands.hpp"

#include "error_stats.hpp"
#include "vector_io.hpp"

#include <uvc/uvc.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <vector>

namespace uvc::tools {

namespace {

struct Failure : io::Error {
  using io::Error::Error;
};

void check(uvc_code code, const uvc_status& st, const std::string& file) {
  if (code != UVC_OK) throw Failure(file + ": " + st.message);
}

uvc_info inspect(const std::vector<uint8_t>& bytes, const std::string& file) {
  uvc_info info;
  info.struct_size = sizeof info;
  uvc_status st;
  check(uvc_inspect(bytes.data(), bytes.size(), &info, &st), st, file);
  return info;
}

const char* quantizer_name(uint32_t q) { return q == UVC_QUANTIZER_OCT ? "oct" : q == UVC_QUANTIZER_SF ? "sf" : "?"; }

template <class F>
int guarded(F&& f) {
  try {
    return f();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uvc: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace

int run_encode(const EncodeArgs& a) {
  return guarded([&] {
    io::refuse_overwrite(a.output, {a.input});
    if (!a.permutation.empty()) io::refuse_overwrite(a.permutation, {a.input, a.output});
    const io::VectorSource v(a.input);
    uvc_encode_params p;
    uvc_encode_params_init(&p);
    if (a.quantizer == "oct") p.quantizer = UVC_QUANTIZER_OCT;
    else if (a.quantizer == "sf") p.quantizer = UVC_QUANTIZER_SF;
    else throw Failure("unknown quantizer '" + a.quantizer + "' (oct or sf)");
    p.bits = uint32_t(a.bits);
    p.window_bits = a.window_bits;
    p.mapping = a.no_mapping ? 0 : 1;
    p.precise = a.precise ? 1 : 0;
    p.margin = a.margin;
    p.invalid_policy = a.keep_invalid ? UVC_INVALID_KEEP : UVC_INVALID_REJECT;
    p.threads = uint32_t(a.threads);
    p.max_error_deg = a.max_error_deg;
    const size_t bound = uvc_encode_bound(v.count(), &p);
    std::vector<uint8_t> out(bound ? bound : 1);
    std::vector<uint64_t> perm(a.permutation.empty() ? 0 : v.count());
    size_t written = 0;
    uvc_status st;
    check(uvc_encode(v.data(), v.count(), 12, &p, out.data(), out.size(), &written, perm.empty() ? nullptr : perm.data(), &st), st,
          a.input);
    if (!a.permutation.empty()) {
      const int width = a.permutation_width ? a.permutation_width : (v.count() <= 0xFFFFFFFFull ? 32 : 64);
      io::write_indices(a.permutation, perm.data(), perm.size(), width, {a.input});
    }
    io::write_file_atomic(a.output, out.data(), written, {a.input});
    if (!a.quiet) {
      out.resize(written);
      const uvc_info info = inspect(out, a.output);
      std::printf("%s: %llu vectors, %s%u, %u window bits%s, %.4f bits/vector, max error %.6g deg\n", a.output.c_str(),
                  (unsigned long long)info.count, quantizer_name(info.quantizer), info.bits, info.window_bits, info.mapping ? "" : " (no mapping)",
                  info.bits_per_vector, info.max_error_deg);
    }
    return 0;
  });
}

int run_decode(const DecodeArgs& a) {
  return guarded([&] {
    io::refuse_overwrite(a.output, {a.input});
    const std::vector<uint8_t> bytes = io::read_file(a.input);
    const uvc_info info = inspect(bytes, a.input);
    std::unique_ptr<float[]> xyz(new float[size_t(info.count) * 3 + 3]);  // uninitialized: the decoder writes it all
    uvc_status st;
    check(uvc_decode(bytes.data(), bytes.size(), xyz.get(), 12, size_t(info.count), &st), st, a.input);
    io::write_vectors(a.output, xyz.get(), size_t(info.count));
    return 0;
  });
}

int run_stat(const StatArgs& a) {
  return guarded([&] {
    const std::vector<uint8_t> bytes = io::read_file(a.input);
    const uvc_info info = inspect(bytes, a.input);
    nlohmann::ordered_json j;
    j["file"] = a.input;
    j["format_version"] = std::to_string(info.format_major) + "." + std::to_string(info.format_minor);
    j["layout"] = info.layout == 0 ? "set" : "unknown";
    j["codec"] = info.codec == 0 ? "fixed-rate" : "unknown";
    j["count"] = info.count;
    j["invalid_count"] = info.invalid_count;
    j["quantizer"] = quantizer_name(info.quantizer);
    j["bits"] = info.bits;
    j["mapping"] = bool(info.mapping);
    j["margin"] = info.margin;
    j["window_bits"] = info.window_bits;
    j["windows"] = info.windows;
    j["nonempty_windows"] = info.nonempty_windows;
    j["file_bytes"] = info.file_size;
    j["bits_per_vector"] = info.bits_per_vector;
    j["compression_ratio"] = info.bits_per_vector > 0 ? 96.0 / info.bits_per_vector : 0.0;
    j["declared_max_error_deg"] = info.max_error_deg;
    int rc = 0;
    if (!a.reference.empty()) {
      const io::VectorSource ref(a.reference);
      if (ref.count() != info.count)
        throw Failure(a.reference + ": holds " + std::to_string(ref.count()) + " vectors, " + a.input + " holds " + std::to_string(info.count));
      std::vector<float> xyz(size_t(info.count) * 3);
      uvc_status st;
      check(uvc_decode(bytes.data(), bytes.size(), xyz.data(), 12, size_t(info.count), &st), st, a.input);
      std::vector<uint64_t> perm;
      if (!a.permutation.empty()) {
        perm = io::read_indices(a.permutation, info.count);
        std::vector<uint8_t> seen(perm.size(), 0);
        for (uint64_t p : perm) {
          if (p >= perm.size() || seen[size_t(p)]) throw Failure(a.permutation + ": not a permutation of 0.." + std::to_string(perm.size() - 1));
          seen[size_t(p)] = 1;
        }
      } else {
        perm.resize(size_t(info.count));
        check(uvc_file_order(bytes.data(), bytes.size(), ref.data(), ref.count(), 12, perm.data(), &st), st, a.reference);
      }
      std::vector<double> errors;
      const ErrorStats e = angular_errors(xyz.data(), ref.data(), size_t(info.count), perm.data(), a.check ? &errors : nullptr);
      j["reference"] = a.reference;
      j["compared"] = e.count;
      j["mean_error_deg"] = e.mean_deg;
      j["rms_error_deg"] = e.rms_deg;
      j["p99_error_deg"] = e.p99_deg;
      j["max_error_deg"] = e.max_deg;
      if (a.check) {
        uint64_t over = 0;
        nlohmann::json worst = nlohmann::json::array();
        for (size_t k = 0; k < errors.size(); ++k)
          if (errors[k] > info.max_error_deg) {
            if (over++ < 10) worst.push_back({{"file_index", k}, {"input_index", perm[k]}, {"error_deg", errors[k]}});
          }
        j["check"] = over == 0 ? "pass" : "fail";
        j["vectors_over_bound"] = over;
        if (over) j["first_over_bound"] = worst;
        if (over) {
          rc = 3;
          std::fprintf(stderr, "uvc: check failed: %llu vectors exceed the declared bound of %.9g deg\n", (unsigned long long)over, info.max_error_deg);
        }
      }
    } else if (a.check) {
      throw Failure("--check needs --reference");
    }
    if (a.json) {
      std::cout << j.dump(2) << "\n";
    } else {
      for (auto it = j.begin(); it != j.end(); ++it) {
        std::string v = it.value().is_string() ? it.value().get<std::string>() : it.value().dump();
        std::printf("%-24s %s\n", it.key().c_str(), v.c_str());
      }
    }
    return rc;
  });
}

}  // namespace uvc::tools
