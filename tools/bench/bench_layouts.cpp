// uvc bench --images / --clouds: the image and cloud layouts (format 1.1) against their peers, on
// the same inputs, in one run, through the public C API only (uvc_image_*, uvc_cloud_*,
// uvc_angular_errors).
//
// Images (per image, per bound): uvc's file (bits per pixel of the whole file, measured max and
// mean error, encode and decode Mpx/s with one thread and all threads) against the image peers of
// bench_image_peers.cpp (oct codes in PNG and JPEG XL lossless, the source's values losslessly,
// OpenEXR half, BC5), with the goals side by side (bits against the bound's peer, decode
// against libpng's oct8, encode against libjxl's oct12, the speeds timed in turns).
// Clouds (per cloud): uvc in both orders, positions lossless and within Draco's qp14 step, at each
// bound and at each Draco -cl 0 qp 14 row's measured max error, against Draco (-cl 0 and -cl 7,
// qn 8/10/12, qp 11 and 14) through the library and meshoptimizer (its oct filter on the normals
// alone; its vertex codec on positions and filtered normals, with and without zstd).
// Inputs: generated (uvc-datagen's tangent map and render pass, its scanner cloud) and files or
// folders of them.
#include "bench.hpp"
#include "bench_image_peers.hpp"
#include "bench_peers.hpp"
#include "bench_report.hpp"
#include "cloud_data.hpp"
#include "clouds.hpp"
#include "image_io.hpp"
#include "normal_maps.hpp"
#include "vector_io.hpp"

#include <nlohmann/json.hpp>
#include <omp.h>

#ifdef UVC_BENCH_DRACO
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/point_cloud/point_cloud_builder.h>
#endif

