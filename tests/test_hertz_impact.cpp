// Elastic Hertz impacts against the closed-form solution (docs/physics.md §5):
//   delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^{2/5},  F_max = 4/3 E* sqrt(R*) delta_max^{3/2},
//   t_c = 2.868 (m*^2 / (R* E*^2 v))^{1/5}         (v: relative impact speed)
// for two equal spheres head-on, two unequal spheres of one material, and a sphere on a rigid
// wall (m* = m, R* = R, E* = E/(1-nu^2)). No gravity, no damping, no friction; every step is
// recorded; the time step is t_c / 2000.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/simulation.hpp"
#include "physics_test_util.hpp"

namespace crushlab {
namespace {

using namespace test;  // physics_test_util.hpp

// Stated tolerance of the brief: 1% on each of delta_max, F_max, t_c. (The constant 2.868 of
// t_c is itself rounded: the exact value is 2.94336 (15/16)^{2/5} = 2.86835.)
constexpr double kImpactTol = 0.01;
// Elastic rebound: velocity Verlet conserves the energy of one smooth collision to O(dt^2);
// with t_c / 2000 the rebound speed is exact to ~1e-6. Tolerance 1e-4.
constexpr double kReboundTol = 1e-4;
constexpr double kStepsPerContact = 2000;

struct HertzTheory {
  double delta_max, f_max, t_c;
};

HertzTheory hertz_theory(double m_star, double r_star, double e_star, double v) {
  HertzTheory t;
  t.delta_max = std::pow(15.0 * m_star * v * v / (16.0 * e_star * std::sqrt(r_star)), 0.4);
  t.f_max = 4.0 / 3.0 * e_star * std::sqrt(r_star) * std::pow(t.delta_max, 1.5);
  t.t_c = 2.868 * std::pow(m_star * m_star / (r_star * e_star * e_star * v), 0.2);
  return t;
}

// Records the overlap signal (negative = gap) each step and measures max overlap, max force
// and the contact duration between the interpolated zero crossings of the overlap.
struct ImpactRecord {
  double max_overlap = 0, max_force = 0;
  double t_start = -1, t_end = -1;
  double prev_overlap = 0, prev_time = 0;
  long contact_steps = 0;
  void sample(double t, double geometric_overlap, double reported_overlap, double force) {
    if (t > 0 && prev_overlap <= 0 && geometric_overlap > 0)
      t_start = prev_time + (t - prev_time) * (-prev_overlap) / (geometric_overlap - prev_overlap);
    if (t_start >= 0 && t_end < 0 && prev_overlap > 0 && geometric_overlap <= 0)
      t_end = prev_time + (t - prev_time) * prev_overlap / (prev_overlap - geometric_overlap);
    if (reported_overlap > 0) ++contact_steps;
    max_overlap = std::max(max_overlap, reported_overlap);
    max_force = std::max(max_force, force);
    prev_overlap = geometric_overlap;
    prev_time = t;
  }
  bool done() const { return t_end >= 0; }
};

void check(const char* label, const ImpactRecord& rec, const HertzTheory& th) {
  std::printf("%s\n", label);
  report("max overlap [m]", rec.max_overlap, th.delta_max, kImpactTol);
  report("max normal force [N]", rec.max_force, th.f_max, kImpactTol);
  report("contact duration [s]", rec.t_end - rec.t_start, th.t_c, kImpactTol);
  ASSERT_TRUE(rec.done()) << "the bodies never separated";
  EXPECT_LT(rel_err(rec.max_overlap, th.delta_max), kImpactTol);
  EXPECT_LT(rel_err(rec.max_force, th.f_max), kImpactTol);
  EXPECT_LT(rel_err(rec.t_end - rec.t_start, th.t_c), kImpactTol);
  // the contact really was resolved with ~2000 steps
  EXPECT_NEAR(rec.contact_steps, kStepsPerContact, 0.02 * kStepsPerContact);
}

void setup_elastic(Simulation& sim, const Material& m) {
  sim.materials = {m};
  sim.settings.model = {NormalLaw::kHertz, TangentialLaw::kMindlin, DampingLaw::kNone};
  sim.settings.gravity = {0, 0, 0};
  sim.settings.local_damping = 0.0;
}

// Initializes `sim` with t_c / kStepsPerContact and steps it until the bodies separate (at most
// three contact durations, or until a fatal failure), `sample` recording each step.
template <class Sample>
ImpactRecord run_impact(Simulation& sim, const HertzTheory& th, Sample sample) {
  sim.set_time_step(th.t_c / kStepsPerContact, "test");
  sim.initialize();
  ImpactRecord rec;
  const long max_steps = 3 * static_cast<long>(kStepsPerContact);
  for (long s = 0; s < max_steps && !rec.done() && !::testing::Test::HasFatalFailure(); ++s) {
    sim.step();
    sample(rec);
  }
  return rec;
}

// Two spheres on the x axis approaching head-on.
void run_pair_impact(const char* label, double r1, double r2, double v1, double v2) {
  const Material mat = make_material(70e9, 0.25, 2500);
  const double m1 = mat.density * 4.0 / 3.0 * M_PI * r1 * r1 * r1;
  const double m2 = mat.density * 4.0 / 3.0 * M_PI * r2 * r2 * r2;
  const double m_star = m1 * m2 / (m1 + m2), r_star = r1 * r2 / (r1 + r2);
  const double e_star = mat.young_modulus / (2.0 * (1.0 - mat.poisson_ratio * mat.poisson_ratio));
  const double v = v1 - v2;  // closing speed
  const HertzTheory th = hertz_theory(m_star, r_star, e_star, v);

  Simulation sim;
  setup_elastic(sim, mat);
  const double gap = 0.2 * th.delta_max;
  sim.particles.add_sphere({0, 0, 0}, r1, mat.density, 0, {v1, 0, 0});
  sim.particles.add_sphere({r1 + r2 + gap, 0, 0}, r2, mat.density, 0, {v2, 0, 0});
  const ImpactRecord rec = run_impact(sim, th, [&](ImpactRecord& record) {
    const Simulation::PairState ps = sim.pair_state(0, 1);
    const Vec3& x0 = sim.particles.position[0];
    const Vec3& x1 = sim.particles.position[1];
    const double geometric = r1 + r2 - norm(x1 - x0);
    record.sample(sim.time(), geometric, ps.overlap, ps.normal_force);
    if (ps.overlap > 0) {
      // elastic Hertz at every step, and the force on sphere 0 pushes it back along -x
      ASSERT_LT(rel_err(ps.normal_force, 4.0 / 3.0 * e_star * std::sqrt(r_star) * std::pow(geometric, 1.5)), 1e-9);
      ASSERT_LT(std::abs(ps.force_on_first.x + ps.normal_force), 1e-9 * ps.normal_force);
      ASSERT_EQ(sim.pair_state(1, 0).force_on_first.x, -ps.force_on_first.x);
    }
  });
  if (::testing::Test::HasFatalFailure()) return;
  check(label, rec, th);
  // elastic: relative velocity reversed, momentum unchanged
  const double v_after = sim.particles.velocity[0].x - sim.particles.velocity[1].x;
  report("rebound / impact relative speed", -v_after, v, kReboundTol);
  EXPECT_LT(rel_err(-v_after, v), kReboundTol);
  const double p_after = m1 * sim.particles.velocity[0].x + m2 * sim.particles.velocity[1].x;
  EXPECT_NEAR(p_after, m1 * v1 + m2 * v2, 1e-12 * (m1 * std::abs(v1) + m2 * std::abs(v2)));
}

TEST(HertzImpact, TwoEqualSpheresHeadOn) {
  run_pair_impact("two equal spheres, R = 1 mm, 2 x 0.5 m/s", 1e-3, 1e-3, 0.5, -0.5);
}

TEST(HertzImpact, TwoUnequalSpheresHeadOn) {
  // R* = R1 R2/(R1+R2), m* = m1 m2/(m1+m2); the small sphere hits the resting large one
  run_pair_impact("unequal spheres, R = 1 mm and 0.4 mm, 0 and -2 m/s", 1e-3, 0.4e-3, 0.0, -2.0);
}

TEST(HertzImpact, SphereOnRigidWall) {
  const Material mat = make_material(70e9, 0.25, 2500);
  const double r = 1e-3, v = 0.7;
  const double m = mat.density * 4.0 / 3.0 * M_PI * r * r * r;
  const double e_star = mat.young_modulus / (1.0 - mat.poisson_ratio * mat.poisson_ratio);
  const HertzTheory th = hertz_theory(m, r, e_star, v);

  Simulation sim;
  setup_elastic(sim, mat);
  const WallHandle base = sim.add_wall(make_wall("base", {0, 0, 0}, {0, 0, 1}, 0.0));
  sim.particles.add_sphere({0, 0, r + 0.2 * th.delta_max}, r, mat.density, 0, {0, 0, -v});
  const ImpactRecord rec = run_impact(sim, th, [&](ImpactRecord& record) {
    const Wall& w = sim.wall(base);
    const double overlap = r - w.distance(sim.particles.position[0]);
    const double force = -w.force.z;  // the ball pushes the wall down
    record.sample(sim.time(), overlap, w.contacts > 0 ? overlap : 0.0, force);
    if (w.contacts > 0) {
      ASSERT_LT(rel_err(force, 4.0 / 3.0 * e_star * std::sqrt(r) * std::pow(overlap, 1.5)), 1e-9);
      ASSERT_LT(std::abs(w.force.x) + std::abs(w.force.y), 1e-12 * force);
    }
  });
  if (::testing::Test::HasFatalFailure()) return;
  check("sphere on a rigid wall, R = 1 mm, 0.7 m/s", rec, th);
  report("rebound / impact speed", sim.particles.velocity[0].z, v, kReboundTol);
  EXPECT_LT(rel_err(sim.particles.velocity[0].z, v), kReboundTol);
}

}  // namespace
}  // namespace crushlab
