// uvc: the command line. Parsing only; every subcommand lives in commands.cpp.
#include "bench.hpp"
#include "commands.hpp"

#include <uvc/uvc.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <string>

namespace {
// --- converters: the normal-map options, the same wherever an image is read --------------------
void add_image_options(CLI::App* cmd, uvc::io::ImageOptions& o, const char* which) {
  const std::string w = which;
  cmd->add_option("--channels", o.channels, "channels of " + w + " holding x,y,z (or x,y with --reconstruct-z), e.g. N.x,N.y,N.z (default: found by name)");
  cmd->add_flag("--reconstruct-z", o.reconstruct_z, "two-channel tangent-space map: read x,y only, z = sqrt(1 - x^2 - y^2)");
  cmd->add_flag("--flip-y", o.flip_y, "green points down (DirectX convention): y = -(2g - 1)");
  cmd->add_option("--part", o.part, "the part (subimage) of a multi-part EXR holding the normals, by index or name (default: the one part with normal channels)");
  cmd->add_flag("--color-encoded", o.color_encoded, "float or half channels hold (n + 1) / 2, as some renderers write the normal pass: n = 2c - 1 (written back so)");
}
}  // namespace

int main(int argc, char** argv) {
  using namespace uvc::tools;
  CLI::App app{"uvc: compress 3D unit vectors to a known angular error"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("uvc ") + uvc_version() + " (container " + uvc_format_version() + ")");

  // Names and ranges are the library's (uvc_get_limits, uvc_quantizer_*): the command line only
  // repeats them in its checks and help.
  uvc_limits lim;
  lim.struct_size = sizeof lim;
  uvc_get_limits(&lim);
  uint32_t min_bits = 0, max_bits = 0;
  for (uint32_t q = 0; q < lim.quantizers; ++q) {
    min_bits = q == 0 ? uvc_quantizer_min_bits(q) : std::min(min_bits, uvc_quantizer_min_bits(q));
    max_bits = std::max(max_bits, uvc_quantizer_max_bits(q));
  }
  const std::string bits_range = std::to_string(min_bits) + ".." + std::to_string(max_bits);
  const std::string window_range = std::to_string(lim.window_bits_min) + ".." + std::to_string(lim.window_bits_max);

  EncodeArgs e;
  auto* enc = app.add_subcommand("encode", "compress a vector file, normal map or point cloud into a .uvc file");
  enc->add_option("input", e.input, "vectors: raw float32 xyz (.f32) or NumPy (N, 3) float32/float64 (.npy); a normal map (.exr, .png, .tif: with "
                  "--max-error or --lossless one self-contained image file, else a set of the pixels with a normal); a point cloud's normals (.ply, .pcd). An empty input (an empty .f32, /dev/null) "
                  "gives a valid file of 0 vectors, with a warning")->required();
  enc->add_option("-o,--output", e.output, "the .uvc file to write")->required();
  enc->add_option("-q,--quantizer", e.quantizer, "oct (fastest) or sf (smallest error)")->check(CLI::IsMember(quantizer_names()));
  enc->add_option("-b,--bits", e.bits, "bits per vector, " + bits_range)->check(CLI::Range(int(min_bits), int(max_bits)));
  enc->add_option("-w,--window-bits", e.window_bits, "window key bits " + window_range + " (default: 13, fewer for small sets)")
      ->check(CLI::Range(int(lim.window_bits_min), int(lim.window_bits_max)));
  enc->add_flag("--no-mapping", e.no_mapping, "quantize without the uniform mapping (the paper's baseline)");
  enc->add_flag("--precise", e.precise, "try neighbouring cells, keep the one nearest the input (slower)");
  enc->add_option("--margin", e.margin, "relative safety margin on the window ratio (default: measured best)")->check(CLI::Range(0.0, lim.margin_max));
  enc->add_option("--max-error", e.max_error_deg, "error-bounded mode: the largest error accepted, degrees")->check(CLI::Range(0.0, lim.max_error_max_deg));
  enc->add_option("-p,--permutation", e.permutation, "write each file position's input index (an image's pixel index y*width+x; uint32, or uint64 when needed; .npy by extension)");
  enc->add_option("--permutation-width", e.permutation_width, "32 or 64 bits per index")->check(CLI::IsMember({32, 64}));
  enc->add_flag("--keep-invalid", e.keep_invalid, "keep NaN/Inf/zero vectors as \"no vector\" instead of failing");
  enc->add_option("-j,--threads", e.threads, "threads (default: all; the output does not depend on it)")->check(CLI::Range(0, 1024));
  enc->add_flag("--quiet", e.quiet, "print nothing on success");
  enc->add_option("--tile", e.tile, "an image input: fixed-rate tiles of T x T pixels (8..256, a power of two), each with its own cap and "
                  "--bits codes of --quantizer (format 1.2); any tile decodes alone");
  enc->add_option("--format-version", e.format_version, "an image input: write a file that readers of this format version decode "
                  "(1.1 to 1.4; default: the newest, 1.4: below 1.4 no token stripes, below 1.3 no linear predictor)")
      ->check(CLI::IsMember({"1.1", "1.2", "1.3", "1.4"}));
  enc->add_flag("--lossless", e.lossless, "an 8- or 16-bit image input: the image layout, restoring the source's values bit for bit");
  enc->add_flag("-v,--verbose", e.verbose, "say which layout, channels, pixel type and conventions were picked");
  add_image_options(enc, e.image, "a normal-map input");
  enc->add_flag("--as-set", e.as_set, "an image or point-cloud input: store its normals only, as a set (layout 0, as before format 1.1; decoding needs --like), not the whole image or cloud");
  enc->add_flag("--keep-order", e.keep_order, "a point cloud: keep the input's point order (else the order that codes best)");
  enc->add_option("--position-error", e.position_error, "a point cloud: positions within this per coordinate, in the cloud's units (default 0: lossless)")
      ->check(CLI::NonNegativeNumber);
  enc->add_option("--estimate-normals", e.estimate_normals, "a point cloud without normals: estimate them from the K nearest points (Open3D)")
      ->check(CLI::Range(3, 1000));

  DecodeArgs d;
  auto* dec = app.add_subcommand("decode", "restore the vectors of a .uvc file (in file order, or at their input positions)");
  dec->add_option("input", d.input, "the .uvc file")->required();
  dec->add_option("-o,--output", d.output, "vectors to write: .npy, raw float32 xyz, a normal map (.exr, .png, .tif: an image file needs nothing else, a set needs --like) or .ply")->required();
  dec->add_option("-j,--threads", d.threads, "threads (default: all; the output does not depend on it)")->check(CLI::Range(0, 1024));
  dec->add_option("--max-count", d.max_count, "decode at most this many vectors; a file declaring more is refused before anything is "
                  "allocated (default: 64 per byte of the file, at least 2^24: a fixed-rate file of valid vectors always passes, an "
                  "order-free one at 1/8 bit a vector or more; 0: no limit)")->check(CLI::Range(int64_t(0), int64_t(INT64_MAX)));
  dec->add_option("-p,--permutation", d.permutation, "the permutation written by encode: put each vector back at its input position");
  dec->add_option("--like", d.like, "the file that was encoded: image size and pixels without a normal, cloud positions; "
                  "without --permutation the input order is recomputed from it");
  dec->add_option("--pixel-type", d.pixel_type, "images written: uint8 or uint16 (PNG, TIFF), half or float (EXR, TIFF float); default: as --like")
      ->check(CLI::IsMember({"uint8", "uint16", "half", "float"}));
  add_image_options(dec, d.image, "--like");
  dec->add_flag("--ply-ascii", d.ply_ascii, "a cloud file written as .ply: ascii (default binary little-endian; every value reads back the same)");
  dec->add_flag("-v,--verbose", d.verbose, "image files: say what was written (pixel type, channels, background, attributes)");

  StatArgs s;
  auto* st = app.add_subcommand("stat", "what a .uvc file holds; with --reference, its angular error");
  st->add_option("input", s.input, "the .uvc file")->required();
  st->add_option("-r,--reference", s.reference, "the original vectors (any file encode takes: vectors, normal map, point cloud), to measure the error against");
  st->add_option("-p,--permutation", s.permutation, "the permutation written by encode (else it is recomputed from the reference)");
  st->add_flag("--json", s.json, "print one JSON object");
  st->add_flag("--check", s.check, "exit 3 if any vector exceeds the file's declared error bound");
  st->add_option("-j,--threads", s.threads, "threads")->check(CLI::Range(0, 1024));
  st->add_option("--error-image", s.error_image, "per-pixel angular error of an image reference: .exr (float degrees, NaN without a normal) "
                 "or .png (8-bit heat map: black 0, red 1/3, yellow 2/3, white >= the scale)");
  st->add_option("--error-scale", s.error_scale, "the heat map's full scale in degrees (default: the file's declared bound)")->check(CLI::PositiveNumber);
  add_image_options(st, s.image, "an image reference");
  st->add_option("--heatmap", s.heatmap, "image files with --reference: a false-colour .png of the per-pixel error with its scale drawn in");
  st->add_option("--error-cloud", s.error_cloud, "a cloud file: write the reference as PLY with each point's error (property error_deg) and a colour ramp");

  // ---- uvc bench (bench*.cpp) ----
  PaperArgs pb;
  BenchArgs ba;
  bool paper = false;
  auto* bench = app.add_subcommand("bench", "speed against accuracy: uvc's configurations and its peers on the same vectors, tables and charts");
  bench->add_option("input", ba.input, "vectors to measure (any file uvc encode reads); default: generated uniform random unit vectors");
  bench->add_option("--out", ba.out, "folder for the tables (CSV, JSON) and charts (PNG); default uvc-bench");
  bench->add_flag("--quick", ba.quick, "a smaller sweep: 10^6 vectors, depths 8,16,22,32, default windows only");
  bench->add_flag("--stability", ba.stability, "the stability sweep instead: where each method breaks (adversarial sets, exact references)");
  bench->add_flag("--all", ba.all, "the sweep and the stability sweep, into the same folder");
  bench->add_flag("--paper", paper, "reproduce Table 1 of the paper (10 million uniform vectors, oct/sf 16/22, 13 window bits)");
  bench->add_option("--count", ba.count, "vectors in the generated set (default 10^7, 10^6 with --quick)")->check(CLI::Range(uint64_t(1), uint64_t(1000000000)));
  bench->add_option("--seed", ba.seed, "seed of the generated sets (uvc-datagen)");
  bench->add_option("--depths", ba.depths, "bit depths to sweep, e.g. 8,16,22 or 8-32 or 8-32:2 (default 8,12,16,20,22,24,28,32)");
  bench->add_option("--window-bits", ba.window_bits, "window bits for every depth, e.g. 0,5,9,13,15 (0: no windows; default: 0 and the library's default, plus 5,9,15 at 16 and 22 bits)");
  bench->add_option("--quantizers", ba.quantizers, "oct, sf or oct,sf");
  bench->add_option("--mapping", ba.mapping, "with window bits > 0: on, off or both")->check(CLI::IsMember({"on", "off", "both"}));
  bench->add_flag("--no-peers", ba.no_peers, "uvc only");
  bench->add_flag("--no-orderfree", ba.no_orderfree, "skip the order-free, error-bounded codec");
  bench->add_option("--runs", ba.runs, "timed runs per configuration; the median is reported (default 5)")->check(CLI::Range(1, 1000));
  bench->add_option("--time-count", ba.time_count, "time on the first N vectors (default 2000000; 0: all of them)");
  bench->add_option("-j,--threads", ba.threads, "threads for the all-threads timings (default: all)")->check(CLI::Range(0, 1024));
  bench->add_option("--stability-count", ba.stability_count, "vectors per stability set (default 10^5, 10^4 with --quick)")->check(CLI::Range(uint64_t(1), uint64_t(100000000)));
  bench->add_flag("--no-charts", ba.no_charts, "tables only");
  bench->add_flag("--no-progress", ba.no_progress, "no progress bar on stderr");
  bench->add_flag("--images", ba.images, "the image layout against oct codes in PNG: generated normal maps and the files given");
  bench->add_flag("--clouds", ba.clouds, "the cloud layout against Draco: a generated scan and the files given");
  bench->add_option("--file", ba.files, "--images / --clouds: a normal map or cloud to add (repeatable)");
  bench->add_option("--bounds", ba.bounds, "--images / --clouds: bounds in degrees (default 0.94,0.06)");
  bench->add_option("--image-size", ba.image_size, "--images: the generated maps' width (default 1024, 512 with --quick)")->check(CLI::Range(1u, 16384u));
  bench->add_option("--python", ba.python, "the Python with matplotlib that draws the charts (default /usr/bin/python3)");

  CLI11_PARSE(app, argc, argv);
  if (*enc) {
    for (const char* o : {"--quantizer", "--bits", "--window-bits", "--no-mapping", "--precise", "--margin"})
      if (enc->count(o) > 0) e.set_options.push_back(o);
    return run_encode(e);
  }
  if (*dec) return run_decode(d);
  if (*st) return run_stat(s);
  if (*bench) {
    if (paper) {
      pb.count = ba.count ? ba.count : pb.count;
      pb.seed = ba.seed;
      pb.runs = ba.runs;
      pb.threads = ba.threads;
      if (bench->count("--out")) pb.out = ba.out;
      return run_bench_paper(pb);
    }
    return run_bench(ba);
  }
  return 1;
}
