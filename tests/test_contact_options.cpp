// The contact-law options a case can choose (docs/case_files.md, [contact] and time steps),
// each against its closed form:
//  - friction_limit = "total": an oblique, fully sliding impact of a sphere on a wall with viscous
//    damping changes the tangential velocity by mu times the change of the normal velocity
//    (Coulomb on the total forces, rigid-body theory); "elastic" (PFC: the spring alone slips at
//    mu F_n,elastic, the shear dashpot only acts while sticking) differs;
//  - wall_torque_arm = "radius": the spin change is I dw = R m dv_t exactly (the force's arm is R);
//  - the automatic time step resolves an impact with at least steps_per_impact (default 50) steps
//    and then reproduces the restitution coefficient of the damping map within 0.5%.
#include <gtest/gtest.h>

#include <cmath>

#include "contact/hertz_normal.hpp"
#include "contact/mindlin_tangential.hpp"
#include "contact/pair_properties.hpp"
#include "contact/viscous_damping.hpp"
#include "engine/simulation.hpp"
#include "engine/time_step_policy.hpp"
#include "physics_test_util.hpp"

namespace crushlab {
namespace {

using namespace test;  // physics_test_util.hpp

const double r = 1e-3, E = 1e9, nu = 0.25, rho = 2500, mu = 0.2;

struct ImpactResult {
  Vec3 v_in, v_out, w_out;
  long steps_in_contact = 0;
  double m = 0;
};

// A sphere approaching the plane z = 0 with velocity v (v.z < 0), no gravity, no local damping.
ImpactResult impact(const ContactModel& model, const Vec3& v, double restitution, double dt_fixed = 0) {
  const double beta = damping_ratio_from_restitution(restitution, 1.5);
  Simulation sim;
  sim.materials = {make_material(E, nu, rho, 0.0, beta)};
  const WallHandle plane = sim.add_wall(make_wall("plane", {0, 0, 0}, {0, 0, 1}, mu));
  sim.particles.add_sphere({0, 0, r * 1.0001}, r, rho, 0, v);
  sim.settings.model = model;
  sim.settings.gravity = {};
  sim.set_time_step(1.0, "test");
  sim.initialize();
  TimeStepPolicy policy;
  if (dt_fixed > 0) {
    policy.automatic = false;
    policy.fixed = dt_fixed;
  }
  apply_time_step_policy(sim, policy, "time_step");
  ImpactResult out;
  out.v_in = v;
  out.m = sim.particles.mass[0];
  bool touched = false;
  for (long s = 0; s < 10000000; ++s) {
    sim.step();
    if (s % 100 == 0) apply_time_step_policy(sim, policy, "time_step");
    const bool in = sim.wall(plane).contacts > 0;
    out.steps_in_contact += in;
    touched = touched || in;
    if (touched && !in && sim.particles.position[0].z > r) break;
  }
  out.v_out = sim.particles.velocity[0];
  out.w_out = sim.particles.angular_velocity[0];
  return out;
}

ContactModel viscous_model(FrictionLimit limit, WallTorqueArm arm) {
  ContactModel m{NormalLaw::kHertz, TangentialLaw::kMindlin, DampingLaw::kViscous};
  m.friction_limit = limit;
  m.wall_torque_arm = arm;
  return m;
}

TEST(ContactOptions, TotalFrictionLimitGivesMuTimesTheNormalImpulseInASlidingImpact) {
  const Vec3 v{1.0, 0, -0.2};  // v_t / v_n = 5 >> (1 + e) mu (7/2): slides throughout
  const ImpactResult tot = impact(viscous_model(FrictionLimit::kTotal, WallTorqueArm::kRadius), v, 0.5);
  const ImpactResult el = impact(viscous_model(FrictionLimit::kElastic, WallTorqueArm::kRadius), v, 0.5);
  const double dvn_t = tot.v_out.z - tot.v_in.z, dvt_t = tot.v_in.x - tot.v_out.x;
  const double dvn_e = el.v_out.z - el.v_in.z, dvt_e = el.v_in.x - el.v_out.x;
  // The sum of spring and dashpot is limited at every step, so the friction impulse is mu times
  // the normal impulse to round-off (tolerance 1e-9).
  report("total: dv_t / dv_n", dvt_t / dvn_t, mu, 1e-9);
  EXPECT_LT(rel_err(dvt_t / dvn_t, mu), 1e-9);
  // PFC's elastic limit leaves out the normal dashpot force (net positive for e < 1): less
  // friction impulse than mu times the normal impulse.
  report("elastic: dv_t / dv_n (expected below mu)", dvt_e / dvn_e, mu, 0);
  EXPECT_LT(dvt_e / dvn_e, 0.99 * mu);
}

TEST(ContactOptions, RadiusTorqueArmSpinsTheSphereByRTimesTheTangentialImpulse) {
  const Vec3 v{1.0, 0, -0.2};
  const ImpactResult a = impact(viscous_model(FrictionLimit::kTotal, WallTorqueArm::kRadius), v, 0.5);
  const double I = 0.4 * a.m * r * r;
  const double dvt = a.v_in.x - a.v_out.x;
  // friction -F e_x acts at -R e_z from the centre: torque (-R e_z) x (-F e_x) = R F e_y, so
  // I w_y = R m dv_t.
  const double expected = r * a.m * dvt / I;
  report("radius arm: w_y", a.w_out.y, expected, 1e-9);
  EXPECT_LT(rel_err(a.w_out.y, expected), 1e-9);
  const ImpactResult b = impact(viscous_model(FrictionLimit::kTotal, WallTorqueArm::kContactPoint), v, 0.5);
  const double expected_b = r * b.m * (b.v_in.x - b.v_out.x) / I;
  report("contact-point arm: w_y (below R m dv_t / I)", b.w_out.y, expected_b, 0);
  EXPECT_LT(b.w_out.y, expected_b);
}

TEST(ContactOptions, AutomaticTimeStepResolvesAnImpactAndItsRestitution) {
  const Vec3 v{0, 0, -1.0};
  const ImpactResult a = impact(viscous_model(FrictionLimit::kElastic, WallTorqueArm::kContactPoint), v, 0.5);
  const double e = a.v_out.z / -a.v_in.z;
  std::printf("  steps in contact %ld (policy: >= 50)\n", a.steps_in_contact);
  EXPECT_GE(a.steps_in_contact, 49);  // the duration estimate is the elastic one; damping shortens it a little
  report("restitution coefficient", e, 0.5, 5e-3);
  EXPECT_LT(rel_err(e, 0.5), 5e-3);
}

}  // namespace
}  // namespace crushlab

