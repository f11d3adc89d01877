// Clumps (rigid bodies of member spheres):
//  - mass properties against the parallel-axis theorem computed by hand;
//  - torque-free motion: a symmetric top's figure axis precesses about L at |L| / I_1
//    (Landau & Lifshitz, Mechanics §33) — compared after a full precession period within 1e-4;
//    an asymmetric body conserves momentum, angular momentum and kinetic energy;
//  - a clump dropped on a frictional plane comes to rest with the plane carrying its weight;
//  - releasing a clump hands its momentum and angular momentum to the free members.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/simulation.hpp"
#include "physics_test_util.hpp"

namespace crushlab {
namespace {

Material stone(double friction = 0.5) {
  Material m;
  m.name = "stone";
  m.young_modulus = 1e8;
  m.poisson_ratio = 0.25;
  m.density = 2650;
  m.friction = friction;
  return m;
}

TEST(Clumps, MassPropertiesFromTheMembers) {
  Particles p;
  const double r = 1e-3, rho = 2650;
  p.add_sphere({0, 0, 0}, r, rho, 0);
  p.add_sphere({3e-3, 0, 0}, 2 * r, rho, 0);
  ClumpStore c;
  c.make_clump(p, {0, 1});
  const double m0 = rho * 4.0 / 3.0 * M_PI * r * r * r, m1 = 8 * m0;
  EXPECT_NEAR(c.mass[0], m0 + m1, 1e-12 * m1);
  const double X = m1 * 3e-3 / (m0 + m1);
  EXPECT_NEAR(c.position[0].x, X, 1e-15);
  // about the x axis: the two sphere moments; about y/z: plus m d^2 terms
  const double Ix = 0.4 * m0 * r * r + 0.4 * m1 * 4 * r * r;
  const double Iy = Ix + m0 * X * X + m1 * (3e-3 - X) * (3e-3 - X);
  const Vec3 I = c.principal_inertia[0];  // ascending
  EXPECT_NEAR(I.x, Ix, 1e-12 * Iy);
  EXPECT_NEAR(I.y, Iy, 1e-12 * Iy);
  EXPECT_NEAR(I.z, Iy, 1e-12 * Iy);
  EXPECT_EQ(p.inv_mass[0], 0.0);  // members are kinematic
}

Simulation free_clump(const std::vector<Vec3>& centres, const std::vector<double>& radii, const Vec3& w) {
  Simulation s;
  s.materials = {stone()};
  for (std::size_t k = 0; k < centres.size(); ++k)
    s.particles.add_sphere(centres[k], radii[k], 2650, 0, cross(w, centres[k]), w);
  std::vector<std::uint32_t> all;
  for (std::uint32_t k = 0; k < centres.size(); ++k) all.push_back(k);
  s.clumps.make_clump(s.particles, all);
  s.settings.gravity = {};
  s.set_time_step(1.0, "test");
  return s;
}

TEST(Clumps, SymmetricTopPrecessesAboutTheAngularMomentum) {
  // three equal spheres on a line along (1,1,0)/sqrt2: I_1 = I_2 (transverse) > I_3 (figure axis)
  const Vec3 a = normalized(Vec3{1, 1, 0});
  const double r = 1e-3, d = 2.2e-3;
  Simulation s = free_clump({-d * a, {0, 0, 0}, d * a}, {r, r, r}, {50.0, -20.0, 80.0});
  s.initialize();
  ClumpStore& c = s.clumps;
  const Vec3 L = c.angular_momentum[0];
  const double I1 = c.principal_inertia[0].z, I3 = c.principal_inertia[0].x;
  ASSERT_NEAR(c.principal_inertia[0].y, I1, 1e-12 * I1);
  ASSERT_GT(I1, 2 * I3);
  const Vec3 e3_0 = c.orientation[0].rotate({1, 0, 0});  // figure axis (smallest moment)
  ASSERT_NEAR(std::abs(dot(e3_0, a)), 1.0, 1e-12);
  const double rate = norm(L) / I1, period = 2 * M_PI / rate;
  const long n = 20000;
  s.set_time_step(period / n, "test");
  const double ke0 = s.energy().kinetic();
  s.run(n);
  // analytic: e3 rotated about L-hat by rate * t = 2 pi, i.e. back where it started; check half way too
  const Vec3 e3 = c.orientation[0].rotate({1, 0, 0});
  EXPECT_LT(norm(e3 - e3_0), 1e-4) << "after one precession period";
  EXPECT_LT(norm(c.angular_momentum[0] - L), 1e-12 * norm(L));
  EXPECT_LT(std::abs(s.energy().kinetic() - ke0), 1e-6 * ke0);
  // half a period: e3 is the mirror image of e3_0 across L-hat
  Simulation h = free_clump({-d * a, {0, 0, 0}, d * a}, {r, r, r}, {50.0, -20.0, 80.0});
  h.initialize();
  h.set_time_step(period / n, "test");
  h.run(n / 2);
  const Vec3 Lh = normalized(L);
  const Vec3 expected = 2 * dot(e3_0, Lh) * Lh - e3_0;
  EXPECT_LT(norm(h.clumps.orientation[0].rotate({1, 0, 0}) - expected), 1e-4);
}

TEST(Clumps, AsymmetricBodyConservesMomentumAndEnergy) {
  Simulation s = free_clump({{0, 0, 0}, {2.5e-3, 0.3e-3, 0}, {-0.5e-3, 2.2e-3, 0.4e-3}, {0.3e-3, 0.2e-3, 1.9e-3}},
                            {1e-3, 0.8e-3, 1.2e-3, 0.9e-3}, {30.0, -70.0, 45.0});
  s.particles.velocity[0] += {0.1, 0, 0};  // some translation too
  s.initialize();
  const Vec3 P = s.clumps.mass[0] * s.clumps.velocity[0], L = s.clumps.angular_momentum[0];
  const double ke0 = s.energy().kinetic();
  s.set_time_step(2e-5, "test");
  s.run(20000);  // ~ 10 rotations
  EXPECT_LT(norm(s.clumps.mass[0] * s.clumps.velocity[0] - P), 1e-14 * norm(P));
  EXPECT_LT(norm(s.clumps.angular_momentum[0] - L), 1e-12 * norm(L));
  EXPECT_LT(std::abs(s.energy().kinetic() - ke0), 1e-6 * ke0);
  // members stay rigidly attached
  EXPECT_NEAR(norm(s.particles.position[1] - s.particles.position[0]), std::hypot(2.5e-3, 0.3e-3), 1e-15);
}

TEST(Clumps, DroppedClumpComesToRestOnAPlane) {
  Simulation s;
  s.materials = {stone()};
  const std::vector<Vec3> c = {{0, 0, 3e-3}, {2e-3, 0, 3.2e-3}, {1e-3, 1.7e-3, 3.1e-3}, {1e-3, 0.6e-3, 4.7e-3}};
  for (const Vec3& x : c) s.particles.add_sphere(x, 1.1e-3, 2650, 0);
  s.clumps.make_clump(s.particles, {0, 1, 2, 3});
  const WallHandle base_wall = s.add_wall(test::make_wall("base", {}, {0, 0, 1}, 0.5));
  s.settings.gravity = {0, 0, -9.81};
  s.settings.local_damping = 0.7;
  test::initialize_at_critical_fraction(s, 0.3);
  long steps = 0;
  for (; steps < 400000; steps += 1000) {
    s.run(1000);
    if (s.wall(base_wall).contacts >= 3 && s.energy().kinetic() < 1e-18) break;
  }
  const double weight = s.clumps.mass[0] * 9.81;
  std::printf("clump at rest after %ld steps: KE %.3e J, base force %.6e N, weight %.6e N\n", steps,
              s.energy().kinetic(), -s.wall(base_wall).force.z, weight);
  EXPECT_GE(s.wall(base_wall).contacts, 3);
  EXPECT_LT(s.energy().kinetic(), 1e-18);
  EXPECT_NEAR(-s.wall(base_wall).force.z, weight, 1e-3 * weight);
  EXPECT_LT(s.energy().relative_error(), 0.01);
}

TEST(Clumps, ReleaseHandsOverMomentumAndAngularMomentum) {
  Simulation s = free_clump({{0, 0, 0}, {2.5e-3, 0, 0}, {0, 2.5e-3, 0}}, {1e-3, 1e-3, 1e-3}, {10.0, 20.0, -30.0});
  s.initialize();
  s.set_time_step(1e-5, "test");
  s.run(100);
  const Vec3 P = s.clumps.mass[0] * s.clumps.velocity[0], L = s.clumps.angular_momentum[0], X = s.clumps.position[0];
  s.clumps.release(s.particles, 0);
  Vec3 Pm, Lm;
  for (std::size_t i = 0; i < 3; ++i) {
    const Particles& p = s.particles;
    EXPECT_GT(p.inv_mass[i], 0.0);
    Pm += p.mass[i] * p.velocity[i];
    Lm += p.mass[i] * cross(p.position[i] - X, p.velocity[i]) + p.inertia[i] * p.angular_velocity[i];
  }
  EXPECT_LT(norm(Pm - P), 1e-12 * (norm(P) + 1e-30) + 1e-20);
  EXPECT_LT(norm(Lm - L), 1e-9 * norm(L));
  EXPECT_FALSE(s.clumps.active(0));
}

}  // namespace
}  // namespace crushlab
