#include "commands.hpp"
#include "report.hpp"

#include "image_commands.hpp"  // layout hook: image
#include "cloud_commands.hpp"  // layout hook: cloud

#include "sources.hpp"
#include "vector_io.hpp"

#include <uvc/uvc.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <new>
#include <stdexcept>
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

// The library's names ("unknown" for a value it does not know, which uvc_inspect never reports).
std::string name_or_unknown(const char* name) { return name ? name : "unknown"; }

// "oct16, 13 window bits" or "order-free rings (42 blocks)": what a file is, in a few words.
std::string describe_codec(const uvc_info& info) {
  if (info.codec == UVC_CODEC_ORDER_FREE) return "order-free, ring grid, " + std::to_string(info.blocks) + " blocks";
  return name_or_unknown(uvc_quantizer_name(info.quantizer)) + std::to_string(info.bits) + ", " + std::to_string(info.window_bits) + " window bits" +
         (info.mapping ? "" : " (no mapping)");
}

// Every failure ends here as one line naming the file; the standard library's own exceptions (an
// allocation that failed, a size out of range) are named in words, never by their type.
template <class F>
int guarded(F&& f) {
  try {
    return f();
  } catch (const io::Error& e) {
    std::fprintf(stderr, "uvc: error: %s\n", e.what());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "uvc: error: out of memory\n");
  } catch (const std::length_error&) {
    std::fprintf(stderr, "uvc: error: out of memory (a size too large to allocate)\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uvc: error: %s\n", e.what());
  }
  return 1;
}

// new float[] for n vectors, or a message naming the file and what it needed.
std::unique_ptr<float[]> vectors_for(uint64_t n, const std::string& file) {
  const double gib = double(n) * 12.0 / double(1 << 30);
  char need[64];
  std::snprintf(need, sizeof need, "%.3g GiB", gib);
  if (n > (SIZE_MAX / 12) - 1) throw Failure(file + ": " + std::to_string(n) + " vectors (" + need + ") do not fit this machine's address space");
  try {
    return std::unique_ptr<float[]>(new float[size_t(n) * 3 + 3]);
  } catch (const std::bad_alloc&) {
    throw Failure(file + ": out of memory for the " + std::to_string(n) + " vectors it declares (" + need + ")");
  }
}

}  // namespace

std::vector<std::string> quantizer_names() {
  uvc_limits lim;
  lim.struct_size = sizeof lim;
  std::vector<std::string> names;
  if (uvc_get_limits(&lim) == UVC_OK)
    for (uint32_t q = 0; q < lim.quantizers; ++q) names.push_back(uvc_quantizer_name(q));
  return names;
}

bool parse_quantizer(const std::string& name, uint32_t& quantizer) {
  const std::vector<std::string> names = quantizer_names();
  for (size_t q = 0; q < names.size(); ++q)
    if (names[q] == name) {
      quantizer = uint32_t(q);
      return true;
    }
  return false;
}

std::string join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string s;
  for (const std::string& p : parts) s += (s.empty() ? "" : sep) + p;
  return s;
}

int run_guarded(const std::function<int()>& f) { return guarded(f); }

uint64_t default_max_count(uint64_t bytes) {
  const uint64_t floor = uint64_t(1) << 24;
  return bytes > floor / 64 ? (bytes > UINT64_MAX / 64 ? UINT64_MAX : 64 * bytes) : floor;
}

