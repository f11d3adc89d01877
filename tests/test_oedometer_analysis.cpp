// The oedometer analysis (report §5; dem/analysis/fits, clusters; dem/oedometer/) on synthetic data
// with known answers: fits recover the parameters they were generated with, cluster sizes and
// grading entropies equal hand calculations, contacts on a crafted configuration fall in the right
// class; below, each step of dem/oedometer/oedometer_analysis.hpp, the records table and the
// specimen's measures.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "analysis/clusters.hpp"
#include "analysis/fits.hpp"
#include "cli_test_helpers.hpp"
#include "io/case_error.hpp"
#include "io/hdf5_file.hpp"
#include "oedometer/oedometer_analysis.hpp"
#include "oedometer/oedometer_measures.hpp"
#include "oedometer/oedometer_records.hpp"
#include "oedometer/oedometer_report.hpp"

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

// ----------------------------------------------------------------------------------------------------
// The oedometer's own steps (dem/oedometer/): the records table, the specimen's measures and each
// analysis step of oedometer_analysis.hpp on synthetic records and crafted snapshots whose answers
// are known in closed form.
// ----------------------------------------------------------------------------------------------------
using namespace crushlab::oedometer_column;

namespace {
// In-memory results: records with sigma_x = kx sigma_z, sigma_y = ky sigma_z and the void ratios
// given, no bond broken; no load steps and no snapshots (the tests add them where needed).
OedometerResults synthetic_results(const std::vector<double>& sz, double kx, double ky, const std::vector<double>& e,
                                   const std::vector<double>& ec) {
  OedometerResults R;
  R.name = "synthetic";
  R.dir = "/nowhere";
  R.n = sz.size();
  R.rec.col[kTime].resize(R.n);
  R.rec.col[kSigmaZ] = sz;
  for (double s : sz) R.rec.col[kSigmaX].push_back(kx * s), R.rec.col[kSigmaY].push_back(ky * s);
  R.rec.col[kVoidRatio] = e;
  R.rec.col[kCoreVoidRatio] = ec;
  R.rec.col[kBrokenTension].assign(R.n, 0.0);
  R.rec.col[kBrokenShear].assign(R.n, 0.0);
  return R;
}

std::vector<double> log_spaced(double lo, double hi, int n) {
  std::vector<double> v;
  for (int k = 0; k < n; ++k) v.push_back(lo * std::pow(hi / lo, double(k) / (n - 1)));
  return v;
}

// CaseError's message, "" when f does not throw one.
template <class F>
std::string case_error_of(F f) {
  try {
    f();
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

// The columns: each named once; the report reads the protocol's state (time, height, stresses, void
// ratios, broken bonds, energies) and not the diagnostics; the energy residual alone may be NaN.
TEST(OedometerRecords, EachColumnNamedOnceWithAUnit) {
  std::set<std::string> names;
  for (const auto& c : kOedometerColumns) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    EXPECT_GT(std::string(c.unit).size(), 0u) << c.name;
  }
  EXPECT_TRUE(kOedometerColumns[kSigmaZ].analysed);
  EXPECT_STREQ(kOedometerColumns[kSigmaZ].name, "sigma_z");
  EXPECT_STREQ(kOedometerColumns[kSigmaZ].unit, "Pa");
  EXPECT_FALSE(kOedometerColumns[kEnergyResidual].finite);
  EXPECT_FALSE(kOedometerColumns[kMaxRatio].analysed);
  EXPECT_EQ(oedometer_step_name(7), "step_0007");
  EXPECT_EQ(oedometer_step_name(1234), "step_1234");
}

// What the run writes the report reads back bit for bit (records.h5), and records.csv parses back to
// the same doubles (17 significant digits round-trip every double); the reader refuses a missing
// column, a column of another length and a non-finite value, naming the dataset.
TEST(OedometerRecords, WrittenAndReadBackThroughTheOneTable) {
  crushlab_test::ScratchDir d("test_oedometer_records");
  OedometerRecords r;
  for (int k = 0; k < kColumns; ++k)
    for (int i = 0; i < 5; ++i) r.col[k].push_back(std::ldexp(1.0 + k, -i) / 3.0 + 1e-300 * i);
  r.col[kEnergyResidual][2] = NAN;
  OedometerLoadSteps steps;
  steps.sigma_z = {1e5, 2e5}, steps.void_ratio = {1.5, 1.4}, steps.core_void_ratio = {1.3, 1.2}, steps.broken_ratio = {0, 0.1};
  const std::string file = (d.path / "records.h5").string();
  {
    Hdf5File h5(file);
    write_records_h5(h5, r);
    write_load_steps_h5(h5, steps);
    h5.close();
  }
  {  // the reader closes the file before it is written again below
    Hdf5Reader in(file);
    const OedometerRecords back = read_records(in, file);
    for (int k = 0; k < kColumns; ++k) {
      if (!kOedometerColumns[k].analysed) {
        EXPECT_TRUE(back.col[k].empty()) << kOedometerColumns[k].name;
        continue;
      }
      ASSERT_EQ(back.col[k].size(), 5u) << kOedometerColumns[k].name;
      for (int i = 0; i < 5; ++i) {
        if (k == kEnergyResidual && i == 2) continue;
        EXPECT_EQ(back.col[k][i], r.col[k][i]) << kOedometerColumns[k].name << " " << i;
      }
    }
    EXPECT_TRUE(std::isnan(back.col[kEnergyResidual][2]));
    const OedometerLoadSteps s = read_load_steps(in, file);
    EXPECT_EQ(s.sigma_z, steps.sigma_z);
    EXPECT_EQ(s.void_ratio, steps.void_ratio);
    EXPECT_EQ(s.core_void_ratio, steps.core_void_ratio);
    EXPECT_EQ(s.broken_ratio, steps.broken_ratio);
  }

  const std::string csv = records_csv(r);
  std::istringstream lines(csv);
  std::string header, line;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("time [s],step [-],load_step [-],height [m],", 0), 0u) << header;
  for (int i = 0; std::getline(lines, line); ++i) {
    std::istringstream fields(line);
    std::string v;
    for (int k = 0; std::getline(fields, v, ','); ++k) {
      const double x = std::strtod(v.c_str(), nullptr);
      if (std::isnan(r.col[k][i])) {
        EXPECT_TRUE(std::isnan(x));
      } else {
        EXPECT_EQ(x, r.col[k][i]) << kOedometerColumns[k].name << " " << i;
      }
    }
  }

  auto write_without = [&](int skip, int shorter, int nan_at) {
    Hdf5File h5(file);
    for (int k = 0; k < kColumns; ++k) {
      if (k == skip) continue;
      std::vector<double> v = r.col[k];
      if (k == shorter) v.pop_back();
      if (k == nan_at) v[1] = NAN;
      h5.write(std::string("/records/") + kOedometerColumns[k].name, v, 1, kOedometerColumns[k].unit);
    }
    h5.close();
  };
  auto read_error = [&]() { return case_error_of([&] { read_records(Hdf5Reader(file), file); }); };
  write_without(kSigmaY, -1, -1);
  EXPECT_EQ(read_error(), file + ": dataset /records/sigma_y missing (not written by crushlab oedometer?)");
  write_without(-1, kHeight, -1);
  EXPECT_EQ(read_error(), file + ": dataset /records/height has 4 values, the records 5");
  write_without(-1, -1, kSigmaX);
  EXPECT_EQ(read_error(), file + ": dataset /records/sigma_x holds a non-finite value");
  write_without(-1, -1, kMaxRatio);  // a diagnostic column the report does not read
  EXPECT_EQ(read_error(), "");
}

// e = L² h / V_s − 1; sigma_z the mean of platen and base pressure; the lateral stresses over the
// side walls' loaded area h L; the core void ratio of one ball inside the measurement sphere of
// radius h/4: (h/4)³ / r³ − 1; the broken ratio with and without bonds.
TEST(OedometerMeasures, StressesAndVoidRatiosOfAKnownSpecimen) {
  const double L = 4e-3, h = 6e-3;
  const double Vs = 0.4 * L * L * h;  // 40 % solid
  EXPECT_NEAR(specimen_void_ratio(L, h, Vs), 1.5, 1e-14);
  WallLoads f;
  f.top = 16.0, f.base = 17.6, f.x_min = 2.4, f.x_max = 2.6, f.y_min = 1.2, f.y_max = 1.2;
  const SpecimenStresses s = specimen_stresses(L, h, f);
  EXPECT_NEAR(s.top, 16.0 / 16e-6, 1e-9);
  EXPECT_NEAR(s.bottom, 17.6 / 16e-6, 1e-9);
  EXPECT_NEAR(s.z, 16.8 / 16e-6, 1e-9);
  EXPECT_NEAR(s.delta_z, 1.6 / 16e-6, 1e-6);
  EXPECT_NEAR(s.x, 2.5 / 24e-6, 1e-9);
  EXPECT_NEAR(s.y, 1.2 / 24e-6, 1e-9);
  const double r = 0.5e-3;  // inside the sphere of radius h/4 = 1.5 mm at (L/2, L/2, h/2)
  EXPECT_NEAR(core_void_ratio(L, h, {{0.5 * L + 0.2e-3, 0.5 * L, 0.5 * h - 0.3e-3}}, {r}), 27.0 - 1.0, 1e-12);
  // a second ball wholly outside the sphere adds no solid (lens volumes: analysis/measurement_sphere)
  EXPECT_NEAR(core_void_ratio(L, h, {{0.5 * L, 0.5 * L, 0.5 * h}, {0.1 * L, 0.1 * L, 0.9 * h}}, {r, r}), 26.0, 1e-12);
  EXPECT_DOUBLE_EQ(broken_ratio(3, 12), 0.25);
  EXPECT_DOUBLE_EQ(broken_ratio(0, 0), 0.0);
}

// The core void ratio rises by 2.5 % to record 10, then falls: a branch ending there. A rise of
// 0.3 % is none; a maximum after the first fall 1 % below e0 is not the branch's end.
TEST(OedometerAnalysis, DilatancyBranchIsTheRiseBeforeTheFirstFall) {
  std::vector<double> sz, ec;
  for (int k = 0; k < 40; ++k) {
    sz.push_back(1e3 * (k + 1));
    ec.push_back(k <= 10 ? 2.0 + 0.005 * k : 2.05 - 0.02 * (k - 10));
  }
  DilatancyBranch d = find_dilatancy_branch(synthetic_results(sz, 0.4, 0.4, ec, ec));
  EXPECT_TRUE(d.present);
  EXPECT_EQ(d.end, 10u);
  EXPECT_NEAR(d.rise, 0.05, 1e-14);
  EXPECT_EQ(d.sigma_z_end, sz[10]);
  std::vector<double> small = ec;
  for (int k = 0; k < 40; ++k) small[k] = k <= 10 ? 2.0 + 0.0006 * k : 2.006 - 0.02 * (k - 10);
  small[30] = 2.5;  // after the fall: a grain's rattle, not the branch
  d = find_dilatancy_branch(synthetic_results(sz, 0.4, 0.4, small, small));
  EXPECT_FALSE(d.present);
  EXPECT_EQ(d.end, 0u);
  EXPECT_NEAR(d.rise, 0.006, 1e-14);
}

// sigma_x = 0.45 sigma_z, sigma_y = 0.41 sigma_z after a dilatancy branch of garbage: K0 = 0.43
// exactly, the relative difference 0.04 / 0.43 at every record, 3p_s / sigma_z = 1.86, and every
// K0 up to an end stress 0.43 (straight lines); the branch is left out.
TEST(OedometerAnalysis, LateralStressesGiveK0OfStraightLines) {
  std::vector<double> sz;
  for (int k = 1; k <= 200; ++k) sz.push_back(1e5 * k);  // 0.1 .. 20 MPa
  const std::vector<double> e(sz.size(), 1.0);
  OedometerResults R = synthetic_results(sz, 0.45, 0.41, e, e);
  for (int k = 0; k < 5; ++k) R.rec.col[kSigmaX][k] = 7e6;  // the dilatancy branch
  DilatancyBranch d;
  d.present = true, d.end = 5;
  const LateralStresses L = fit_lateral_stresses(R, d);
  ASSERT_TRUE(L.available);
  EXPECT_NEAR(L.k0, 0.43, 1e-12);
  EXPECT_NEAR(L.x.slope, 0.45, 1e-12);
  EXPECT_NEAR(L.y.slope, 0.41, 1e-12);
  EXPECT_NEAR(L.mean.intercept, 0.0, 1e-6);  // Pa
  EXPECT_NEAR(L.y_on_x.slope, 0.41 / 0.45, 1e-12);
  EXPECT_NEAR(L.mean_relative_difference, 0.04 / 0.43, 1e-12);
  EXPECT_NEAR(L.ps_ratio_median, 1.86, 1e-12);
  EXPECT_EQ(L.sigma_z_max, 2e7);
  // end stresses 1, 2, 5 x 10^k Pa below the largest, each with 10 records at least after the
  // branch (records from 0.6 MPa on): 2, 5, 10 MPa (1 MPa has 5)
  ASSERT_EQ(L.by_end_stress.size(), 3u);
  const double cuts[] = {2e6, 5e6, 1e7};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(L.by_end_stress[i].sigma_z_max, cuts[i]);
    EXPECT_NEAR(L.by_end_stress[i].fit.slope, 0.43, 1e-12);
  }
  ASSERT_TRUE(L.bilinear);
  EXPECT_NEAR(L.kink.slope_below, 0.43, 1e-9);
  EXPECT_NEAR(L.kink.slope_above, 0.43, 1e-9);
  // fewer than 3 records with sigma_z > 0: nothing fitted
  EXPECT_FALSE(fit_lateral_stresses(synthetic_results({0, 1e5, 2e5}, 0.4, 0.4, {1, 1, 1}, {1, 1, 1}), {}).available);
}

