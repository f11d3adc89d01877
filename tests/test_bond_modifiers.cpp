// Bond property modifiers (report §3.4): statistics of the modified strengths against the
// requested distributions, with tolerances from the sampling error of 200,000 bonds, and
// reproducibility from the seed. The fracture-energy stiffness is checked by the energy balance
// it is defined by (a bond pulled to failure stores Gamma x 2A).
#include <gtest/gtest.h>

#include <cmath>

#include "bonds/bond_modifiers.hpp"
#include "engine/simulation.hpp"

namespace crushlab {
namespace {

constexpr std::size_t kBonds = 200000;
constexpr double kMean = 465e6;

BondStore make_store() {
  Particles p;
  for (int i = 0; i < 2; ++i) p.add_sphere({2e-3 * i, 0, 0}, 1e-3, 2650, 0);
  BondProperties props;
  props.normal_stiffness = props.shear_stiffness = 4.75e14;
  props.tensile_strength = props.shear_strength = kMean;
  BondStore b;
  for (std::size_t k = 0; k < kBonds; ++k) b.add(p, 0, 1, props);
  return b;
}

struct Stats {
  double mean = 0, sd = 0, min = 1e300;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  for (double x : v) s.mean += x, s.min = std::min(s.min, x);
  s.mean /= v.size();
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(s.sd / (v.size() - 1));
  return s;
}

TEST(BondModifiers, NormalDistributionWithLowerCut) {
  for (double cv : {0.10, 0.25, 0.50}) {
    BondStore b = make_store();
    randomize_strength_normal(b, cv, 11);
    const Stats s = stats(b.sigma_c);
    // the cut at 0.05 mean only matters for v = 0.5 (P(z < -1.9) = 2.9%): compare with the
    // moments of the censored normal, computed by quadrature
    double m1 = 0, m2 = 0;
    const int nq = 200000;
    for (int q = 0; q < nq; ++q) {
      const double z = -8.0 + 16.0 * (q + 0.5) / nq, w = std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI) * 16.0 / nq;
      const double f = std::max(0.05, 1.0 + cv * z);
      m1 += w * f;
      m2 += w * f * f;
    }
    const double mean = kMean * m1, sd = kMean * std::sqrt(m2 - m1 * m1);
    const double se = sd / std::sqrt(double(kBonds));
    EXPECT_NEAR(s.mean, mean, 5 * se) << "v = " << cv;
    EXPECT_NEAR(s.sd, sd, 0.01 * sd) << "v = " << cv;  // s.e. of s ~ sd/sqrt(2n) = 0.16%
    EXPECT_GE(s.min, 0.05 * kMean * (1 - 1e-12));
    EXPECT_EQ(b.sigma_c, b.tau_c);
  }
}

// The two readings the report leaves open (bond_modifiers.hpp), at v = 0.5: redraw gives the
// truncated normal (no value at the cut, mean 1 + v phi(a) / (1 - Phi(a)) with a = -0.95 / v,
// +3.4 %), clip puts Phi(a) = 2.87 % of the bonds at the cut (mean +0.55 %); independent draws
// give normal and shear strengths with the same law and no correlation (|r| < 5 / sqrt(n)), one
// factor gives equal ones. The defaults draw the numbers of the runs so far (one call, clip).
TEST(BondModifiers, NormalDistributionReadings) {
  const double cv = 0.5, a = -0.95 / cv;
  const double phi = std::exp(-0.5 * a * a) / std::sqrt(2 * M_PI), Phi = 0.5 * std::erfc(-a / std::sqrt(2.0));
  BondStore clip = make_store(), redraw = make_store(), indep = make_store(), dflt = make_store();
  randomize_strength_normal(clip, cv, 11, StrengthDraw::kOneFactor, StrengthCut::kClip);
  randomize_strength_normal(dflt, cv, 11);
  randomize_strength_normal(redraw, cv, 11, StrengthDraw::kOneFactor, StrengthCut::kRedraw);
  randomize_strength_normal(indep, cv, 11, StrengthDraw::kIndependent, StrengthCut::kClip);
  EXPECT_EQ(clip.sigma_c, dflt.sigma_c);
  const double n = double(kBonds);
  long at_cut_clip = 0, at_cut_redraw = 0;
  for (std::size_t k = 0; k < clip.size(); ++k) {
    at_cut_clip += clip.sigma_c[k] == 0.05 * kMean;
    at_cut_redraw += redraw.sigma_c[k] <= 0.05 * kMean;
  }
  EXPECT_NEAR(at_cut_clip / n, Phi, 5 * std::sqrt(Phi * (1 - Phi) / n));
  EXPECT_EQ(at_cut_redraw, 0);
  const Stats r = stats(redraw.sigma_c), c = stats(clip.sigma_c);
  EXPECT_NEAR(r.mean, kMean * (1 + cv * phi / (1 - Phi)), 5 * r.sd / std::sqrt(n));
  EXPECT_NEAR(c.mean, kMean * (1 + cv * (a * Phi + phi)), 5 * c.sd / std::sqrt(n));
  EXPECT_EQ(redraw.sigma_c, redraw.tau_c);
  const Stats sn = stats(indep.sigma_c), ss = stats(indep.tau_c);
  EXPECT_NEAR(sn.mean, c.mean, 5 * c.sd * std::sqrt(2 / n));
  EXPECT_NEAR(ss.mean, c.mean, 5 * c.sd * std::sqrt(2 / n));
  double cov = 0;
  for (std::size_t k = 0; k < indep.size(); ++k) cov += (indep.sigma_c[k] - sn.mean) * (indep.tau_c[k] - ss.mean);
  EXPECT_LT(std::fabs(cov / n / (sn.sd * ss.sd)), 5 / std::sqrt(n));
}

TEST(BondModifiers, DepletionFractionAndLevel) {
  for (double f : {0.1, 0.2}) {
    BondStore b = make_store();
    const long n = deplete(b, f, 5, false);
    // binomial: s.d. sqrt(n f (1-f)) ~ 134 (f = 0.1)
    EXPECT_NEAR(double(n), f * kBonds, 5 * std::sqrt(kBonds * f * (1 - f)));
    long low = 0;
    for (std::size_t k = 0; k < b.size(); ++k) {
      if (b.sigma_c[k] < kMean) {
        ++low;
        EXPECT_DOUBLE_EQ(b.sigma_c[k], 0.01 * kMean);
      }
      EXPECT_DOUBLE_EQ(b.kn[k], 4.75e14);  // strength only
    }
    EXPECT_EQ(low, n);
  }
  BondStore b = make_store();
  deplete(b, 0.1, 5, true);
  long soft = 0;
  for (std::size_t k = 0; k < b.size(); ++k) soft += b.kn[k] < 4.75e14;
  EXPECT_GT(soft, 0);
}

TEST(BondModifiers, DepletionThenUniformRandomisation) {
  BondStore b = make_store();
  const long n = deplete_then_randomize(b, 0.2, 9, false);
  std::vector<double> rest;
  for (double s : b.sigma_c)
    if (s > 0.02 * kMean) rest.push_back(s);
  EXPECT_EQ(long(kBonds - rest.size()), n);
  const Stats s = stats(rest);
  const double sd = kMean / std::sqrt(12.0);  // uniform on mean +- 0.5 mean
  EXPECT_NEAR(s.mean, kMean, 5 * sd / std::sqrt(double(rest.size())));
  EXPECT_NEAR(s.sd, sd, 0.01 * sd);
  EXPECT_GE(s.min, 0.5 * kMean);
  for (double x : rest) EXPECT_LE(x, 1.5 * kMean);
}

// The text's reading of report §3.4.2's depleted "v = 0.25" series: the bonds that are not depleted
// drawn from the normal law of v = 0.25 within ±0.5 mean. Clipped, Phi(-2) = 2.28 % of them sit at
// each limit; redrawn, none does and the standard deviation is that of the normal truncated at
// ±2 s.d., v sqrt(1 - 2 a phi(a) / (2 Phi(a) - 1)) with a = 2 (0.880 v); the depleted bonds
// (flagged) keep their 1 % untouched, and every other bond gets the value it gets without flags.
TEST(BondModifiers, NormalDrawWithinABandSkipsTheDepletedBonds) {
  const double cv = 0.25, band = 0.5, a = band / cv;
  const double phi = std::exp(-0.5 * a * a) / std::sqrt(2 * M_PI), Phi = 0.5 * std::erfc(a / std::sqrt(2.0));  // Phi(-a)
  const double n = double(kBonds);
  BondStore clip = make_store(), redraw = make_store();
  randomize_strength_normal(clip, cv, 11, StrengthDraw::kOneFactor, StrengthCut::kClip, band);
  randomize_strength_normal(redraw, cv, 11, StrengthDraw::kOneFactor, StrengthCut::kRedraw, band);
  long low = 0, high = 0, outside = 0;
  for (std::size_t k = 0; k < clip.size(); ++k) {
    low += clip.sigma_c[k] == 0.5 * kMean;
    high += clip.sigma_c[k] == 1.5 * kMean;
    outside += clip.sigma_c[k] < 0.5 * kMean * (1 - 1e-12) || clip.sigma_c[k] > 1.5 * kMean * (1 + 1e-12);
    outside += redraw.sigma_c[k] <= 0.5 * kMean || redraw.sigma_c[k] >= 1.5 * kMean;
  }
  EXPECT_EQ(outside, 0);
  EXPECT_NEAR(low / n, Phi, 5 * std::sqrt(Phi * (1 - Phi) / n));
  EXPECT_NEAR(high / n, Phi, 5 * std::sqrt(Phi * (1 - Phi) / n));
  const Stats r = stats(redraw.sigma_c);
  const double sd = kMean * cv * std::sqrt(1 - 2 * a * phi / (1 - 2 * Phi));
  EXPECT_NEAR(r.mean, kMean, 5 * sd / std::sqrt(n));
  EXPECT_NEAR(r.sd, sd, 0.01 * sd);

  BondStore plain = make_store(), depleted = make_store();
  randomize_strength_normal(plain, cv, 11, StrengthDraw::kOneFactor, StrengthCut::kClip, band);
  std::vector<std::uint8_t> flags;
  const long nd = deplete(depleted, 0.1, 5, false, &flags);
  randomize_strength_normal(depleted, cv, 11, StrengthDraw::kOneFactor, StrengthCut::kClip, band, &flags);
  long kept = 0, same = 0;
  for (std::size_t k = 0; k < depleted.size(); ++k) {
    if (flags[k]) kept += depleted.sigma_c[k] == 0.01 * kMean && depleted.tau_c[k] == 0.01 * kMean;
    else same += depleted.sigma_c[k] == plain.sigma_c[k];
  }
  EXPECT_EQ(kept, nd);
  EXPECT_EQ(same, static_cast<long>(kBonds) - nd);
}

TEST(BondModifiers, ReproducibleFromTheSeed) {
  BondStore a = make_store(), b = make_store(), c = make_store();
  deplete_then_randomize(a, 0.1, 42, true);
  deplete_then_randomize(b, 0.1, 42, true);
  deplete_then_randomize(c, 0.1, 43, true);
  EXPECT_EQ(a.sigma_c, b.sigma_c);
  EXPECT_EQ(a.kn, b.kn);
  EXPECT_NE(a.sigma_c, c.sigma_c);
}

TEST(BondModifiers, StiffnessFromFractureEnergyStoresGammaTimesNewSurface) {
  const double sigma = 465e6, gamma = 50.0;
  const double k = stiffness_from_fracture_energy(sigma, gamma);
  // pull a bond of this stiffness to failure and compare the released energy with Gamma 2A
  Simulation sim;
  Material m;
  m.young_modulus = 90e9;
  m.poisson_ratio = 0.08;
  m.density = 2650;
  sim.materials = {m};
  const std::uint8_t fixed = kFixedTranslation | kFixedRotation;
  const double R = 0.25e-3;
  sim.particles.add_sphere({0, 0, 0}, R, 2650, 0, {}, {}, fixed);
  sim.particles.add_sphere({2 * R, 0, 0}, R, 2650, 0, {0.1, 0, 0}, {}, fixed);
  BondProperties props;
  props.normal_stiffness = props.shear_stiffness = k;
  props.tensile_strength = sigma;
  props.shear_strength = 1e30;
  sim.bonds.add(sim.particles, 0, 1, props);
  sim.settings.gravity = {};
  sim.set_time_step(1e-9, "test");
  sim.initialize();
  while (sim.bonds.breaks.empty() && sim.step_count() < 10'000'000) sim.step();
  ASSERT_EQ(sim.bonds.breaks.size(), 1u);
  const BondSection sec = bond_section(0.5 * R);
  // released energy = sigma_at_break^2 A / (2k); sigma overshoots by at most one step's increment
  const double step_rel = k * 0.1 * 1e-9 / sigma;
  EXPECT_NEAR(sim.bonds.breaks[0].energy, gamma * 2 * sec.area, 3 * step_rel * gamma * 2 * sec.area);
  EXPECT_NEAR(k, 1.08e15, 0.01e15);  // [Pa/m] = 1081 GPa/mm
}

}  // namespace
}  // namespace crushlab