#ifdef UVC_BENCH_MESHOPT
#include <meshoptimizer.h>
#endif
#ifdef UVC_BENCH_ZSTD
#include <zstd.h>
#endif

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace uvc::tools {

namespace {

constexpr int kMeshoptZstdLevel = 9;  // zstd after meshoptimizer's vertex codec

bool zstd_built() {
#ifdef UVC_BENCH_ZSTD
  return true;
#else
  return false;
#endif
}

double mps(uint64_t n, double s) { return s > 0 ? double(n) / s / 1e6 : 0.0; }

// Max and mean angular error of decoded against reference (invalid references skipped), through
// the C API.
struct Errors {
  double max_deg = 0, mean_deg = 0;
};
Errors errors(const float* decoded, const float* reference, size_t count, const uint64_t* perm = nullptr) {
  uvc_error_stats s;
  s.struct_size = sizeof s;
  if (uvc_angular_errors(decoded, 12, reference, 12, count, perm, 0, nullptr, &s, nullptr) != UVC_OK)
    throw std::runtime_error("measuring the errors failed");
  return {s.max_deg, s.mean_deg};
}

// Medians of a and b timed in turns (a, b, a, b, ...), so that both see the same machine load.
template <class A, class B>
std::pair<double, double> interleaved_seconds(int runs, A&& a, B&& b) {
  std::vector<double> ta, tb;
  for (int r = 0; r < std::max(1, runs); ++r) {
    ta.push_back(median_seconds(1, a));
    tb.push_back(median_seconds(1, b));
  }
  std::sort(ta.begin(), ta.end());
  std::sort(tb.begin(), tb.end());
  return {ta[ta.size() / 2], tb[tb.size() / 2]};
}

std::vector<double> parse_bounds(const std::string& s) {
  std::vector<double> out;
  size_t pos = 0;
  while (pos <= s.size()) {
    const size_t comma = s.find(',', pos);
    const std::string part = s.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    pos = comma == std::string::npos ? s.size() + 1 : comma + 1;
    if (part.empty()) continue;
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (!end || *end || !(v > 0 && v < 90)) throw std::invalid_argument("--bounds: '" + part + "' is not a bound in (0, 90) degrees");
    out.push_back(v);
  }
  if (out.empty()) throw std::invalid_argument("--bounds: empty list");
  return out;
}

// A row of either table: one method on one input.
struct Row {
  std::string input, method, family;
  bool cloud = false;
  double bound = 0;           // the bound asked for (0: none, a peer)
  uint64_t count = 0;         // pixels or points
  double bits_per_unit = 0;   // images: per pixel (the whole file); clouds: per point (the whole file)
  double bits_per_normal = -1, bits_per_position = -1;  // clouds
  Errors err;
  double max_position_error = -1;
  double enc_1t = 0, enc_nt = 0, dec_1t = 0, dec_nt = 0;  // seconds, medians
  int threads_nt = 1;
  // uvc's rows against the peer of the goal: bits (images: per pixel, the bits peer of the
  // bound; clouds: per normal, Draco -cl 0 at the error targeted) and speed (peer's time over
  // uvc's, all threads: images encode against oct12-jxl, decode against oct8-png, timed in turns;
  // clouds against the Draco row's medians). 0 where there is none.
  std::string goal_peer;
  double bits_x_goal = 0, encode_x_goal = 0, decode_x_goal = 0;
  std::string note;
};

nlohmann::ordered_json row_json(const Row& r) {
  nlohmann::ordered_json j = {{"input", r.input}, {"method", r.method}, {"family", r.family}, {"bound_deg", r.bound}, {"count", r.count}};
  j[r.cloud ? "bits_per_point" : "bits_per_pixel"] = r.bits_per_unit;
  if (r.cloud) {
    j["bits_per_normal"] = r.bits_per_normal;
    j["bits_per_position"] = r.bits_per_position;
    j["max_position_error"] = r.max_position_error;
  }
  j["max_error_deg"] = r.err.max_deg;
  j["mean_error_deg"] = r.err.mean_deg;
  j["threads_nt"] = r.threads_nt;
  const char* unit = r.cloud ? "mpts" : "mpx";
  j[std::string("encode_") + unit + "_s_1t"] = mps(r.count, r.enc_1t);
  j[std::string("encode_") + unit + "_s_nt"] = mps(r.count, r.enc_nt);
  j[std::string("decode_") + unit + "_s_1t"] = mps(r.count, r.dec_1t);
  j[std::string("decode_") + unit + "_s_nt"] = mps(r.count, r.dec_nt);
  j["goal_peer"] = r.goal_peer;
  j["bits_x_goal"] = r.bits_x_goal;
  j["encode_x_goal"] = r.encode_x_goal;
  j["decode_x_goal"] = r.decode_x_goal;
  if (!r.note.empty()) j["note"] = r.note;
  return j;
}

// The table as CSV and as markdown, from the rows' JSON (the same columns in both).
void write_tables(const std::string& dir, const std::string& name, const std::vector<Row>& rows, const nlohmann::ordered_json& head) {
  std::filesystem::create_directories(dir);  // only now: a failed run leaves nothing behind
  nlohmann::ordered_json all = head;
  all["rows"] = nlohmann::ordered_json::array();
  std::string csv, md;
  for (const Row& r : rows) {
    const nlohmann::ordered_json j = row_json(r);
    if (csv.empty()) {
      std::string sep;
      for (auto it = j.begin(); it != j.end(); ++it) {
        csv += (it == j.begin() ? "" : ",") + it.key();
        md += "| " + it.key() + " ";
        sep += "|---";
      }
      if (!j.contains("note")) csv += ",note", md += "| note ", sep += "|---";
      csv += "\n";
      md += "|\n" + sep + "|\n";
    }
    std::string line, mline;
    for (auto it = j.begin(); it != j.end(); ++it) {
      std::string v;
      if (it->is_string()) {
        v = it->get<std::string>();
        for (char& c : v)
          if (c == ',' || c == '|' || c == '\n') c = ';';
      } else if (it->is_number_float()) {
        char b[32];
        std::snprintf(b, sizeof b, "%.4g", it->get<double>());
        v = b;
      } else {
        v = it->dump();
      }
      line += (it == j.begin() ? "" : ",") + v;
      mline += "| " + v + " ";
    }
    if (!j.contains("note")) line += ",", mline += "| ";
    csv += line + "\n";
    md += mline + "|\n";
    all["rows"].push_back(j);
  }
  write_text(dir + "/" + name + ".csv", csv);
  write_text(dir + "/" + name + ".md", md);
  write_text(dir + "/" + name + ".json", all.dump(2) + "\n");
  std::printf("\n%s", md.c_str());
}

// --file arguments, a folder standing for the normal maps and clouds in it (sorted by name, so
// that the report's order does not depend on the file system; each run takes its own kind).
struct InputFile {
  std::string path;
  bool in_folder = false;
};
std::vector<InputFile> input_files(const BenchArgs& a) {
  std::vector<InputFile> out;
  for (const std::string& f : a.files) {
    std::error_code ec;
    if (!std::filesystem::is_directory(f, ec)) {
      out.push_back({f, false});
      continue;
    }
    std::vector<std::string> in;
    for (const auto& e : std::filesystem::directory_iterator(f))
      if (e.is_regular_file() && (io::is_image_path(e.path().string()) || io::is_cloud_path(e.path().string()))) in.push_back(e.path().string());
    if (in.empty()) throw io::Error(f + ": a folder with no normal map or cloud uvc bench reads");
    std::sort(in.begin(), in.end());
    for (const std::string& p : in) out.push_back({p, true});
  }
  return out;
}

std::vector<ImageInput> image_inputs(const BenchArgs& a) {
  std::vector<ImageInput> out;
  const uint32_t side = a.image_size ? a.image_size : (a.quick ? 512 : 1024);
  {
    datagen::TangentMap t;
    t.width = t.height = side;
    t.grain_steps = 0.8;
    ImageInput im;
    im.name = "tangent-" + std::to_string(side) + " (datagen, grain 0.8)";
    im.width = im.height = side;
    im.codes = datagen::tangent_map(a.seed, t);
    im.xyz.resize(im.codes.size());
    for (size_t i = 0; i < im.codes.size(); ++i) im.xyz[i] = float(2.0 * im.codes[i] / 255.0 - 1.0);
    out.push_back(std::move(im));
  }
  {
    datagen::RenderPass r;
    r.width = side;
    r.height = side * 9 / 16 ? side * 9 / 16 : 1;
    datagen::RenderPassImage p = datagen::render_pass(a.seed, r);
    ImageInput im;
    im.name = "render-" + std::to_string(r.width) + "x" + std::to_string(r.height) + " (datagen)";
    im.width = r.width, im.height = r.height;
    im.xyz = std::move(p.xyz);
    im.mask = std::move(p.mask);
    out.push_back(std::move(im));
  }
  for (const InputFile& in : input_files(a)) {
    const std::string& path = in.path;
    if (!io::is_image_path(path)) {
      if ((a.clouds || in.in_folder) && io::is_cloud_path(path)) continue;  // the clouds' run takes it
      throw io::Error(path + ": not a normal map uvc bench --images reads (.exr, .png, .tif, .tiff)");
    }
    io::NormalImage n = io::read_normal_image(path, io::ImageOptions());
    ImageInput im;
    im.name = std::filesystem::path(path).filename().string();
    im.width = uint32_t(n.layout.width), im.height = uint32_t(n.layout.height);
    im.xyz = std::move(n.xyz);
    im.mask.resize(n.state.size());
    bool any = false;
    for (size_t i = 0; i < n.state.size(); ++i) {
      im.mask[i] = n.state[i] == io::kPixelNormal;
      any |= !im.mask[i];
      if (!im.mask[i]) im.xyz[3 * i] = im.xyz[3 * i + 1] = im.xyz[3 * i + 2] = 0;
    }
    if (!any) im.mask.clear();
    if (n.layout.type == io::PixelType::uint8 && !any) {  // 8-bit RGB: uvc and the lossless peers get its codes
      im.codes.resize(im.xyz.size());
      for (size_t i = 0; i < im.xyz.size(); ++i) im.codes[i] = uint8_t(std::nearbyint((double(im.xyz[i]) + 1.0) * 127.5));
    }
    out.push_back(std::move(im));
  }
  return out;
}

// uvc's image codec through the C API, as one more coder of the same images.
class UvcImage final : public ImageCoder {
 public:
  UvcImage(const ImageInput& im, double bound) : file_(im.pixels() * 16 + 65536) {
    method = "uvc", family = "uvc", threaded = true;
    if (!im.codes.empty()) note = "U8 codes";
    uvc_image_desc_init(&d_);
    d_.width = im.width, d_.height = im.height;
    d_.pixel_type = im.codes.empty() ? UVC_PIXEL_F32 : UVC_PIXEL_U8;
    uvc_image_params_init(&p_);
    p_.max_error_deg = bound;
  }
  void encode(const ImageInput& im, int threads) override {
    const bool u8 = d_.pixel_type == UVC_PIXEL_U8;
    const void* pixels = u8 ? static_cast<const void*>(im.codes.data()) : static_cast<const void*>(im.xyz.data());
    p_.threads = uint32_t(threads);
    uvc_status st;
    if (uvc_image_encode(&d_, pixels, u8 ? 3 : 12, 0, im.mask.empty() ? nullptr : im.mask.data(), &p_, nullptr, 0, file_.data(), file_.size(), &written_, &st) !=
        UVC_OK)
      throw std::runtime_error(im.name + ": uvc_image_encode: " + st.message);
  }
  void decode(const ImageInput& im, std::vector<float>& out, int threads) override {
    out.resize(im.pixels() * 3);
    uvc_status st;
    if (uvc_image_decode(file_.data(), written_, out.data(), nullptr, nullptr, im.pixels(), uint32_t(threads), &st) != UVC_OK)
      throw std::runtime_error(im.name + ": uvc_image_decode: " + st.message);
  }
  size_t bytes() const override { return written_; }

 private:
  uvc_image_desc d_;
  uvc_image_params p_;
  std::vector<uint8_t> file_;
  size_t written_ = 0;
};

// One coder's row: encode and decode medians with one thread and all threads (the same for a
// coder that runs on one), the file's bits per pixel and the errors of what it decodes.
Row bench_image_coder(ImageCoder& c, const ImageInput& im, double bound, const BenchArgs& a) {
  Row r;
  r.input = im.name, r.method = c.method, r.family = c.family, r.bound = bound, r.count = im.pixels(), r.note = c.note;
  r.threads_nt = c.threaded ? bench_threads(a.threads) : 1;
  std::vector<float> dec;
  r.enc_1t = median_seconds(a.runs, [&] { c.encode(im, 1); });
  r.enc_nt = c.threaded ? median_seconds(a.runs, [&] { c.encode(im, r.threads_nt); }) : r.enc_1t;
  r.dec_1t = median_seconds(a.runs, [&] { c.decode(im, dec, 1); });
  r.dec_nt = c.threaded ? median_seconds(a.runs, [&] { c.decode(im, dec, r.threads_nt); }) : r.dec_1t;
  r.bits_per_unit = 8.0 * double(c.bytes()) / double(r.count);
  r.err = errors(dec.data(), im.xyz.data(), r.count);
  return r;
}

// ---- clouds --------------------------------------------------------------------------------

struct CloudInput {
  std::string name;
  std::vector<float> positions, normals;
};

std::vector<CloudInput> cloud_inputs(const BenchArgs& a) {
  std::vector<CloudInput> out;
  datagen::ScanParams sp;
  sp.count = a.count ? a.count : (a.quick ? 50000 : 200000);
  datagen::ScanCloud sc = datagen::scan_cloud(a.seed, sp);
  out.push_back({"scan-" + std::to_string(sp.count) + " (datagen)", std::move(sc.positions), std::move(sc.normals)});
  for (const InputFile& in : input_files(a)) {
    const std::string& path = in.path;
    if (!io::is_cloud_path(path)) {
      if ((a.images || in.in_folder) && io::is_image_path(path)) continue;  // the images' run took it
      throw io::Error(path + ": not a cloud uvc bench --clouds reads (.ply, .pcd, .xyzn, .obj)");
    }
    const io::CloudData c = io::read_cloud_data(path);
    const io::CloudRoles roles = io::cloud_roles(c, path);
    if (roles.normal[0] < 0) throw io::Error(path + ": no normals to measure");
    if (c.count == 0) throw io::Error(path + ": no points to measure");
    CloudInput ci;
    ci.name = std::filesystem::path(path).filename().string();
    ci.normals = io::cloud_normals(c, roles);
    ci.positions.resize(size_t(c.count) * 3);
    for (int k = 0; k < 3; ++k) {
      const io::CloudColumn& col = c.columns[size_t(roles.position[k])];
      for (size_t i = 0; i < c.count; ++i) {
        double v;
        if (col.type == io::kFloat64) std::memcpy(&v, &col.values[8 * i], 8);
        else {
          float f;
          std::memcpy(&f, &col.values[4 * i], 4);
          v = f;
        }
        ci.positions[3 * i + size_t(k)] = float(v);  // float64 sources measured as float32
      }
    }
    out.push_back(std::move(ci));
  }
  return out;
}

// Draco's quantization step for qp bits over the cloud's largest extent (its max error: half that).
double draco_step(const std::vector<float>& pos, int qp) {
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < pos.size(); ++i) lo[i % 3] = std::min(lo[i % 3], double(pos[i])), hi[i % 3] = std::max(hi[i % 3], double(pos[i]));
  const double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  return ext / double((1 << qp) - 1);
}

Row bench_uvc_cloud(const CloudInput& c, double bound, bool keep, double position_error, const BenchArgs& a, const std::string& why) {
  const size_t n = c.normals.size() / 3;
  uvc_cloud cl;
  uvc_cloud_init(&cl);
  cl.count = n;
  cl.positions = c.positions.data();
  cl.normals = c.normals.data();
  uvc_cloud_params p;
  uvc_cloud_params_init(&p);
  p.keep_order = keep;
  p.max_error_deg = bound;
  p.position_error = position_error;
  void* file = nullptr;
  size_t size = 0;
  std::vector<uint32_t> order(n);
  uvc_status st;
  auto encode = [&](int threads) {
    uvc_free(file);
    file = nullptr;
    p.threads = uint32_t(threads);
    if (uvc_cloud_encode(&cl, &p, &file, &size, order.data(), &st) != UVC_OK) throw std::runtime_error(c.name + ": uvc_cloud_encode: " + st.message);
  };
  std::vector<float> pos(3 * n + 3), nrm(3 * n + 3);
  auto decode = [&](int threads) {
    uvc_cloud_out o;
    std::memset(&o, 0, sizeof o);
    o.struct_size = sizeof o;
    o.threads = uint32_t(threads);
    o.positions = pos.data();
    o.normals = nrm.data();
    if (uvc_cloud_decode(file, size, &o, &st) != UVC_OK) throw std::runtime_error(c.name + ": uvc_cloud_decode: " + st.message);
  };
  Row r;
  r.input = c.name, r.family = "uvc", r.cloud = true, r.bound = bound, r.count = n;
  r.method = std::string("uvc-") + (keep ? "keep" : "reordered") + (position_error > 0 ? "-qp14step" : "-lossless");
  r.threads_nt = bench_threads(a.threads);
  try {
    r.enc_1t = median_seconds(a.runs, [&] { encode(1); });
    r.enc_nt = median_seconds(a.runs, [&] { encode(r.threads_nt); });
    r.dec_1t = median_seconds(a.runs, [&] { decode(1); });
    r.dec_nt = median_seconds(a.runs, [&] { decode(r.threads_nt); });
    uvc_cloud_info info;
    info.struct_size = sizeof info;
    if (uvc_cloud_inspect(file, size, &info, &st) != UVC_OK) throw std::runtime_error(c.name + ": uvc_cloud_inspect: " + st.message);
    r.bits_per_unit = 8.0 * double(size) / double(n);
    r.bits_per_normal = 8.0 * double(info.normals_bytes) / double(n);
    r.bits_per_position = 8.0 * double(info.positions_bytes) / double(n);
    std::vector<uint64_t> perm(order.begin(), order.end());
    r.err = errors(nrm.data(), c.normals.data(), n, perm.data());
    double mp = 0;
    for (size_t s = 0; s < n; ++s)
      for (int k = 0; k < 3; ++k) mp = std::max(mp, std::fabs(double(pos[3 * s + size_t(k)]) - c.positions[3 * order[s] + size_t(k)]));
    r.max_position_error = mp;
  } catch (...) {
    uvc_free(file);
    throw;
  }
  uvc_free(file);
  r.note = why;
  return r;
}

#ifdef UVC_BENCH_DRACO
// Draco on positions (qp) and normals (qn) at compression level cl (speed 10 - cl). The file timed
// and sized holds only those two attributes; the errors come from a second file that adds each
// point's index as a generic attribute, so that decoded points (reordered by the k-d tree) can be
// matched to their sources; its normals and positions are quantized alike.
std::unique_ptr<draco::PointCloud> draco_cloud(const CloudInput& c, bool with_normals, bool with_index) {
  const size_t n = c.normals.size() / 3;
  draco::PointCloudBuilder b;
  b.Start(draco::PointIndex::ValueType(n));
  b.SetAttributeValuesForAllPoints(b.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32), c.positions.data(), 12);
  if (with_normals) b.SetAttributeValuesForAllPoints(b.AddAttribute(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32), c.normals.data(), 12);
  std::vector<uint32_t> idx(n);
  for (size_t i = 0; i < n; ++i) idx[i] = uint32_t(i);
  if (with_index) b.SetAttributeValuesForAllPoints(b.AddAttribute(draco::GeometryAttribute::GENERIC, 1, draco::DT_UINT32), idx.data(), 4);
  std::unique_ptr<draco::PointCloud> pc = b.Finalize(false);
  if (!pc) throw std::runtime_error("draco: building the point cloud failed");
  return pc;
}

