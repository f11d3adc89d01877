// Parallel bonds against beam theory (Potyondy & Cundall 2004; docs/physics.md §2):
//  - prescribed pure tension, shear, bending and twisting of a two-ball bond give k_n A d,
//    k_s A d, k_n I theta, k_s J theta (relative 1e-9: the increments are summed exactly up to
//    round-off of ~1e3 additions);
//  - the bond breaks in the first step at which sigma_max or tau_max reaches its strength,
//    with the right mode, releasing the energy it stored;
//  - a rigid rotation of the bonded pair creates no bond force, and rotates a stored shear force
//    with the bond plane;
//  - a cantilever chain of bonded balls under a tip load deflects as the discrete beam of
//    rotational and shear springs predicts (independent static sum), within 1e-3;
//  - the law for one bond, evaluate_parallel_bond(), without an engine: pulled apart at a
//    constant speed it carries k_n A v t and breaks in tension in the first step at which
//    k_n A v t >= sigma_c A, releasing F^2/(2 k_n A); a pure shear slide fails in shear at
//    tau_c A; the torques are the moment plus the lever arm times n x F.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/simulation.hpp"
#include "engine/time_step_policy.hpp"
#include "physics_test_util.hpp"

namespace crushlab {
namespace {

constexpr double kExact = 1e-9;
const double R = 0.25e-3, rho = 2650.0;
const double kn = 4.75e14, ks = 4.75e14 / 2.5;  // per unit area [Pa/m]

Material quartz() {
  Material m;
  m.name = "q";
  m.young_modulus = 90e9;
  m.poisson_ratio = 0.08;
  m.density = rho;
  m.friction = 0.0;
  return m;
}

BondProperties strong_bond() {
  BondProperties b;
  b.radius_multiplier = 0.5;
  b.normal_stiffness = kn;
  b.shear_stiffness = ks;
  b.tensile_strength = b.shear_strength = 1e30;
  return b;
}

// Ball 0 fixed at the origin, ball 1 at +x touching it; both kinematically prescribed.
struct TwoBalls {
  Simulation sim;
  BondSection sec;
  explicit TwoBalls(const BondProperties& b, double dt = 1e-8) {
    sim.materials = {quartz()};
    const std::uint8_t fixed = kFixedTranslation | kFixedRotation;
    sim.particles.add_sphere({0, 0, 0}, R, rho, 0, {}, {}, fixed);
    sim.particles.add_sphere({2 * R, 0, 0}, R, rho, 0, {}, {}, fixed);
    sim.bonds.add(sim.particles, 0, 1, b);
    sim.settings.gravity = {};
    sim.set_time_step(dt, "test");
    sim.initialize();
    sec = bond_section(0.5 * R);
  }
  void move(const Vec3& v, const Vec3& w, long steps) {
    sim.particles.velocity[1] = v;
    sim.particles.angular_velocity[1] = w;
    sim.run(steps);
    sim.particles.velocity[1] = {};
    sim.particles.angular_velocity[1] = {};
  }
  const BondState& state() const { return sim.bonds.state[0]; }
};

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

TEST(ParallelBond, PureTension) {
  TwoBalls t(strong_bond());
  const double v = 1e-3, dt = t.sim.time_step();
  const long n = 1000;
  t.move({v, 0, 0}, {}, n);
  const double d = v * dt * n;
  EXPECT_LT(rel(-t.state().normal_force, kn * t.sec.area * d), kExact);
  // the ball feels it: ball 0 is pulled towards +x
  EXPECT_LT(rel(t.sim.particles.force[0].x, kn * t.sec.area * d), kExact);
  EXPECT_LT(rel(t.sim.particles.force[1].x, -kn * t.sec.area * d), kExact);
  EXPECT_LT(rel(t.sim.energy().strain_bonds, std::pow(kn * t.sec.area * d, 2) / (2 * kn * t.sec.area)), kExact);
}

TEST(ParallelBond, PureShear) {
  TwoBalls t(strong_bond());
  const double v = 1e-4, dt = t.sim.time_step();
  const long n = 1000;
  t.move({0, v, 0}, {}, n);
  const double d = v * dt * n;  // 1e-9 m: the bond axis turns by d / 2R = 2e-6 rad
  EXPECT_LT(rel(norm(t.state().shear_force), ks * t.sec.area * d), kExact);
  EXPECT_GT(t.state().shear_force.y, 0.0);  // ball 0 dragged along +y
}

TEST(ParallelBond, PureBending) {
  TwoBalls t(strong_bond());
  const double w = 0.1, dt = t.sim.time_step();
  const long n = 1000;
  t.move({}, {0, 0, w}, n);
  const double theta = w * dt * n;
  EXPECT_LT(rel(t.state().bending.z, t.sec.inertia * kn * theta), kExact);
  EXPECT_NEAR(t.state().twist, 0.0, 1e-30);
}

TEST(ParallelBond, PureTwist) {
  TwoBalls t(strong_bond());
  const double w = 0.1, dt = t.sim.time_step();
  const long n = 1000;
  t.move({}, {w, 0, 0}, n);
  const double theta = w * dt * n;
  EXPECT_LT(rel(t.state().twist, ks * t.sec.polar * theta), kExact);
  EXPECT_NEAR(norm(t.state().shear_force), 0.0, 1e-30);
  EXPECT_NEAR(norm(t.state().bending), 0.0, 1e-30);
  // torque on ball 0 is the twisting moment
  EXPECT_LT(rel(t.sim.particles.torque[0].x, ks * t.sec.polar * theta), kExact);
}

// Steps until sigma = k * rate * dt * steps reaches the strength.
long steps_to(double strength, double k, double rate, double dt) { return static_cast<long>(std::ceil(strength / (k * rate * dt))); }

TEST(ParallelBond, BreaksInTensionExactlyAtTheStrength) {
  BondProperties b = strong_bond();
  b.tensile_strength = 465e6;
  TwoBalls t(b);
  const double v = 1e-3, dt = t.sim.time_step();
  const long expected = steps_to(b.tensile_strength, kn, v, dt);  // sigma = k_n d
  t.move({v, 0, 0}, {}, expected - 1);
  EXPECT_EQ(t.sim.bonds.failure[0], BondFailure::kIntact);
  const double energy = std::pow(kn * t.sec.area * v * dt * expected, 2) / (2 * kn * t.sec.area);
  t.move({v, 0, 0}, {}, 1);
  ASSERT_EQ(t.sim.bonds.failure[0], BondFailure::kTension);
  ASSERT_EQ(t.sim.bonds.breaks.size(), 1u);
  EXPECT_LT(rel(t.sim.bonds.breaks[0].energy, energy), 1e-9);
  EXPECT_LT(rel(t.sim.energy().released_bonds, energy), 1e-9);
  EXPECT_NEAR(t.sim.bonds.breaks[0].position.x, R + 0.5 * v * dt * expected, 1e-12);
  EXPECT_EQ(t.sim.particles.force[0], Vec3{});  // broken and apart: nothing left
}

TEST(ParallelBond, BreaksInShearExactlyAtTheStrength) {
  BondProperties b = strong_bond();
  b.shear_strength = 1e6;  // small: the bond axis turns by only 1e-5 rad until it breaks
  TwoBalls t(b);
  const double v = 1e-3, dt = t.sim.time_step();
  const long expected = steps_to(b.shear_strength, ks, v, dt);  // tau = k_s d
  t.move({0, v, 0}, {}, expected - 1);
  EXPECT_EQ(t.sim.bonds.failure[0], BondFailure::kIntact);
  t.move({0, v, 0}, {}, 1);
  EXPECT_EQ(t.sim.bonds.failure[0], BondFailure::kShear);
}

TEST(ParallelBond, BendingBreaksInTension) {
  BondProperties b = strong_bond();
  b.tensile_strength = 465e6;
  TwoBalls t(b);
  const double w = 10.0, dt = t.sim.time_step();
  // sigma_max = |M_s| R_b / I = k_n theta R_b; ball 1 spins about z around its own centre, which
  // also shears the bond (its surface moves), but the shear strength is infinite here.
  const long expected = steps_to(b.tensile_strength, kn * t.sec.radius, w, dt);
  t.move({}, {0, 0, w}, expected - 1);
  EXPECT_EQ(t.sim.bonds.failure[0], BondFailure::kIntact);
  t.move({}, {0, 0, w}, 1);
  EXPECT_EQ(t.sim.bonds.failure[0], BondFailure::kTension);
}

TEST(ParallelBond, RigidRotationCreatesNoForceAndCarriesTheShearAlong) {
  TwoBalls t(strong_bond());
  // preload: shear along +y
  const double v = 1e-4, dt = t.sim.time_step();
  t.move({0, v, 0}, {}, 100);
  const double fs0 = norm(t.state().shear_force);
  const double fn0 = t.state().normal_force;
  // rigid rotation of the pair about z through ball 0's centre by 90 degrees, prescribed each
  // step: the (chord) velocity carries every centre exactly onto its rotated position
  const double omega = 2e3;  // rad/s
  const long n = static_cast<long>(std::lround(0.5 * M_PI / (omega * dt)));
  const double c = std::cos(omega * dt), s_ = std::sin(omega * dt);
  Particles& p = t.sim.particles;
  for (long s = 0; s < n; ++s) {
    for (int i = 0; i < 2; ++i) {
      const Vec3 r = p.position[i] - p.position[0];
      const Vec3 rotated{c * r.x - s_ * r.y, s_ * r.x + c * r.y, r.z};
      p.velocity[i] = (rotated - r) / dt;
      // spin matching the chord speed |v| = 2 |r| sin(w dt / 2) / dt of the centres
      p.angular_velocity[i] = {0, 0, 2.0 * std::sin(0.5 * omega * dt) / dt};
    }
    t.sim.step();
  }
  const Vec3 axis = normalized(p.position[1] - p.position[0]);
  EXPECT_NEAR(axis.y, 1.0, 1e-6);  // turned by 90 degrees
  // No new force. The positions are rotated numerically, so the arm length drifts by at most
  // n eps relative (c^2 + s^2 = 1 to round-off each step), which a bond of axial stiffness k A
  // turns into k A d n eps: that bounds the change of each force.
  const double drift = 2 * R * n * 2.2e-16;
  EXPECT_LT(std::abs(norm(t.state().shear_force) - fs0), ks * t.sec.area * drift);
  EXPECT_LT(std::abs(t.state().normal_force - fn0), kn * t.sec.area * drift);
  EXPECT_LT(norm(t.state().bending), kn * t.sec.inertia * drift / R);
  // and the shear force turned with the bond: it was +y, now it lies along -x (perpendicular to the axis)
  EXPECT_LT(std::abs(dot(t.state().shear_force, axis)), 1e-6 * fs0);
  EXPECT_LT(t.state().shear_force.x, -0.999 * fs0);
}

TEST(ParallelBond, CantileverChainDeflectsAsTheDiscreteBeam) {
  const int N = 8;  // balls along x, ball 0 clamped
  Simulation sim;
  sim.materials = {quartz()};
  for (int k = 0; k < N; ++k)
    sim.particles.add_sphere({2 * R * k, 0, 0}, R, rho, 0, {}, {}, k == 0 ? (kFixedTranslation | kFixedRotation) : 0);
  for (int k = 0; k + 1 < N; ++k) sim.bonds.add(sim.particles, k, k + 1, strong_bond());
  const double F = 1e-4;  // N, tip load along -z
  sim.particles.applied_force[N - 1] = {0, 0, -F};
  sim.settings.gravity = {};
  sim.settings.local_damping = 0.7;
  test::initialize_at_critical_fraction(sim, 0.5);
  for (int it = 0; it < 400; ++it) {
    sim.run(1000);
    if (it > 10 && sim.equilibrium().max_unbalanced < 1e-12 * F) break;
  }
  // Discrete beam: rigid balls joined at the bond centres x_k = (2k+1)R by rotational springs
  // k_n I and shear springs k_s A. Moment at joint k: F s_k, s_k = x_tip - x_k.
  const BondSection sec = bond_section(0.5 * R);
  const double x_tip = 2 * R * (N - 1);
  double sum_s2 = 0.0;
  for (int k = 0; k + 1 < N; ++k) sum_s2 += std::pow(x_tip - (2 * k + 1) * R, 2);
  const double deflection = F * sum_s2 / (kn * sec.inertia) + (N - 1) * F / (ks * sec.area);
  const double measured = -sim.particles.position[N - 1].z;
  std::printf("cantilever: tip deflection %.6e m, discrete beam %.6e m (%.2e relative)\n", measured, deflection,
              rel(measured, deflection));
  EXPECT_LT(rel(measured, deflection), 1e-3);
  EXPECT_LT(deflection, 1e-3 * R);  // small-deflection regime
}

// The parameters of a bond of radius R/2 with the stiffnesses above and the given strengths [Pa].
BondParameters bond_law(double sigma_c, double tau_c) {
  BondParameters p;
  p.radius = 0.5 * R, p.kn = kn, p.ks = ks;
  p.sigma_c = sigma_c, p.tau_c = tau_c;
  return p;
}

// The bond law alone (no Simulation): balls along +x, ball 2 moving away at v.
TEST(ParallelBondLaw, SingleBondBreaksInTensionAtStrengthTimesArea) {
  const BondParameters p = bond_law(465e6, 1e30);
  const BondSection sec = bond_section(p.radius);
  BondKinematics k;
  k.normal = k.normal_mid = {1, 0, 0};
  k.v_rel = {1e-3, 0, 0};  // opening
  k.arm_first = k.arm_second = R;
  k.dt = 1e-9;
  BondState st;
  const double per_step = kn * sec.area * 1e-3 * 1e-9;  // tension added per step [N]
  const long expected = static_cast<long>(std::ceil(p.sigma_c * sec.area / per_step - 1e-9));
  long step = 0;
  BondResult r;
  double last_force = 0;
  for (step = 1; step < 10 * expected; ++step) {
    r = evaluate_parallel_bond(k, st, p);
    if (r.mode != BondFailure::kIntact) break;
    last_force = r.force.x;
    // tension pulls ball 1 towards ball 2 (+x); no moment for a pure pull
    ASSERT_NEAR(r.force.x, per_step * step, kExact * per_step * step);
    ASSERT_NEAR(r.strain_energy, r.force.x * r.force.x / (2 * kn * sec.area), 1e-9 * r.strain_energy);
    ASSERT_LT(bond_failure_ratio(st, sec, p.sigma_c, p.tau_c), 1.0);
  }
  EXPECT_EQ(r.mode, BondFailure::kTension);
  EXPECT_NEAR(static_cast<double>(step), static_cast<double>(expected), 1.0);
  const double f_break = per_step * step;
  EXPECT_NEAR(r.released_energy, f_break * f_break / (2 * kn * sec.area), 1e-8 * r.released_energy);
  EXPECT_EQ(r.force, Vec3{});
  EXPECT_EQ(st.normal_force, 0.0);  // broken: the state is cleared
  EXPECT_LT(last_force, p.sigma_c * sec.area);
}

TEST(ParallelBondLaw, SingleBondShearSlideFailsInShearWithLeverArmTorques) {
  const BondParameters p = bond_law(1e30, 100e6);
  const BondSection sec = bond_section(p.radius);
  BondKinematics k;
  k.normal = k.normal_mid = {1, 0, 0};
  k.v_rel = {0, 2e-3, 0};  // ball 2 slides along +y
  k.arm_first = 0.9 * R;
  k.arm_second = 1.1 * R;
  k.dt = 1e-9;
  BondState st;
  BondResult r = evaluate_parallel_bond(k, st, p);
  // shear force on ball 1 along +y (dragged along), torque = arm x n x F about z
  const double fs = ks * sec.area * 2e-3 * 1e-9;
  EXPECT_NEAR(r.force.y, fs, kExact * fs);
  EXPECT_NEAR(r.torque_first.z, 0.9 * R * fs, kExact * R * fs);
  EXPECT_NEAR(r.torque_second.z, 1.1 * R * fs, kExact * R * fs);
  long step = 1;
  while (r.mode == BondFailure::kIntact && step < 100000000) {
    r = evaluate_parallel_bond(k, st, p);
    ++step;
  }
  EXPECT_EQ(r.mode, BondFailure::kShear);
  EXPECT_NEAR(fs * step, p.tau_c * sec.area, 1.01 * fs);
}

}  // namespace
}  // namespace crushlab

