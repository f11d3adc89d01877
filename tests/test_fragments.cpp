// Fragments = connected components over intact bonds, against an independent breadth-first
// search on random bond graphs, with random bonds broken.
#include <gtest/gtest.h>

#include <queue>
#include <random>

#include "analysis/fragments.hpp"

namespace crushlab {
namespace {

TEST(Fragments, MatchBreadthFirstSearchOnRandomGraphs) {
  std::mt19937_64 rng(4);
  for (int trial = 0; trial < 20; ++trial) {
    const std::uint32_t n = 500;
    Particles p;
    for (std::uint32_t i = 0; i < n; ++i) p.add_sphere({double(i), 0, 0}, 0.1, 1000, 0);
    BondStore b;
    std::uniform_int_distribution<std::uint32_t> pick(0, n - 1);
    const int nb = 300 + 40 * trial;
    for (int k = 0; k < nb; ++k) {
      const std::uint32_t i = pick(rng), j = pick(rng);
      if (i != j) b.add(p, i, j, BondProperties{});
    }
    std::bernoulli_distribution broken(0.3);
    for (auto& f : b.failure)
      if (broken(rng)) f = BondFailure::kTension;
    const Fragments f = find_fragments(n, b);
    // BFS over the intact bonds
    std::vector<std::vector<std::uint32_t>> adj(n);
    for (std::size_t k = 0; k < b.size(); ++k)
      if (b.failure[k] == BondFailure::kIntact) {
        adj[b.first[k]].push_back(b.second[k]);
        adj[b.second[k]].push_back(b.first[k]);
      }
    std::vector<int> comp(n, -1);
    int count = 0;
    std::vector<std::uint32_t> sizes;
    for (std::uint32_t s = 0; s < n; ++s) {
      if (comp[s] >= 0) continue;
      std::queue<std::uint32_t> q;
      q.push(s);
      comp[s] = count;
      std::uint32_t size = 0;
      while (!q.empty()) {
        const std::uint32_t x = q.front();
        q.pop();
        ++size;
        for (std::uint32_t y : adj[x])
          if (comp[y] < 0) comp[y] = count, q.push(y);
      }
      sizes.push_back(size);
      ++count;
    }
    ASSERT_EQ(f.count(), std::size_t(count));
    EXPECT_EQ(f.size, sizes);  // both number fragments by their lowest particle
    for (std::uint32_t i = 0; i < n; ++i) EXPECT_EQ(int(f.label[i]), comp[i]);
    EXPECT_EQ(f.largest(), *std::max_element(sizes.begin(), sizes.end()));
  }
}

}  // namespace
}  // namespace crushlab
