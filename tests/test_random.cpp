// The project's random draws (dem/core/random.hpp), which define what a seed gives:
//  - with libstdc++ of GCC 11 or later (GCC 12 made every committed run) they are libstdc++'s own
//    distributions draw for draw, so the committed runs keep their numbers: uniform01 and
//    uniform(a, b) against std::uniform_real_distribution, NormalDraws against
//    std::normal_distribution (one object each, so the kept second value is checked too),
//    uniform_index against std::uniform_int_distribution, shuffle against std::shuffle, for sizes
//    even and odd, 0 to 1000, and the engine left in the same state;
//  - with any library, their distributions: the mean and variance of 1e6 draws within 5 standard
//    errors (uniform 1/2, 1/12; normal 0, 1), uniform_index's 10 classes and the 6 orders of a
//    3-element shuffle each within 5 sigma of their binomial count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <vector>

#include "core/random.hpp"

using namespace crushlab;

#if defined(__GLIBCXX__) && defined(_GLIBCXX_RELEASE) && _GLIBCXX_RELEASE >= 11  // Lemire since GCC 11
TEST(Random, UniformIsLibstdcxxsDrawForDraw) {
  Rng a(12345), b(12345);
  std::uniform_real_distribution<double> u01(0.0, 1.0), uab(-M_PI, M_PI);
  for (int k = 0; k < 200000; ++k) {
    ASSERT_EQ(uniform01(a), u01(b)) << k;
    ASSERT_EQ(uniform(a, -M_PI, M_PI), uab(b)) << k;
  }
  EXPECT_EQ(a(), b());
}

TEST(Random, NormalIsLibstdcxxsDrawForDraw) {
  Rng a(7), b(7);
  NormalDraws z;
  std::normal_distribution<double> n(0.0, 1.0), m(3.0, 0.25);
  for (int k = 0; k < 100001; ++k) ASSERT_EQ(z(a), n(b)) << k;  // odd: a kept value is left over
  NormalDraws w;
  for (int k = 0; k < 1001; ++k) ASSERT_EQ(w(a, 3.0, 0.25), m(b)) << k;
  EXPECT_EQ(a(), b());
}

TEST(Random, IndexAndShuffleAreLibstdcxxsDrawForDraw) {
  Rng a(99), b(99);
  for (std::uint64_t n : {1ULL, 2ULL, 3ULL, 10ULL, 1000ULL, 1ULL << 33, (1ULL << 63) + 12345})
    for (int k = 0; k < 2000; ++k) ASSERT_EQ(uniform_index(a, n), std::uniform_int_distribution<std::uint64_t>(0, n - 1)(b)) << n;
  for (std::size_t n = 0; n <= 1000; n += (n < 20 ? 1 : 97)) {
    std::vector<int> x(n), y(n);
    std::iota(x.begin(), x.end(), 0);
    y = x;
    shuffle(x, a);
    std::shuffle(y.begin(), y.end(), b);
    ASSERT_EQ(x, y) << n;
  }
  EXPECT_EQ(a(), b());
}
#endif

TEST(Random, TheDistributionsHaveTheirMoments) {
  Rng g(2026);
  const int n = 1000000;
  double s = 0, s2 = 0, zs = 0, zs2 = 0;
  NormalDraws z;
  for (int k = 0; k < n; ++k) {
    const double u = uniform01(g), v = z(g);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    s += u, s2 += u * u, zs += v, zs2 += v * v;
  }
  const double mean = s / n, var = s2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(var, 1.0 / 12, 5 * std::sqrt(1.0 / 180 / n));  // var of (u - 1/2)^2 is 1/180
  EXPECT_NEAR(zs / n, 0.0, 5 * std::sqrt(1.0 / n));
  EXPECT_NEAR(zs2 / n - (zs / n) * (zs / n), 1.0, 5 * std::sqrt(2.0 / n));
  std::vector<long> classes(10, 0);
  for (int k = 0; k < n; ++k) ++classes[uniform_index(g, 10)];
  for (long c : classes) EXPECT_NEAR(double(c), n / 10.0, 5 * std::sqrt(n * 0.1 * 0.9));
  std::map<std::vector<int>, long> orders;
  const int m = 60000;
  for (int k = 0; k < m; ++k) {
    std::vector<int> x{0, 1, 2};
    shuffle(x, g);
    ++orders[x];
  }
  ASSERT_EQ(orders.size(), 6u);
  for (const auto& [order, count] : orders) EXPECT_NEAR(double(count), m / 6.0, 5 * std::sqrt(m / 6.0 * 5 / 6));
}
