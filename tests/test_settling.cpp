// Static equilibrium of a settled pack: a polydisperse Hertz-Mindlin pack falls under gravity into
// a box with frictionless side walls and base (ball friction 0.5, local damping 0.7) and is run
// until Simulation::equilibrium().max_ratio() < 1e-5. Then Newton's first law for the whole pack:
// the base carries the total weight, the frictionless side walls carry nothing vertically.
// Young's modulus is lowered (1e7 Pa, overlaps ~0.3% of R) to keep the run short.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/simulation.hpp"
#include "physics_test_util.hpp"

namespace crushlab {
namespace {

using namespace test;  // physics_test_util.hpp

// Brief: base force = total weight within 0.1%. With max unbalanced force < 1e-5 x max contact
// force (~10 weights of a grain) the sum of all unbalanced forces is bounded by
// N x 1e-5 x 10 m g ~ 1e-4 of the weight even if they all pointed the same way.
constexpr double kWeightTol = 1e-3;
constexpr double kEquilibriumRatio = 1e-5;

TEST(Settling, BaseCarriesTheWeightOfASettledPack) {
  const int nx = 6, ny = 6, nz = 9;
  const double r_min = 0.6e-3, r_max = 1.2e-3, a = 2.5e-3, rho = 2500, g = 9.81;
  Simulation sim;
  sim.materials = {make_material(1e7, 0.3, rho, 0.5)};
  add_lattice_pack(sim, {0, 0, 0}, a, nx, ny, nz, r_min, r_max, rho, 0.05, 7);
  const double Lx = nx * a, Ly = ny * a;
  sim.add_wall(make_wall("x-", {0, 0, 0}, {1, 0, 0}));
  sim.add_wall(make_wall("x+", {Lx, 0, 0}, {-1, 0, 0}));
  sim.add_wall(make_wall("y-", {0, 0, 0}, {0, 1, 0}));
  sim.add_wall(make_wall("y+", {0, Ly, 0}, {0, -1, 0}));
  sim.add_wall(make_wall("base", {0, 0, 0}, {0, 0, 1}));
  sim.settings.model = {NormalLaw::kHertz, TangentialLaw::kMindlin, DampingLaw::kNone};
  sim.settings.gravity = {0, 0, -g};
  sim.settings.local_damping = 0.7;
  // Rayleigh bound before contacts; once settled the contact estimate is checked below
  initialize_at_critical_fraction(sim, 0.2);

  double weight = 0;
  for (double m : sim.particles.mass) weight += m * g;
  const long check_every = 500, max_steps = 200000;
  EquilibriumMeasures eq;
  long steps = 0;
  while (steps < max_steps) {
    sim.run(check_every);
    steps += check_every;
    eq = sim.equilibrium();
    if (steps > 5000 && eq.max_ratio() < kEquilibriumRatio) break;
  }
  const Wall& base = sim.wall(sim.find_wall("base"));
  double side_z = 0, side_max = 0;
  for (const char* name : {"x-", "x+", "y-", "y+"}) {
    const Wall& w = sim.wall(sim.find_wall(name));
    side_z += std::abs(w.force.z);
    side_max = std::max(side_max, std::abs(w.force.x) + std::abs(w.force.y));
  }
  double zmax = 0;
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    zmax = std::max(zmax, sim.particles.position[i].z + sim.particles.radius[i]);
  const TimeStepEstimate crit = sim.critical_time_step();
  std::printf("settling: %zu spheres, %ld steps of %.3g s (critical now %.3g s, %s); pack height %.2f mm\n",
              sim.particles.size(), steps, sim.time_step(), crit.critical,
              crit.from_contacts ? "contacts" : "Rayleigh", zmax * 1e3);
  std::printf("  equilibrium: max ratio %.2e, mean ratio %.2e, %ld contacts (base %d)\n", eq.max_ratio(),
              eq.mean_ratio(), eq.contacts, base.contacts);
  report("base wall force -F_z [N]", -base.force.z, weight, kWeightTol);
  std::printf("  side walls: sum |F_z| %.3g N, sum |F_x|+|F_y| %.3g N\n", side_z, side_max);
  ASSERT_LT(eq.max_ratio(), kEquilibriumRatio) << "did not reach equilibrium in " << max_steps << " steps";
  EXPECT_LT(rel_err(-base.force.z, weight), kWeightTol);
  EXPECT_EQ(side_z, 0.0);  // frictionless walls: their forces are along their normals exactly
  EXPECT_EQ(std::abs(base.force.x) + std::abs(base.force.y), 0.0);
  EXPECT_GT(side_max, 0.0);  // the pack does lean on the side walls
  EXPECT_LT(sim.time_step(), 0.5 * crit.critical);
  // settled: no ball is floating (every ball's lowest point below the initial lattice's top)
  EXPECT_LT(zmax, nz * a);
}

}  // namespace
}  // namespace crushlab