// Records on Bauer's law e = e0 exp(-(3p_s/h_s)^n) with sigma_x = sigma_y = 0.5 sigma_z (3p_s = 2
// sigma_z): the fit recovers h_s and n, and the clastic yield sigma_z is h_s u^(1/n) / (1 + 2 K0)
// with u = (3 - sqrt 5)/2 (the limiting curve: u = (3 + sqrt 5)/2); the records below the weight
// stress are left out; a stress range under a decade, or under 4 records, is no fit.
TEST(OedometerAnalysis, CompressionLawRecoversBauerAndTheYieldStress) {
  const double e0 = 2.1, hs = 3e7, n = 0.55, ec0 = 1.9, hs_core = 2e7, n_core = 0.7;
  const std::vector<double> sz = log_spaced(1e3, 1e8, 120);
  std::vector<double> e, ec;
  for (double s : sz) {
    e.push_back(e0 * std::exp(-std::pow(2 * s / hs, n)));
    ec.push_back(ec0 * std::exp(-std::pow(2 * s / hs_core, n_core)));
  }
  OedometerResults R = synthetic_results(sz, 0.5, 0.5, e, ec);
  R.weight_stress = 1e4;
  const LateralStresses L = fit_lateral_stresses(R, {});
  ASSERT_NEAR(L.k0, 0.5, 1e-12);
  const CompressionLaw C = fit_compression_law(R, {}, L);
  ASSERT_TRUE(C.available) << C.note;
  EXPECT_TRUE(C.overall.converged);
  EXPECT_TRUE(C.note.empty()) << C.note;
  EXPECT_EQ(C.points, std::size_t(std::count_if(sz.begin(), sz.end(), [](double s) { return s >= 1e4; })));
  EXPECT_NEAR(C.overall.hs, hs, 1e-6 * hs);  // exact data
  EXPECT_NEAR(C.overall.n, n, 1e-6 * n);
  EXPECT_NEAR(C.overall.e0, e0, 1e-6 * e0);
  EXPECT_NEAR(C.core.hs, hs_core, 1e-6 * hs_core);
  EXPECT_NEAR(C.core.n, n_core, 1e-6 * n_core);
  const double u_y = 0.5 * (3 - std::sqrt(5.0)), u_l = 0.5 * (3 + std::sqrt(5.0));
  EXPECT_NEAR(C.yield_sigma_z, hs * std::pow(u_y, 1 / n) / 2, 1e-5 * hs * std::pow(u_y, 1 / n) / 2);
  EXPECT_NEAR(C.limiting_sigma_z, hs * std::pow(u_l, 1 / n) / 2, 1e-5 * hs * std::pow(u_l, 1 / n) / 2);

  const std::vector<double> narrow = log_spaced(1e6, 5e6, 20);
  std::vector<double> en;
  for (double s : narrow) en.push_back(e0 * std::exp(-std::pow(2 * s / hs, n)));
  const OedometerResults Rn = synthetic_results(narrow, 0.5, 0.5, en, en);
  const CompressionLaw Cn = fit_compression_law(Rn, {}, fit_lateral_stresses(Rn, {}));
  EXPECT_FALSE(Cn.available);
  EXPECT_NE(Cn.note.find("too little to fit a compression law"), std::string::npos) << Cn.note;
  const OedometerResults R3 = synthetic_results({1e5, 1e6, 1e7}, 0.5, 0.5, {2, 1.9, 1.5}, {2, 1.9, 1.5});
  const CompressionLaw C3 = fit_compression_law(R3, {}, fit_lateral_stresses(R3, {}));
  EXPECT_FALSE(C3.available);
  EXPECT_NE(C3.note.find("fewer than 4 records"), std::string::npos) << C3.note;
}

