// The oedometer analysis (report §5; dem/analysis/fits, clusters) on synthetic data with known
// answers: fits recover the parameters they were generated with, cluster sizes and grading
// entropies equal hand calculations, contacts on a crafted configuration fall in the right class.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/clusters.hpp"
#include "analysis/fits.hpp"

using namespace crushlab;

namespace {
std::vector<double> noise(std::size_t n, double amplitude, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  std::vector<double> v(n);
  for (auto& x : v) x = u(g);
  return v;
}
}  // namespace

TEST(Fits, LineRecoversK0) {
  std::vector<double> sz, sx;
  const auto eps = noise(60, 0.01, 1);
  for (int k = 0; k < 60; ++k) {
    sz.push_back(1e6 * (k + 1));
    sx.push_back(0.42 * sz.back() * (1 + eps[k]));
  }
  const LinearFit f = fit_line(sz, sx);
  EXPECT_NEAR(f.slope, 0.42, 0.005);  // 1% scatter on 60 points
  EXPECT_GT(f.r2, 0.999);
}

TEST(Fits, BilinearFindsTheKink) {
  std::vector<double> x, y;
  for (int k = 0; k <= 100; ++k) {
    x.push_back(1.0 * k);  // MPa
    y.push_back(x.back() < 70 ? 0.42 * x.back() : 0.42 * 70 + 0.36 * (x.back() - 70));
  }
  const BilinearFit f = fit_bilinear(x, y);
  EXPECT_NEAR(f.x_kink, 70.0, 1e-9);  // exact data: the kink is a data point
  EXPECT_NEAR(f.slope_below, 0.42, 1e-9);
  EXPECT_NEAR(f.slope_above, 0.36, 1e-9);
  EXPECT_NEAR(f.r2, 1.0, 1e-12);
}

// K0 of a run stopped at sigma_z,max: the records before sigma_z first exceeds it. Bilinear
// records (0.58 below a kink at 60 MPa, 0.44 above): every cut below the kink gives 0.58 exactly;
// above it the slope falls towards 0.44 as the cut rises, and the full range equals fit_line.
// A record sequence that overshoots and comes back is cut at its first overshoot.
TEST(Fits, LineUpToAnEndStressUsesTheRecordsBeforeIt) {
  std::vector<double> x, y;
  for (int k = 1; k <= 1000; ++k) {
    x.push_back(1e6 * k);  // 1 .. 1000 MPa
    y.push_back(x.back() < 60e6 ? 0.58 * x.back() : 0.58 * 60e6 + 0.44 * (x.back() - 60e6));
  }
  for (double cut : {10e6, 30e6, 59.5e6}) EXPECT_NEAR(fit_line_up_to(x, y, cut).slope, 0.58, 1e-12) << cut;
  double last = 0.58;
  for (double cut : {100e6, 200e6, 500e6, 1000e6}) {
    const double s = fit_line_up_to(x, y, cut).slope;
    EXPECT_LT(s, last) << cut;
    EXPECT_GT(s, 0.44) << cut;
    last = s;
  }
  EXPECT_LT(last, 0.45);  // up to 1000 MPa the line is nearly that of the upper branch
  EXPECT_EQ(fit_line_up_to(x, y, 1e12).slope, fit_line(x, y).slope);
  const LinearFit f = fit_line_up_to({1, 2, 5, 3, 4}, {1, 2, 9, 9, 9}, 4.0);  // stops at the 5
  EXPECT_EQ(f.n, 2u);
  EXPECT_NEAR(f.slope, 1.0, 1e-15);
  EXPECT_THROW(fit_line_up_to({5, 1, 2}, {1, 2, 3}, 4.0), std::invalid_argument);
}

TEST(Fits, BauerRecoversHsAndN) {
  const double e0 = 2.1, hs = 8e6, n = 0.45;
  std::vector<double> p, e;
  const auto eps = noise(80, 0.002, 2);
  for (int k = 0; k < 80; ++k) {
    p.push_back(1e4 * std::pow(10.0, 4.0 * k / 79));
    e.push_back(e0 * std::exp(-std::pow(p.back() / hs, n)) * (1 + eps[k]));
  }
  const BauerFit f = fit_bauer(p, e);
  EXPECT_TRUE(f.converged);
  EXPECT_NEAR(f.e0, e0, 0.01 * e0);
  EXPECT_NEAR(f.hs, hs, 0.03 * hs);
  EXPECT_NEAR(f.n, n, 0.02 * n);
  // the true values lie within three standard errors
  EXPECT_LT(std::abs(f.hs - hs), 3 * f.se_hs + 1e-9);
  EXPECT_LT(std::abs(f.n - n), 3 * f.se_n + 1e-9);
}

