#include "cloud/knn.hpp"

#include "cloud/sort.hpp"

#include <algorithm>
#include <cmath>

namespace uvc::detail::cloud {

namespace {

constexpr int64_t kCellMax = (int64_t(1) << 21) - 1;
constexpr uint64_t kEmpty = ~uint64_t(0);

int64_t cell_coord(double x, double o, double h) {
  const double t = (x - o) / h;
  if (!(t >= 0)) return 0;  // NaN too
  if (t >= double(kCellMax)) return kCellMax;
  return int64_t(t);
}
uint64_t key_of(const int64_t c[3]) { return (uint64_t(c[0]) << 42) | (uint64_t(c[1]) << 21) | uint64_t(c[2]); }
uint64_t hash_key(uint64_t k) {
  k ^= k >> 33;
  k *= 0xFF51AFD7ED558CCDull;
  k ^= k >> 33;
  return k;
}

void bounds(const double* p, const uint8_t* usable, size_t n, double lo[3], double hi[3]) {
  for (int c = 0; c < 3; ++c) lo[c] = hi[c] = 0;
  bool first = true;
  for (size_t i = 0; i < n; ++i) {
    if (!usable[i]) continue;
    for (int c = 0; c < 3; ++c) {
      const double v = p[3 * i + c];
      if (first || v < lo[c]) lo[c] = v;
      if (first || v > hi[c]) hi[c] = v;
    }
    first = false;
  }
}

}  // namespace

uint64_t Grid::cell_of(const double* q, int64_t c[3]) const {
  for (int a = 0; a < 3; ++a) c[a] = cell_coord(q[a], o_[a], h_);
  return key_of(c);
}

void Grid::build(const double* p, const uint8_t* usable, size_t n, double h) {
  p_ = p;
  h_ = h;
  double hi[3];
  bounds(p, usable, n, o_, hi);
  std::vector<std::pair<uint64_t, uint32_t>> keyed;
  keyed.reserve(n);
  int64_t c[3];
  for (size_t i = 0; i < n; ++i)
    if (usable[i]) keyed.emplace_back(cell_of(p + 3 * i, c), uint32_t(i));
  sort_by_key(keyed);
  ids_.resize(keyed.size());
  pts_.resize(3 * keyed.size());
  size_t cells = 0;
  for (size_t i = 0; i < keyed.size(); ++i) {
    ids_[i] = keyed[i].second;
    for (int a = 0; a < 3; ++a) pts_[3 * i + size_t(a)] = p[3 * size_t(keyed[i].second) + size_t(a)];
    if (i == 0 || keyed[i].first != keyed[i - 1].first) ++cells;
  }
  size_t size = 16;
  while (size < 2 * cells) size *= 2;
  mask_ = size - 1;
  table_key_.assign(size, kEmpty);
  table_start_.assign(size, 0);
  table_count_.assign(size, 0);
  cell_start_.clear();
  for (size_t i = 0; i < keyed.size();) {
    cell_start_.push_back(uint32_t(i));
    size_t j = i;
    while (j < keyed.size() && keyed[j].first == keyed[i].first) ++j;
    uint64_t slot = hash_key(keyed[i].first) & mask_;
    while (table_key_[slot] != kEmpty) slot = (slot + 1) & mask_;
    table_key_[slot] = keyed[i].first;
    table_start_[slot] = uint32_t(i);
    table_count_[slot] = uint32_t(j - i);
    i = j;
  }
  cell_start_.push_back(uint32_t(keyed.size()));
}

int Grid::block(size_t cell, uint32_t* entries) const {
  int64_t c[3];
  cell_of(pts_.data() + 3 * size_t(cell_start_[cell]), c);
  int m = 0;
  for (int64_t dx = -1; dx <= 1; ++dx)
    for (int64_t dy = -1; dy <= 1; ++dy)
      for (int64_t dz = -1; dz <= 1; ++dz) {
        const int64_t x = c[0] + dx, y = c[1] + dy, z = c[2] + dz;
        if (x < 0 || y < 0 || z < 0 || x > kCellMax || y > kCellMax || z > kCellMax) continue;
        const int64_t cc[3] = {x, y, z};
        uint32_t count;
        const uint32_t start = find(key_of(cc), count);
        for (uint32_t t = start; t < start + count && m < kMaxScan; ++t) entries[m++] = t;
      }
  return m;
}

uint32_t Grid::find(uint64_t key, uint32_t& count) const {
  uint64_t slot = hash_key(key) & mask_;
  while (table_key_[slot] != kEmpty) {
    if (table_key_[slot] == key) {
      count = table_count_[slot];
      return table_start_[slot];
    }
    slot = (slot + 1) & mask_;
  }
  count = 0;
  return 0;
}

int Grid::query(size_t i, int k, uint32_t* ids, double* xyz, double* d2, QueryScratch& w) const {
  if (ids_.empty() || k <= 0) return 0;
  k = std::min(k, kMaxScan);
  const double* q = p_ + 3 * i;
  int64_t c[3];
  cell_of(q, c);
  int m = 0;  // candidates, in scan order (a fixed order of cells, entries in grid order)
  for (int ring = 1; ring <= 2 && m < k; ++ring) {
    for (int64_t dx = -ring; dx <= ring; ++dx)
      for (int64_t dy = -ring; dy <= ring; ++dy)
        for (int64_t dz = -ring; dz <= ring; ++dz) {
          // ring 2 adds its shell only
          if (ring == 2 && dx > -2 && dx < 2 && dy > -2 && dy < 2 && dz > -2 && dz < 2) continue;
          const int64_t x = c[0] + dx, y = c[1] + dy, z = c[2] + dz;
          if (x < 0 || y < 0 || z < 0 || x > kCellMax || y > kCellMax || z > kCellMax) continue;
          const int64_t cc[3] = {x, y, z};
          uint32_t count;
          const uint32_t start = find(key_of(cc), count);
          for (uint32_t t = start; t < start + count && m < kMaxScan; ++t, ++m) {
            const double* r = pts_.data() + 3 * size_t(t);
            const double ex = r[0] - q[0], ey = r[1] - q[1], ez = r[2] - q[2];
            w.d2[size_t(m)] = ex * ex + ey * ey + ez * ez;
            w.entry[size_t(m)] = t;
          }
        }
  }
  // The k smallest by (squared distance, scan position), kept in scan order: a set and an order
  // that depend on the positions only.
  double kth = 0;
  if (m > k) {
    std::copy(w.d2.begin(), w.d2.begin() + m, w.tmp.begin());
    std::nth_element(w.tmp.begin(), w.tmp.begin() + (k - 1), w.tmp.begin() + m);
    kth = w.tmp[size_t(k - 1)];
  }
  int out = 0, ties = 0;
  if (m > k) {
    int less = 0;
    for (int t = 0; t < m; ++t) less += w.d2[size_t(t)] < kth;
    ties = k - less;
  }
  for (int t = 0; t < m && out < k; ++t) {
    const double d = w.d2[size_t(t)];
    if (m > k && !(d < kth)) {
      if (d != kth || ties == 0) continue;
      --ties;
    }
    const uint32_t e = w.entry[size_t(t)];
    ids[out] = ids_[e];
    d2[out] = d;
    for (int a = 0; a < 3; ++a) xyz[3 * out + a] = pts_[3 * size_t(e) + size_t(a)];
    ++out;
  }
  return out;
}

double choose_cell(const double* p, const uint8_t* usable, size_t n, int k) {
  double lo[3], hi[3];
  bounds(p, usable, n, lo, hi);
  size_t m = 0;
  for (size_t i = 0; i < n; ++i) m += usable[i] != 0;
  double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  if (m < 2 || !(extent > 0) || !std::isfinite(extent)) return 1;
  // a surface of side `extent` holding m points: about k / 4 points per occupied cell
  double h = extent * std::sqrt(double(k) / 4 / double(m));
  std::vector<std::pair<uint64_t, uint32_t>> keys;
  keys.reserve(m);
  for (int iter = 0; iter < 2; ++iter) {
    keys.clear();
    for (size_t i = 0; i < n; ++i) {
      if (!usable[i]) continue;
      int64_t c[3];
      for (int a = 0; a < 3; ++a) c[a] = cell_coord(p[3 * i + a], lo[a], h);
      keys.emplace_back(key_of(c), 0);
    }
    sort_by_key(keys);
    size_t cells = 0;
    for (size_t i = 0; i < keys.size(); ++i) cells += i == 0 || keys[i].first != keys[i - 1].first;
    const double per_cell = double(m) / double(cells);
    double f = std::sqrt(double(k) / 4 / per_cell);
    f = std::min(4.0, std::max(0.25, f));
    h *= f;
  }
  if (!(h > 0) || !std::isfinite(h)) h = 1;
  return h;
}

}  // namespace uvc::detail::cloud