namespace {
// 40 load steps with sigma_z = 10^(3 + k/10) Pa at the end of load step k; snapshots of all.
OedometerResults forty_load_steps() {
  OedometerResults R = synthetic_results({1e3, 2e3}, 0.5, 0.5, {2, 2}, {2, 2});
  for (long k = 0; k <= 40; ++k) R.snapshots.push_back(k);
  for (long k = 1; k <= 40; ++k) {
    R.steps.sigma_z.push_back(std::pow(10.0, 3 + k / 10.0));
    R.steps.void_ratio.push_back(2), R.steps.core_void_ratio.push_back(2), R.steps.broken_ratio.push_back(0);
  }
  return R;
}
// The load step nearest in lg to s on that curve, by its formula.
long step_of(double s) { return std::lround(10 * (std::log10(s) - 3)); }
}  // namespace

// Given stresses fall on the load step nearest in lg; given steps are taken as given (sorted); from
// a Bauer fit the points lie at (3p_s/h_s)^n = 0.02, 0.1, 0.382, 1, 2.618, and the last load step;
// without one evenly in lg sigma_z. Bad points are refused naming the option.
TEST(OedometerAnalysis, CharacteristicPointsByStepStressOrFit) {
  OedometerResults R = forty_load_steps();
  OedometerReportOptions o;
  const CompressionLaw none;
  const LateralStresses lateral = fit_lateral_stresses(R, {});
  o.stresses = {1e4, 3.2e5, 1e6};
  EXPECT_EQ(choose_points(R, o, none, lateral).steps, (std::vector<long>{10, 25, 30}));
  EXPECT_EQ(nearest_step_in_lg(R, 1.3e5), step_of(1.3e5));
  o.stresses = {1e12};
  EXPECT_NE(case_error_of([&] { choose_points(R, o, none, lateral); }).find("--points-stress 1e+12 Pa is outside"),
            std::string::npos);
  o.stresses = {};
  o.steps = {30, 5, 0};
  EXPECT_EQ(choose_points(R, o, none, lateral).steps, (std::vector<long>{0, 5, 30}));
  o.steps = {41};
  EXPECT_NE(case_error_of([&] { choose_points(R, o, none, lateral); }).find("load step 41 outside 0..40"), std::string::npos);
  o.steps = {5, 5};
  EXPECT_NE(case_error_of([&] { choose_points(R, o, none, lateral); }).find("given twice"), std::string::npos);
  R.snapshots.erase(std::find(R.snapshots.begin(), R.snapshots.end(), 7));
  o.steps = {7};
  EXPECT_NE(case_error_of([&] { choose_points(R, o, none, lateral); }).find("step_0007.h5: missing"), std::string::npos);
  R = forty_load_steps();
  o.steps = {};
  CompressionLaw C;
  C.available = true, C.overall.converged = true, C.overall.hs = 2e7, C.overall.n = 0.5;
  LateralStresses k0_half;
  k0_half.available = true, k0_half.k0 = 0.5;
  std::vector<long> expected;
  for (double u : {0.02, 0.1, 0.5 * (3 - std::sqrt(5.0)), 1.0, 0.5 * (3 + std::sqrt(5.0))}) {
    const long k = step_of(2e7 * u * u / 2);  // h_s u^(1/n) / (1 + 2 K0), K0 = 0.5
    if (k >= 1 && k <= 40) expected.push_back(k);
  }
  expected.push_back(40);
  std::sort(expected.begin(), expected.end());
  expected.erase(std::unique(expected.begin(), expected.end()), expected.end());
  EXPECT_EQ(choose_points(R, o, C, k0_half).steps, expected);
  // no fit: 5 stresses evenly in lg from the first to the last load step's, and the last
  std::vector<long> even;
  for (int i = 0; i < 5; ++i) even.push_back(step_of(std::pow(10.0, 3.1 + 3.9 * i / 5)));
  even.push_back(40);
  EXPECT_EQ(choose_points(R, o, none, lateral).steps, even);
}

