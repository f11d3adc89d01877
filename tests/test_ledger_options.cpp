// The energy ledger (energy_ledger.hpp) under every contact option, against an independent
// bookkeeping of the same impact: the work of all forces integrated from the trajectory.
//
// For velocity Verlet the work of the force F_k computed at step k is exactly
// F_k . (x_{k+1} - x_{k-1}) / 2 (it acts in the second half kick of step k and the first of step
// k+1, and x_{k+1} - x_k = dt v_{k+1/2}); likewise for torques with the rotation dt w_{k+1/2}
// (recovered from the recorded w_{k+1} and torque). After the bodies separate nothing is stored in
// the contact, so the energy the contact took from the bodies, -W_contact, is what the ledger must
// show as dissipated net of the stiffness work: D_slip + D_viscous - W_shear_stiffness. Tolerance:
// 1 % of the kinetic energy brought in, at the default (automatic) time step, for both friction
// limits, Hertz / linear normal, Mindlin / Mindlin-rescale / linear tangential, viscous damping on
// or off, both wall laws, ball-wall and ball-ball, sliding and sticking (rolling) incidences.
// Before issue 30 the "total" friction limit with viscous damping ended up to ~150 % off.
//
// Also the ball-ball torque arm option: in an oblique sliding impact of two equal spheres with
// ball_torque_arm = "radius" the spin change is exactly I dw = R m dv_t (each sphere).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/simulation.hpp"
#include "engine/time_step_policy.hpp"
#include "physics_test_util.hpp"

