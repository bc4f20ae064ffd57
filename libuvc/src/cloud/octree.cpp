// Octree occupancy coding (octree.hpp; docs/cloud-codec.md, "Octree"). One traversal serves both
// directions: the encoder knows each node's points (a range of the sorted codes), the decoder
// learns them from the decisions, and both keep the same node lists, so their contexts agree.
#include "cloud/octree.hpp"

#include "cloud/sort.hpp"

#include <memory>

namespace uvc::detail::cloud {

namespace {

constexpr int kChildContexts = 8 * 8 * 4 * 4 * 4;

struct Models {
  Bit child[kChildContexts];
  Bit direct[2];                        // an isolated node holds one leaf: by its chain, 2 or 3
  Bit direct_bit[3][kMaxOctreeDepth];   // by axis and the level of the bit
  Bit more[3];                          // another point in this leaf: by how many came before (0, 1, 2+)
};

struct Node {
  uint64_t code;        // Morton code at its level
  uint32_t begin, end;  // encoder: its points in the sorted codes
  uint32_t parent;      // its index in the level above
  uint32_t first;       // its first child's index in the level below (children in digit order)
  int32_t nb[6];        // the face neighbours' indices in its level (-x, +x, -y, +y, -z, +z), -1 none
  uint8_t occ;          // the occupancy of its children, once coded
  uint8_t chain;        // how many levels it has been an only child, 0 .. 3 (the root: 1)
};

inline int popcount8(unsigned v) {
  v = v - ((v >> 1) & 0x55u);
  v = (v & 0x33u) + ((v >> 2) & 0x33u);
  return int((v + (v >> 4)) & 0x0Fu);
}

// The index of child `digit` of node p in the level below, or -1.
inline int32_t child_of(const std::vector<Node>& level, int32_t p, int digit) {
  if (p < 0) return -1;
  const Node& n = level[size_t(p)];
  if (!((n.occ >> digit) & 1)) return -1;
  return int32_t(n.first) + popcount8(n.occ & ((1u << digit) - 1));
}

// The face neighbours of every node of `below` from their parents' (`above`): a sibling where the
// neighbour shares the parent, else a child of the parent's neighbour.
void link(const std::vector<Node>& above, std::vector<Node>& below) {
  for (Node& c : below) {
    const Node& p = above[c.parent];
    const int j = int(c.code & 7);
    for (int a = 0; a < 3; ++a) {
      const int ab = 4 >> a;
      if (j & ab) {
        c.nb[2 * a] = child_of(above, int32_t(c.parent), j ^ ab);
        c.nb[2 * a + 1] = child_of(above, p.nb[2 * a + 1], j ^ ab);
      } else {
        c.nb[2 * a] = child_of(above, p.nb[2 * a], j | ab);
        c.nb[2 * a + 1] = child_of(above, int32_t(c.parent), j | ab);
      }
    }
  }
}

inline int code_bit(RangeEncoder& rc, Bit& b, int bit) {
  rc.encode(b, bit);
  return bit;
}
inline int code_bit(Decoder& rd, Bit& b, int) { return rd.decode(b); }

// The count of points of a leaf (>= 1) as "another one" decisions; the decoder refuses a count
// past `room` (the points still to come).
template <class RC>
bool code_count(RC& rc, Models& m, uint32_t& count, uint64_t room) {
  uint32_t k = 1;
  while (code_bit(rc, m.more[k < 3 ? k - 1 : 2], k < count)) {
    if (++k > room) return false;
  }
  count = k;
  return true;
}

template <bool kEncode, class RC>
Status walk(RC& rc, int depth, size_t count, const uint64_t* sorted, std::vector<uint64_t>& out) {
  auto m = std::make_unique<Models>();
  std::vector<Node> cur, next;
  cur.push_back({0, 0, uint32_t(count), 0, 0, {-1, -1, -1, -1, -1, -1}, 0, 1});
  uint64_t emitted = 0;  // the points so far (direct leaves and leaves)
  std::vector<std::pair<uint64_t, uint32_t>> finished;  // the decoder's direct leaves: code, count
  for (int d = 0; d <= depth; ++d) {
    if (d == depth) {  // the leaves: their counts
      for (Node& nd : cur) {
        uint32_t k = nd.end - nd.begin;
        if (!code_count(rc, *m, k, count - emitted)) return fail(UVC_ERROR_CORRUPT, "cloud positions: more points than the cloud has");
        emitted += k;
        if (!kEncode) out.insert(out.end(), k, nd.code);
      }
      break;
    }
    const int shift = 3 * (depth - d - 1);  // the child's digit in a leaf code
    next.clear();
    for (size_t i = 0; i < cur.size(); ++i) {
      if constexpr (!kEncode)  // damaged bytes: stop soon, not at the level's end
        if ((i & 4095) == 0 && !rc.ok()) return fail(UVC_ERROR_TRUNCATED, "cloud positions: the stream ends inside the octree");
      Node& nd = cur[i];
      nd.first = uint32_t(next.size());
      // the face neighbours before it (smaller codes) have their children coded
      int minus[3], plus[3], around = 0, above = 0;
      for (int a = 0; a < 3; ++a) {
        const int32_t lo = nd.nb[2 * a], hi = nd.nb[2 * a + 1];
        minus[a] = lo >= 0 ? cur[size_t(lo)].occ : 0;
        plus[a] = hi >= 0;
        around += (lo >= 0) + (hi >= 0);
        above += hi >= 0;
      }
      if (nd.chain >= 2 && around == 0) {  // isolated: often a single point below
        if (code_bit(rc, m->direct[nd.chain - 2], kEncode ? sorted[nd.begin] == sorted[nd.end - 1] : 0)) {
          uint64_t full = nd.code;
          for (int k = d + 1; k <= depth; ++k) {
            const int digit = kEncode ? int((sorted[nd.begin] >> (3 * (depth - k))) & 7) : 0;
            int got = 0;
            for (int a = 0; a < 3; ++a) got |= code_bit(rc, m->direct_bit[a][depth - k], (digit >> (2 - a)) & 1) << (2 - a);
            full = (full << 3) | uint64_t(got);
          }
          uint32_t k = nd.end - nd.begin;
          if (!code_count(rc, *m, k, count - emitted)) return fail(UVC_ERROR_CORRUPT, "cloud positions: more points than the cloud has");
          emitted += k;
          if (!kEncode) finished.push_back({full, k});
          continue;  // it has no node below: its neighbours there see it as empty
        }
      }
      int o = 0;
      if (kEncode)
        for (uint32_t p = nd.begin; p < nd.end; ++p) o |= 1 << ((sorted[p] >> shift) & 7);
      int got = 0, seen = 0;
      for (int j = 0; j < 8; ++j) {
        if (j == 7 && seen == 0) {  // a node has a child
          got |= 1 << 7;
          break;
        }
        // the child's face neighbours: known ones (a coded sibling, or a child of the neighbour
        // before), and how many of the neighbours after exist, beside it and across
        int pat = 0, near = 0;
        for (int a = 0; a < 3; ++a) {
          const int ab = 4 >> a;
          const int sib = (j & ab) != 0;
          pat |= (((sib ? got : minus[a]) >> (j ^ ab)) & 1) << a;
          near += sib & plus[a];
        }
        const int ctx = (((j * 8 + pat) * 4 + near) * 4 + above - near) * 4 + (seen < 3 ? seen : 3);
        const int bit = code_bit(rc, m->child[ctx], (o >> j) & 1);
        got |= bit << j;
        seen += bit;
      }
      nd.occ = uint8_t(got);
      const uint8_t chain = seen == 1 || got == 0x80 ? uint8_t(nd.chain < 3 ? nd.chain + 1 : 3) : 0;
      uint32_t p = nd.begin;
      for (int j = 0; j < 8; ++j) {
        if (!((got >> j) & 1)) continue;
        Node c{(nd.code << 3) | uint64_t(j), nd.begin, nd.end, uint32_t(i), 0, {-1, -1, -1, -1, -1, -1}, 0, chain};
        if (kEncode) {
          c.begin = p;
          while (p < nd.end && int((sorted[p] >> shift) & 7) == j) ++p;
          c.end = p;
        }
        next.push_back(c);
      }
      if (!kEncode && next.size() > count) return fail(UVC_ERROR_CORRUPT, "cloud positions: more octree nodes than points");
    }
    if constexpr (!kEncode)
      if (!rc.ok()) return fail(UVC_ERROR_TRUNCATED, "cloud positions: the stream ends inside the octree");
    link(cur, next);
    cur.swap(next);
  }
  if (!kEncode && emitted != count) return fail(UVC_ERROR_CORRUPT, "cloud positions: the octree holds fewer points than the cloud");
  if constexpr (!kEncode) {  // the directly coded leaves into the Morton order of the others
    sort_by_key(finished);
    std::vector<uint64_t> merged;
    merged.reserve(count);
    size_t at = 0;
    for (const auto& f : finished) {
      while (at < out.size() && out[at] < f.first) merged.push_back(out[at++]);
      merged.insert(merged.end(), f.second, f.first);
    }
    merged.insert(merged.end(), out.begin() + long(at), out.end());
    out.swap(merged);
  }
  return Status::success();
}

}  // namespace

void encode_octree(RangeEncoder& rc, const std::vector<uint64_t>& codes, int depth) {
  std::vector<uint64_t> none;
  if (!codes.empty()) (void)walk<true>(rc, depth, codes.size(), codes.data(), none);
}

Status decode_octree(Decoder& rd, int depth, size_t count, std::vector<uint64_t>& codes) {
  codes.clear();
  if (count == 0) return Status::success();
  codes.reserve(count);
  return walk<false>(rd, depth, count, nullptr, codes);
}

}  // namespace uvc::detail::cloud
