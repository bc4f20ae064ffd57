// uvc encode / decode / stat of whole clouds (cloud_commands.hpp): converters' CloudData to the
// C API's uvc_cloud and back (tools/convert/cloud_codec.hpp). Everything about the format is libuvc's (uvc_cloud_*).
#include "cloud_commands.hpp"
#include "report.hpp"

#include "cloud_codec.hpp"
#include "cloud_data.hpp"
#include "vector_io.hpp"

#include <uvc/uvc.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <new>

namespace uvc::tools {

namespace {

using io::CloudData;
using io::CloudView;
using io::DecodedCloud;
using io::Error;

void check(uvc_code code, const uvc_status& st, const std::string& file) {
  if (code != UVC_OK) throw Error(file + ": " + st.message);
}

std::string position_text(const uvc_cloud_info& info) {
  if (info.requested_position_error == 0) return "positions lossless";
  char b[96];
  std::snprintf(b, sizeof b, "positions within %.6g (max %.6g)", info.requested_position_error, info.max_position_error);
  return b;
}

// Values of one column as double, for comparing positions.
double value_at(const io::CloudColumn& c, size_t i) {
  if (c.type == io::kFloat32) {
    float f;
    std::memcpy(&f, c.values.data() + 4 * i, 4);
    return f;
  }
  double d;
  std::memcpy(&d, c.values.data() + 8 * i, 8);
  return d;
}

// The error ramp MeshLab and CloudCompare show as vertex colours: blue 0, green 1/3, yellow 2/3, red >= scale.
void ramp(double t, uint8_t rgb[3]) {
  t = std::isfinite(t) ? std::min(std::max(t, 0.0), 1.0) : 1.0;
  static const double stops[4][3] = {{0, 0, 255}, {0, 255, 0}, {255, 255, 0}, {255, 0, 0}};
  const double s = t * 3.0;
  const int k = std::min(int(s), 2);
  const double f = s - k;
  for (int c = 0; c < 3; ++c) rgb[c] = uint8_t(std::lround(stops[k][c] + f * (stops[k + 1][c] - stops[k][c])));
}

}  // namespace

bool cloud_encode_input(const EncodeArgs& a) { return !a.as_set && io::is_cloud_path(a.input); }

bool is_cloud_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  uint8_t h[13];
  const size_t got = std::fread(h, 1, sizeof h, f);
  std::fclose(f);
  static const uint8_t magic[8] = {0x89, 'U', 'V', 'C', 0x0D, 0x0A, 0x1A, 0x0A};
  return got == sizeof h && std::memcmp(h, magic, 8) == 0 && h[12] == UVC_LAYOUT_CLOUD;
}