TEST(Fits, BauerYieldIsTheKneeOfTheCurveInLnP) {
  // independent check of the analytic phase points: -d2e/d(ln p)^2 by finite differences is
  // largest at yield() and smallest (most negative) at limiting()
  BauerFit f;
  f.e0 = 2.0, f.hs = 1e7, f.n = 0.6;
  double best = -1e300, worst = 1e300, x_best = 0, x_worst = 0;
  const double h = 1e-3;
  for (double x = std::log(1e3); x < std::log(1e10); x += 1e-3) {
    const double c = -(f.value(std::exp(x + h)) - 2 * f.value(std::exp(x)) + f.value(std::exp(x - h))) / (h * h);
    if (c > best) best = c, x_best = x;
    if (c < worst) worst = c, x_worst = x;
  }
  EXPECT_NEAR(x_best, std::log(f.yield()), 2e-3);
  EXPECT_NEAR(x_worst, std::log(f.limiting()), 2e-3);
}

namespace {
// Balls of radius r at the given centres, all bonded in one cluster.
struct Cluster {
  std::vector<Vec3> x;
  std::vector<double> r;
};
Cluster grid(int nx, int ny, int nz, double r) {
  Cluster c;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) c.x.push_back({2 * r * i, 2 * r * j, 2 * r * k}), c.r.push_back(r);
  return c;
}
Cluster rotated(Cluster c, double angle_z, double angle_x) {
  for (auto& p : c.x) {
    Vec3 q{std::cos(angle_z) * p.x - std::sin(angle_z) * p.y, std::sin(angle_z) * p.x + std::cos(angle_z) * p.y, p.z};
    p = {q.x, std::cos(angle_x) * q.y - std::sin(angle_x) * q.z, std::sin(angle_x) * q.y + std::cos(angle_x) * q.z};
  }
  return c;
}
ClusterSizes sizes_of(const Cluster& c) {
  Fragments f;
  f.label.assign(c.x.size(), 0);
  f.size = {static_cast<std::uint32_t>(c.x.size())};
  return cluster_sizes(f, c.x, c.r);
}
}  // namespace

TEST(Clusters, LineAlongXAndRotated) {
  const double r = 0.2e-3;
  const ClusterSizes a = sizes_of(grid(4, 1, 1, r));
  EXPECT_NEAR(a.eq9[0], 2 * r * std::cbrt(4.0), 1e-15);  // (8r 2r 2r)^(1/3)
  EXPECT_NEAR(a.principal[0], 2 * r * std::cbrt(4.0), 1e-15);
  EXPECT_NEAR(a.volume[0], 4 * 4.0 / 3.0 * M_PI * r * r * r, 1e-24);
  // 45 degrees about z: d_x = d_y = 6r cos 45 + 2r, d_z = 2r (Eq. 9 changes, the principal size does not)
  const ClusterSizes b = sizes_of(rotated(grid(4, 1, 1, r), M_PI / 4, 0));
  const double dxy = 6 * r / std::sqrt(2.0) + 2 * r;
  EXPECT_NEAR(b.eq9[0], std::cbrt(dxy * dxy * 2 * r), 1e-15);
  EXPECT_NEAR(b.principal[0], 2 * r * std::cbrt(4.0), 1e-12 * r);
}

TEST(Clusters, CubeAndRotatedCuboid) {
  const double r = 0.1e-3;
  const ClusterSizes cube = sizes_of(grid(2, 2, 2, r));
  EXPECT_NEAR(cube.eq9[0], 4 * r, 1e-15);
  EXPECT_NEAR(cube.principal[0], 4 * r, 1e-6 * r);  // equal moments: the smallest box (search to 1e-8 rad)
  const ClusterSizes box = sizes_of(rotated(grid(3, 2, 1, r), 0.4, 0.9));
  EXPECT_NEAR(box.principal[0], std::cbrt(6 * r * 4 * r * 2 * r), 1e-12 * r);
  EXPECT_GT(box.eq9[0], box.principal[0]);  // a tilted box spans more along x, y, z
}

TEST(Clusters, MassPassingOfAKnownSet) {
  const GradingCurve g = mass_passing({3e-3, 1e-3, 2e-3, 2e-3}, {2, 1, 0.5, 0.5});
  ASSERT_EQ(g.size.size(), 3u);
  EXPECT_DOUBLE_EQ(g.size[0], 1e-3);
  EXPECT_DOUBLE_EQ(g.passing_percent[0], 25.0);
  EXPECT_DOUBLE_EQ(g.passing_percent[1], 50.0);
  EXPECT_DOUBLE_EQ(g.passing_percent[2], 100.0);
}