int run_encode(const EncodeArgs& a) {
  if (cloud_encode_input(a)) return run_cloud_encode(a);  // layout hook: cloud
  return guarded([&] {
    std::string why;  // layout hook: image
    if (encode_as_image(a, why)) return run_encode_image(a);
    if (a.lossless) throw Failure(a.input + ": --lossless is for an image input stored as an image (" + why + ")");
    if (!a.format_version.empty()) throw Failure(a.input + ": --format-version is for an image input stored as an image (" + why + ")");
    if (a.verbose && io::is_image_path(a.input)) std::printf("uvc: %s: set layout (%s)\n", a.input.c_str(), why.c_str());
    io::refuse_overwrite(a.output, {a.input});
    if (!a.permutation.empty()) io::refuse_overwrite(a.permutation, {a.input, a.output});
    // Any input: vector files (memory-mapped), normal maps (pixels without a normal left out), point clouds.
    const io::Source v = io::read_source(a.input, a.image);
    if (v.kind == io::FileKind::image && v.count() == 0 && v.positions_count() > 0) throw Failure(a.input + ": no pixel holds a normal");
    // An empty input (an empty .f32, /dev/null) is an empty set, which the format stores: it is
    // encoded, with a warning, since it is more often a mistake upstream than a wish.
    if (v.count() == 0) std::fprintf(stderr, "uvc: warning: %s holds no vector: writing a file of 0 vectors\n", a.input.c_str());
    uvc_encode_params p;
    uvc_encode_params_init(&p);
    if (!parse_quantizer(a.quantizer, p.quantizer)) throw Failure("unknown quantizer '" + a.quantizer + "' (" + join(quantizer_names(), " or ") + ")");
    p.bits = uint32_t(a.bits);
    p.window_bits = a.window_bits;
    p.mapping = a.no_mapping ? 0 : 1;
    p.precise = a.precise ? 1 : 0;
    p.margin = a.margin;
    p.invalid_policy = a.keep_invalid ? UVC_INVALID_KEEP : UVC_INVALID_REJECT;
    p.threads = uint32_t(a.threads);
    p.max_error_deg = a.max_error_deg;
    const size_t bound = uvc_encode_bound(v.count(), &p);
    // Uninitialized: the bound of the order-free codec is generous, and untouched pages cost nothing.
    std::unique_ptr<uint8_t[]> out(new uint8_t[bound ? bound : 1]);
    std::vector<uint64_t> perm(a.permutation.empty() ? 0 : v.count());
    size_t written = 0;
    uvc_status st;
    check(uvc_encode(v.vectors(), v.count(), 12, &p, out.get(), bound, &written, perm.empty() ? nullptr : perm.data(), &st), st, a.input);
    if (!a.permutation.empty()) {
      for (uint64_t& i : perm) i = v.position_of(size_t(i));  // input positions: an image's pixel index y * width + x
      const int width = a.permutation_width ? a.permutation_width : (v.positions_count() <= 0xFFFFFFFFull ? 32 : 64);
      io::write_indices(a.permutation, perm.data(), perm.size(), width, {a.input});
    }
    io::write_file_atomic(a.output, out.get(), written, {a.input});
    if (!a.quiet) {
      const uvc_info info = inspect(std::vector<uint8_t>(out.get(), out.get() + written), a.output);
      std::string from;
      if (v.kind == io::FileKind::image)
        from = " (" + v.describe() + ", " + std::to_string(v.positions_count() - v.count()) + " pixels without a normal)";
      std::printf("%s: %llu vectors%s, %s, %.4f bits/vector, max error %.6g deg\n", a.output.c_str(), (unsigned long long)info.count, from.c_str(),
                  describe_codec(info).c_str(), info.bits_per_vector, info.max_error_deg);
    }
    return 0;
  });
}