namespace crushlab {
namespace {

using namespace test;  // physics_test_util.hpp

constexpr double kTol = 1e-2;  // issue 30: closes within 1 % at the default step
const double r = 1e-3, E = 1e9, nu = 0.25, rho = 2500, mu = 0.4;

struct Outcome {
  double input = 0;           // kinetic energy brought in [J]
  double dissipated_indep = 0;  // -W_contact from the trajectory [J]
  double dissipated_ledger = 0;  // D_slip + D_viscous - W_shear_stiffness + E_strain [J]
  double ke_check = 0;        // |KE_end - KE_0 - W_all| / input: the independent bookkeeping itself
  double max_residual = 0;    // largest |ledger residual| / input during the impact
};

// Sphere(s) with velocity v (v.z < 0) hitting the plane z = 0 (two_balls = false) or a resting
// equal sphere below it (two_balls = true); no gravity, no local damping.
Outcome impact(const ContactModel& model, const Vec3& v, const Vec3& w, bool two_balls, double beta) {
  Simulation sim;
  Material m = make_material(E, nu, rho, mu, beta);
  m.normal_stiffness = 2e5;  // linear laws [N/m]: an impact of the same order of duration
  m.shear_stiffness = 1.5e5;
  sim.materials = {m};
  const std::size_t first = sim.particles.add_sphere({0, 0, r * 1.0001}, r, rho, 0, v);
  if (two_balls)
    sim.particles.add_sphere({0, 0, -r * 1.0001}, r, rho, 0, {});
  else
    sim.add_wall(make_wall("plane", {0, 0, 0}, {0, 0, 1}, mu));
  sim.particles.angular_velocity[first] = w;
  sim.settings.model = model;
  sim.settings.gravity = {};
  sim.set_time_step(1.0, "test");
  sim.initialize();
  TimeStepPolicy policy;  // the default: automatic
  apply_time_step_policy(sim, policy, "time_step");
  Particles& p = sim.particles;
  const std::size_t n = p.size();
  auto kinetic = [&] {
    double e = 0;
    for (std::size_t i = 0; i < n; ++i) e += 0.5 * p.mass[i] * norm2(p.velocity[i]) + 0.5 * p.inertia[i] * norm2(p.angular_velocity[i]);
    return e;
  };
  Outcome out;
  const double ke0 = kinetic();
  out.input = ke0;
  // recorded per step: positions, forces, torques, the rotation of the half step
  std::vector<Vec3> x_prev(p.position.begin(), p.position.end()), f_prev(n), t_prev(n);
  double work = 0;
  bool touched = false;
  for (long s = 0; s < 2000000; ++s) {
    const std::vector<Vec3> x0(p.position.begin(), p.position.end());
    sim.step();
    if (s % 100 == 0) apply_time_step_policy(sim, policy, "time_step");
    const double dt = sim.time_step();
    for (std::size_t i = 0; i < n; ++i) {
      // the force and torque of step s-1 over x_{s} - x_{s-2} / 2: half of it now (x_s - x_{s-1}),
      // half of the current ones over the same displacement
      const Vec3 dx = p.position[i] - x0[i];
      // rotation of this step's drift: dt w_{s+1/2}, w_{s+1/2} = w_{s+1} - (dt/2) T_{s+1} / I
      const Vec3 dth = dt * (p.angular_velocity[i] - (0.5 * dt / p.inertia[i]) * p.torque[i]);
      work += 0.5 * dot(f_prev[i] + p.force[i], dx) + 0.5 * dot(t_prev[i] + p.torque[i], dth);
      f_prev[i] = p.force[i];
      t_prev[i] = p.torque[i];
    }
    const EnergyLedger led = sim.energy();
    out.max_residual = std::max(out.max_residual, std::abs(led.residual()) / ke0);
    const bool in = two_balls ? norm(p.position[0] - p.position[1]) < 2 * r : sim.wall(sim.find_wall("plane")).contacts > 0;
    touched = touched || in;
    if (touched && !in) {
      // the last forces (zero: apart) are complete; one step more books nothing
      break;
    }
  }
  EXPECT_TRUE(touched);
  const EnergyLedger led = sim.energy();
  out.dissipated_indep = -work;  // no gravity: all work is the contact's
  out.dissipated_ledger = led.dissipated_slip + led.dissipated_viscous - led.work_shear_stiffness + led.strain_contacts;
  out.ke_check = std::abs(kinetic() - ke0 - work) / ke0;
  return out;
}

struct Option {
  const char* name;
  ContactModel model;
};

std::vector<Option> all_options() {
  std::vector<Option> v;
  for (FrictionLimit fl : {FrictionLimit::kElastic, FrictionLimit::kTotal})
    for (NormalLaw nl : {NormalLaw::kHertz, NormalLaw::kLinear})
      for (TangentialLaw tl : {TangentialLaw::kMindlin, TangentialLaw::kMindlinRescale, TangentialLaw::kLinear})
        for (DampingLaw dl : {DampingLaw::kNone, DampingLaw::kViscous})
          for (WallLaw wl : {WallLaw::kRigidHertz, WallLaw::kPfc31}) {
            ContactModel m{nl, tl, dl};
            m.friction_limit = fl;
            m.wall_law = wl;
            v.push_back({"", m});
          }
  return v;
}

std::string describe(const ContactModel& m) {
  return std::string(to_string(m.friction_limit)) + "/" + to_string(m.normal) + "/" + to_string(m.tangential) + "/" +
         to_string(m.damping) + "/" + to_string(m.wall_law);
}

void check_all(bool two_balls) {
  struct Incidence {
    const char* name;
    Vec3 v, w;
  };
  // sliding throughout; sticking then rolling; a spinning ball meeting it backwards
  const Incidence incidences[] = {{"sliding", {1.0, 0, -0.2}, {}},
                                  {"sticking", {0.05, 0, -0.2}, {}},
                                  {"spinning", {0.1, 0.05, -0.2}, {0, 300, 0}}};
  double worst = 0;
  int runs = 0;
  for (const Option& o : all_options()) {
    if (two_balls && o.model.wall_law == WallLaw::kPfc31) continue;  // no wall: the law does not apply
    for (const Incidence& inc : incidences) {
      const Outcome out = impact(o.model, inc.v, inc.w, two_balls, 0.2);
      const double err = std::abs(out.dissipated_ledger - out.dissipated_indep) / out.input;
      worst = std::max(worst, std::max(err, out.max_residual));
      ++runs;
      // exact for a constant step; the automatic step is re-chosen every 100 steps (a force then
      // acts over two half kicks of different length): 1e-4
      EXPECT_LT(out.ke_check, 1e-4) << describe(o.model) << " " << inc.name;
      EXPECT_LT(err, kTol) << describe(o.model) << " " << inc.name << ": ledger " << out.dissipated_ledger
                           << " J, trajectory " << out.dissipated_indep << " J of " << out.input << " J";
      EXPECT_LT(out.max_residual, kTol) << describe(o.model) << " " << inc.name;
      if (err > 0.2 * kTol || out.max_residual > 0.2 * kTol)
        std::printf("  %-40s %-9s dissipated: ledger %.6e trajectory %.6e (%.2e of input), max residual %.2e\n",
                    describe(o.model).c_str(), inc.name, out.dissipated_ledger, out.dissipated_indep, err,
                    out.max_residual);
    }
  }
  std::printf("  %d impacts, worst relative difference %.3e (tol %.0e)\n", runs, worst, kTol);
}

TEST(LedgerOptions, BallWallImpactsCloseAgainstTheTrajectoryUnderEveryOption) { check_all(false); }
TEST(LedgerOptions, BallBallImpactsCloseAgainstTheTrajectoryUnderEveryOption) { check_all(true); }

// Two equal spheres, one at rest, in an oblique impact that slides throughout (no damping: the
// spring slips at mu F_n). The engine applies T = a n x F to both spheres (F the force on the
// first, n the unit normal from the first to the second, a the lever arm), so over the impact
// I w = sum_k dt a_k n_k x F_k, summed here from the recorded positions and forces: with
// ball_torque_arm = "radius" a = R, with the default "contact_point" a = R - U/2 (U the overlap
// of the step), each to round-off; the two differ (the +0.001 rad/s residue of issue 30 against
// rigid-body impact theory, whose arm is R).
TEST(LedgerOptions, BallTorqueArmOptionsSpinBothSpheresByTheirArmTimesTheTangentialImpulse) {
  double spin[2] = {0, 0};
  for (TorqueArm arm : {TorqueArm::kRadius, TorqueArm::kContactPoint}) {
    Simulation sim;
    sim.materials = {make_material(E, nu, rho, mu, 0.0)};
    sim.particles.add_sphere({0, 0, r * 1.0001}, r, rho, 0, {1.0, 0, -0.2});
    sim.particles.add_sphere({0, 0, -r * 1.0001}, r, rho, 0, {});
    sim.settings.model = {NormalLaw::kHertz, TangentialLaw::kMindlin, DampingLaw::kNone};
    sim.settings.model.ball_torque_arm = arm;
    sim.settings.gravity = {};
    sim.set_time_step(1.0, "test");
    sim.initialize();
    TimeStepPolicy policy;
    apply_time_step_policy(sim, policy, "time_step");  // once: a constant step
    const double dt = sim.time_step();
    Particles& p = sim.particles;
    Vec3 angular_impulse;  // sum dt a n x F on the upper ball (the first of the pair)
    bool touched = false;
    for (long s = 0; s < 1000000; ++s) {
      sim.step();
      const Vec3 d = p.position[1] - p.position[0];
      const double dist = norm(d);
      const bool in = dist < 2 * r;
      if (in) {
        const double a = arm == TorqueArm::kRadius ? r : r - 0.5 * (2 * r - dist);
        angular_impulse += (dt * a) * cross(d / dist, p.force[0]);
      }
      touched = touched || in;
      if (touched && !in) break;
    }
    ASSERT_TRUE(touched);
    const double I = p.inertia[0];
    for (std::size_t i = 0; i < 2; ++i) {
      test::report(arm == TorqueArm::kRadius ? "radius arm: w_y" : "contact-point arm: w_y", p.angular_velocity[i].y,
                   angular_impulse.y / I, 1e-9);
      EXPECT_LT(test::rel_err(p.angular_velocity[i].y, angular_impulse.y / I), 1e-9) << "ball " << i;
    }
    spin[arm == TorqueArm::kRadius ? 0 : 1] = p.angular_velocity[0].y;
  }
  // the options differ by the overlap's share of the arm (U/2R ~ 1e-3 here)
  EXPECT_GT(spin[0], spin[1] * (1 + 1e-5));
}

}  // namespace
}  // namespace crushlab
