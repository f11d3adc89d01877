// The engine's public API that bindings build on (engine/simulation.hpp): walls by handle, the one
// owner of the time step, and the structure-of-arrays views, which must show the same numbers as
// the copying queries (ball_ball_contact_list, wall_contact_list) computed the other way.
#include <gtest/gtest.h>

#include <stdexcept>

#include "engine/simulation.hpp"
#include "physics_test_util.hpp"

namespace crushlab {
namespace {

// Three overlapping balls in a row resting on a base wall, one force evaluation done.
Simulation three_balls_on_a_wall(WallHandle& base) {
  Simulation sim;
  sim.materials = {test::make_material(1e8, 0.3, 2500, 0.5)};
  const double r = 1e-3;
  for (int k = 0; k < 3; ++k) sim.particles.add_sphere({k * 1.9 * r, 0, 0.99 * r}, r, 2500, 0);
  base = sim.add_wall(test::make_wall("base", {0, 0, 0}, {0, 0, 1}, 0.5));
  sim.set_time_step(1e-8, "test: fixed");
  sim.initialize();
  return sim;
}

TEST(SimulationApi, WallsAreAddressedByTheHandleAddWallReturned) {
  WallHandle base;
  EXPECT_FALSE(base.valid());
  Simulation sim = three_balls_on_a_wall(base);
  ASSERT_TRUE(base.valid());
  EXPECT_EQ(sim.find_wall("base"), base);
  EXPECT_FALSE(sim.find_wall("no such wall").valid());
  EXPECT_THROW(sim.wall(sim.find_wall("no such wall")), std::out_of_range);
  EXPECT_EQ(&sim.wall(base), &sim.walls()[0]);
  EXPECT_EQ(sim.wall(base).contacts, 3);  // every ball overlaps the base by 1% of its radius
  EXPECT_THROW(sim.add_wall(Wall{}), std::logic_error);  // after initialize(): refused
}

TEST(SimulationApi, TheTimeStepHasOneWriterWithAReason) {
  WallHandle base;
  Simulation sim = three_balls_on_a_wall(base);
  EXPECT_EQ(sim.time_step(), 1e-8);
  EXPECT_EQ(sim.time_step_reason(), "test: fixed");
  EXPECT_THROW(sim.set_time_step(0.0, "zero"), std::invalid_argument);
  EXPECT_EQ(sim.time_step(), 1e-8);  // unchanged by a refused value
  sim.set_time_step(2e-8, "test: halved rate");
  sim.step();
  EXPECT_DOUBLE_EQ(sim.time(), 2e-8);
  EXPECT_EQ(sim.time_step_reason(), "test: halved rate");
}

TEST(SimulationApi, ArrayViewsShowTheStateWithoutCopies) {
  WallHandle base;
  Simulation sim = three_balls_on_a_wall(base);
  sim.run(5);
  EXPECT_EQ(sim.positions().data(), sim.particles.position.data());
  EXPECT_EQ(sim.forces().size(), 3u);
  EXPECT_EQ(sim.radii()[1], sim.particles.radius[1]);
  // the touching pairs of the pair arrays are the ball-ball contact list, in the same order
  const Simulation::PairArrays pa = sim.pair_arrays();
  const ContactList cl = sim.ball_ball_contact_list();
  std::size_t n = 0;
  for (std::size_t k = 0; k < pa.first.size(); ++k) {
    if (pa.normal_stiffness[k] <= 0) continue;
    ASSERT_LT(n, cl.first.size());
    EXPECT_EQ(pa.first[k], cl.first[n]);
    EXPECT_EQ(pa.second[k], cl.second[n]);
    EXPECT_EQ(pa.load[k].force, cl.force_on_first[n]);
    ++n;
  }
  EXPECT_EQ(n, cl.first.size());
  EXPECT_EQ(n, 2u);  // neighbours 0-1 and 1-2 overlap (centres 1.9 r apart), 0-2 do not
  // the sum of the forces the wall exerts on the balls is minus the force on the wall
  const WallContactList wl = sim.wall_contact_list();
  Vec3 on_balls;
  for (std::size_t k = 0; k < wl.wall.size(); ++k) {
    EXPECT_EQ(wl.wall[k], base);
    on_balls += wl.force_on_particle[k];
  }
  EXPECT_NEAR(on_balls.z, -sim.wall(base).force.z, 1e-12 * std::abs(on_balls.z));
  EXPECT_GT(on_balls.z, 0.0);
}

}  // namespace
}  // namespace crushlab