namespace {
// Balls 0-1 bonded (grain A), 2-3 bonded (grain B), 4-5-6 a triangle with the bond 4-5 broken
// (a crack inside one cluster). Contacts: 0-1 bonded; 1-2 between clusters with force (3, 4, 0) N
// along x and y (normal 3 N along the x centre line, |F| 5 N); 4-5 inside a cluster with 2 N along
// their centre line; 3-4 between clusters touching without force.
OedometerSnapshot crafted_snapshot(double r) {
  OedometerSnapshot s;
  s.x = {{0, 0, 0}, {2 * r, 0, 0}, {4 * r, 0, 0}, {6 * r, 0, 0}, {10 * r, 0, 0}, {10 * r, 2 * r, 0}, {11 * r, r, 0}};
  s.r.assign(7, r);
  s.grain = {0, 0, 1, 1, 2, 2, 2};
  s.bond_first = {0, 2, 4, 4, 5}, s.bond_second = {1, 3, 5, 6, 6};
  s.bond_intact = {true, true, false, true, true};
  s.contact_first = {0, 1, 4, 3}, s.contact_second = {1, 2, 5, 4};
  s.contact_bonded = {true, false, false, false};
  s.force = {{9, 9, 9}, {3, 4, 0}, {0, -2, 0}, {0, 0, 0}};
  return s;
}
}  // namespace