std::vector<uint8_t> draco_encode(const draco::PointCloud& pc, int cl, int qp, int qn) {
  draco::Encoder e;
  e.SetSpeedOptions(10 - cl, 10 - cl);
  e.SetAttributeQuantization(draco::GeometryAttribute::POSITION, qp);
  e.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, qn);
  draco::EncoderBuffer buf;
  const draco::Status st = e.EncodePointCloudToBuffer(pc, &buf);
  if (!st.ok()) throw std::runtime_error(std::string("draco: encoding failed: ") + st.error_msg());
  return std::vector<uint8_t>(buf.data(), buf.data() + buf.size());
}

std::unique_ptr<draco::PointCloud> draco_decode(const std::vector<uint8_t>& f) {
  draco::DecoderBuffer db;
  db.Init(reinterpret_cast<const char*>(f.data()), f.size());
  draco::Decoder d;
  auto r = d.DecodePointCloudFromBuffer(&db);
  if (!r.ok()) throw std::runtime_error(std::string("draco: decoding failed: ") + r.status().error_msg());
  return std::move(r).value();
}

Row bench_draco(const CloudInput& c, int cl, int qp, int qn, const BenchArgs& a) {
  const size_t n = c.normals.size() / 3;
  Row r;
  r.input = c.name, r.family = "draco", r.cloud = true, r.count = n;
  r.method = "draco-cl" + std::to_string(cl) + "-qn" + std::to_string(qn) + "-qp" + std::to_string(qp);
  std::vector<float> pos(3 * n), nrm(3 * n);
  std::vector<uint8_t> f;
  r.enc_1t = r.enc_nt = median_seconds(a.runs, [&] { f = draco_encode(*draco_cloud(c, true, false), cl, qp, qn); });
  r.dec_1t = r.dec_nt = median_seconds(a.runs, [&] {
    const std::unique_ptr<draco::PointCloud> pc = draco_decode(f);
    const draco::PointAttribute* pa = pc->GetNamedAttribute(draco::GeometryAttribute::POSITION);
    const draco::PointAttribute* na = pc->GetNamedAttribute(draco::GeometryAttribute::NORMAL);
    for (uint32_t i = 0; i < n; ++i) {
      pa->ConvertValue<float>(pa->mapped_index(draco::PointIndex(i)), 3, &pos[3 * i]);
      na->ConvertValue<float>(na->mapped_index(draco::PointIndex(i)), 3, &nrm[3 * i]);
    }
  });
  const size_t pos_only = draco_encode(*draco_cloud(c, false, false), cl, qp, qn).size();
  r.bits_per_unit = 8.0 * double(f.size()) / double(n);
  r.bits_per_position = 8.0 * double(pos_only) / double(n);
  r.bits_per_normal = r.bits_per_unit - r.bits_per_position;
  // errors: through the index attribute
  const std::unique_ptr<draco::PointCloud> pc = draco_decode(draco_encode(*draco_cloud(c, true, true), cl, qp, qn));
  const draco::PointAttribute* pa = pc->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  const draco::PointAttribute* na = pc->GetNamedAttribute(draco::GeometryAttribute::NORMAL);
  const draco::PointAttribute* ia = pc->GetNamedAttribute(draco::GeometryAttribute::GENERIC);
  if (!pa || !na || !ia || pc->num_points() != n) throw std::runtime_error("draco: the decoded cloud lacks points or attributes");
  std::vector<uint64_t> perm(n);
  double mp = 0;
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t src = 0;
    ia->ConvertValue<uint32_t>(ia->mapped_index(draco::PointIndex(i)), 1, &src);
    if (src >= n) throw std::runtime_error("draco: a decoded point index out of range");
    perm[i] = src;
    pa->ConvertValue<float>(pa->mapped_index(draco::PointIndex(i)), 3, &pos[3 * i]);
    na->ConvertValue<float>(na->mapped_index(draco::PointIndex(i)), 3, &nrm[3 * i]);
    for (int k = 0; k < 3; ++k) mp = std::max(mp, std::fabs(double(pos[3 * i + size_t(k)]) - c.positions[3 * src + size_t(k)]));
  }
  r.err = errors(nrm.data(), c.normals.data(), n, perm.data());
  r.max_position_error = mp;
  r.note = "bits per normal: the file less a positions-only file; one thread";
  return r;
}
#endif