int run_cloud_encode(const EncodeArgs& a) {
  return run_guarded([&] {
    io::refuse_overwrite(a.output, {a.input});
    if (!a.permutation.empty()) throw Error("--permutation: a cloud file needs none (its points move with their properties); use --as-set for a set of normals");
    if (a.tile > 0) throw Error(a.input + ": --tile: fixed-rate tiles are for image inputs");
    if (!a.format_version.empty()) throw Error(a.input + ": --format-version is for image inputs");
    if (a.lossless)
      throw Error(a.input + ": --lossless is for 8- and 16-bit image inputs: a cloud's positions are lossless by default, its normals within --max-error");
    if (!a.set_options.empty())
      throw Error(a.input + ": " + a.set_options[0] + " is an option of the fixed-rate set codec: a point cloud is stored as a cloud file, its normals within --max-error (default 0.5 degrees); --as-set stores its normals alone as a set");
    CloudData d = io::read_cloud_data(a.input);
    io::CloudRoles r = io::cloud_roles(d, a.input);
    if (r.normal[0] < 0) {
      if (a.estimate_normals <= 0)
        throw Error(a.input + ": the point cloud has no normals (no vertex properties nx, ny, nz); --estimate-normals K computes them from the K nearest points");
      io::estimate_cloud_normals(d, r, a.estimate_normals, a.input);
      r = io::cloud_roles(d, a.input);
      std::fprintf(stderr, "uvc: note: %s has no normals: estimated them from the %d nearest points of each (Open3D), oriented towards +z\n", a.input.c_str(),
                   a.estimate_normals);
    } else if (a.estimate_normals > 0) {
      throw Error(a.input + ": --estimate-normals: the point cloud already has normals");
    }
    uvc_cloud_params p;
    uvc_cloud_params_init(&p);
    if (a.max_error_deg > 0) p.max_error_deg = a.max_error_deg;
    p.position_error = a.position_error;
    p.keep_order = a.keep_order ? 1 : 0;
    p.threads = uint32_t(a.threads);
    const std::vector<uint8_t> bytes = io::encode_cloud(d, r, p, a.input);
    const uint8_t* out = bytes.data();
    const size_t size = bytes.size();
    uvc_status st;
    io::write_file_atomic(a.output, out, size, {a.input});
    if (!a.quiet) {
      uvc_cloud_info info;
      info.struct_size = sizeof info;
      check(uvc_cloud_inspect(out, size, &info, &st), st, a.output);
      const double n = info.count ? double(info.count) : 1.0;
      std::printf("%s: %llu points (%u properties%s), %s order, %.4f bits/normal, %.4f bits/point, max error %.6g deg, %s\n", a.output.c_str(),
                  (unsigned long long)info.count, info.property_count, info.face_count ? (", " + std::to_string(info.face_count) + " faces").c_str() : "",
                  info.keep_order ? "input" : "coding", double(info.normals_bytes) * 8 / n, double(size) * 8 / n, info.max_error_deg, position_text(info).c_str());
    }
    return 0;
  });
}

int run_cloud_decode(const DecodeArgs& a) {
  return run_guarded([&] {
    io::refuse_overwrite(a.output, {a.input});
    if (!a.like.empty() || !a.permutation.empty()) throw Error(a.input + ": a cloud file decodes alone (every point and property): no --like or --permutation");
    const std::vector<uint8_t> bytes = io::read_file(a.input);
    const uint64_t limit = a.max_count >= 0 ? uint64_t(a.max_count) : default_max_count(bytes.size());
    DecodedCloud c = io::decode_cloud(bytes, a.input, a.threads, limit);
    if (a.ply_ascii && !io::ends_with(a.output, ".ply")) throw Error(a.output + ": --ply-ascii is for a .ply output");
    if (io::ends_with(a.output, ".ply")) {
      const std::vector<uint8_t> ply = io::ply_cloud_bytes(c.data, a.ply_ascii);
      io::write_file_atomic(a.output, ply.data(), ply.size(), {a.input});
    } else if (io::ends_with(a.output, ".pcd")) {
      const std::vector<uint8_t> pcd = io::pcd_cloud_bytes(c.data, a.output);
      io::write_file_atomic(a.output, pcd.data(), pcd.size(), {a.input});
    } else if (io::ends_with(a.output, ".npy") || io::ends_with(a.output, ".f32") || io::ends_with(a.output, ".bin")) {
      io::write_vectors(a.output, c.normals.data(), size_t(c.info.count));  // the normals, in stored order
    } else {
      throw Error(a.output + ": a cloud is written as .ply or .pcd (or its normals as .npy, .f32)");
    }
    return 0;
  });
}

