// Determinism: the same set-up gives bit-identical results whatever the number of threads, and
// spatial sorting only renumbers particles. The system is large enough (> 8192 particles and
// pairs) for every parallel loop of the engine to run in parallel.
#include <gtest/gtest.h>
#include <omp.h>

#include <random>

#include "contact/viscous_damping.hpp"
#include "engine/simulation.hpp"
#include "physics_test_util.hpp"

using namespace crushlab;

namespace {

Simulation make_pack(unsigned seed) {
  Simulation s;
  const Material m = test::make_material(90e9, 0.08, 2650, 0.5, 0.2);
  s.materials = {m};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double r = 1e-4, a = 1.98 * r;  // lattice spacing slightly below 2r: contacts at t = 0
  const int nx = 22, ny = 22, nz = 22;  // 10648 particles
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const Vec3 x{(i + 1) * a + 0.01 * r * u(rng), (j + 1) * a + 0.01 * r * u(rng), (k + 1) * a + 0.01 * r * u(rng)};
        s.particles.add_sphere(x, r * (1.0 + 0.005 * u(rng)), m.density, 0, {0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng)},
                               {100 * u(rng), 100 * u(rng), 100 * u(rng)});
      }
  const double L = (nx + 1) * a;
  for (int d = 0; d < 3; ++d) {
    Wall lo, hi;
    lo.name = std::string(1, "xyz"[d]) + "_lo";
    hi.name = std::string(1, "xyz"[d]) + "_hi";
    lo.normal[d] = 1.0;
    hi.normal[d] = -1.0;
    hi.point[d] = L;
    lo.friction = hi.friction = 0.3;
    s.add_wall(lo);
    s.add_wall(hi);
  }
  s.wall(s.find_wall("z_hi")).velocity = {0, 0, -0.05};
  s.settings.model = {NormalLaw::kHertz, TangentialLaw::kMindlin, DampingLaw::kViscous};
  s.settings.gravity = {0, 0, -9.81};
  s.settings.local_damping = 0.3;
  s.set_time_step(2e-9, "test");
  s.settings.skin = 0.02 * r;  // small skin: several neighbour rebuilds during the run
  return s;
}

void run_with_threads(Simulation& s, int threads, long steps) {
  omp_set_num_threads(threads);
  s.initialize();
  s.run(steps);
}

}  // namespace

TEST(Determinism, BitIdenticalForOneAndTwoThreads) {
  Simulation a = make_pack(7), b = make_pack(7);
  ASSERT_GT(a.particles.size(), 8192u);
  run_with_threads(a, 1, 400);
  run_with_threads(b, 2, 400);
  EXPECT_GT(a.neighbors().size(), 8192u);
  EXPECT_GT(a.ball_ball_contacts(), 1000);
  EXPECT_GT(a.neighbors().builds, 1);  // history was carried over rebuilds
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    ASSERT_EQ(a.particles.position[i], b.particles.position[i]) << "particle " << i;
    ASSERT_EQ(a.particles.velocity[i], b.particles.velocity[i]) << "particle " << i;
    ASSERT_EQ(a.particles.angular_velocity[i], b.particles.angular_velocity[i]) << "particle " << i;
  }
  const EnergyLedger ea = a.energy(), eb = b.energy();
  EXPECT_EQ(ea.dissipated_local, eb.dissipated_local);
  EXPECT_EQ(ea.dissipated_viscous, eb.dissipated_viscous);
  EXPECT_EQ(ea.dissipated_slip, eb.dissipated_slip);
  EXPECT_EQ(ea.strain_contacts, eb.strain_contacts);
  EXPECT_EQ(a.wall(a.find_wall("z_hi")).work, b.wall(b.find_wall("z_hi")).work);
  omp_set_num_threads(1);
}

TEST(Determinism, SpatialSortOnlyRenumbers) {
  // Sorting changes the summation order, so agreement is to round-off, not bitwise.
  Simulation a = make_pack(11), b = make_pack(11);
  b.sort_spatially();
  bool moved = false;
  for (std::size_t i = 0; i < b.particles.size(); ++i) moved = moved || b.particles.id[i] != i;
  EXPECT_TRUE(moved);
  run_with_threads(a, 1, 100);
  run_with_threads(b, 1, 100);
  const auto inv = b.particles.index_of_id();
  double max_dx = 0.0;
  for (std::size_t i = 0; i < a.particles.size(); ++i)
    max_dx = std::max(max_dx, norm(a.particles.position[i] - b.particles.position[inv[i]]));
  EXPECT_LT(max_dx, 1e-15);  // [m]; displacements during the run are ~1e-9 m
  EXPECT_NEAR(a.energy().strain_contacts, b.energy().strain_contacts, 1e-9 * a.energy().strain_contacts);
}