int run_decode(const DecodeArgs& a) {
  if (is_cloud_file(a.input)) return run_cloud_decode(a);  // layout hook: cloud
  return guarded([&] {
    if (a.ply_ascii) throw io::Error(a.input + ": --ply-ascii is for cloud files (layout 2); this one is not");  // layout hook: cloud
    std::vector<std::string> inputs = {a.input};
    if (!a.like.empty()) inputs.push_back(a.like);
    if (!a.permutation.empty()) inputs.push_back(a.permutation);
    io::refuse_overwrite(a.output, inputs);
    {  // layout hook: image (an image file decodes alone)
      const std::vector<uint8_t> head = io::read_file(a.input);
      if (is_image_file(head)) return run_decode_image(a, head);
    }
    io::OutputOptions oo;
    oo.flip_y = a.image.flip_y;
    if (!a.pixel_type.empty()) oo.pixel_type = io::parse_pixel_type(a.pixel_type);
    const io::FileKind out_kind = io::file_kind(a.output);
    if (out_kind == io::FileKind::image && a.like.empty())
      throw Failure(a.output + ": writing an image needs --like <the source image> (for its size and its pixels without a normal)");
    if (out_kind == io::FileKind::image) (void)io::output_pixel_type(a.output, oo.pixel_type, io::PixelType::unknown);
    if (out_kind == io::FileKind::pointcloud && !io::ends_with(a.output, ".ply")) throw Failure(a.output + ": point clouds are written as .ply only");
    const std::vector<uint8_t> bytes = io::read_file(a.input);
    uvc_decode_params dp;
    uvc_decode_params_init(&dp);
    dp.threads = uint32_t(a.threads);
    dp.max_count = a.max_count >= 0 ? uint64_t(a.max_count) : default_max_count(bytes.size());
    uvc_status st;
    // The declared count against the limit before anything is read or allocated (capacity 0: only
    // the header and the chunk frames are read; an empty file decodes).
    const uvc_code first = uvc_decode_with_params(bytes.data(), bytes.size(), nullptr, 12, 0, &dp, &st);
    if (first == UVC_ERROR_LIMIT)
      throw Failure(a.input + ": " + st.message + " (" + (a.max_count >= 0 ? "--max-count" : "the default for a file of " + std::to_string(bytes.size()) +
                    " bytes: 64 vectors a byte, at least 2^24") + "); to decode it anyway, raise --max-count (0: no limit)");
    if (first != UVC_OK && first != UVC_ERROR_BUFFER_TOO_SMALL) check(first, st, a.input);
    const uvc_info info = inspect(bytes, a.input);
    const size_t n = size_t(info.count);
    std::unique_ptr<float[]> xyz = vectors_for(info.count, a.input);  // uninitialized: the decoder writes it all
    check(uvc_decode_with_params(bytes.data(), bytes.size(), xyz.get(), 12, n, &dp, &st), st, a.input);
    if (a.like.empty() && a.permutation.empty()) {  // file order
      io::write_output(a.output, xyz.get(), nullptr, n, nullptr, oo, inputs);
      return 0;
    }
    // Back to the input positions.
    std::unique_ptr<io::Source> like;
    if (!a.like.empty()) {
      like = std::make_unique<io::Source>(io::read_source(a.like, a.image));
      if (like->count() != info.count) {
        const std::string held = like->kind == io::FileKind::image
                                     ? "a " + like->describe() + " with " + std::to_string(like->count()) + " pixels holding a normal"
                                     : like->describe();
        throw Failure(a.like + ": " + held + ", but " + a.input + " holds " + std::to_string(info.count) +
                      " vectors: --like must be the file that was encoded");
      }
    }
    std::vector<uint64_t> pos;
    if (!a.permutation.empty()) {
      pos = io::read_indices(a.permutation, info.count);
      io::check_positions(pos, like.get(), a.permutation);
    } else {
      pos.resize(n);
      check(uvc_file_order(bytes.data(), bytes.size(), like->vectors(), like->count(), 12, pos.data(), &st), st, a.like);
      for (uint64_t& i : pos) i = like->position_of(size_t(i));
    }
    std::vector<float> out;
    std::vector<uint8_t> state;
    io::place(xyz.get(), n, pos.data(), like.get(), out, state);
    io::write_output(a.output, out.data(), state.data(), state.size(), like.get(), oo, inputs);
    return 0;
  });
}