// meshoptimizer's octahedral filter on the normals alone (the sweep's peer, bench_peers.cpp): no
// positions, no vertex codec; the filter's chunks run on all threads.
Row bench_meshopt(const CloudInput& c, const PeerConfig& pc, const BenchArgs& a) {
  BenchOptions o;
  o.runs = a.runs;
  o.threads = a.threads;
  const Measurement m = measure_peer(pc, c.normals, o);
  Row r;
  r.input = c.name, r.method = pc.method, r.family = "meshopt", r.cloud = true, r.count = m.count;
  r.bits_per_unit = r.bits_per_normal = m.bits_per_vector;
  r.bits_per_position = 0;
  r.err.max_deg = m.max_deg, r.err.mean_deg = m.mean_deg;
  r.enc_1t = m.encode.seconds_1t * double(m.count) / double(m.timed_count);
  r.enc_nt = m.encode.seconds_nt * double(m.count) / double(m.timed_count);
  r.dec_1t = m.decode.seconds_1t * double(m.count) / double(m.timed_count);
  r.dec_nt = m.decode.seconds_nt * double(m.count) / double(m.timed_count);
  r.threads_nt = m.threads_nt;
  r.note = "the filter on the normals alone (no positions; no vertex codec)";
  return r;
}

#ifdef UVC_BENCH_MESHOPT
// meshoptimizer as its documentation recommends for vertex data: positions as float32 (lossless)
// and the normal through the octahedral filter (bits a component in 8- or 16-bit lanes) in one
// vertex, the vertex codec on the cloud in its input order, then zstd at kMeshoptZstdLevel when
// zstd_level > 0; one thread. Its bits per normal are the file less a positions-only file coded
// alike.
std::vector<uint8_t> meshopt_vertex_encode(const CloudInput& c, int bits, int zstd_level, bool normals) {
  const size_t n = c.normals.size() / 3, lane = bits <= 8 ? 4 : 8, stride = 12 + (normals ? lane : 0);
  std::vector<uint8_t> v(n * stride);
  std::vector<float> xyzw(4 * n, 0.0f);
  std::vector<uint8_t> oct(n * lane);
  if (normals) {
    for (size_t i = 0; i < n; ++i) std::memcpy(&xyzw[4 * i], &c.normals[3 * i], 12);
    meshopt_encodeFilterOct(oct.data(), n, lane, bits, xyzw.data());
  }
  for (size_t i = 0; i < n; ++i) {
    std::memcpy(&v[i * stride], &c.positions[3 * i], 12);
    if (normals) std::memcpy(&v[i * stride + 12], &oct[i * lane], lane);
  }
  std::vector<uint8_t> out(meshopt_encodeVertexBufferBound(n, stride));
  out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), v.data(), n, stride));
  if (out.empty()) throw std::runtime_error("meshopt: the vertex codec failed");
