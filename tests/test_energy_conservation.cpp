// Energy balance of many-body runs (energy_ledger.hpp).
//
// 1. Conservative system: 216 polydisperse Hertz spheres with random velocities in a closed box
//    of six rigid walls, no gravity, no friction (balls and walls), no damping. Velocity Verlet
//    is symplectic: E_kin + E_strain must stay constant up to its O(dt^2) bounded error.
//    The time step is 0.1 x Simulation::critical_time_step() measured in a pilot run once the
//    pack is colliding; the run counts contact onsets to make sure it really collides.
// 2. Dissipative system: the same pack under gravity with ball and wall friction, viscous
//    contact damping and local damping settles; the ledger (kinetic + strain + dissipated =
//    initial + work of gravity) must close: relative_error() below 1% throughout.
// 3. A closed quasi-static load cycle of one contact (a rigid wall moving under a fixed ball):
//    press in, shear, unload normally, unshear to zero shear force, reload. The contact ends in
//    its initial state, so a passive contact law must not return more work than it received.
//    The linear shear spring passes; the incremental Mindlin spring (k_s depends on the overlap
//    at fixed shear force) creates energy — DISABLED, reported as an engine bug.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <vector>

#include "contact/viscous_damping.hpp"
#include "engine/simulation.hpp"
#include "physics_test_util.hpp"