int run_stat(const StatArgs& a) {
  if (is_cloud_file(a.input)) return run_cloud_stat(a);  // layout hook: cloud
  if (!a.error_cloud.empty()) return guarded([&]() -> int { throw Failure("--error-cloud needs a cloud file (" + a.input + " is not one)"); });
  return guarded([&] {
    const std::vector<uint8_t> bytes = io::read_file(a.input);
    if (is_image_file(bytes)) return run_stat_image(a, bytes);  // layout hook: image
    if (!a.heatmap.empty()) throw Failure("--heatmap is for image files (" + a.input + " is not one)");
    const uvc_info info = inspect(bytes, a.input);
    nlohmann::ordered_json j;
    j["file"] = a.input;
    j["format_version"] = std::to_string(info.format_major) + "." + std::to_string(info.format_minor);
    j["layout"] = name_or_unknown(uvc_layout_name(info.layout));
    j["codec"] = name_or_unknown(uvc_codec_name(info.codec));
    j["count"] = info.count;
    j["invalid_count"] = info.invalid_count;
    j["quantizer"] = name_or_unknown(uvc_quantizer_name(info.quantizer));
    j["bits"] = info.bits;
    j["mapping"] = bool(info.mapping);
    j["margin"] = info.margin;
    j["window_bits"] = info.window_bits;
    j["windows"] = info.windows;
    j["nonempty_windows"] = info.nonempty_windows;
    if (info.codec == UVC_CODEC_ORDER_FREE) j["blocks"] = info.blocks;
    j["file_bytes"] = info.file_size;
    j["bits_per_vector"] = info.bits_per_vector;
    j["compression_ratio"] = info.bits_per_vector > 0 ? 96.0 / info.bits_per_vector : 0.0;
    j["declared_max_error_deg"] = info.max_error_deg;
    if (info.count > default_max_count(info.file_size))
      std::fprintf(stderr, "uvc: warning: %s declares %llu vectors in %llu bytes, more than uvc decode's default limit (%llu); decoding it needs --max-count\n",
                   a.input.c_str(), (unsigned long long)info.count, (unsigned long long)info.file_size,
                   (unsigned long long)default_max_count(info.file_size));
    int rc = 0;
    if (!a.error_image.empty()) {  // --error-image: checked before any work
      if (a.reference.empty()) throw Failure("--error-image needs --reference <the source image>");
      if (!io::is_error_image_path(a.error_image)) throw Failure(a.error_image + ": the error image must be .exr (degrees) or .png (heat map)");
      io::refuse_overwrite(a.error_image, {a.input, a.reference, a.permutation});
    }
    if (!a.reference.empty()) {
      const io::Source ref = io::read_source(a.reference, a.image);  // vector file, normal map or point cloud
      if (!a.error_image.empty() && ref.kind != io::FileKind::image)
        throw Failure("--error-image needs an image --reference (" + a.reference + " is " + ref.describe() + ")");
      if (ref.count() != info.count)
        throw Failure(a.reference + ": holds " + std::to_string(ref.count()) + " vectors" +
                      (ref.kind == io::FileKind::image ? " (the pixels of its " + ref.describe() + " that have a normal)" : std::string()) + ", " +
                      a.input + " holds " + std::to_string(info.count));
      std::vector<float> xyz(size_t(info.count) * 3);  // as many as the reference holds
      uvc_decode_params dp;
      uvc_decode_params_init(&dp);
      dp.threads = uint32_t(a.threads);
      uvc_status st;
      check(uvc_decode_with_params(bytes.data(), bytes.size(), xyz.data(), 12, size_t(info.count), &dp, &st), st, a.input);
      std::vector<uint64_t> perm;
      if (!a.permutation.empty()) {
        perm = io::read_indices(a.permutation, info.count);
        io::check_positions(perm, &ref, a.permutation);  // input positions: distinct, in range, on pixels with a normal
      } else {
        perm.resize(size_t(info.count));
        check(uvc_file_order(bytes.data(), bytes.size(), ref.vectors(), ref.count(), 12, perm.data(), &st), st, a.reference);
        for (uint64_t& i : perm) i = ref.position_of(size_t(i));
      }
      std::vector<double> errors;
      const bool per_vector = a.check || !a.error_image.empty();
      if (per_vector) errors.resize(size_t(info.count));
      uvc_error_stats e;
      e.struct_size = sizeof e;
      check(uvc_angular_errors(xyz.data(), 12, ref.position_vectors(), 12, size_t(info.count), perm.data(), uint32_t(a.threads),
                               per_vector ? errors.data() : nullptr, &e, &st),
            st, a.reference);
      j["reference"] = a.reference;
      if (ref.kind == io::FileKind::image) {
        j["reference_image"] = ref.image.size_text();
        j["reference_pixels_without_normal"] = ref.positions_count() - ref.count();
      }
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
      if (!a.error_image.empty()) {
        std::vector<double> per_pixel(ref.positions_count(), -1.0);  // -1: no normal there
        for (size_t k = 0; k < errors.size(); ++k) per_pixel[size_t(perm[k])] = errors[k];
        double scale = a.error_scale > 0 ? a.error_scale : info.max_error_deg;
        if (!(scale > 0)) scale = e.max_deg > 0 ? e.max_deg : 1.0;
        io::write_error_image(a.error_image, ref.image, per_pixel.data(), scale, {a.input, a.reference, a.permutation});
        j["error_image"] = a.error_image;
        if (io::ends_with(a.error_image, ".png")) j["error_image_scale_deg"] = scale;
      }
    } else if (a.check) {
      throw Failure("--check needs --reference");
    }
    print_report(j, a.json);
    return rc;
  });
}

void print_report(const nlohmann::ordered_json& j, bool json) {
  if (json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string v = it.value().is_string() ? it.value().get<std::string>() : it.value().dump();
    std::printf("%-24s %s\n", it.key().c_str(), v.c_str());
  }
}

}  // namespace uvc::tools