TEST(GradingEntropy, SingleFractionAndUniformMixes) {
  const GradingEntropy one = grading_entropy({1.2e-3, 1.5e-3, 1.9e-3}, {1, 2, 3});  // all in [1, 2) mm
  EXPECT_EQ(one.i_min, 0);
  EXPECT_EQ(one.i_max, 0);
  EXPECT_DOUBLE_EQ(one.A, 0.0);
  EXPECT_DOUBLE_EQ(one.B, 0.0);
  EXPECT_DOUBLE_EQ(one.delta_S, 0.0);
  // half in [1, 2) mm, half in [2, 4) mm: A = 0.5, Delta S = 1, B = 1 / ln 2
  const GradingEntropy two = grading_entropy({1.5e-3, 3e-3}, {1, 1});
  EXPECT_DOUBLE_EQ(two.A, 0.5);
  EXPECT_NEAR(two.delta_S, 1.0, 1e-15);
  EXPECT_NEAR(two.B, 1 / std::log(2.0), 1e-15);
  // half in [0.25, 0.5) mm, half in [1, 2) mm: three fractions (one empty), A = 0.5, B = 1 / ln 3
  const GradingEntropy gap = grading_entropy({0.3e-3, 1.5e-3}, {1, 1});
  EXPECT_EQ(gap.i_min, -2);
  EXPECT_EQ(gap.i_max, 0);
  EXPECT_DOUBLE_EQ(gap.A, 0.5);
  EXPECT_NEAR(gap.B, 1 / std::log(3.0), 1e-15);
  // a quarter coarse: A = 0.25
  EXPECT_DOUBLE_EQ(grading_entropy({1.5e-3, 3e-3}, {3, 1}).A, 0.25);
}

TEST(Contacts, InterAndIntraClusterOnACraftedConfiguration) {
  // grain A: 0-1-2 bonded; grain B: 3-4 bonded; A touches B at 2-3 (no bond)
  // grain C: 5, 6, 7 with 5-6 broken but 5-7 and 6-7 intact: 5-6 is a crack inside one cluster
  // grain D: 8-9 with its only bond broken: two fragments
  const std::vector<std::uint32_t> bf = {0, 1, 3, 5, 5, 6, 8}, bs = {1, 2, 4, 6, 7, 7, 9};
  const std::vector<bool> intact = {true, true, true, false, true, true, false};
  const Fragments f = find_clusters(10, bf, bs, intact);
  EXPECT_EQ(f.count(), 5u);  // {0,1,2} {3,4} {5,6,7} {8} {9}
  const std::vector<std::uint32_t> cf = {0, 2, 5, 8}, cs = {1, 3, 6, 9};
  const std::vector<bool> bonded = {true, false, false, false};
  const auto c = classify_contacts(f, cf, cs, bonded);
  EXPECT_EQ(c[0], ContactClass::kBonded);
  EXPECT_EQ(c[1], ContactClass::kInterCluster);
  EXPECT_EQ(c[2], ContactClass::kIntraCluster);
  EXPECT_EQ(c[3], ContactClass::kInterCluster);
}

TEST(Histograms, LogBinsModeAndKsDistance) {
  const LogHistogram h = log_histogram({0.15, 1.5, 1.6, 1.7, 15, 1e-9, 1e9}, 0.1, 100, 3);
  ASSERT_EQ(h.counts.size(), 3u);
  EXPECT_DOUBLE_EQ(h.counts[0], 2);  // 0.15 and the clamped 1e-9
  EXPECT_DOUBLE_EQ(h.counts[1], 3);
  EXPECT_DOUBLE_EQ(h.counts[2], 2);
  EXPECT_NEAR(h.mode, std::sqrt(10.0), 1e-12);
  EXPECT_DOUBLE_EQ(ks_distance({1, 2, 3, 4}, {1, 2, 3, 4}), 0.0);
  EXPECT_DOUBLE_EQ(ks_distance({1, 2}, {3, 4}), 1.0);
  EXPECT_DOUBLE_EQ(ks_distance({1, 2, 3, 4}, {3, 4, 5, 6}), 0.5);
}

TEST(Clusters, RotatedCubeKeepsItsPrincipalSize) {
  const double r = 0.1e-3;
  const ClusterSizes cube = sizes_of(rotated(grid(2, 2, 2, r), 0.3, 0.7));
  EXPECT_NEAR(cube.principal[0], 4 * r, 1e-6 * r);
  EXPECT_GT(cube.eq9[0], 4.2 * r);
}
