// Servo-controlled walls: a loose random pack in a box of six servo walls is compressed to an
// isotropic 1 kPa (report §2 step 2) and must reach it on all six walls within 1% and stay there.
#include <gtest/gtest.h>

#include <random>

#include "engine/servo_box.hpp"

namespace crushlab {
namespace {

TEST(ServoWalls, PackReachesAndHoldsIsotropicTargetStress) {
  Simulation s;
  Material m;
  m.name = "soft";
  m.young_modulus = 10e6;  // the report's generation stiffness (10 MPa)
  m.poisson_ratio = 0.2;
  m.density = 2650;
  m.friction = 0.0;
  s.materials = {m};
  // random sequential addition of 400 spheres (r 0.2 .. 0.3 mm) in a 6 mm cube
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double L = 6e-3;
  while (s.particles.size() < 400) {
    const double r = 0.2e-3 + 0.1e-3 * u(rng);
    const Vec3 x{r + (L - 2 * r) * u(rng), r + (L - 2 * r) * u(rng), r + (L - 2 * r) * u(rng)};
    bool free = true;
    for (std::size_t i = 0; i < s.particles.size() && free; ++i)
      free = norm(s.particles.position[i] - x) >= s.particles.radius[i] + r;
    if (free) s.particles.add_sphere(x, r, m.density, 0);
  }
  const double target = 1e3;
  ServoBox::add_walls(s, {0, 0, 0}, {L, L, L}, target, 0.05);
  s.settings.gravity = {};
  s.settings.local_damping = 0.7;
  s.set_time_step(1.0, "test");
  s.initialize();
  s.set_time_step(0.5 * s.critical_time_step().critical, "test");
  const long reached = ServoBox::run_to_target(s, 0.01, 200, 50, 400000);
  ASSERT_GT(reached, 0) << "servo did not reach the target; deviation " << ServoBox::max_deviation(s);
  // and it holds: 20,000 more steps, every 100 steps within 1%
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    for (int j = 0; j < 100; ++j) {
      ServoBox::update_areas(s);
      s.step();
    }
    worst = std::max(worst, ServoBox::max_deviation(s));
  }
  std::printf("servo: reached 1%% after %ld steps; worst deviation afterwards %.3e\n", reached, worst);
  EXPECT_LT(worst, 0.01);
  for (WallHandle h : ServoBox::walls(s)) EXPECT_GT(s.wall(h).contacts, 5);
}

}  // namespace
}  // namespace crushlab
