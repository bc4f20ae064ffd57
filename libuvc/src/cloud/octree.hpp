// The octree occupancy coder of the positions stream's mode 2 (docs/cloud-codec.md, "Octree"):
// grid integers of up to 21 bits an axis, as Morton codes (x the most significant of each bit
// triple), coded level by level from the root with adaptive binary contexts on the already
// known neighbours. The points come back in Morton order, equal codes together.
#pragma once

#include "cloud/coder.hpp"
#include "internal/status.hpp"

#include <cstdint>
#include <vector>

namespace uvc::detail::cloud {

constexpr int kMaxOctreeDepth = 21;

// codes: sorted ascending (duplicates adjacent), each below 2^(3 depth); depth 0 .. 21.
void encode_octree(RangeEncoder& rc, const std::vector<uint64_t>& codes, int depth);
// Exactly `count` codes, sorted, or CORRUPT / TRUNCATED. `count` must be bounded by the caller
// (what the body can hold): every level's node list is bounded by it.
Status decode_octree(Decoder& rd, int depth, size_t count, std::vector<uint64_t>& codes);

}  // namespace uvc::detail::cloud
