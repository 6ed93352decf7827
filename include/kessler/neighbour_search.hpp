// Neighbour search by linked cells (method.md §9), kept as a Verlet list with a skin.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace kessler {

class NeighbourList {
 public:
  // Points [0, n_real) are real particles, [n_real, n_total) ghosts (mirror images now, halo
  // copies later). A pair is listed when |x_i - x_j| < reach_i + reach_j + skin. Pairs of two
  // ghosts are never listed; a real-ghost pair lists the real point first.
  // xyz: 3 * n_total coordinates; reach: n_total interaction radii.
  void build(const double* xyz, const double* reach, std::size_t n_real, std::size_t n_total, double skin);

  const std::vector<std::array<int, 2>>& real_pairs() const { return real_pairs_; }
  const std::vector<std::array<int, 2>>& ghost_pairs() const { return ghost_pairs_; }
  std::size_t builds() const { return builds_; }

 private:
  void sort_pairs(std::vector<std::array<int, 2>>& pairs, std::size_t n_first);

  std::vector<std::array<int, 2>> real_pairs_;
  std::vector<std::array<int, 2>> ghost_pairs_;
  std::vector<std::uint64_t> keys_;
  std::vector<int> order_;
  std::vector<std::uint64_t> cell_keys_;
  std::vector<int> cell_start_;
  std::vector<std::size_t> bucket_start_;
  std::vector<std::array<int, 2>> sorted_;
  std::size_t builds_ = 0;
};

}  // namespace kessler
