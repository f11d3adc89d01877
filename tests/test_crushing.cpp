// Single-grain crushing tests (report §3.1): the validity logic on crafted force curves, case
// validation, and a short series of the 2 mm grain end to end, checked for physics invariants
// (not frozen numbers): peak force positive, broken-bond ratio monotone and starting at 0,
// platen forces equal before the peak (quasi-static loading), energy ledger closed, fragments
// partition the grain, results identical whatever the number of workers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numeric>

#include <unistd.h>

#include "crush/crush_validity.hpp"
#include "crush/crush_series.hpp"
#include "crush/single_grain_crush.hpp"
#include "crush/size_effect_report.hpp"
#include "io/case_error.hpp"
#include "crush/crush_checkpoint.hpp"
#include "crush/crush_case.hpp"
#include "engine/simulation.hpp"
#include "setup/love_weber.hpp"

namespace crushlab {
namespace {
namespace fs = std::filesystem;

const std::string kCases = std::string(CRUSHLAB_SOURCE_DIR) + "/tests/cases_crush/";

// tests/cases_crush/short_2mm.toml compressed to max_strain only.
CrushCase short_2mm_to(double max_strain) {
  CrushCase c = read_crush_case(kCases + "short_2mm.toml");
  c.test.max_strain = max_strain;
  return c;
}

// A crafted curve on strains k/2000, k = 0..100: linear rise to the peak at sample kp, then a
// drop to `residual` x peak; broken ratio from b0 to `before` at the peak, `after` beyond it.
struct Curve {
  std::vector<double> strain, force, broken;
};
Curve crafted(double peak, int kp, double residual, double before, double after, double b0 = 0.0) {
  Curve c;
  for (int k = 0; k <= 100; ++k) {
    c.strain.push_back(k / 2000.0);
    c.force.push_back(k <= kp ? peak * k / kp : peak * residual);
    c.broken.push_back(k <= kp ? b0 + (before - b0) * k / kp : after);
  }
  return c;
}

TEST(CrushValidity, TypicalBrittleCurveIsValid) {
  const Curve c = crafted(300, 26, 0.2, 0.01, 0.08);
  const auto j = judge_crush_curve(c.strain, c.force, c.broken, 0.5, 0.02, 0.25);
  EXPECT_TRUE(j.valid) << j.reason;
  EXPECT_DOUBLE_EQ(j.peak_force, 300);
  EXPECT_EQ(j.peak_strain, 26 / 2000.0);
  EXPECT_NEAR(j.drop, 0.8, 1e-12);
  // breakage counted from the sample before the force first reached 5% of the peak (k = 1)
  EXPECT_NEAR(j.break_jump, (0.08 - 0.01) / (0.08 - 0.01 / 26), 1e-12);
}

TEST(CrushValidity, BreakageIsCountedFromTheStartOfLoading) {
  // Depleted bonds that break on release (before the platen force reaches 5% of the peak) are
  // not caused by the load: 25% of the bonds break in the first two samples at zero force, then
  // the typical brittle curve follows (1% more before the peak, 7% in the drop). Counted from
  // zero, only 0.07 / 0.33 = 21% of the breakage would fall in the drop (rejected).
  Curve c = crafted(300, 26, 0.2, 0.01, 0.08);
  for (std::size_t k = 0; k < c.force.size(); ++k) {
    if (k >= 1) c.broken[k] += 0.25;
    if (k <= 2) c.force[k] = 0.0;
  }
  auto j = judge_crush_curve(c.strain, c.force, c.broken, 0.5, 0.02, 0.25);
  EXPECT_TRUE(j.valid) << j.reason;
  const double before = 0.25 + 0.01 * 2 / 26.0;  // at the sample before the force reached 5% (k = 2)
  EXPECT_NEAR(j.broken_before_load, before, 1e-12);
  EXPECT_NEAR(j.broken_at_drop, 0.08 + 0.25 - before, 1e-12);
  EXPECT_NEAR(j.break_jump, 0.07 / (0.08 + 0.25 - before), 1e-12);
  // The same 25% breaking while the force rises (from 46% of the peak on) precede the peak.
  c = crafted(300, 26, 0.2, 0.01, 0.08);
  for (std::size_t k = 0; k < c.force.size(); ++k)
    if (k >= 12) c.broken[k] += 0.25;
  j = judge_crush_curve(c.strain, c.force, c.broken, 0.5, 0.02, 0.25);
  EXPECT_FALSE(j.valid);
  EXPECT_NE(j.reason.find("do not follow"), std::string::npos) << j.reason;
}

TEST(CrushValidity, EachCriterionRejectsWithItsReason) {
  auto judge = [](const Curve& c) { return judge_crush_curve(c.strain, c.force, c.broken, 0.5, 0.02, 0.25); };
  // no post-peak drop: force falls only to 70%
  auto j = judge(crafted(300, 26, 0.7, 0.01, 0.08));
  EXPECT_FALSE(j.valid);
  EXPECT_NE(j.reason.find("no prominent post-peak drop"), std::string::npos) << j.reason;
  // force still rising at the end
  j = judge(crafted(300, 100, 0.2, 0.01, 0.08));
  EXPECT_FALSE(j.valid);
  EXPECT_NE(j.reason.find("still rises"), std::string::npos) << j.reason;
  // bonds broken before loading
  j = judge(crafted(300, 26, 0.2, 0.01, 0.08, 0.005));
  EXPECT_FALSE(j.valid);
  EXPECT_NE(j.reason.find("before loading"), std::string::npos) << j.reason;
  // a drop with hardly any breakage (asperity loss or slip)
  j = judge(crafted(300, 26, 0.2, 0.001, 0.005));
  EXPECT_FALSE(j.valid);
  EXPECT_NE(j.reason.find("no fracture"), std::string::npos) << j.reason;
  // breakage precedes the force: 90% of the bonds were broken before the peak
  j = judge(crafted(300, 26, 0.2, 0.09, 0.10));
  EXPECT_FALSE(j.valid);
  EXPECT_NE(j.reason.find("do not follow"), std::string::npos) << j.reason;
  // no force at all
  Curve z = crafted(300, 26, 0.2, 0.01, 0.08);
  std::fill(z.force.begin(), z.force.end(), 0.0);
  j = judge(z);
  EXPECT_FALSE(j.valid);
  EXPECT_NE(j.reason.find("no compressive force"), std::string::npos) << j.reason;
}

TEST(CrushCase, BadCasesNameFileAndKey) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"bad_max_strain.toml", "compression.max_strain"},
      {"bad_unknown_key.toml", "colour"},
      {"bad_grain_path.toml", "grain.path"},
      {"bad_variation.toml", "depleted_fraction"},
  };
  for (const auto& [file, key] : bad) {
    try {
      read_crush_case(kCases + file);
      ADD_FAILURE() << file << " was accepted";
    } catch (const CaseError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(file), std::string::npos) << m;
      EXPECT_NE(m.find(key), std::string::npos) << m;
    }
  }
}

