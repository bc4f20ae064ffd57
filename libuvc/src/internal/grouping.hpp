// Grouping a set by key, the same way for any thread count (both set codecs; SPEC.md's file order).
//
// The file order is a stable counting sort of the vectors by bucket (a window, a ring), invalid
// vectors last. The input is cut into contiguous chunks, each walked in input order on one
// thread. Pass 1 counts every (chunk, bucket); the counts give every (chunk, bucket) its first file
// position (chunk by chunk within a bucket, so the order does not depend on the chunking); pass
// 2 walks each chunk again, recomputing the keys (cheaper than storing them), and places each
// vector at its (chunk, bucket) cursor.
#pragma once

#include "parallel.hpp"
#include "status.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace uvc::detail {

// The number of input chunks: one per thread, none under 65536 vectors (at least one).
inline int input_chunks(uint64_t n) { return std::max(1, std::min<int>(team(), int(std::max<uint64_t>(1, n / 65536)))); }

// Runs f(chunk, begin, end) for every chunk of [0, n), chunk c on one thread; f must not throw
// (wrap what may allocate in a RegionGuard).
template <class F>
void for_each_chunk(uint64_t n, int chunks, F&& f) {
#pragma omp parallel for num_threads(team()) schedule(static, 1)
  for (int c = 0; c < chunks; ++c) f(c, n * uint64_t(c) / uint64_t(chunks), n * uint64_t(c + 1) / uint64_t(chunks));
}

// The per-(chunk, bucket) counts of pass 1, then the cursors of pass 2.
struct Grouping {
  int chunks = 1;
  std::vector<std::vector<uint64_t>> cursor;  // [chunk][bucket]: counts, then file positions
  std::vector<uint64_t> start;                // buckets + 1: each bucket's first file position, then the end
  std::vector<uint64_t> first_invalid;        // per chunk: the least input index of an invalid vector

  void init(int chunk_count, size_t buckets) {
    chunks = chunk_count;
    cursor.assign(size_t(chunks), std::vector<uint64_t>(buckets, 0));
    first_invalid.assign(size_t(chunks), std::numeric_limits<uint64_t>::max());
    start.clear();
  }
  void note_invalid(int c, uint64_t i) { first_invalid[size_t(c)] = std::min(first_invalid[size_t(c)], i); }
  // Counts to cursors: per bucket, chunk by chunk.
  void counts_to_cursors() {
    const size_t buckets = cursor.empty() ? 0 : cursor[0].size();
    start.assign(buckets + 1, 0);
    uint64_t run = 0;
    for (size_t b = 0; b < buckets; ++b) {
      start[b] = run;
      for (int c = 0; c < chunks; ++c) {
        const uint64_t h = cursor[size_t(c)][b];
        cursor[size_t(c)][b] = run;
        run += h;
      }
    }
    start[buckets] = run;
  }
  uint64_t bucket_size(size_t b) const { return start[b + 1] - start[b]; }
  uint64_t least_invalid() const { return *std::min_element(first_invalid.begin(), first_invalid.end()); }
};

// What uvc_encode reports when the input holds invalid vectors and the policy rejects them.
inline Status invalid_input(uint64_t invalid, uint64_t n, uint64_t first) {
  return fail(UVC_ERROR_INPUT, std::to_string(invalid) + " of " + std::to_string(n) + " vectors are NaN, infinite or of zero length; the first is at index " +
                                   std::to_string(first) + " (to keep them as \"no vector\": UVC_INVALID_KEEP, or uvc encode --keep-invalid)");
}

}  // namespace uvc::detail
