// Neighbour list against brute force: the same pairs, in lexicographic order.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <random>
#include <vector>

#include "kessler/neighbour_search.hpp"

namespace kessler {
namespace {

struct Cloud {
  std::vector<double> xyz, reach;
};

// Points clustered so that cells hold many particles and some cells are empty.
Cloud random_cloud(std::size_t n, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> box(0.0, 1.0), radius(0.02, 0.06);
  Cloud c;
  for (std::size_t i = 0; i < n; ++i) {
    const double squeeze = i % 3 == 0 ? 0.2 : 1.0;
    for (int d = 0; d < 3; ++d) c.xyz.push_back(squeeze * box(gen));
    c.reach.push_back(radius(gen));
  }
  return c;
}

TEST(NeighbourList, ListsExactlyThePairsWithinReachInLexicographicOrder) {
  const std::size_t n_real = 700, n_total = 900;
  const double skin = 0.01;
  const Cloud c = random_cloud(n_total, 7);
  std::vector<std::array<int, 2>> real, ghost;
  for (std::size_t i = 0; i < n_real; ++i)  // a pair of two ghosts is never listed
    for (std::size_t j = i + 1; j < n_total; ++j) {
      double r2 = 0;
      for (int d = 0; d < 3; ++d) r2 += (c.xyz[3 * i + d] - c.xyz[3 * j + d]) * (c.xyz[3 * i + d] - c.xyz[3 * j + d]);
      const double cut = c.reach[i] + c.reach[j] + skin;
      if (r2 >= cut * cut) continue;
      (j < n_real ? real : ghost).push_back({static_cast<int>(i), static_cast<int>(j)});
    }
  std::sort(real.begin(), real.end());
  std::sort(ghost.begin(), ghost.end());
  ASSERT_GT(real.size(), 1000u);
  ASSERT_GT(ghost.size(), 100u);

  NeighbourList list;
  list.build(c.xyz.data(), c.reach.data(), n_real, n_total, skin);
  EXPECT_EQ(list.real_pairs(), real);
  EXPECT_EQ(list.ghost_pairs(), ghost);
  // A second build reuses the buffers and gives the same lists.
  list.build(c.xyz.data(), c.reach.data(), n_real, n_total, skin);
  EXPECT_EQ(list.real_pairs(), real);
  EXPECT_EQ(list.ghost_pairs(), ghost);
  EXPECT_EQ(list.builds(), 2u);
}

}  // namespace
}  // namespace kessler
