// Octree occupancy coding (octree.hpp; docs/cloud-codec.md, "Octree"). One traversal serves both
// directions: the encoder knows each node's points (a range of the sorted codes), the decoder
// learns them from the decisions, and both keep the same node lists, so their contexts agree.
#include "cloud/octree.hpp"

#include <memory>

namespace uvc::detail::cloud {

uint64_t spread3(uint64_t v) {
  v &= 0x1FFFFF;
  v = (v | (v << 32)) & 0x1F00000000FFFFull;
  v = (v | (v << 16)) & 0x1F0000FF0000FFull;
  v = (v | (v << 8)) & 0x100F00F00F00F00Full;
  v = (v | (v << 4)) & 0x10C30C30C30C30C3ull;
  v = (v | (v << 2)) & 0x1249249249249249ull;
  return v;
}
uint64_t compact3(uint64_t v) {
  v &= 0x1249249249249249ull;
  v = (v | (v >> 2)) & 0x10C30C30C30C30C3ull;
  v = (v | (v >> 4)) & 0x100F00F00F00F00Full;
  v = (v | (v >> 8)) & 0x1F0000FF0000FFull;
  v = (v | (v >> 16)) & 0x1F00000000FFFFull;
  v = (v | (v >> 32)) & 0x1FFFFF;
  return v;
}

namespace {

constexpr uint64_t kAxisMask[3] = {0x4924924924924924ull, 0x2492492492492492ull, 0x1249249249249249ull};  // x, y, z
constexpr int kChildContexts = 8 * 8 * 4 * 4;

struct Models {
  Bit child[kChildContexts];
  Bit direct[3];                        // by the node's occupied face neighbours: 0, 1, 2 or more
  Bit direct_bit[3][kMaxOctreeDepth];   // by axis and the level of the bit
  Bit more[3];                          // another point in this leaf: by how many came before (0, 1, 2+)
};

struct Node {
  uint64_t code;      // Morton code at its level
  uint64_t full;      // finished (coded directly): its leaf's code
  uint32_t begin, end;  // encoder: its points in the sorted codes; decoder, finished: end = count
  uint8_t occ;        // the occupancy of its children, once coded
  uint8_t finished;   // its one leaf is known (and its count coded)
  uint8_t only;       // the only child of its parent
};

// The nodes of one level by code: open addressing, the node's index + 1 (0 empty).
class Table {
 public:
  void build(const std::vector<Node>& nodes) {
    size_t size = 16;
    shift_ = 60;
    while (size < 2 * nodes.size()) size *= 2, --shift_;
    slots_.assign(size, 0);
    for (size_t i = 0; i < nodes.size(); ++i) {
      size_t h = slot(nodes[i].code);
      while (slots_[h]) h = (h + 1) & (slots_.size() - 1);
      slots_[h] = uint32_t(i + 1);
    }
    nodes_ = &nodes;
  }
  // The node's index, or -1.
  long find(uint64_t code) const {
    size_t h = slot(code);
    while (const uint32_t s = slots_[h]) {
      if ((*nodes_)[s - 1].code == code) return long(s - 1);
      h = (h + 1) & (slots_.size() - 1);
    }
    return -1;
  }