namespace crushlab {
namespace {

using namespace test;  // physics_test_util.hpp

// Brief: E_kin + E_strain conserved within 0.1% over 1e5 steps.
constexpr double kConservationTol = 1e-3;
// Brief: ledger closes within 1% of the energy that entered, throughout a damped settling run.
constexpr double kLedgerTol = 1e-2;

constexpr int kSide = 6;                  // 6 x 6 x 6 = 216 spheres
constexpr double kSpacing = 2.5e-3;       // lattice spacing [m]; box = 15 mm, solid fraction ~0.28
constexpr double kRmin = 0.8e-3, kRmax = 1.2e-3;

void build_pack(Simulation& sim, double friction_balls, double friction_walls, double beta, double v) {
  sim.materials = {make_material(5e7, 0.3, 2500, friction_balls, beta)};
  add_lattice_pack(sim, {0, 0, 0}, kSpacing, kSide, kSide, kSide, kRmin, kRmax, 2500, v, 20261212);
  const double L = kSide * kSpacing;
  add_box(sim, {0, 0, 0}, {L, L, L}, friction_walls);
}

// Sorted keys of the ball-ball pairs currently overlapping (from positions, independent of the
// engine's contact flags).
std::vector<std::uint64_t> touching_pairs(const Simulation& sim) {
  std::vector<std::uint64_t> keys;
  const NeighborList& nl = sim.neighbors();
  const Particles& p = sim.particles;
  for (std::size_t k = 0; k < nl.size(); ++k) {
    const std::uint32_t i = nl.first[k], j = nl.second[k];
    const double rs = p.radius[i] + p.radius[j];
    if (norm2(p.position[j] - p.position[i]) < rs * rs) keys.push_back((std::uint64_t(i) << 32) | j);
  }
  return keys;  // the list is sorted by (i, j)
}

TEST(EnergyConservation, FrictionlessUndampedPackInClosedBox) {
  const double v = 1.0;  // velocity components uniform in [-1, 1] m/s
  // pilot: find the critical step once the pack collides (starts at a tenth of the Rayleigh bound)
  double dt_crit = 0;
  {
    Simulation pilot;
    build_pack(pilot, 0.0, 0.0, 0.0, v);
    pilot.settings.model = {NormalLaw::kHertz, TangentialLaw::kMindlin, DampingLaw::kNone};
    pilot.set_time_step(1.0, "test");
    pilot.initialize();
    dt_crit = pilot.critical_time_step().critical;  // Rayleigh bound, no contact yet
    pilot.set_time_step(0.1 * dt_crit, "test");
    bool contacts = false;
    for (int s = 0; s < 50; ++s) {
      pilot.run(100);
      const TimeStepEstimate est = pilot.critical_time_step();
      contacts = contacts || est.from_contacts || pilot.ball_ball_contacts() > 0;
      dt_crit = std::min(dt_crit, est.critical);
    }
    ASSERT_TRUE(contacts);
  }

  Simulation sim;
  build_pack(sim, 0.0, 0.0, 0.0, v);
  sim.settings.model = {NormalLaw::kHertz, TangentialLaw::kMindlin, DampingLaw::kNone};
  sim.settings.gravity = {0, 0, 0};
  sim.settings.local_damping = 0.0;
  sim.set_time_step(0.1 * dt_crit, "test");
  sim.initialize();
  const double e0 = sim.energy().stored();
  ASSERT_GT(e0, 0.0);

  const long steps = 100000;
  double max_dev = 0, max_strain_fraction = 0, min_crit = dt_crit;
  long onsets = 0, samples = 0, contact_sum = 0;
  std::vector<std::uint64_t> prev = touching_pairs(sim), now;
  for (long s = 1; s <= steps; ++s) {
    sim.step();
    if (s % 2 == 0) {  // contacts last ~10+ steps: sampling every 2nd step sees every collision
      now = touching_pairs(sim);
      std::vector<std::uint64_t> fresh;
      std::set_difference(now.begin(), now.end(), prev.begin(), prev.end(), std::back_inserter(fresh));
      onsets += static_cast<long>(fresh.size());
      prev.swap(now);
    }
    if (s % 10 == 0) {
      const EnergyLedger e = sim.energy();
      max_dev = std::max(max_dev, std::abs(e.stored() - e0) / e0);
      max_strain_fraction = std::max(max_strain_fraction, e.strain_contacts / e0);
      long wall_contacts = 0;
      for (const Wall& w : sim.walls()) wall_contacts += w.contacts;
      contact_sum += sim.ball_ball_contacts() + wall_contacts;
      ++samples;
    }
    if (s % 1000 == 0) min_crit = std::min(min_crit, sim.critical_time_step().critical);
  }
  const EnergyLedger e = sim.energy();
  const double final_dev = std::abs(e.stored() - e0) / e0;
  std::printf("closed box: %zu spheres, %ld steps of %.3g s (0.1 x critical %.3g s; min critical seen %.3g s)\n",
              sim.particles.size(), steps, sim.time_step(), dt_crit, min_crit);
  std::printf("  ball-ball contact onsets %ld (%.1f per sphere), mean contacts %.1f, max strain/E0 %.3g\n", onsets,
              2.0 * onsets / sim.particles.size(), double(contact_sum) / samples, max_strain_fraction);
  std::printf("  max |E - E0|/E0 %.3e, final %.3e (tol %.0e); dissipated %.3g J\n", max_dev, final_dev,
              kConservationTol, e.dissipated());
  EXPECT_LT(max_dev, kConservationTol);
  EXPECT_LT(final_dev, kConservationTol);
  // nothing may be booked as dissipated in a frictionless undamped run
  EXPECT_EQ(e.dissipated(), 0.0);
  // the pack really collided: every sphere took part in many collisions
  EXPECT_GT(onsets, 20 * static_cast<long>(sim.particles.size()));
  // and the step stayed a small fraction of the critical one
  EXPECT_LT(sim.time_step(), 0.2 * min_crit);
}

TEST(EnergyConservation, LedgerClosesWithFrictionViscousLocalDampingAndGravity) {
  Simulation sim;
  build_pack(sim, 0.5, 0.3, damping_ratio_from_restitution(0.6, 1.5), 0.5);
  sim.settings.model = {NormalLaw::kHertz, TangentialLaw::kMindlin, DampingLaw::kViscous};
  sim.settings.gravity = {0, 0, -9.81};
  sim.settings.local_damping = 0.3;
  // The usual 0.1 x critical. Viscous work is booked over both half kicks a damping force acts
  // in (matching the integrator); slip is still booked with the mid-step estimate, an O(dt)
  // error (measured on this pack, all mechanisms together: 0.33% at 0.1 x critical, 0.17% at
  // 0.05 x; before the viscous booking was made two-sided: 0.84% / 0.25%).
  initialize_at_critical_fraction(sim, 0.1);

  double worst = 0;
  const long steps = 80000;
  for (long s = 1; s <= steps; ++s) {
    sim.step();
    if (s % 100 == 0) worst = std::max(worst, sim.energy().relative_error());
  }
  const EnergyLedger e = sim.energy();
  std::printf("damped settling: %ld steps of %.3g s\n", steps, sim.time_step());
  std::printf("  input %.4g J (initial %.4g, gravity %.4g); kinetic %.3g, strain %.3g; dissipated local %.4g,"
              " viscous %.4g, slip %.4g\n",
              e.input(), e.initial, e.work_gravity, e.kinetic(), e.strain_contacts, e.dissipated_local,
              e.dissipated_viscous, e.dissipated_slip);
  std::printf("  worst relative_error %.3e, final %.3e (tol %.0e)\n", worst, e.relative_error(), kLedgerTol);
  EXPECT_LT(worst, kLedgerTol);
  // every mechanism took a real share, so each one's accounting is tested
  EXPECT_GT(e.dissipated_local, 0.05 * e.input());
  EXPECT_GT(e.dissipated_viscous, 0.05 * e.input());
  EXPECT_GT(e.dissipated_slip, 0.05 * e.input());
  EXPECT_GT(e.work_gravity, 0.1 * e.input());  // the pack fell
  // and it has come (nearly) to rest: most of the input was dissipated
  EXPECT_LT(e.kinetic(), 0.01 * e.input());
}

// ---------------------------------------------------------------------------------------------
// Closed load cycle of one ball-wall contact. The ball is fixed (translation and rotation), the
// wall below it moves with prescribed velocities:
//   0. start at overlap U_h, no shear force
//   1. shear: wall +x by d, F_s = k_s(U_h) d            (work in: F_s^2 / (2 k_s(U_h)))
//   2. unload normally to U_l = U_h / 4                  (Hertz part returns its energy later)
//   3. unshear: wall -x until F_s = 0                    (work out: F_s^2 / (2 k_s(U_l)))
//   4. reload normally to U_h                            (back to the initial state)
// Net work done by the wall on the contact: W = F_s^2 / 2 (1/k_s(U_h) - 1/k_s(U_l)); a passive
// law needs W >= 0. For a constant k_s, W = 0; for the incremental Mindlin law, which keeps F_s
// fixed while k_s = 8 G* sqrt(R U) halves, W = -F_s^2 / (2 k_s(U_h)): the cycle creates the whole
// shear energy stored in step 1. (LAMMPS' `mindlin_rescale` scales the stored shear by the
// ratio of contact radii when a contact unloads to prevent exactly this.)
struct CycleResult {
  double work = 0;          // net work of the wall on the ball over the cycle [J]
  double shear_energy = 0;  // F_s^2 / (2 k_s(U_h)) stored by step 1 [J]
  double final_shear = 0, peak_shear = 0, final_overlap = 0, overlap_h = 0;
  double residual = 0;      // ledger residual at the end [J]
  long rebuilds = 0;
};

CycleResult run_load_cycle(TangentialLaw law) {
  const double r = 1e-3, E = 1e9, nu = 0.25, rho = 2500, mu = 1.0;
  Material mat = make_material(E, nu, rho, 0.0, 0.0);
  mat.shear_stiffness = 3e4;  // linear tangential law only [N/m]
  const double U_h = 4e-7, U_l = 1e-7;
  const double e_star = E / (1 - nu * nu), g_star = mat.shear_modulus() / (2 - nu);
  const double fn_l = 4.0 / 3.0 * e_star * std::sqrt(r) * std::pow(U_l, 1.5);
  const bool mindlin = law != TangentialLaw::kLinear;
  const double ks_h = mindlin ? 8 * g_star * std::sqrt(r * U_h) : mat.shear_stiffness;
  const double ks_l = mindlin ? 8 * g_star * std::sqrt(r * U_l) : mat.shear_stiffness;
  const double fs = 0.5 * mu * fn_l;  // stays below the Coulomb limit all the time
  const double dt = 1e-6;
  const long n_shear = 200, n_normal = 1000;
  // Unshearing to F_s = 0 takes F_s(after unloading) / k_s(U_l) of wall travel: the PFC law keeps
  // F_s (400 steps), the rescaled law scales it by k_l/k_h (200 steps, as for a linear spring).
  const bool rescaled = law != TangentialLaw::kMindlin;
  const long n_unshear = rescaled ? n_shear : std::lround(n_shear * ks_h / ks_l);
  const double u = fs / ks_h / (n_shear * dt);                 // tangential wall speed
  const double w = (U_h - U_l) / (n_normal * dt);              // normal wall speed

  Simulation sim;
  sim.materials = {mat};
  const WallHandle mover = sim.add_wall(make_wall("mover", {0, 0, 0}, {0, 0, 1}, mu));
  sim.particles.add_sphere({0, 0, r - U_h}, r, rho, 0, {}, {}, kFixedTranslation | kFixedRotation);
  sim.settings.model = {NormalLaw::kHertz, law, DampingLaw::kNone};
  sim.set_time_step(dt, "test");
  sim.settings.skin = 2e-8;  // the contact lists are rebuilt every 1e-8 m of wall motion
  sim.initialize();
  Wall& wall = sim.wall(mover);
  auto phase = [&](const Vec3& v, long n) {
    wall.velocity = v;
    sim.run(n);
  };
  CycleResult res;
  phase({u, 0, 0}, n_shear);
  res.peak_shear = -wall.force.x;
  phase({0, 0, -w}, n_normal);
  phase({-u, 0, 0}, n_unshear);
  phase({0, 0, w}, n_normal);
  res.work = sim.energy().work_walls;
  res.shear_energy = fs * fs / (2 * ks_h);
  res.final_shear = -wall.force.x;
  res.final_overlap = r - wall.distance(sim.particles.position[0]);
  res.overlap_h = U_h;
  res.residual = sim.energy().residual();
  res.rebuilds = sim.neighbors().builds;
  std::printf("load cycle (%s shear): peak F_s %.6g N (expected %.6g), final F_s %.3g N, rebuilds %ld\n",
              to_string(law), res.peak_shear, fs, res.final_shear, res.rebuilds);
  std::printf("  net wall work %.4g J = %.4f x stored shear energy %.4g J; ledger residual %.3g J\n", res.work,
              res.work / res.shear_energy, res.shear_energy, res.residual);
  return res;
}

// Tolerances of the cycle: the state must close to 1e-6 (relative; the shear force is a sum of
// ~600 increments), and the net work must vanish to 1e-3 of the stored shear energy (the
// trapezoidal wall work of the Hertz part cancels between steps 2 and 4 to ~1e-7 of it).
constexpr double kCycleStateTol = 1e-6, kCycleWorkTol = 1e-3;

TEST(EnergyConservation, ClosedLoadCycleLinearShearSpringIsConservative) {
  const CycleResult c = run_load_cycle(TangentialLaw::kLinear);
  EXPECT_LT(std::abs(c.final_shear), kCycleStateTol * c.peak_shear);
  EXPECT_NEAR(c.final_overlap, c.overlap_h, kCycleStateTol * c.overlap_h);
  EXPECT_GT(c.rebuilds, 20);  // the wall's shear history survived these
  EXPECT_LT(std::abs(c.work), kCycleWorkTol * c.shear_energy);
  EXPECT_LT(std::abs(c.residual), kCycleWorkTol * c.shear_energy);
}

// PFC3D 3.1's incremental Mindlin law creates the stored shear energy in this cycle
// (W = -F_s^2/(2 k_s(U_h)), derived above); the engine books it as work_shear_stiffness, so the
// ledger still closes.
TEST(EnergyConservation, ClosedLoadCyclePfcMindlinCreatesEnergyAndTheLedgerBooksIt) {
  const CycleResult c = run_load_cycle(TangentialLaw::kMindlin);
  EXPECT_LT(std::abs(c.final_shear), kCycleStateTol * c.peak_shear);
  EXPECT_NEAR(c.final_overlap, c.overlap_h, kCycleStateTol * c.overlap_h);
  EXPECT_NEAR(c.work, -c.shear_energy, kCycleWorkTol * c.shear_energy);
  EXPECT_LT(std::abs(c.residual), kCycleWorkTol * c.shear_energy);
}

// With the shear force rescaled on unloading (LAMMPS mindlin_rescale) the cycle is passive:
// W = F_s^2/(2 k_h) (1 - k_l/k_h) = 1/2 of the stored shear energy here (k_l/k_h = 1/2).
TEST(EnergyConservation, ClosedLoadCycleRescaledMindlinCreatesNoEnergy) {
  const CycleResult c = run_load_cycle(TangentialLaw::kMindlinRescale);
  EXPECT_LT(std::abs(c.final_shear), kCycleStateTol * c.peak_shear);
  EXPECT_NEAR(c.final_overlap, c.overlap_h, kCycleStateTol * c.overlap_h);
  EXPECT_NEAR(c.work, 0.5 * c.shear_energy, kCycleWorkTol * c.shear_energy);
  EXPECT_LT(std::abs(c.residual), kCycleWorkTol * c.shear_energy);
}

}  // namespace
}  // namespace crushlab