TEST(OedometerAnalysis, OnePointSplitsContactsByCluster) {
  const double r = 0.1e-3;
  const PointAnalysis p = analyse_snapshot(crafted_snapshot(r));
  EXPECT_EQ(p.micrograins, 7u);
  EXPECT_EQ(p.clusters, 3u);
  EXPECT_EQ(p.bonded_contacts, 1u);
  EXPECT_EQ(p.f_inter, (std::vector<double>{3.0}));
  EXPECT_EQ(p.f_intra, (std::vector<double>{2.0}));
  ASSERT_EQ(p.f_magnitude.size(), 2u);
  EXPECT_NEAR(p.f_magnitude[0], 5.0, 1e-15);
  EXPECT_NEAR(p.f_magnitude[1], 2.0, 1e-15);
  // GSD: two clusters of 2 balls (D of Eq. 9 = (4r 2r 2r)^(1/3)) and one of 3: 4/7 of the mass in the pairs
  const double v = 4.0 / 3.0 * M_PI * r * r * r;
  ASSERT_EQ(p.sizes.volume.size(), 3u);
  EXPECT_NEAR(p.sizes.volume[0] + p.sizes.volume[1] + p.sizes.volume[2], 7 * v, 1e-9 * v);
  ASSERT_GE(p.gsd_eq9.size.size(), 2u);
  EXPECT_NEAR(p.gsd_eq9.size[0], 2 * r * std::cbrt(2.0), 1e-15);
  EXPECT_NEAR(p.gsd_eq9.passing_percent[0], 100.0 * 4 / 7, 1e-9);
  EXPECT_DOUBLE_EQ(p.gsd_eq9.passing_percent.back(), 100.0);
}

