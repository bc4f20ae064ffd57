// uvc-image-bench: encodes one raw normal map with the image codec, decodes it, checks every valid
// pixel against its source and prints one JSON line (size, bits per pixel, declared and measured
// max error, median encode and decode times). tools/experiments/nm_measure.py drives it.
//
//   uvc_image_bench W H XYZ.f32 BOUND_DEG TYPE [key=value ...]
//   keys: mask=FILE.u8 ints=FILE.u16 lossless=1 predictor=0..5 step=F rows=N delta=N hex=1 tokens=-1|0|1 threads=N repeat=N
//         decode_repeat=N (decode N times instead of repeat: to profile the decoder) payload=FILE (write it)
#include "image/image_codec.hpp"
#include "internal/sphere.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

using namespace uvc::detail;

namespace {

template <class T>
bool read_file(const std::string& path, size_t count, std::vector<T>& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  out.resize(count);
  f.read(reinterpret_cast<char*>(out.data()), std::streamsize(count * sizeof(T)));
  return size_t(f.gcount()) == count * sizeof(T);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double cpu_now() { return double(std::clock()) / CLOCKS_PER_SEC; }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr, "usage: %s W H XYZ.f32 BOUND_DEG f32|f16|u8|u16 [key=value ...]\n", argv[0]);
    return 2;
  }
  const uint32_t w = uint32_t(std::atol(argv[1])), h = uint32_t(std::atol(argv[2]));
  const size_t px = size_t(w) * h;
  const std::string types[4] = {"f32", "f16", "u8", "u16"};
  image::Params prm;
  prm.max_error_deg = std::atof(argv[4]);
  const int ti = int(std::find(types, types + 4, std::string(argv[5])) - types);
  if (ti == 4) return std::fprintf(stderr, "unknown type %s\n", argv[5]), 2;
  prm.type = image::PixelType(ti);
  std::string mask_path, ints_path, payload_path;
  int repeat = 3, decode_repeat = 0;
  for (int i = 6; i < argc; ++i) {
    const std::string a = argv[i];
    const size_t eq = a.find('=');
    if (eq == std::string::npos) return std::fprintf(stderr, "bad argument %s\n", argv[i]), 2;
    const std::string k = a.substr(0, eq), v = a.substr(eq + 1);
    if (k == "mask") mask_path = v;
    else if (k == "ints") ints_path = v;
    else if (k == "payload") payload_path = v;
    else if (k == "lossless") prm.lossless = v == "1";
    else if (k == "predictor") prm.predictor = std::atoi(v.c_str());
    else if (k == "step") prm.step_factor = std::atof(v.c_str());
    else if (k == "rows") prm.stripe_rows = uint32_t(std::atol(v.c_str()));
    else if (k == "delta") prm.delta = std::atoi(v.c_str());
    else if (k == "tokens") prm.token_stripes = std::atoi(v.c_str());
    else if (k == "threads") prm.threads = std::atoi(v.c_str());
    else if (k == "hex") prm.hex_grid = v == "1";
    else if (k == "repeat") repeat = std::max(1, std::atoi(v.c_str()));
    else if (k == "decode_repeat") decode_repeat = std::max(1, std::atoi(v.c_str()));
    else return std::fprintf(stderr, "unknown key %s\n", k.c_str()), 2;
  }
  std::vector<float> xyz;
  std::vector<uint8_t> mask;
  std::vector<uint16_t> ints;
  if (!read_file(argv[3], px * 3, xyz)) return std::fprintf(stderr, "%s: cannot read %zu float32 xyz\n", argv[3], px), 1;
  if (!mask_path.empty() && !read_file(mask_path, px, mask)) return std::fprintf(stderr, "%s: cannot read the mask\n", mask_path.c_str()), 1;
  if (!ints_path.empty() && !read_file(ints_path, px * 3, ints)) return std::fprintf(stderr, "%s: cannot read the ints\n", ints_path.c_str()), 1;
  image::Source s;
  s.width = w;
  s.height = h;
  s.xyz = xyz.data();
  s.mask = mask.empty() ? nullptr : mask.data();
  s.ints = ints.empty() ? nullptr : ints.data();

  image::Encoded enc;
  // Wall time and process CPU time (all threads): on a shared machine CPU time is the steadier figure;
  // the fastest decode (decode_best, wall and CPU) is the one least disturbed by other jobs.
  std::vector<double> te, td, ce, cd;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpu_now();
    const Status st = image::encode(s, prm, enc);
    te.push_back(seconds_since(t0));
    ce.push_back(cpu_now() - c0);
    if (!st.ok()) return std::fprintf(stderr, "encode: %s\n", st.message.c_str()), 1;
  }
  if (!payload_path.empty()) {
    std::ofstream f(payload_path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(enc.payload.data()), std::streamsize(enc.payload.size()));
    if (!f) return std::fprintf(stderr, "%s: cannot write the payload\n", payload_path.c_str()), 1;
  }
  image::Decoded dec;
  for (int r = 0; r < (decode_repeat ? decode_repeat : repeat); ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpu_now();
    const Status st = image::decode(enc.payload.data(), enc.payload.size(), prm.threads, dec);
    td.push_back(seconds_since(t0));
    cd.push_back(cpu_now() - c0);
    if (!st.ok()) return std::fprintf(stderr, "decode: %s\n", st.message.c_str()), 1;
  }
  // Independent check: every valid pixel of the decoded output against the source, in double.
  double max_deg = 0, sum_deg = 0;
  size_t valid = 0, mask_errors = 0, lattice_diff = 0;
  const double m = prm.type == image::PixelType::u8 ? 255.0 : 65535.0;
  for (size_t i = 0; i < px; ++i) {
    const bool v = mask.empty() || mask[i];
    if (v != bool(dec.mask[i])) ++mask_errors;
    if (!v) continue;
    ++valid;
    dvec3 ref(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    if (!ints.empty()) ref = dvec3(2 * ints[3 * i] / m - 1, 2 * ints[3 * i + 1] / m - 1, 2 * ints[3 * i + 2] / m - 1);
    dvec3 got(dec.xyz[3 * i], dec.xyz[3 * i + 1], dec.xyz[3 * i + 2]);
    const bool lattice = prm.type == image::PixelType::u8 || prm.type == image::PixelType::u16;
    const size_t b = size_t(image::pixel_bytes(prm.type));
    uint32_t val[3] = {0, 0, 0};
    for (size_t k = 0; k < 3 && lattice; ++k) {
      val[k] = dec.typed[(3 * i + k) * b];
      if (b == 2) val[k] |= uint32_t(dec.typed[(3 * i + k) * b + 1]) << 8;
    }
    if (lattice) got = dvec3(2 * val[0] / m - 1, 2 * val[1] / m - 1, 2 * val[2] / m - 1);
    const double e = angle_between(ref, got) * kDegPerRad;
    max_deg = std::max(max_deg, e);
    sum_deg += e;
    if (!ints.empty())
      for (size_t k = 0; k < 3; ++k) lattice_diff += val[k] != ints[3 * i + k];
  }
  std::printf(
      "{\"bytes\": %zu, \"bpp\": %.5f, \"declared_max_deg\": %.6g, \"measured_max_deg\": %.6g, \"mean_deg\": %.6g, "
      "\"valid\": %zu, \"mask_errors\": %zu, \"values_changed\": %zu, \"encode_s\": %.6f, \"decode_s\": %.6f, "
      "\"encode_mpx_s\": %.3f, \"decode_mpx_s\": %.3f, \"encode_cpu_mpx_s\": %.3f, \"decode_cpu_mpx_s\": %.3f, "
      "\"decode_best_mpx_s\": %.3f, \"decode_best_cpu_mpx_s\": %.3f}\n",
      enc.payload.size(), enc.payload.size() * 8.0 / double(px), enc.max_error_deg, max_deg, valid ? sum_deg / valid : 0.0,
      valid, mask_errors, lattice_diff, median(te), median(td), px / median(te) / 1e6, px / median(td) / 1e6,
      px / median(ce) / 1e6, px / median(cd) / 1e6, px / *std::min_element(td.begin(), td.end()) / 1e6,
      px / *std::min_element(cd.begin(), cd.end()) / 1e6);
  return max_deg <= enc.max_error_deg && mask_errors == 0 ? 0 : 3;
}