#ifdef UVC_BENCH_ZSTD
  if (zstd_level > 0) {
    std::vector<uint8_t> z(ZSTD_compressBound(out.size()));
    const size_t zn = ZSTD_compress(z.data(), z.size(), out.data(), out.size(), zstd_level);
    if (ZSTD_isError(zn)) throw std::runtime_error("zstd: compression failed");
    z.resize(zn);
    return z;
  }
#else
  (void)zstd_level;
#endif
  return out;
}

Row bench_meshopt_vertex(const CloudInput& c, int bits, int zstd_level, const BenchArgs& a) {
  const size_t n = c.normals.size() / 3, lane = bits <= 8 ? 4 : 8, stride = 12 + lane;
  Row r;
  r.input = c.name, r.family = "meshopt", r.cloud = true, r.count = n;
  r.method = "meshopt-vtx-oct" + std::to_string(bits) + (zstd_level > 0 ? "-zstd" + std::to_string(zstd_level) : "");
  std::vector<uint8_t> f, v(n * stride), raw;
  std::vector<float> pos(3 * n), nrm(3 * n);
  r.enc_1t = r.enc_nt = median_seconds(a.runs, [&] { f = meshopt_vertex_encode(c, bits, zstd_level, true); });
  r.dec_1t = r.dec_nt = median_seconds(a.runs, [&] {
    const uint8_t* in = f.data();
    size_t size = f.size();
#ifdef UVC_BENCH_ZSTD
    if (zstd_level > 0) {
      const unsigned long long rn = ZSTD_getFrameContentSize(f.data(), f.size());
      if (rn == ZSTD_CONTENTSIZE_ERROR || rn == ZSTD_CONTENTSIZE_UNKNOWN) throw std::runtime_error("zstd: no content size");
      raw.resize(size_t(rn));
      if (ZSTD_isError(ZSTD_decompress(raw.data(), raw.size(), f.data(), f.size()))) throw std::runtime_error("zstd: decompression failed");
      in = raw.data(), size = raw.size();
    }
#endif
    if (meshopt_decodeVertexBuffer(v.data(), n, stride, in, size) != 0) throw std::runtime_error("meshopt: the vertex decoder failed");
    std::vector<uint8_t> oct(n * lane);
    for (size_t i = 0; i < n; ++i) {
      std::memcpy(&pos[3 * i], &v[i * stride], 12);
      std::memcpy(&oct[i * lane], &v[i * stride + 12], lane);
    }
    meshopt_decodeFilterOct(oct.data(), n, lane);
    for (size_t i = 0; i < n; ++i)
      for (size_t k = 0; k < 3; ++k) {
        if (lane == 4) nrm[3 * i + k] = float(int8_t(oct[4 * i + k])) / 127.0f;
        else {
          int16_t q;
          std::memcpy(&q, &oct[8 * i + 2 * k], 2);
          nrm[3 * i + k] = float(q) / 32767.0f;
        }
      }
  });
  const size_t pos_only = meshopt_vertex_encode(c, bits, zstd_level, false).size();
  r.bits_per_unit = 8.0 * double(f.size()) / double(n);
  r.bits_per_position = 8.0 * double(pos_only) / double(n);
  r.bits_per_normal = r.bits_per_unit - r.bits_per_position;
  r.err = errors(nrm.data(), c.normals.data(), n);
  double mp = 0;
  for (size_t i = 0; i < 3 * n; ++i) mp = std::max(mp, std::fabs(double(pos[i]) - c.positions[i]));
  r.max_position_error = mp;
  r.note = "vertex codec on positions (float32) + oct-filtered normal" + std::string(zstd_level > 0 ? ", then zstd" : "") +
           "; bits per normal: the file less a positions-only file; one thread";
  return r;
}
#endif