// Step 1's two readings (crush_case.hpp InitialRotation), against their analytic distributions of
// the loading axis a = R0^T e_z in the grain's frame, over 20000 draws:
// - the report's Rz(alpha0) Rx(beta0): a = (0, sin beta0, cos beta0) exactly (one great circle);
// - "uniform": a uniform on the unit sphere, so each component has mean 0 and mean square 1/3
//   (standard error of the mean square sqrt(4/45 / n) = 0.0021; tolerance 0.01, ~5 sigma), and
//   the fraction of axes within 30 degrees of a fixed axis (either way) is 1 - cos 30 = 0.134 (taken
//   for the grain's x axis, which the report's reading never reaches; binomial sigma 0.0024).
TEST(CrushTest, InitialRotationReadings) {
  const int n = 20000;
  Rng rng(7);
  double sq[3] = {0, 0, 0}, mean[3] = {0, 0, 0}, near_x = 0, report_off_plane = 0;
  for (int i = 0; i < n; ++i) {
    CrushTestResult r;
    draw_initial_rotation(InitialRotation::kZThenRotatedX, rng, r);
    EXPECT_EQ(r.gamma0, 0.0);
    const Vec3 a = initial_load_axis(r);
    report_off_plane = std::max(report_off_plane, std::abs(a.x));
    ASSERT_NEAR(a.y, std::sin(r.beta0), 1e-12);
    ASSERT_NEAR(a.z, std::cos(r.beta0), 1e-12);
    CrushTestResult u;
    draw_initial_rotation(InitialRotation::kUniform, rng, u);
    const Vec3 b = initial_load_axis(u);
    ASSERT_NEAR(norm(b), 1.0, 1e-12);
    const double c[3] = {b.x, b.y, b.z};
    for (int k = 0; k < 3; ++k) mean[k] += c[k] / n, sq[k] += c[k] * c[k] / n;
    near_x += (std::abs(b.x) >= std::cos(M_PI / 6) ? 1.0 : 0.0) / n;  // the two caps about +x and -x
  }
  EXPECT_LT(report_off_plane, 1e-12) << "the report's reading leaves the grain's y-z plane";
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(mean[k], 0.0, 0.02) << "component " << k;  // standard error 0.0041
    EXPECT_NEAR(sq[k], 1.0 / 3.0, 0.01) << "component " << k;
  }
  EXPECT_NEAR(near_x, 1 - std::cos(M_PI / 6), 0.012);
}