namespace crushlab {
namespace {

// Time step bound (Simulation::critical_time_step, docs/physics.md §3).
//  * Two balls on one bond, rotations fixed: the block-Gershgorin bound is the exact
//    2/omega = 2/sqrt(k_n A (1/m + 1/m)) of the axial mode (to round-off); the leapfrog stays
//    bounded at 0.99 of it and diverges at 1.01 (|lambda| = 1.33 per step there).
//  * A bonded cluster (a 4x4x4 cubic lattice of 0.3 mm balls, every touching pair bonded, random
//    velocities, no damping): at the automatic step (0.8 of the bound) the energy residual stays
//    small and scales as dt^2 against a step half as long — integration error, not instability.
TEST(TimeStepBound, ExactForTwoBallsOnABond) {
  const double gap = 1e-6;  // no contact: the bond alone
  for (double factor : {0.99, 1.01}) {
    Simulation sim;
    sim.materials = {quartz()};
    sim.particles.add_sphere({0, 0, 0}, R, rho, 0, {}, {}, kFixedRotation);
    sim.particles.add_sphere({2 * R + gap, 0, 0}, R, rho, 0, {}, {}, kFixedRotation);
    sim.bonds.add(sim.particles, 0, 1, strong_bond());
    sim.settings.gravity = {};
    sim.set_time_step(1e-9, "test");
    sim.initialize();
    const double m = sim.particles.mass[0], K = kn * bond_section(0.5 * R).area;
    const double omega = std::sqrt(2.0 * K / m), exact = 2.0 / omega;
    const TimeStepEstimate est = sim.critical_time_step();
    EXPECT_NEAR(est.stability, exact, 1e-12 * exact);
    EXPECT_DOUBLE_EQ(est.critical, std::min(est.stability, est.rayleigh));
    sim.set_time_step(factor * exact, "test");
    const double v = 1e-6, x0 = sim.particles.position[1].x;
    sim.particles.velocity[1] = {v, 0, 0};
    double amp = 0.0;
    for (int s = 0; s < 60; ++s) {
      sim.step();
      amp = std::max(amp, std::abs(sim.particles.position[1].x - x0 - (sim.particles.position[0].x)));
    }
    std::printf("two balls on a bond, dt = %.2f x bound: max axial excursion %.3g x v/omega\n", factor, amp * omega / v);
    if (factor < 1) EXPECT_LT(amp * omega / v, 50.0);
    else EXPECT_GT(amp * omega / v, 1e4);
  }
}

double max_energy_residual(double dt_factor, double& dt_used) {
  Simulation sim;
  sim.materials = {quartz()};
  test::add_lattice_pack(sim, {0, 0, 0}, 2.0 * 0.3e-3, 4, 4, 4, 0.3e-3, 0.3e-3, rho, 0.0, 7);
  // neighbours touch (spacing = diameter): bond every touching pair
  BondProperties b = strong_bond();
  sim.bonds.install_at_contacts(sim.particles, 1e-6, b);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    sim.particles.velocity[i] = {1e-3 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng)};
    sim.particles.angular_velocity[i] = {3.0 * u(rng), 3.0 * u(rng), 3.0 * u(rng)};
  }
  sim.settings.gravity = {};
  sim.set_time_step(1e-9, "test");
  sim.initialize();
  const TimeStepEstimate est = sim.critical_time_step();
  dt_used = dt_factor * est.stability;
  sim.set_time_step(dt_used, "test");
  double worst = 0.0;
  for (int s = 0; s < 200; ++s) {
    sim.run(100);
    worst = std::max(worst, std::abs(sim.energy().residual()) / sim.energy().initial);
  }
  EXPECT_EQ(sim.bonds.intact(), static_cast<long>(sim.bonds.size()));
  return worst;
}