nlohmann::ordered_json report_head(const BenchArgs& a) {
  return {{"machine", machine_description()}, {"threads_nt", bench_threads(a.threads)}, {"runs", a.runs}, {"seed", a.seed}};
}

// The subcommands' body: an error is one line on stderr and status 1 (nothing was written).
template <class F>
int guarded(F&& body) {
  try {
    body();
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uvc: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace

int run_bench_images(const BenchArgs& a) {
  return guarded([&] {
    const std::vector<double> bounds = parse_bounds(a.bounds);
    std::vector<Row> rows;
    std::vector<std::string> left_out;
    for (const ImageInput& im : image_inputs(a)) {
      if (!a.no_progress) std::fprintf(stderr, "uvc bench --images: %s\n", im.name.c_str());
      std::vector<std::unique_ptr<ImageCoder>> peers = image_peers(im);
      std::vector<Row> peer_rows;
      for (auto& c : peers) peer_rows.push_back(bench_image_coder(*c, im, 0, a));
      auto peer = [&](const char* method) -> int {
        for (size_t i = 0; i < peers.size(); ++i)
          if (peers[i]->method == method) return int(i);
        return -1;
      };
      const int png8 = peer("oct8-png"), jxl12 = peer("oct12-jxl") >= 0 ? peer("oct12-jxl") : peer("oct12-png");
      for (double b : bounds) {
        UvcImage u(im, b);
        Row r = bench_image_coder(u, im, b, a);
        // the goals: within 0.94 degrees against oct8 in PNG, within 0.06 against oct12 in JPEG XL
        const int bits_peer = b >= 0.5 ? png8 : jxl12;
        if (bits_peer >= 0) r.goal_peer = peers[size_t(bits_peer)]->method, r.bits_x_goal = r.bits_per_unit / peer_rows[size_t(bits_peer)].bits_per_unit;
        std::vector<float> dec;
        if (png8 >= 0) {
          const auto t = interleaved_seconds(a.runs, [&] { u.decode(im, dec, r.threads_nt); }, [&] { peers[size_t(png8)]->decode(im, dec, 1); });
          r.decode_x_goal = t.second / t.first;
        }
        if (jxl12 >= 0) {
          ImageCoder& j = *peers[size_t(jxl12)];
          const int jt = j.threaded ? r.threads_nt : 1;
          const auto t = interleaved_seconds(a.runs, [&] { u.encode(im, r.threads_nt); }, [&] { j.encode(im, jt); });
          r.encode_x_goal = t.second / t.first;
        }
        rows.push_back(r);
      }
      rows.insert(rows.end(), peer_rows.begin(), peer_rows.end());
      for (const MissingPeer& m : image_peers_not_built(im)) {  // a row each, saying so (no figures)
        Row r;
        r.input = im.name, r.method = m.method, r.family = m.family, r.count = im.pixels(), r.note = m.why;
        r.err.max_deg = r.err.mean_deg = -1;
        rows.push_back(r);
        if (std::find(left_out.begin(), left_out.end(), m.why) == left_out.end()) left_out.push_back(m.why);
      }
    }
    nlohmann::ordered_json head = report_head(a);
    head["left_out"] = left_out;
    write_tables(a.out, "images", rows, head);
    if (!a.no_charts) run_charts(a.out, a.python, a.no_progress);
  });
}

int run_bench_clouds(const BenchArgs& a) {
  return guarded([&] {
    const std::vector<double> bounds = parse_bounds(a.bounds);
    std::vector<Row> rows;
    for (const CloudInput& c : cloud_inputs(a)) {
      if (!a.no_progress) std::fprintf(stderr, "uvc bench --clouds: %s\n", c.name.c_str());
      const double step = draco_step(c.positions, 14);
      std::vector<std::pair<double, std::string>> targets;
      std::vector<Row> peer_rows;
      std::vector<const Row*> goal;  // per target: the Draco row whose error it matches, or none
      for (double b : bounds) targets.push_back({b, ""}), goal.push_back(nullptr);
#ifdef UVC_BENCH_DRACO
      for (int cl : {0, 7})
        for (int qp : {11, 14})
          for (int qn : {8, 10, 12}) peer_rows.push_back(bench_draco(c, cl, qp, qn, a));
#endif
#ifdef UVC_BENCH_MESHOPT
      for (const PeerConfig& pc : peer_configs({16}, false))
        if (pc.family == "meshopt") peer_rows.push_back(bench_meshopt(c, pc, a));
      for (int bits : {8, 12, 16})
        for (int level : {0, kMeshoptZstdLevel})
          if (level == 0 || zstd_built()) peer_rows.push_back(bench_meshopt_vertex(c, bits, level, a));
#endif
      for (const Row& p : peer_rows)  // the goal: Draco's sequential coder at qp 14
        if (p.method.rfind("draco-cl0-", 0) == 0 && p.method.find("-qp14") != std::string::npos)
          targets.push_back({p.err.max_deg, "at " + p.method + "'s max error"}), goal.push_back(&p);
      for (size_t t = 0; t < targets.size(); ++t)
        for (int keep = 0; keep < 2; ++keep)
          for (double pe : {0.0, step / 2})
            if (pe == 0 || step > 0) {  // (a cloud of one point, or of one place, has no step)
              Row r = bench_uvc_cloud(c, targets[t].first, keep != 0, pe, a, targets[t].second);
              if (const Row* g = goal[t]) {
                r.goal_peer = g->method;
                r.bits_x_goal = r.bits_per_normal / g->bits_per_normal;
                r.encode_x_goal = g->enc_nt / r.enc_nt;
                r.decode_x_goal = g->dec_nt / r.dec_nt;
              }
              rows.push_back(r);
            }
      rows.insert(rows.end(), peer_rows.begin(), peer_rows.end());
    }
    nlohmann::ordered_json head = report_head(a);
    std::vector<std::string> left_out;
#ifndef UVC_BENCH_DRACO
    left_out.push_back("Draco (not found at configure time)");
#endif
#ifndef UVC_BENCH_MESHOPT
    left_out.push_back("meshoptimizer (not found at configure time)");
#endif
    if (!zstd_built()) left_out.push_back("meshoptimizer's vertex codec with zstd (zstd not found at configure time)");
    head["left_out"] = left_out;
    write_tables(a.out, "clouds", rows, head);
    if (!a.no_charts) run_charts(a.out, a.python, a.no_progress);
  });
}

}  // namespace uvc::tools
