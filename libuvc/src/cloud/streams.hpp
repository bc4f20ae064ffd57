// The cloud codec's two streams, as cloud_codec.cpp chains them: positions first (their decoded
// values are what the normals are predicted from), then normals. docs/cloud-codec.md gives the bytes.
#pragma once

#include "cloud/cloud_codec.hpp"

namespace uvc::detail::cloud {

// The stored order: Morton order of the positions (points with a non-finite coordinate last, in
// input order), or the identity with keep_order.
void choose_order(const Source& src, bool keep_order, std::vector<uint32_t>& order);

// The positions stream's first byte: version 1 (lossless, or a grid as differences, mode 1), or
// version 2 (format 1.3: a reordered grid as an octree, mode 2).
constexpr uint8_t kPositionsVersion = 1, kPositionsOctreeVersion = 2;

// Positions in stored order, which it chooses: the octree's (Morton order of the grid integers,
// then the escaped points) for a reordered grid, else choose_order's. Fills `order`, `decoded`
// (count * 3 doubles, what the decoder will see) and `usable` (1 where all three are finite).
Status encode_positions(const Source& src, const Params& params, std::vector<uint32_t>& order, std::vector<uint8_t>& out,
                        std::vector<double>& decoded, std::vector<uint8_t>& usable, double& max_error);
Status decode_positions(const uint8_t* data, size_t size, size_t count, Decoded& out, std::vector<double>& decoded,
                        std::vector<uint8_t>& usable);

// Normals in stored order (normals: count * 3 source floats, already permuted), predicted from
// the decoded positions.
Status encode_normals(const float* normals, size_t count, const std::vector<double>& positions,
                      const std::vector<uint8_t>& usable, const Params& params, std::vector<uint8_t>& out,
                      double& max_error_deg);
Status decode_normals(const uint8_t* data, size_t size, size_t count, const std::vector<double>& positions,
                      const std::vector<uint8_t>& usable, int threads, std::vector<float>& normals,
                      double& max_error_deg);

}  // namespace uvc::detail::cloud
