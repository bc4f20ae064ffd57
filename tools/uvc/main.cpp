// uvc: the command line. Parsing only; every subcommand lives in commands.cpp.
#include "bench.hpp"
#include "commands.hpp"

#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
  using namespace uvc::tools;
  CLI::App app{"uvc: compress 3D unit vectors to a known angular error"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "uvc 0.1.0 (container 1.0)");

  EncodeArgs e;
  auto* enc = app.add_subcommand("encode", "compress a vector file (.f32 xyz or .npy) into a .uvc file");
  enc->add_option("input", e.input, "vectors: raw float32 xyz (.f32) or NumPy (N, 3) float32/float64 (.npy)")->required();
  enc->add_option("-o,--output", e.output, "the .uvc file to write")->required();
  enc->add_option("-q,--quantizer", e.quantizer, "oct (fastest) or sf (smallest error)")->check(CLI::IsMember({"oct", "sf"}));
  enc->add_option("-b,--bits", e.bits, "bits per vector, 8..32")->check(CLI::Range(8, 32));
  enc->add_option("-w,--window-bits", e.window_bits, "window key bits 0..20 (default: 13, fewer for small sets)")->check(CLI::Range(0, 20));
  enc->add_flag("--no-mapping", e.no_mapping, "quantize without the uniform mapping (the paper's baseline)");
  enc->add_flag("--precise", e.precise, "try neighbouring cells, keep the one nearest the input (slower)");
  enc->add_option("--margin", e.margin, "relative safety margin on the window ratio (default: measured best)")->check(CLI::Range(0.0, 1e6));
  enc->add_option("--max-error", e.max_error_deg, "error-bounded mode: the largest error accepted, degrees")->check(CLI::Range(0.0, 180.0));
  enc->add_option("-p,--permutation", e.permutation, "write each file position's input index (uint32, or uint64 when needed; .npy by extension)");
  enc->add_option("--permutation-width", e.permutation_width, "32 or 64 bits per index")->check(CLI::IsMember({32, 64}));
  enc->add_flag("--keep-invalid", e.keep_invalid, "keep NaN/Inf/zero vectors as \"no vector\" instead of failing");
  enc->add_option("-j,--threads", e.threads, "threads (default: all; the output does not depend on it)")->check(CLI::Range(0, 1024));
  enc->add_flag("--quiet", e.quiet, "print nothing on success");

  DecodeArgs d;
  auto* dec = app.add_subcommand("decode", "restore the vectors of a .uvc file (in file order)");
  dec->add_option("input", d.input, "the .uvc file")->required();
  dec->add_option("-o,--output", d.output, "vectors to write: .npy, or raw float32 xyz otherwise")->required();
  dec->add_option("-j,--threads", d.threads, "threads")->check(CLI::Range(0, 1024));

  StatArgs s;
  auto* st = app.add_subcommand("stat", "what a .uvc file holds; with --reference, its angular error");
  st->add_option("input", s.input, "the .uvc file")->required();
  st->add_option("-r,--reference", s.reference, "the original vectors, to measure the error against");
  st->add_option("-p,--permutation", s.permutation, "the permutation written by encode (else it is recomputed from the reference)");
  st->add_flag("--json", s.json, "print one JSON object");
  st->add_flag("--check", s.check, "exit 3 if any vector exceeds the file's declared error bound");
  st->add_option("-j,--threads", s.threads, "threads")->check(CLI::Range(0, 1024));

  PaperArgs pb;
  bool paper = false;
  auto* bench = app.add_subcommand("bench", "speed against accuracy");
  bench->add_flag("--paper", paper, "reproduce Table 1 of the paper (10 million uniform vectors, oct/sf 16/22, 13 window bits)");
  bench->add_option("--count", pb.count, "vectors in the generated set")->check(CLI::Range(uint64_t(1), uint64_t(1000000000)));
  bench->add_option("--seed", pb.seed, "seed of the generated set (uvc-datagen uniform)");
  bench->add_option("--runs", pb.runs, "timed runs per configuration; the median is reported")->check(CLI::Range(1, 1000));
  bench->add_option("-j,--threads", pb.threads, "threads for the all-threads timings (default: all)")->check(CLI::Range(0, 1024));
  bench->add_option("--out", pb.out, "folder for the tables (CSV and JSON)");

  CLI11_PARSE(app, argc, argv);
  if (*enc) return run_encode(e);
  if (*dec) return run_decode(d);
  if (*st) return run_stat(s);
  if (*bench) return run_bench_paper(pb);
  return 1;
}