namespace crushlab {
namespace {

// platen_contact / wall_law = "pfc3d_3_1": PFC3D 3.1's ball-ball Hertz-Mindlin law (report Eq. 8)
// with the ball's properties and R~ = R_ball, against its formulas written out (not via E*, G*).
TEST(ContactOptions, Pfc31WallLawIsTheReportEquation8WithTheBallRadius) {
  const Material m = test::make_material(90e9, 0.08, 2650);
  const double G = m.shear_modulus(), nu = m.poisson_ratio, R = 0.25e-3, U = 1e-7;
  const PairProperties pfc = ball_wall_properties_pfc31(m, 0.0), rigid = ball_wall_properties(m, 0.0);
  const double F_eq8 = 2 * G * std::sqrt(2 * R) / (3 * (1 - nu)) * std::pow(U, 1.5);
  const double F = hertz_normal(pfc.e_star, R, U).force;
  report("pfc3d_3_1: normal force", F, F_eq8, 1e-13);
  EXPECT_LT(rel_err(F, F_eq8), 1e-13);
  const double ks_pfc = 2 * std::cbrt(G * G * 3 * (1 - nu) * R) / (2 - nu) * std::cbrt(F_eq8);
  const double ks = mindlin_shear_stiffness(pfc.g_star, R, U);
  report("pfc3d_3_1: shear stiffness", ks, ks_pfc, 1e-13);
  EXPECT_LT(rel_err(ks, ks_pfc), 1e-13);
  // and 2 sqrt(2) softer than the rigid plane, normal and shear
  EXPECT_NEAR(hertz_normal(rigid.e_star, R, U).force / F, 2 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(mindlin_shear_stiffness(rigid.g_star, R, U) / ks, 2 * std::sqrt(2.0), 1e-12);
}

}  // namespace
}  // namespace crushlab