int run_cloud_stat(const StatArgs& a) {
  return run_guarded([&] {
    if (!a.error_image.empty()) throw Error("--error-image is for images; a cloud file takes --error-cloud");
    if (!a.permutation.empty()) throw Error("--permutation: a cloud file's points are matched through its stored order");
    if (!a.error_cloud.empty()) {
      if (a.reference.empty()) throw Error("--error-cloud needs --reference <the source cloud>");
      if (!io::ends_with(a.error_cloud, ".ply")) throw Error(a.error_cloud + ": the error cloud is written as .ply");
      io::refuse_overwrite(a.error_cloud, {a.input, a.reference});
    }
    if (a.check && a.reference.empty()) throw Error("--check needs --reference");
    const std::vector<uint8_t> bytes = io::read_file(a.input);
    uvc_info base;
    base.struct_size = sizeof base;
    uvc_status st;
    check(uvc_inspect(bytes.data(), bytes.size(), &base, &st), st, a.input);
    uvc_cloud_info info;
    const std::vector<uvc_cloud_property_info> props = io::inspect_cloud(bytes, a.input, nullptr, info);
    nlohmann::ordered_json j;
    const double n = info.count ? double(info.count) : 1.0;
    j["file"] = a.input;
    j["format_version"] = std::to_string(base.format_major) + "." + std::to_string(base.format_minor);
    j["layout"] = uvc_layout_name(base.layout);
    j["codec"] = uvc_codec_name(base.codec);
    j["count"] = info.count;
    j["invalid_count"] = info.invalid_count;
    j["order"] = info.keep_order ? "input" : "coding";
    j["position_type"] = io::ply_type_name(uint8_t(info.position_type));
    j["properties"] = info.property_count;
    j["faces"] = info.face_count;
    j["file_bytes"] = base.file_size;
    j["bits_per_vector"] = base.bits_per_vector;
    j["bits_per_normal"] = double(info.normals_bytes) * 8 / n;
    j["bits_per_position"] = double(info.positions_bytes) * 8 / n;
    j["declared_max_error_deg"] = info.max_error_deg;
    j["max_error_deg"] = info.max_error_deg;
    j["requested_max_error_deg"] = info.requested_max_error_deg;
    j["position_error"] = info.requested_position_error;
    j["max_position_error"] = info.max_position_error;
    nlohmann::ordered_json streams;
    streams["positions"] = info.positions_bytes;
    streams["normals"] = info.normals_bytes;
    for (const uvc_cloud_property_info& pi : props) {
      const std::string name = streams.contains(pi.name) ? std::string("property:") + pi.name : std::string(pi.name);
      streams[name] = pi.bytes;
    }
    if (info.face_count) streams[streams.contains("faces") ? "mesh:faces" : "faces"] = info.faces_bytes;
    j["streams"] = streams;
    int rc = 0;
    if (!a.reference.empty()) {
      DecodedCloud c = io::decode_cloud(bytes, a.input, a.threads, 0);
      CloudData ref = io::read_cloud_data(a.reference);
      const io::CloudRoles rr = io::cloud_roles(ref, a.reference);
      if (rr.normal[0] < 0) throw Error(a.reference + ": the reference has no normals");
      if (ref.count != info.count) throw Error(a.reference + ": holds " + std::to_string(ref.count) + " points, " + a.input + " holds " + std::to_string(info.count));
      CloudView v;
      io::fill_view(ref, rr, v);
      std::vector<uint32_t> order(size_t(info.count));
      check(uvc_cloud_order(bytes.data(), bytes.size(), v.positions.data(), v.c.position_type, v.normals.data(), size_t(info.count), order.data(), &st), st,
            a.reference);
      std::vector<uint64_t> perm(order.begin(), order.end());
      std::vector<double> errors(size_t(info.count));
      uvc_error_stats e;
      e.struct_size = sizeof e;
      check(uvc_angular_errors(c.normals.data(), 12, v.normals.data(), 12, size_t(info.count), perm.data(), uint32_t(a.threads), errors.data(), &e, &st), st,
            a.reference);
      // Positions within the declared error (bit for bit when lossless), other columns bit for bit.
      uint64_t pos_over = 0, prop_diff = 0, invalid_diff = 0;
      const size_t pts = size_t(info.count);
      for (int k = 0; k < 3; ++k) {
        const io::CloudColumn& got = c.data.columns[info.position_columns[k]];
        const io::CloudColumn& want = ref.columns[size_t(rr.position[k])];
        const size_t es = io::scalar_bytes(got.type);
        for (size_t i = 0; i < pts; ++i) {
          const uint8_t* g = got.values.data() + i * es;
          const uint8_t* w = want.values.data() + size_t(order[i]) * es;
          if (info.requested_position_error == 0) pos_over += std::memcmp(g, w, es) != 0;
          else {
            const double dv = std::fabs(value_at(got, i) - value_at(want, order[i]));
            pos_over += !(dv <= info.max_position_error) && !(std::isnan(value_at(got, i)) && std::isnan(value_at(want, order[i])));
          }
        }
      }
      for (size_t i = 0; i < pts; ++i)
        if (errors[i] < 0 && std::memcmp(c.normals.data() + 3 * i, v.normals.data() + 3 * size_t(order[i]), 12) != 0) ++invalid_diff;
      for (const uvc_cloud_property& p : v.props) {
        const int col = c.data.find(p.name);
        const io::CloudColumn& got = c.data.columns[size_t(col)];
        const size_t es = io::scalar_bytes(got.type);
        const auto* w = static_cast<const uint8_t*>(p.data);
        for (size_t i = 0; i < pts; ++i) prop_diff += std::memcmp(got.values.data() + i * es, w + size_t(order[i]) * es, es) != 0;
      }
      j["reference"] = a.reference;
      j["compared"] = e.count;
      j["mean_error_deg"] = e.mean_deg;
      j["rms_error_deg"] = e.rms_deg;
      j["p99_error_deg"] = e.p99_deg;
      j["max_error_deg"] = e.max_deg;
      j["positions_out_of_bound"] = pos_over;
      j["property_values_changed"] = prop_diff;
      j["invalid_normals_changed"] = invalid_diff;
      if (a.check) {
        uint64_t over = 0;
        for (double x : errors) over += x > info.max_error_deg;
        const bool pass = over == 0 && pos_over == 0 && prop_diff == 0 && invalid_diff == 0;
        j["check"] = pass ? "pass" : "fail";
        j["vectors_over_bound"] = over;
        if (!pass) {
          rc = 3;
          std::fprintf(stderr, "uvc: check failed: %llu normals over the declared %.9g deg, %llu positions out of bound, %llu property values and %llu invalid normals changed\n",
                       (unsigned long long)over, info.max_error_deg, (unsigned long long)pos_over, (unsigned long long)prop_diff, (unsigned long long)invalid_diff);
        }
      }
      if (!a.error_cloud.empty()) {  // the reference, in its own order, with each point's error
        CloudData out;
        out.count = ref.count;
        out.comments = "comment uvc stat --error-cloud of " + a.input + ": error_deg per point (-1: no normal), colour ramp blue 0 .. red >= the bound\n";
        for (int k = 0; k < 3; ++k) out.columns.push_back(ref.columns[size_t(rr.position[k])]);
        for (int k = 0; k < 3; ++k) out.columns.push_back(ref.columns[size_t(rr.normal[k])]);
        io::CloudColumn err{"error_deg", io::kFloat32, std::vector<uint8_t>(pts * 4)};
        io::CloudColumn rgb[3] = {{"red", io::kUint8, std::vector<uint8_t>(pts)}, {"green", io::kUint8, std::vector<uint8_t>(pts)}, {"blue", io::kUint8, std::vector<uint8_t>(pts)}};
        const double scale = info.max_error_deg > 0 ? info.max_error_deg : (e.max_deg > 0 ? e.max_deg : 1.0);
        for (size_t i = 0; i < pts; ++i) {
          const size_t src = order[i];
          const float f = float(errors[i]);
          std::memcpy(err.values.data() + 4 * src, &f, 4);
          uint8_t col[3] = {128, 128, 128};
          if (errors[i] >= 0) ramp(errors[i] / scale, col);
          for (int k = 0; k < 3; ++k) rgb[k].values[src] = col[k];
        }
        out.columns.push_back(std::move(err));
        for (auto& c3 : rgb) out.columns.push_back(std::move(c3));
        const std::vector<uint8_t> ply = io::ply_cloud_bytes(out);
        io::write_file_atomic(a.error_cloud, ply.data(), ply.size(), {a.input, a.reference});
        j["error_cloud"] = a.error_cloud;
        j["error_cloud_scale_deg"] = scale;
      }
    }
    print_report(j, a.json);
    return rc;
  });
}

}  // namespace uvc::tools
