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
// Cells numbered x, then y, then z within the bounds' cells (cell_coord is monotonic, so no
// point's cell passes the cell of hi): the order of the cell keys, in fewer bits, so that the
// radix sort makes fewer passes.
struct Dense {
  uint64_t ny, nz;
  Dense(const double o[3], const double hi[3], double h)
      : ny(uint64_t(cell_coord(hi[1], o[1], h)) + 1), nz(uint64_t(cell_coord(hi[2], o[2], h)) + 1) {}
  uint64_t key(const double* q, const double o[3], double h) const {
    const uint64_t x = uint64_t(cell_coord(q[0], o[0], h)), y = uint64_t(cell_coord(q[1], o[1], h));
    return (x * ny + y) * nz + uint64_t(cell_coord(q[2], o[2], h));  // < 2^63
  }
  uint64_t cell_key(uint64_t k) const {
    const int64_t c[3] = {int64_t(k / nz / ny), int64_t(k / nz % ny), int64_t(k % nz)};
    return key_of(c);
  }
};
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

void Grid::build(const double* p, const uint8_t* usable, size_t n, double h) {
  p_ = p;
  h_ = h;
  double hi[3];
  bounds(p, usable, n, o_, hi);
  const Dense dense(o_, hi, h_);
  std::vector<std::pair<uint64_t, uint32_t>> keyed;
  keyed.reserve(n);
  for (size_t i = 0; i < n; ++i)
    if (usable[i]) keyed.emplace_back(dense.key(p + 3 * i, o_, h_), uint32_t(i));
  sort_by_key(keyed);
  ids_.resize(keyed.size());
  pts_.resize(3 * keyed.size());
  cell_start_.clear();
  cell_key_.clear();
  size_t columns = 0;
  for (size_t i = 0; i < keyed.size(); ++i) {
    ids_[i] = keyed[i].second;
    for (int a = 0; a < 3; ++a) pts_[3 * i + size_t(a)] = p[3 * size_t(keyed[i].second) + size_t(a)];
    if (i == 0 || keyed[i].first != keyed[i - 1].first) {
      cell_start_.push_back(uint32_t(i));
      cell_key_.push_back(dense.cell_key(keyed[i].first));
      columns += i == 0 || (cell_key_.back() >> 21) != (cell_key_[cell_key_.size() - 2] >> 21);
    }
  }
  cell_start_.push_back(uint32_t(keyed.size()));
  size_t size = 16;
  while (size < 2 * columns) size *= 2;
  mask_ = size - 1;
  table_.assign(size, Column());
  for (size_t c = 0; c < cell_key_.size();) {
    const uint64_t col = cell_key_[c] >> 21;
    size_t d = c;
    while (d < cell_key_.size() && (cell_key_[d] >> 21) == col) ++d;
    uint64_t slot = hash_key(col) & mask_;
    while (table_[slot].key != kEmpty) slot = (slot + 1) & mask_;
    table_[slot] = {col, uint32_t(c), uint32_t(d - c)};
    c = d;
  }
}

void Grid::run(int64_t x, int64_t y, int64_t zlo, int64_t zhi, uint32_t& begin, uint32_t& end) const {
  begin = end = 0;
  if (x < 0 || y < 0 || x > kCellMax || y > kCellMax) return;
  zlo = std::max<int64_t>(zlo, 0);
  zhi = std::min<int64_t>(zhi, kCellMax);
  if (zlo > zhi) return;
  const uint64_t col = (uint64_t(x) << 21) | uint64_t(y);
  uint64_t slot = hash_key(col) & mask_;
  while (table_[slot].key != col) {
    if (table_[slot].key == kEmpty) return;
    slot = (slot + 1) & mask_;
  }
  const uint64_t* k = cell_key_.data();
  const uint32_t first = table_[slot].first, last = first + table_[slot].count;
  const uint64_t lo = (col << 21) | uint64_t(zlo), hi = (col << 21) | uint64_t(zhi);
  uint32_t c = first;
  if (last - first > 8) {
    c = uint32_t(std::lower_bound(k + first, k + last, lo) - k);
  } else {
    while (c < last && k[c] < lo) ++c;
  }
  uint32_t d = c;
  while (d < last && k[d] <= hi) ++d;
  begin = cell_start_[c];
  end = cell_start_[d];
}

int Grid::block(size_t cell, uint32_t* entries) const {
  const uint64_t key = cell_key_[cell];
  const int64_t x = int64_t(key >> 42), y = int64_t((key >> 21) & kCellMax), z = int64_t(key & kCellMax);
  int m = 0;
  for (int64_t dx = -1; dx <= 1; ++dx)
    for (int64_t dy = -1; dy <= 1; ++dy) {
      uint32_t b, e;
      run(x + dx, y + dy, z - 1, z + 1, b, e);
      for (uint32_t t = b; t < e && m < kMaxScan; ++t) entries[m++] = t;
    }
  return m;
}

int Grid::query(size_t i, int k, uint32_t* ids, double* xyz, double* d2, QueryScratch& w) const {
  if (ids_.empty() || k <= 0) return 0;
  k = std::min(k, kMaxScan);
  const double* q = p_ + 3 * i;
  int64_t c[3];
  for (int a = 0; a < 3; ++a) c[a] = cell_coord(q[a], o_[a], h_);
  int m = 0;  // candidates, in scan order (a fixed order of cells, entries in grid order)
  const auto scan = [&](uint32_t b, uint32_t e) {
    for (uint32_t t = b; t < e && m < kMaxScan; ++t, ++m) {
      const double* r = pts_.data() + 3 * size_t(t);
      const double ex = r[0] - q[0], ey = r[1] - q[1], ez = r[2] - q[2];
      w.d2[size_t(m)] = ex * ex + ey * ey + ez * ez;
      w.entry[size_t(m)] = t;
    }
  };
  for (int ring = 1; ring <= 2 && m < k; ++ring) {
    for (int64_t dx = -ring; dx <= ring; ++dx)
      for (int64_t dy = -ring; dy <= ring; ++dy) {
        uint32_t b, e;
        if (ring == 2 && dx > -2 && dx < 2 && dy > -2 && dy < 2) {  // ring 2 adds its shell only
          run(c[0] + dx, c[1] + dy, c[2] - 2, c[2] - 2, b, e);
          scan(b, e);
          run(c[0] + dx, c[1] + dy, c[2] + 2, c[2] + 2, b, e);
        } else {
          run(c[0] + dx, c[1] + dy, c[2] - ring, c[2] + ring, b, e);
        }
        scan(b, e);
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
  std::vector<uint64_t> keys;
  keys.reserve(m);
  for (int iter = 0; iter < 2; ++iter) {
    keys.clear();
    const Dense dense(lo, hi, h);
    for (size_t i = 0; i < n; ++i) {
      if (!usable[i]) continue;
      const uint64_t key = dense.key(p + 3 * i, lo, h);
      if (keys.empty() || keys.back() != key) keys.push_back(key);  // runs of a cell: one key (the count is the same)
    }
    sort_by_key(keys);
    size_t cells = 0;
    for (size_t i = 0; i < keys.size(); ++i) cells += i == 0 || keys[i] != keys[i - 1];
    const double per_cell = double(m) / double(cells);
    double f = std::sqrt(double(k) / 4 / per_cell);
    f = std::min(4.0, std::max(0.25, f));
    h *= f;
  }
  if (!(h > 0) || !std::isfinite(h)) h = 1;
  return h;
}

}  // namespace uvc::detail::cloud