TEST(TimeStepBound, AutomaticStepConservesEnergyOfABondedCluster) {
  double dt_auto = 0, dt_half = 0;
  const double e_auto = max_energy_residual(TimeStepPolicy{}.safety, dt_auto);
  const double e_half = max_energy_residual(0.5 * TimeStepPolicy{}.safety, dt_half);
  std::printf("bonded cluster: max |energy residual| / E0 = %.3g at dt = %.3g s (auto), %.3g at %.3g s\n", e_auto,
              dt_auto, e_half, dt_half);
  EXPECT_LT(e_auto, 0.1);  // every mode excited equally (white noise): the worst case for the leapfrog
  // second-order integrator: halving the step divides the error by ~4 (2.5 - 6 accepted)
  EXPECT_GT(e_auto / e_half, 2.5);
  EXPECT_LT(e_auto / e_half, 6.0);
}

}  // namespace
}  // namespace crushlab

namespace crushlab {
namespace {

// The kernel's root-free failure test decides as the peripheral stresses of the beam do
// (sigma_max = -F_n/A + |M_s| R/I against sigma_c first, then tau_max = |F_s|/A + |M_n| R/J
// against tau_c): random states from far inside to far outside the rectangle, decisions equal
// wherever the stress ratios are not within 1e-12 of 1 (rounding may split those).
TEST(ParallelBondLaw, RootFreeFailureTestDecidesAsThePeripheralStresses) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const BondSection sec = bond_section(0.125e-3);
  const double sc = 465e6, tc = 300e6;
  const double f0 = sc * sec.area, m0 = sc * sec.inertia / sec.radius;  // force, moment scales at failure
  int decided = 0, tension = 0, shear = 0;
  for (int t = 0; t < 200000; ++t) {
    BondState b;
    const double s = 2.0 * std::abs(u(rng));  // 0 .. 2 times the failure scales
    b.normal_force = s * f0 * u(rng);
    b.shear_force = s * f0 * Vec3{u(rng), u(rng), u(rng)};
    b.twist = s * m0 * u(rng);
    b.bending = s * m0 * Vec3{u(rng), u(rng), u(rng)};
    const double rs = bond_max_tension(b, sec) / sc, rt = bond_max_shear(b, sec) / tc;
    if (std::abs(rs - 1.0) < 1e-12 || std::abs(rt - 1.0) < 1e-12) continue;
    const BondFailure expected = rs >= 1.0 ? BondFailure::kTension : (rt >= 1.0 ? BondFailure::kShear : BondFailure::kIntact);
    ASSERT_EQ(bond_failure_mode(b, sec, sc, tc), expected) << "sigma/sigma_c " << rs << ", tau/tau_c " << rt;
    ++decided;
    tension += expected == BondFailure::kTension;
    shear += expected == BondFailure::kShear;
  }
  EXPECT_GT(decided, 199000);
  EXPECT_GT(tension, 10000);  // all three outcomes are exercised
  EXPECT_GT(shear, 10000);
  EXPECT_GT(decided - tension - shear, 10000);
}

}  // namespace
}  // namespace crushlab
