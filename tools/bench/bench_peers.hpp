// The peers of uvc bench, run on the same vectors as uvc: meshoptimizer's octahedral filter,
// Draco's normal coding, zfp fixed-rate, LZ4 and zstd on the raw float32. Each is optional at build
// time (tools/bench/CMakeLists.txt); peer_families() and missing_peer_families() say which are here.
//
// Every peer codes the set in chunks of kPeerChunk vectors (one file: a small header, the chunks'
// sizes, the chunks), so that "all threads" runs the chunks in parallel with OpenMP and one thread
// runs them in order; the file and its size are the same either way and every byte of it counts in
// bits per vector. Times include what a caller needs to go from float xyz to the file and back to
// float xyz (e.g. padding to meshoptimizer's 4 floats, its snorm output to float).
#pragma once

#include "bench.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace uvc::tools {

constexpr size_t kPeerChunk = 65536;

struct PeerConfig {
  std::string method;     // "meshopt-oct12", "draco-q11", "zfp-r8", "zfp-sorted-r10", "lz4", "zstd-3"
  std::string family;     // "meshopt", "draco", "zfp", "lz4", "zstd"
  std::string quantizer;  // "octahedral", "fixed-rate", "lossless"
  uint32_t bits = 0;      // the nominal depth it matches (bits per vector of its payload)
  int param = 0;          // meshopt: bits per component; draco: quantization bits; zstd: level
  double rate = 0;        // zfp: bits per scalar
  bool sorted = false;    // zfp: vectors sorted by the Morton code of their spherical coordinates first
  std::string note;
  double cost = 1;        // relative run time, for the progress bar
};

// The families built in, and those that are not (their package was missing at configure time).
std::vector<std::string> peer_families();
std::vector<std::string> missing_peer_families();

// The peers' configurations matching a sweep over these uvc depths.
std::vector<PeerConfig> peer_configs(const std::vector<int>& depths, bool quick);
// Lossy peers at every depth of a list (for the stability sweep: meshopt 8..16 per component,
// Draco's q = depth / 2, zfp at depth / 3 bits per scalar).
std::vector<PeerConfig> peer_configs_by_depth(const std::vector<int>& depths);

// One configuration's file: encode, decode, and the measurement (error, size, timing).
Measurement measure_peer(const PeerConfig& c, const std::vector<float>& xyz, const BenchOptions& o);

// An untimed round trip (the stability sweep): decoded[j] is the decoded vector of input perm[j]
// (perm is empty when the order is kept).
struct PeerRoundTrip {
  std::vector<float> decoded;
  std::vector<uint64_t> perm;
  size_t bytes = 0;
};
PeerRoundTrip peer_round_trip(const PeerConfig& c, const float* xyz, size_t count);

}  // namespace uvc::tools