TEST(CrushTest, SeedsAreDistinctAndReproducible) {
  EXPECT_EQ(crush_test_seed(7, 3), crush_test_seed(7, 3));
  EXPECT_NE(crush_test_seed(7, 3), crush_test_seed(7, 4));
  EXPECT_NE(crush_test_seed(7, 3), crush_test_seed(8, 3));
}

TEST(CrushSeries, ShortSeriesOfThe2mmGrainEndToEnd) {
  const CrushCase c = read_crush_case(kCases + "short_2mm.toml");
  const std::string dir = (fs::temp_directory_path() / ("crushlab_test_crush_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  CrushOptions o;
  o.output = dir;
  o.workers = 2;
  o.progress = false;
  const CrushSeriesResult s = run_crush_series(c, o);
  ASSERT_EQ(s.tests.size(), 3u);
  for (const CrushTestResult& r : s.tests) {
    SCOPED_TRACE("test " + std::to_string(r.index));
    ASSERT_TRUE(r.error.empty()) << r.error;
    EXPECT_TRUE(r.drop_settled);
    EXPECT_GT(r.peak_force, 0.0);
    EXPECT_GT(r.peak_strain, 0.0);
    EXPECT_LE(r.peak_strain, c.test.max_strain * (1 + 1e-3));  // the last step may overshoot a little
    EXPECT_NEAR(r.strength, r.peak_force / (c.test.grain_diameter * c.test.grain_diameter), 1e-9 * r.strength);
    EXPECT_LE(std::abs(r.alpha0), M_PI);
    EXPECT_LE(std::abs(r.beta0), M_PI);
    EXPECT_GE(r.beta, 0.0);
    EXPECT_LE(r.beta, M_PI);
    EXPECT_NEAR(norm(r.load_axis_in_grain), 1.0, 1e-12);
    const CrushRecord& q = r.record;
    ASSERT_GT(q.strain.size(), 100u);
    EXPECT_EQ(q.broken[0], 0.0);  // the clump drop breaks nothing
    for (std::size_t k = 1; k < q.broken.size(); ++k) ASSERT_GE(q.broken[k], q.broken[k - 1]);
    EXPECT_NEAR(q.broken.back(), double(r.broken_tension + r.broken_shear) / r.bonds, 1e-12);
    // where the breakage starts: every bond broken at the end has a break strain (the release's
    // -1, else a sampled strain in [0, the last sample]), the intact ones none; the midpoints lie
    // between the platens, at most half their gap from the nearer one (the grain is up to ~1.1 D
    // tall with its protruding surface micrograins: 0.6 D)
    ASSERT_EQ(r.bond_break_strain.size(), std::size_t(r.bonds));
    ASSERT_EQ(r.bond_platen_distance.size(), std::size_t(r.bonds));
    long broken_seen = 0;
    for (std::size_t b = 0; b < r.bond_break_strain.size(); ++b) {
      const double e = r.bond_break_strain[b];
      EXPECT_EQ(std::isnan(e), r.bond_state[b] == 0) << "bond " << b;
      if (!std::isnan(e)) {
        ++broken_seen;
        EXPECT_TRUE(e == -1.0 || (e >= 0 && e <= q.strain.back() + 1e-12)) << "bond " << b << ": " << e;
      }
      EXPECT_GT(r.bond_platen_distance[b], 0.0);
      EXPECT_LE(r.bond_platen_distance[b], 0.6);
    }
    EXPECT_EQ(broken_seen, r.broken_tension + r.broken_shear);
    // quasi-static loading (report §3.2, Fig. 9): before the first bond breaks (breakage is a
    // dynamic event), top and bottom platen forces agree, |F_top - F_bottom| / F_top < 2%
    // wherever F_top > 10% of the peak
    long checked = 0;
    for (std::size_t k = 0; k < q.strain.size() && q.broken[k] == 0.0; ++k)
      if (q.force_top[k] > 0.1 * r.peak_force) {
        ASSERT_LT(std::abs(q.force_difference[k]), 0.02) << "strain " << q.strain[k];
        ++checked;
      }
    EXPECT_GT(checked, 0);
    // the energy ledger closes (1%)
    EXPECT_LT(std::abs(r.energy_relative_error), 0.01);
    // fragments partition the grain
    EXPECT_EQ(std::accumulate(r.fragment_sizes.begin(), r.fragment_sizes.end(), 0L), r.micrograins);
    EXPECT_TRUE(std::is_sorted(r.fragment_sizes.rbegin(), r.fragment_sizes.rend()));
  }
  // results whatever the number of workers: a test re-run alone gives the same numbers
  const CrushTestResult again = run_crushing_test(c.test, 2, crush_test_seed(c.seed, 2));
  EXPECT_EQ(again.peak_force, s.tests[2].peak_force);
  EXPECT_EQ(again.record.force_top, s.tests[2].record.force_top);
  EXPECT_EQ(again.alpha, s.tests[2].alpha);
  // outputs
  for (const char* f : {"results.h5", "tests.csv", "summary.json", "force_strain.svg"})
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  std::ifstream csv(dir + "/tests.csv");
  long lines = 0;
  for (std::string l; std::getline(csv, l);) ++lines;
  EXPECT_EQ(lines, 4);
  // never overwritten silently
  EXPECT_THROW(run_crush_series(c, o), CaseError);
  fs::remove_all(dir);
}

TEST(CrushCase, EveryCommittedSeriesCaseIsValid) {
  long n = 0;
  for (const auto& e : fs::directory_iterator(std::string(CRUSHLAB_SOURCE_DIR) + "/cases/crush")) {
    if (e.path().extension() != ".toml") continue;
    SCOPED_TRACE(e.path().string());
    const CrushCase c = read_crush_case(e.path().string());
    EXPECT_GT(c.test.grain.radii.size(), 10u);
    EXPECT_GT(c.test.grain_diameter, 1e-3);
    ++n;
  }
  EXPECT_GE(n, 10);  // the report's other series are variants of cases/studies/ (test_studies checks them)
}

// Report §3.2 (Figs. 7-9): the contact and bond laws are rate independent, so a 5x slower
// platen and a ~4x smaller time step give the same force-strain curve up to the peak. Checked on
// one 2 mm test (same seed: same orientation and bonds): before the first bond breaks the forces
// agree within 2% (where F > 10% of the peak), and the peak forces within 5%.
TEST(CrushTest, RateAndTimeStepIndependentUpToThePeak) {
  const CrushCase c = short_2mm_to(0.012);
  const std::uint64_t seed = crush_test_seed(c.seed, 0);
  const CrushTestResult ref = run_crushing_test(c.test, 0, seed);
  ASSERT_TRUE(ref.error.empty()) << ref.error;
  ASSERT_TRUE(ref.judgement.valid) << ref.judgement.reason;  // this seed crushes at ~0.8% strain
  CrushTestSpec slow = c.test;
  slow.platen_velocity /= 5;
  CrushTestSpec fine = c.test;
  fine.time_step.automatic = false;
  fine.time_step.fixed = 0.25 * ref.time_step_min;
  for (const CrushTestSpec* v : {&slow, &fine}) {
    const CrushTestResult r = run_crushing_test(*v, 0, seed);
    SCOPED_TRACE(v == &slow ? "slow platen" : "small time step");
    ASSERT_TRUE(r.error.empty()) << r.error;
    EXPECT_EQ(r.alpha, ref.alpha);  // the drop does not depend on the compression settings
    long compared = 0;
    for (std::size_t k = 0; k < ref.record.strain.size() && k < r.record.strain.size(); ++k) {
      if (ref.record.broken[k] > 0) break;
      ASSERT_NEAR(r.record.strain[k], ref.record.strain[k], 1e-6);
      if (ref.record.force_top[k] < 0.1 * ref.peak_force) continue;
      EXPECT_NEAR(r.record.force_top[k], ref.record.force_top[k], 0.02 * ref.record.force_top[k]) << "strain " << ref.record.strain[k];
      ++compared;
    }
    EXPECT_GT(compared, 5);
    EXPECT_NEAR(r.peak_force, ref.peak_force, 0.05 * ref.peak_force);
  }
}

// The sample observer (the bridge's replay of a test to its half-peak record): it sees exactly the
// recorded samples — the same strain and platen force as the full run, bit for bit — and ending
// the test at a sample leaves the record up to it. There, the Love–Weber moments of all
// micrograins add up to the external moment: sum_i M_i = sum_ext x_c (x) f_c - sum_i x_i (x) F_i,
// the internal pair forces acting at one point cancel, and F_i (inertia, gravity) is small in this
// quasi-static test; zz: -F_top z_top + F_bottom z_base within 2% of F_top (z_top - z_base).
TEST(CrushTest, SampleObserverSeesTheRecordAndCanEndTheTest) {
  const CrushCase c = short_2mm_to(0.012);
  const std::uint64_t seed = crush_test_seed(c.seed, 0);
  const CrushTestResult ref = run_crushing_test(c.test, 0, seed);
  ASSERT_TRUE(ref.error.empty()) << ref.error;
  const double stop_at = ref.contacts_at_half_peak.strain;
  ASSERT_GT(stop_at, 0.0);
  std::vector<double> strain, force;
  double mzz = 0, external = 0, lever = 0;
  const CrushSampleObserver observe = [&](const Simulation& sim, double e, const Vec3&) {
    strain.push_back(e);
    const CrushPlatens P = crush_platens(sim);
    const Wall &top = sim.wall(P.top), &base = sim.wall(P.base);
    force.push_back(-dot(top.force, top.normal));
    if (e < stop_at) return false;
    for (const Sym3& m : love_weber_moments(sim)) mzz += m.zz;
    const double fb = -dot(base.force, base.normal);
    external = -force.back() * top.point.z + fb * base.point.z;
    lever = force.back() * (top.point.z - base.point.z);
    return true;
  };
  const CrushTestResult r = run_crushing_test(c.test, 0, seed, observe);
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.record.strain.size(), strain.size());
  ASSERT_LT(strain.size(), ref.record.strain.size());
  for (std::size_t k = 0; k < strain.size(); ++k) {
    ASSERT_EQ(strain[k], ref.record.strain[k]) << k;
    ASSERT_EQ(force[k], ref.record.force_top[k]) << k;
  }
  EXPECT_EQ(strain.back(), stop_at);
  EXPECT_EQ(force.back(), ref.contacts_at_half_peak.force_top);
  ASSERT_GT(lever, 0.0);
  EXPECT_NEAR(mzz, external, 0.02 * lever);
  EXPECT_LT(mzz, 0.0);  // compression
}

// The size-effect command reads tests.csv folders: two series whose valid forces lie exactly on
// Weibull lines with sigma0 = 20 MPa (D = 2 mm) and 10 MPa (D = 4 mm) give b = log(1/2)/log(2) = -1.
TEST(SizeEffect, ReadsSeriesFoldersAndFitsTheExponent) {
  const std::string root = (fs::temp_directory_path() / ("crushlab_test_size_" + std::to_string(::getpid()))).string();
  fs::remove_all(root);
  const double m = 4.0;
  std::vector<std::string> dirs;
  for (const auto& [D, sigma0] : std::vector<std::pair<double, double>>{{2e-3, 20e6}, {4e-3, 10e6}}) {
    const std::string d = root + "/D" + std::to_string(int(D * 1e3 + 0.5));
    fs::create_directories(d);
    std::ofstream f(d + "/tests.csv");
    f << "test,peak_force_N,strength_Pa,valid,reason\n";
    const int n = 20;
    for (int i = 1; i <= n; ++i) {  // P_s(i) = 1 - i/(n+1) exactly on F = F0 (ln(1/P_s))^(1/m)
      const double F = sigma0 * D * D * std::pow(std::log(1.0 / (1.0 - double(i) / (n + 1))), 1.0 / m);
      f << i << "," << std::setprecision(17) << F << "," << F / (D * D) << ",1,\"valid\"\n";
    }
    f << "99,1.0," << 1.0 / (D * D) << ",0,\"no prominent post-peak drop, say\"\n";  // rejected: not fitted
    dirs.push_back(d);
  }
  const SeriesTable t = read_series_table(dirs[1]);
  EXPECT_NEAR(t.diameter, 4e-3, 1e-15);
  EXPECT_EQ(t.valid_forces.size(), 20u);
  EXPECT_EQ(t.tests, 21);
  run_size_effect(dirs, root + "/out", false);
  std::ifstream js(root + "/out/summary.json");
  const std::string text((std::istreambuf_iterator<char>(js)), std::istreambuf_iterator<char>());
  const auto pos = text.find("\"b\": ");
  ASSERT_NE(pos, std::string::npos) << text;
  EXPECT_NEAR(std::stod(text.substr(pos + 5)), -1.0, 1e-9);
  EXPECT_TRUE(fs::exists(root + "/out/size_effect.svg"));
  EXPECT_THROW(run_size_effect(dirs, root + "/out", false), CaseError);  // never overwritten silently
  EXPECT_THROW(read_series_table(root + "/nothing"), CaseError);
  // issue 30: a file cut inside a quoted field (its row has the header's field count) is refused
  {
    std::ofstream f(dirs[0] + "/tests.csv", std::ios::app);
    f << "100,1.0," << 1.0 / (2e-3 * 2e-3) << ",1,\"val";
  }
  try {
    read_series_table(dirs[0]);
    ADD_FAILURE() << "a row cut inside its quoted field was read";
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("line 23: a quoted field does not end"), std::string::npos) << e.what();
  }
  fs::remove_all(root);
}

