// Deterministic k-nearest-neighbour search over decoded positions: a uniform grid of cubic cells
// (cell keys sorted, a hash of the occupied cells), queries that scan the 27 cells around a point
// (125 when those hold too few) and keep the k nearest by (squared distance, index). Encoder and
// decoder run the same code on the same positions, so they get the same neighbours. Every query
// looks at kMaxScan points at most, so no input (duplicates, a hostile cell size) makes it slow.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace uvc::detail::cloud {

constexpr int kMaxScan = 1024;

struct QueryScratch {  // a query's buffers, sized once (a query never allocates)
  std::vector<double> d2 = std::vector<double>(kMaxScan), tmp = std::vector<double>(kMaxScan);
  std::vector<uint32_t> entry = std::vector<uint32_t>(kMaxScan);
};

class Grid {
 public:
  // p: n * 3 doubles; usable[i] == 0 leaves point i out (not finite). h: the cell edge (> 0, finite).
  void build(const double* p, const uint8_t* usable, size_t n, double h);
  // The k (<= kMaxScan) nearest usable points to point i among those in the 27 cells around it
  // (125 when they hold fewer than k), i itself included when usable, ties by scan position: their
  // indices, positions (3 each) and squared distances, in a fixed order; returns how many.
  int query(size_t i, int k, uint32_t* ids, double* xyz, double* d2, QueryScratch& scratch) const;

  // The occupied cells in key order; entries are the usable points in grid order.
  size_t cells() const { return cell_start_.size() - 1; }
  uint32_t cell_begin(size_t c) const { return cell_start_[c]; }
  uint32_t cell_end(size_t c) const { return cell_start_[c + 1]; }
  // The entries of the 27 cells around cell c (kMaxScan at most), in a fixed order (dx, dy, dz
  // from -1 to 1, dz fastest, entries in grid order); returns how many.
  int block(size_t c, uint32_t* entries) const;
  uint32_t id(uint32_t entry) const { return ids_[entry]; }
  const double* at(uint32_t entry) const { return pts_.data() + 3 * size_t(entry); }

 private:
  // A column is the occupied cells of one (cx, cy), consecutive in key order: the 3 cells dz = -1,
  // 0, 1 of a column are one run of entries, so a block is 9 look-ups and 9 runs.
  struct Column {
    uint64_t key = ~uint64_t(0);  // cx << 21 | cy, ~0 for an empty slot
    uint32_t first = 0, count = 0;  // its cells
  };
  // The entries [begin, end) of the cells of column (x, y) with zlo <= cz <= zhi (empty outside
  // the grid's coordinates).
  void run(int64_t x, int64_t y, int64_t zlo, int64_t zhi, uint32_t& begin, uint32_t& end) const;
  const double* p_ = nullptr;
  double h_ = 1, o_[3] = {0, 0, 0};
  std::vector<uint32_t> ids_;  // usable points by cell key, then index
  std::vector<double> pts_;    // their positions, in that order (scans read memory in sequence)
  std::vector<uint32_t> cell_start_ = std::vector<uint32_t>(1, 0);  // first entry of each occupied cell, then the entry count
  std::vector<uint64_t> cell_key_;  // each occupied cell's key
  std::vector<Column> table_;       // open addressing on the column key
  uint64_t mask_ = 0;
};

// A cell edge for which the 27 cells around a point of a surface hold a few times k points.
double choose_cell(const double* p, const uint8_t* usable, size_t n, int k);

}  // namespace uvc::detail::cloud
