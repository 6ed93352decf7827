#include "kessler/neighbour_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace kessler {

void NeighbourList::build(const double* xyz, const double* reach, std::size_t n_real, std::size_t n_total,
                          double skin) {
  ++builds_;
  real_pairs_.clear();
  ghost_pairs_.clear();
  if (n_total == 0) return;

  double lo[3], hi[3];
  for (int d = 0; d < 3; ++d) {
    lo[d] = std::numeric_limits<double>::max();
    hi[d] = std::numeric_limits<double>::lowest();
  }
  double max_reach = 0;
  for (std::size_t i = 0; i < n_total; ++i) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], xyz[3 * i + d]);
      hi[d] = std::max(hi[d], xyz[3 * i + d]);
    }
    max_reach = std::max(max_reach, reach[i]);
  }
  const double cell = std::max(2.0 * max_reach + skin, 1e-300);
  // Cells are keyed by their linear index in the bounding grid and found by sorting, so an
  // expanding debris cloud costs memory in particles, not in empty cells.
  std::uint64_t dims[3];
  for (int d = 0; d < 3; ++d) dims[d] = static_cast<std::uint64_t>((hi[d] - lo[d]) / cell) + 1;
  auto cell_of = [&](std::size_t i, int d) {
    return static_cast<std::uint64_t>((xyz[3 * i + d] - lo[d]) / cell);
  };

  keys_.resize(n_total);
  for (std::size_t i = 0; i < n_total; ++i)
    keys_[i] = cell_of(i, 0) + dims[0] * (cell_of(i, 1) + dims[1] * cell_of(i, 2));
  order_.resize(n_total);
  std::iota(order_.begin(), order_.end(), 0);
  std::sort(order_.begin(), order_.end(), [&](int a, int b) {
    return keys_[a] < keys_[b] || (keys_[a] == keys_[b] && a < b);
  });
  cell_keys_.clear();
  cell_start_.clear();
  for (std::size_t k = 0; k < n_total; ++k) {
    const std::uint64_t key = keys_[order_[k]];
    if (cell_keys_.empty() || cell_keys_.back() != key) {
      cell_keys_.push_back(key);
      cell_start_.push_back(static_cast<int>(k));
    }
  }
  cell_start_.push_back(static_cast<int>(n_total));

  // Half stencil: the cell itself and the 13 "forward" neighbours, so every pair is seen once.
  static const int stencil[14][3] = {{0, 0, 0},  {1, 0, 0},   {-1, 1, 0}, {0, 1, 0},  {1, 1, 0},
                                     {-1, -1, 1}, {0, -1, 1}, {1, -1, 1}, {-1, 0, 1}, {0, 0, 1},
                                     {1, 0, 1},  {-1, 1, 1},  {0, 1, 1},  {1, 1, 1}};
  const std::size_t ncells = cell_keys_.size();
  for (std::size_t a = 0; a < ncells; ++a) {
    const std::uint64_t key = cell_keys_[a];
    const std::int64_t ix = static_cast<std::int64_t>(key % dims[0]);
    const std::int64_t iy = static_cast<std::int64_t>((key / dims[0]) % dims[1]);
    const std::int64_t iz = static_cast<std::int64_t>(key / (dims[0] * dims[1]));
    for (const auto& s : stencil) {
      const std::int64_t jx = ix + s[0], jy = iy + s[1], jz = iz + s[2];
      if (jx < 0 || jy < 0 || jz < 0 || jx >= static_cast<std::int64_t>(dims[0]) ||
          jy >= static_cast<std::int64_t>(dims[1]) || jz >= static_cast<std::int64_t>(dims[2]))
        continue;
      const std::uint64_t nkey = static_cast<std::uint64_t>(jx) + dims[0] * (static_cast<std::uint64_t>(jy) + dims[1] * static_cast<std::uint64_t>(jz));
      std::size_t b = a;
      if (nkey != key) {
        auto it = std::lower_bound(cell_keys_.begin() + a, cell_keys_.end(), nkey);
        if (it == cell_keys_.end() || *it != nkey) continue;
        b = static_cast<std::size_t>(it - cell_keys_.begin());
      }
      for (int pa = cell_start_[a]; pa < cell_start_[a + 1]; ++pa) {
        const int i = order_[pa];
        const int qb_begin = (b == a) ? pa + 1 : cell_start_[b];
        for (int qb = qb_begin; qb < cell_start_[b + 1]; ++qb) {
          const int j = order_[qb];
          const bool gi = static_cast<std::size_t>(i) >= n_real, gj = static_cast<std::size_t>(j) >= n_real;
          if (gi && gj) continue;
          const double dx = xyz[3 * i] - xyz[3 * j], dy = xyz[3 * i + 1] - xyz[3 * j + 1],
                       dz = xyz[3 * i + 2] - xyz[3 * j + 2];
          const double cut = reach[i] + reach[j] + skin;
          if (dx * dx + dy * dy + dz * dz >= cut * cut) continue;
          if (gi) ghost_pairs_.push_back({j, i});
          else if (gj) ghost_pairs_.push_back({i, j});
          else real_pairs_.push_back({std::min(i, j), std::max(i, j)});
        }
      }
    }
  }
  // Sorted pairs give a reproducible summation order whatever the cell layout.
  sort_pairs(real_pairs_, n_real);
  sort_pairs(ghost_pairs_, n_real);
}

// The lexicographic order of std::sort in linear time: the first index is a real particle,
// so a counting sort on it leaves buckets of a few pairs (the neighbours of one particle), and
// an insertion sort orders each bucket by the second index.
void NeighbourList::sort_pairs(std::vector<std::array<int, 2>>& pairs, std::size_t n_first) {
  bucket_start_.assign(n_first + 1, 0);
  for (const auto& pr : pairs) ++bucket_start_[static_cast<std::size_t>(pr[0]) + 1];
  for (std::size_t i = 0; i < n_first; ++i) bucket_start_[i + 1] += bucket_start_[i];
  sorted_.resize(pairs.size());
  for (const auto& pr : pairs) sorted_[bucket_start_[pr[0]]++] = pr;
  // bucket_start_[i] is now the end of bucket i, i.e. the start of bucket i + 1.
  std::size_t begin = 0;
  for (std::size_t i = 0; i < n_first; ++i) {
    const std::size_t end = bucket_start_[i];
    for (std::size_t a = begin + 1; a < end; ++a) {
      const std::array<int, 2> pr = sorted_[a];
      std::size_t b = a;
      for (; b > begin && sorted_[b - 1][1] > pr[1]; --b) sorted_[b] = sorted_[b - 1];
      sorted_[b] = pr;
    }
    begin = end;
  }
  pairs.swap(sorted_);
}

}  // namespace kessler
