// Octree occupancy coding (octree.hpp; docs/cloud-codec.md, "Octree"). One traversal serves both
// directions: the encoder knows each node's points (a range of the sorted codes), the decoder
// learns them from the decisions, and both keep the same node lists, so their contexts agree.
#include "cloud/octree.hpp"

#include "cloud/sort.hpp"

#include <memory>

namespace uvc::detail::cloud {

namespace {

inline int ctz8(unsigned v) {  // v != 0
#if defined(__GNUC__) || defined(__clang__)
  return __builtin_ctz(v);
#else
  int n = 0;
  while (!((v >> n) & 1)) ++n;
  return n;
#endif
}

constexpr int kChildContexts = 8 * 8 * 4 * 4 * 4;

struct Models {
  Bit child[kChildContexts];
  Bit direct[2];                        // an isolated node holds one leaf: by its chain, 2 or 3
  Bit direct_bit[3][kMaxOctreeDepth];   // by axis and the level of the bit
  Bit more[3];                          // another point in this leaf: by how many came before (0, 1, 2+)
};

// One level of the tree, in code order, as arrays (what a node's coding reads of its neighbours
// is then a few bytes each). Index 0 is a sentinel that stands for "no node": it has no children,
// so that a missing neighbour needs no branch.
struct Kids {
  uint32_t first;  // its first child's index in the level below (children in digit order)
  uint32_t occ;    // the occupancy of its children, once coded (0 for a leaf coded directly)
};
struct Level {
  std::unique_ptr<uint64_t[]> code;    // Morton code at its level
  std::unique_ptr<uint32_t[]> parent;  // its index in the level above
  std::unique_ptr<uint32_t[]> nb;      // 6 a node: the face neighbours (-x, +x, -y, +y, -z, +z), 0 none
  std::unique_ptr<Kids[]> kids;
  std::unique_ptr<uint8_t[]> chain;    // how many levels it has been an only child, 0 .. 3 (the root: 1)
  std::unique_ptr<uint32_t[]> begin, end;  // encoder: its points in the sorted codes
  size_t size = 1;
  Level(size_t capacity, bool ranges)
      : code(new uint64_t[capacity]), parent(new uint32_t[capacity]), nb(new uint32_t[6 * capacity]),
        kids(new Kids[capacity]), chain(new uint8_t[capacity]) {
    if (ranges) begin.reset(new uint32_t[capacity]), end.reset(new uint32_t[capacity]);
    kids[0] = {0, 0};
    for (int a = 0; a < 6; ++a) nb[a] = 0;
  }
};

// kRank[occ][digit]: how many children of an occupancy come before child `digit`.
struct Ranks {
  uint8_t r[256][8];
  constexpr Ranks() : r() {
    for (int o = 0; o < 256; ++o)
      for (int d = 0; d < 8; ++d)
        for (int e = 0; e < d; ++e) r[o][d] = uint8_t(r[o][d] + ((o >> e) & 1));
  }
};
constexpr Ranks kRank;

// The index of child `digit` of node p (0: none) in the level below, or 0. Masks, not branches:
// which neighbours exist is close to random.
inline uint32_t child_of(const Level& level, uint32_t p, int digit) {
  const Kids k = level.kids[p];
  return (k.first + kRank.r[k.occ][digit]) & (0u - ((k.occ >> digit) & 1));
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
  // every level holds at most `count` nodes (the decoder checks it after each node's children)
  const size_t capacity = count + 9;
  Level above(capacity, kEncode), cur(capacity, kEncode), next(capacity, kEncode);  // rotated
  cur.size = 2;  // the root, child of the sentinel above
  cur.code[1] = 0, cur.parent[1] = 0, cur.chain[1] = 1;
  if (kEncode) cur.begin[1] = 0, cur.end[1] = uint32_t(count);
  uint64_t emitted = 0;  // the points so far (direct leaves and leaves)
  std::vector<std::pair<uint64_t, uint32_t>> finished;  // the decoder's direct leaves: code, count
  for (int d = 0; d <= depth; ++d) {
    if (d == depth) {  // the leaves: their counts
      for (size_t i = 1; i < cur.size; ++i) {
        uint32_t k = kEncode ? cur.end[i] - cur.begin[i] : 0;
        if (!code_count(rc, *m, k, count - emitted)) return fail(UVC_ERROR_CORRUPT, "cloud positions: more points than the cloud has");
        emitted += k;
        if (!kEncode) out.insert(out.end(), k, cur.code[i]);
      }
      break;
    }
    const int shift = 3 * (depth - d - 1);  // the child's digit in a leaf code
    next.size = 1;
    for (size_t i = 1; i < cur.size; ++i) {
      if constexpr (!kEncode)  // damaged bytes: stop soon, not at the level's end
        if ((i & 4095) == 0 && !rc.ok()) return fail(UVC_ERROR_TRUNCATED, "cloud positions: the stream ends inside the octree");
      // The face neighbours from the parent's: a sibling where the neighbour shares the parent,
      // else a child of the parent's neighbour. Those before it (smaller codes) have their
      // children coded.
      const uint64_t code = cur.code[i];
      const uint32_t P = cur.parent[i];
      const uint32_t* pnb = above.nb.get() + 6 * size_t(P);
      uint32_t* nb = cur.nb.get() + 6 * i;
      const int jp = int(code & 7);
      int minus[3], plus[3], around = 0, up = 0;
      for (int a = 0; a < 3; ++a) {
        const int ab = 4 >> a;
        const uint32_t sib = 0u - uint32_t((jp & ab) != 0);  // all ones where the neighbour is a sibling
        const uint32_t lo = child_of(above, pnb[2 * a] ^ ((P ^ pnb[2 * a]) & sib), jp ^ ab);
        const uint32_t hi = child_of(above, P ^ ((P ^ pnb[2 * a + 1]) & sib), jp ^ ab);
        nb[2 * a] = lo, nb[2 * a + 1] = hi;
        minus[a] = int(cur.kids[lo].occ);
        plus[a] = hi != 0;
        around += (lo != 0) + (hi != 0);
        up += hi != 0;
      }
      const uint32_t first = uint32_t(next.size);
      const uint8_t chain = cur.chain[i];
      if (chain >= 2 && around == 0) {  // isolated: often a single point below
        const uint32_t begin = kEncode ? cur.begin[i] : 0, end = kEncode ? cur.end[i] : 0;
        if (code_bit(rc, m->direct[chain - 2], kEncode ? sorted[begin] == sorted[end - 1] : 0)) {
          cur.kids[i] = {first, 0};  // it has no node below: its neighbours there see it as empty
          uint64_t full = code;
          for (int k = d + 1; k <= depth; ++k) {
            const int digit = kEncode ? int((sorted[begin] >> (3 * (depth - k))) & 7) : 0;
            int got = 0;
            for (int a = 0; a < 3; ++a) got |= code_bit(rc, m->direct_bit[a][depth - k], (digit >> (2 - a)) & 1) << (2 - a);
            full = (full << 3) | uint64_t(got);
          }
          uint32_t k = end - begin;
          if (!code_count(rc, *m, k, count - emitted)) return fail(UVC_ERROR_CORRUPT, "cloud positions: more points than the cloud has");
          emitted += k;
          if (!kEncode) finished.push_back({full, k});
          continue;
        }
      }
      int o = 0;
      if (kEncode)
        for (uint32_t p = cur.begin[i]; p < cur.end[i]; ++p) o |= 1 << ((sorted[p] >> shift) & 7);
      int got = 0, seen = 0;
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC unroll 8
#endif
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
        const int ctx = (((j * 8 + pat) * 4 + near) * 4 + up - near) * 4 + (seen < 3 ? seen : 3);
        const int bit = code_bit(rc, m->child[ctx], (o >> j) & 1);
        got |= bit << j;
        seen += bit;
      }
      cur.kids[i] = {first, uint32_t(got)};
      const uint8_t below = (got & (got - 1)) == 0 ? uint8_t(chain < 3 ? chain + 1 : 3) : 0;  // an only child
      uint32_t p = kEncode ? cur.begin[i] : 0;
      size_t c = next.size;
      for (unsigned left = unsigned(got); left != 0; left &= left - 1, ++c) {
        const int j = ctz8(left);
        next.code[c] = (code << 3) | uint64_t(j);
        next.parent[c] = uint32_t(i);
        next.chain[c] = below;
        if (kEncode) {
          next.begin[c] = p;
          while (p < cur.end[i] && int((sorted[p] >> shift) & 7) == j) ++p;
          next.end[c] = p;
        }
      }
      next.size = c;
      if (!kEncode && next.size - 1 > count) return fail(UVC_ERROR_CORRUPT, "cloud positions: more octree nodes than points");
    }
    if constexpr (!kEncode)
      if (!rc.ok()) return fail(UVC_ERROR_TRUNCATED, "cloud positions: the stream ends inside the octree");
    std::swap(above, cur);
    std::swap(cur, next);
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