// Every micrograin on its own: diameters 1.5 mm (two) and 3 mm (two): 1/9 of the mass in the fine
// fraction [1, 2) mm, 8/9 in [2, 4) mm: A = 8/9, B = -(x ln x + y ln y) / ln 2 / ln 2 (base-2
// entropy over ln N, N = 2 fractions).
TEST(OedometerAnalysis, LimitingGsdOfSingleMicrograins) {
  OedometerSnapshot s;
  s.r = {0.75e-3, 1.5e-3, 0.75e-3, 1.5e-3};
  GradingEntropy H;
  const GradingCurve g = limiting_gsd(s, &H);
  ASSERT_EQ(g.size.size(), 2u);
  EXPECT_DOUBLE_EQ(g.size[0], 1.5e-3);
  EXPECT_NEAR(g.passing_percent[0], 100.0 / 9, 1e-12);
  EXPECT_DOUBLE_EQ(g.passing_percent[1], 100.0);
  EXPECT_NEAR(H.A, 8.0 / 9, 1e-12);
  const double dS = -(1.0 / 9 * std::log2(1.0 / 9) + 8.0 / 9 * std::log2(8.0 / 9));
  EXPECT_NEAR(H.delta_S, dS, 1e-12);
  EXPECT_NEAR(H.B, dS / std::log(2.0), 1e-12);
}