// An interrupted series resumes from its checkpoints: a finished test is loaded (marked by a
// wall time no run can have), the missing one is run, the checkpoint folder goes when complete.
TEST(CrushSeries, ResumesFromCheckpointsOfFinishedTests) {
  const CrushCase c = read_crush_case(kCases + "short_2mm.toml");
  const std::string dir = (fs::temp_directory_path() / ("crushlab_test_resume_" + std::to_string(::getpid()))).string();
  const std::string ck = dir + ".checkpoint";
  fs::remove_all(dir);
  fs::remove_all(ck);
  CrushTestResult r0 = run_crushing_test(c.test, 0, crush_test_seed(c.seed, 0));
  r0.wall_seconds = 12345.0;
  fs::create_directories(ck);
  std::ofstream(ck + "/case.toml") << c.text;
  write_test_checkpoint(ck + "/test_0000.bin", r0);
  // the round trip keeps every number
  const CrushTestResult back = read_test_checkpoint(ck + "/test_0000.bin");
  EXPECT_EQ(back.record.force_top, r0.record.force_top);
  EXPECT_EQ(back.record.energy_residual, r0.record.energy_residual);
  EXPECT_EQ(back.final_position.size(), r0.final_position.size());
  EXPECT_EQ(back.bond_state, r0.bond_state);
  EXPECT_EQ(back.judgement.reason, r0.judgement.reason);
  EXPECT_EQ(back.alpha, r0.alpha);
  EXPECT_EQ(back.fragment_sizes, r0.fragment_sizes);
  // a truncated checkpoint is recognised
  {
    std::ifstream in(ck + "/test_0000.bin", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(ck + "/broken.bin", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    EXPECT_THROW(read_test_checkpoint(ck + "/broken.bin"), std::runtime_error);
    fs::remove(ck + "/broken.bin");
  }
  CrushOptions o;
  o.output = dir;
  o.tests = 2;
  o.workers = 1;
  o.progress = false;
  EXPECT_THROW(run_crush_series(c, o), CaseError);  // not without --resume
  o.resume = true;
  const CrushSeriesResult s = run_crush_series(c, o);
  ASSERT_EQ(s.tests.size(), 2u);
  EXPECT_EQ(s.tests[0].wall_seconds, 12345.0);  // loaded, not re-run
  EXPECT_EQ(s.tests[0].record.force_top, r0.record.force_top);
  EXPECT_NE(s.tests[1].wall_seconds, 12345.0);
  EXPECT_GT(s.tests[1].peak_force, 0.0);
  EXPECT_FALSE(fs::exists(ck));
  EXPECT_TRUE(fs::exists(dir + "/tests.csv"));
  // the summary's performance: this run's part, and the whole series (the loaded test included)
  EXPECT_EQ(s.tests_loaded, 1);
  std::ifstream in(dir + "/summary.json");
  const std::string summary((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(summary.find("\"tests_loaded_from_checkpoint\": 1"), std::string::npos) << summary;
  const std::size_t at = summary.find("\"test_time_all_tests_s\": ");
  ASSERT_NE(at, std::string::npos) << summary;
  EXPECT_NEAR(std::stod(summary.substr(at + 25)), 12345.0 + s.tests[1].wall_seconds, 1e-6 * 12345.0);
  const std::size_t ps = summary.find("\"particle_steps_all_tests\": ");
  ASSERT_NE(ps, std::string::npos);
  EXPECT_NEAR(std::stod(summary.substr(ps + 28)), r0.particle_steps + s.tests[1].particle_steps, 1e-9 * r0.particle_steps);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace crushlab
