// Coefficient of restitution of viscously damped impacts (docs/physics.md §3).
//
// For e = 0.2, 0.3, ..., 0.9 the material's damping ratio is set to
// damping_ratio_from_restitution(e, 1.5) (Hertz) or (e, 1.0) (linear spring); a head-on impact of
// two equal spheres and of a sphere on a rigid wall must rebound with (relative) speed e times
// the impact speed. No gravity, no friction, time step = undamped contact duration / 2000.
// Since c = 2 beta sqrt(m* k_n(U)) makes e independent of the impact speed, two speeds are tried.
#include <gtest/gtest.h>

#include <cmath>

#include "contact/viscous_damping.hpp"
#include "engine/simulation.hpp"
#include "physics_test_util.hpp"

namespace crushlab {
namespace {

using namespace test;  // physics_test_util.hpp

// Tolerance of the brief: rebound / impact speed within 2% (relative) of e.
constexpr double kRestitutionTol = 0.02;
constexpr double kStepsPerContact = 2000;

enum class Target { kSphere, kWall };

// Runs one impact with damping ratio beta; returns rebound speed / impact speed.
double impact_restitution(NormalLaw law, Target target, double beta, double v) {
  const double r = 1e-3, E = 70e9, nu = 0.25, rho = 2500;
  Material mat = make_material(E, nu, rho, 0.0, beta);
  mat.normal_stiffness = 2e6;  // linear law only [N/m]
  mat.shear_stiffness = 1e6;
  const double m = rho * 4.0 / 3.0 * M_PI * r * r * r;
  const double m_star = target == Target::kWall ? m : 0.5 * m;
  const double r_star = target == Target::kWall ? r : 0.5 * r;
  const double e_star = target == Target::kWall ? E / (1 - nu * nu) : E / (2 * (1 - nu * nu));
  const double kn = target == Target::kWall ? mat.normal_stiffness : 0.5 * mat.normal_stiffness;  // springs in series
  // undamped contact duration
  const double t_c = law == NormalLaw::kHertz
                         ? 2.868 * std::pow(m_star * m_star / (r_star * e_star * e_star * v), 0.2)
                         : M_PI * std::sqrt(m_star / kn);
  Simulation sim;
  sim.materials = {mat};
  sim.settings.model = {law, law == NormalLaw::kHertz ? TangentialLaw::kMindlin : TangentialLaw::kLinear,
                        DampingLaw::kViscous};
  sim.settings.gravity = {0, 0, 0};
  sim.set_time_step(t_c / kStepsPerContact, "test");
  // the contact starts in the middle of a step (step 100): the onset of the linear law's damping
  // force c v is a jump, and its timing within the step would otherwise add an O(dt) scatter
  const double gap = 100.5 * v * sim.time_step();
  if (target == Target::kWall) {
    sim.add_wall(make_wall("base", {0, 0, 0}, {0, 0, 1}, 0.0));
    sim.particles.add_sphere({0, 0, r + gap}, r, rho, 0, {0, 0, -v});
  } else {
    sim.particles.add_sphere({0, 0, 0}, r, rho, 0, {0, 0, 0.5 * v});
    sim.particles.add_sphere({0, 0, 2 * r + gap}, r, rho, 0, {0, 0, -0.5 * v});
  }
  sim.initialize();
  auto overlap = [&] {
    return target == Target::kWall ? r - sim.particles.position[0].z
                                   : 2 * r - (sim.particles.position[1].z - sim.particles.position[0].z);
  };
  bool touched = false;
  const long max_steps = 10 * static_cast<long>(kStepsPerContact);  // damping lengthens the contact
  long s = 0;
  for (; s < max_steps; ++s) {
    sim.step();
    if (overlap() > 0) touched = true;
    if (touched && overlap() < 0) break;
  }
  EXPECT_TRUE(touched);
  EXPECT_LT(s, max_steps) << "no separation";
  const double v_rebound = target == Target::kWall ? sim.particles.velocity[0].z
                                                   : sim.particles.velocity[1].z - sim.particles.velocity[0].z;
  return v_rebound / v;
}

void check_law(NormalLaw law, Target target, const char* label) {
  std::printf("%s\n", label);
  double worst = 0;
  for (int k = 2; k <= 9; ++k) {
    const double e = 0.1 * k;
    const double beta = damping_ratio_from_restitution(e, law == NormalLaw::kHertz ? 1.5 : 1.0);
    for (double v : {0.1, 1.0}) {
      const double measured = impact_restitution(law, target, beta, v);
      const double err = rel_err(measured, e);
      worst = std::max(worst, err);
      std::printf("  e %.1f, v %.1f m/s: measured %.6f  rel.err %.2e  (tol %.0e)\n", e, v, measured, err,
                  kRestitutionTol);
      EXPECT_LT(err, kRestitutionTol) << label << ", e " << e << ", v " << v;
    }
  }
  std::printf("  worst rel.err %.2e\n", worst);
}

TEST(Restitution, HertzSphereSphere) { check_law(NormalLaw::kHertz, Target::kSphere, "Hertz, sphere-sphere"); }
TEST(Restitution, HertzSphereWall) { check_law(NormalLaw::kHertz, Target::kWall, "Hertz, sphere-wall"); }
TEST(Restitution, LinearSphereSphere) { check_law(NormalLaw::kLinear, Target::kSphere, "linear, sphere-sphere"); }
TEST(Restitution, LinearSphereWall) { check_law(NormalLaw::kLinear, Target::kWall, "linear, sphere-wall"); }

}  // namespace
}  // namespace crushlab