// Common bins: whole decades around every force of the points and of the initial state (0.003 N to
// 40 N: 1e-3 .. 100 N, 5 decades of `per_decade` bins); each histogram counts its point's forces; two
// points with the same forces have KS distance 0, and a point whose forces are all far above its
// mode against one whose forces sit at its mode have a positive one.
TEST(OedometerAnalysis, ForceHistogramsOnCommonBins) {
  PointAnalysis initial, a, b, c;
  initial.f_inter = {0.003};
  a.f_inter = {1.2, 1.3, 1.4, 25}, a.f_intra = {1.25}, a.f_magnitude = {1.3, 1.4, 1.5, 26, 1.3};
  b = a;
  c.f_inter = {0.5, 0.51, 0.52, 40}, c.f_magnitude = c.f_inter;
  std::vector<PointAnalysis> pts = {a, b, c};
  const ForceHistograms H = compare_histograms(pts, 4, initial);
  EXPECT_DOUBLE_EQ(H.lo, 1e-3);
  EXPECT_DOUBLE_EQ(H.hi, 100.0);
  EXPECT_EQ(H.bins, 20);
  EXPECT_EQ(pts[0].h_all.samples, 5u);
  EXPECT_EQ(pts[0].h_inter.samples, 4u);
  EXPECT_EQ(pts[0].h_intra.samples, 1u);
  EXPECT_EQ(pts[0].h_all.counts.size(), 20u);
  // the mode: the bin [10^0, 10^0.25) N holding the four forces 1.2 .. 1.4 N, at its centre in lg
  EXPECT_NEAR(pts[0].h_all.mode, std::pow(10.0, 0.125), 1e-12);
  EXPECT_DOUBLE_EQ(H.ks[0][1], 0.0);
  EXPECT_DOUBLE_EQ(H.ks[0][0], 0.0);
  EXPECT_EQ(H.ks[0][2], H.ks[2][0]);
  EXPECT_GT(H.ks_max, 0.0);
}