 private:
  size_t slot(uint64_t code) const { return size_t((code * 0x9E3779B97F4A7C15ull) >> shift_); }
  std::vector<uint32_t> slots_;
  const std::vector<Node>* nodes_ = nullptr;
  int shift_ = 60;
};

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
  Table table;
  cur.push_back({0, 0, 0, uint32_t(count), 0, 0, 1});
  uint64_t emitted = 0;  // the decoder's points so far (finished leaves and leaves)
  for (int d = 0; d <= depth; ++d) {
    if (d == depth) {  // the leaves: their counts, then the points in order
      for (Node& nd : cur) {
        if (!nd.finished) {
          uint32_t k = nd.end - nd.begin;
          if (!code_count(rc, *m, k, count - emitted)) return fail(UVC_ERROR_CORRUPT, "cloud positions: more points than the cloud has");
          nd.full = nd.code, nd.end = k, emitted += k;
        }
        if (!kEncode) out.insert(out.end(), nd.end, nd.full);
      }
      break;
    }
    table.build(cur);
    const uint64_t low = (uint64_t(1) << (3 * d)) - 1;  // the code bits of level d
    const int shift = 3 * (depth - d - 1);              // the child's digit in a leaf code
    next.clear();
    for (size_t i = 0; i < cur.size(); ++i) {
      Node& nd = cur[i];
      if (!nd.finished) {
        // the 6 face neighbours: those before (smaller code) have their children coded
        int minus[3], plus[3], around = 0;
        for (int a = 0; a < 3; ++a) {
          const uint64_t mask = kAxisMask[a] & low, part = nd.code & mask, rest = nd.code & ~mask;
          long lo = -1, hi = -1;
          if (part != 0) lo = table.find(rest | ((part - 1) & mask));
          if (part != mask) hi = table.find(rest | (((part | ~mask) + 1) & mask));
          minus[a] = lo >= 0 ? cur[size_t(lo)].occ : 0;
          plus[a] = hi >= 0;
          around += (lo >= 0) + (hi >= 0);
        }
        if (nd.only) {
          int direct = kEncode ? sorted[nd.begin] == sorted[nd.end - 1] : 0;
          direct = code_bit(rc, m->direct[around < 2 ? around : 2], direct);
          if (direct) {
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
            nd.finished = 1, nd.full = full;
            if (!kEncode) nd.begin = 0, nd.end = k;
          }
        }
        if (!nd.finished) {
          int o = 0;
          if (kEncode)
            for (uint32_t p = nd.begin; p < nd.end; ++p) o |= 1 << ((sorted[p] >> shift) & 7);
          int got = 0, seen = 0;
          for (int j = 0; j < 8; ++j) {
            if (j == 7 && seen == 0) {  // a node has a child
              got |= 1 << 7;
              break;
            }
            int pat = 0, near = 0;
            for (int a = 0; a < 3; ++a) {
              const int ab = 4 >> a;
              if (j & ab) {
                pat |= ((got >> (j ^ ab)) & 1) << a;
                near += plus[a];
              } else {
                pat |= ((minus[a] >> (j | ab)) & 1) << a;
              }
            }
            const int ctx = ((j * 8 + pat) * 4 + near) * 4 + (seen < 3 ? seen : 3);
            const int bit = code_bit(rc, m->child[ctx], (o >> j) & 1);
            got |= bit << j;
            seen += bit;
          }
          nd.occ = uint8_t(got);
          const uint8_t only = seen == 1 || got == 0x80;
          uint32_t p = nd.begin;
          for (int j = 0; j < 8; ++j) {
            if (!((got >> j) & 1)) continue;
            Node c{(nd.code << 3) | uint64_t(j), 0, 0, 0, 0, 0, only};
            if (kEncode) {
              c.begin = p;
              while (p < nd.end && int((sorted[p] >> shift) & 7) == j) ++p;
              c.end = p;
            }
            next.push_back(c);
          }
          if (!kEncode && next.size() > count) return fail(UVC_ERROR_CORRUPT, "cloud positions: more octree nodes than points");
          continue;
        }
      }
      // finished: its one child, known
      nd.occ = uint8_t(1 << ((nd.full >> shift) & 7));
      next.push_back({nd.full >> shift, nd.full, nd.begin, nd.end, 0, 1, 1});
    }
    if constexpr (!kEncode) if (!rc.ok()) return fail(UVC_ERROR_TRUNCATED, "cloud positions: the stream ends inside the octree");
    cur.swap(next);
  }
  if (!kEncode && emitted != count) return fail(UVC_ERROR_CORRUPT, "cloud positions: the octree holds fewer points than the cloud");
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