// The volume-weighted centroid of a grain of a ball r at the origin and a ball 2r at (3r, 0, 0):
// x = 8 r³ 3r / 9 r³ = 8r/3; its volume 4/3 pi 9 r³. A negative grain index is refused.
TEST(OedometerAnalysis, GrainCentroidsAreVolumeWeighted) {
  const double r = 0.2e-3;
  OedometerSnapshot s;
  s.x = {{0, 0, 0}, {3 * r, 0, 0}, {1, 2, 3}};
  s.r = {r, 2 * r, r};
  s.grain = {0, 0, 1};
  std::vector<double> v;
  const std::vector<Vec3> c = grain_centroids(s, "snap.h5", &v);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_NEAR(c[0].x, 8 * r / 3, 1e-15);
  EXPECT_NEAR(c[0].y, 0.0, 1e-18);
  EXPECT_NEAR(v[0], 4.0 / 3.0 * M_PI * 9 * r * r * r, 1e-24);
  EXPECT_NEAR(c[1].z, 3.0, 1e-15);
  s.grain[2] = -1;
  EXPECT_EQ(case_error_of([&] { grain_centroids(s, "snap.h5", &v); }), "snap.h5: /particles/grain holds a negative grain index");
}

// A results folder as the run leaves it: records.h5 with the case text, snapshots/step_NNNN.h5. The
// reader takes the name, box side, density and gravity from the case text and the weight stress
// rho g h0 / (1 + e0) from the first record; it lists the snapshots present and refuses a folder
// without the one of load step 0 or a case without a density.
TEST(OedometerAnalysis, ResultsFolderReadWithTheCaseItCarries) {
  crushlab_test::ScratchDir d("test_oedometer_results");
  OedometerRecords r;
  for (int k = 0; k < kColumns; ++k) r.col[k] = {1.0, 1.0, 1.0};
  r.col[kHeight] = {8e-3, 7e-3, 6e-3};
  r.col[kVoidRatio] = {1.5, 1.2, 1.0};
  OedometerLoadSteps steps;
  steps.sigma_z = {1e5, 2e5}, steps.void_ratio = {1.2, 1.0}, steps.core_void_ratio = {1.1, 0.9}, steps.broken_ratio = {0, 0};
  auto write = [&](const std::string& case_text) {
    Hdf5File h5((d.path / "records.h5").string());
    h5.attribute("/", "crushlab_case", case_text);
    write_records_h5(h5, r);
    write_load_steps_h5(h5, steps);
    h5.close();
  };
  write("name = \"specimen\"\n[box]\nside = 5e-3\n[material]\ndensity = 2500.0\n[sedimentation]\ngravity = 10.0\n");
  const std::string dir = d.path.string();
  EXPECT_EQ(case_error_of([&] { read_results(dir); }),
            dir + "/snapshots/step_0000.h5: missing (the specimen before loading)");
  std::filesystem::create_directories(d.path / "snapshots");
  for (const char* f : {"step_0000.h5", "step_0002.h5"}) std::ofstream(d.path / "snapshots" / f) << "";
  const OedometerResults R = read_results(dir);
  EXPECT_EQ(R.name, "specimen");
  EXPECT_EQ(R.side, 5e-3);
  EXPECT_EQ(R.n, 3u);
  EXPECT_EQ(R.load_steps(), 2);
  EXPECT_EQ(R.snapshots, (std::vector<long>{0, 2}));
  EXPECT_TRUE(R.has_snapshot(2));
  EXPECT_FALSE(R.has_snapshot(1));
  EXPECT_NEAR(R.weight_stress, 2500 * 10.0 * 8e-3 / 2.5, 1e-12);
  write("[box]\nside = 5e-3\n");
  EXPECT_EQ(case_error_of([&] { read_results(dir); }),
            dir + "/records.h5: material.density of the case is missing or not positive");
  EXPECT_EQ(case_error_of([&] { read_results(dir + "/nowhere"); }),
            dir + "/nowhere: no such folder (expected the results folder of crushlab oedometer)");
}
