// ServoBox: six axis-aligned rigid walls forming a box, servo-controlled to an isotropic target
// stress (report §2 step 2: isotropic compression to 1 kPa). The walls are named x_min, x_max,
// y_min, y_max, z_min, z_max (found by name: Simulation::find_wall); their loaded areas follow the
// current box.
#pragma once
#include <array>

#include "engine/simulation.hpp"

namespace crushlab {

struct ServoBox {
  // Adds the six walls around [lo, hi] (frictionless), servo-controlled to `stress` [Pa].
  static void add_walls(Simulation& s, const Vec3& lo, const Vec3& hi, double stress, double max_speed);
  // The six walls: [2 d] the low and [2 d + 1] the high wall of axis d.
  static std::array<WallHandle, 6> walls(const Simulation& s);
  // Current box extents and low corner from the wall positions.
  static Vec3 extents(const Simulation& s);
  static Vec3 low_corner(const Simulation& s);
  // Mean stress of the two walls of each axis [Pa].
  static Vec3 axis_stresses(const Simulation& s);
  static void update_areas(Simulation& s);
  // Largest relative deviation of the six wall stresses from the target.
  static double max_deviation(const Simulation& s);
  // Steps (updating the areas) until all walls are within `tol` for `hold` consecutive checks
  // every `check` steps, or `max_steps`; returns the steps taken (< 0 when not reached).
  static long run_to_target(Simulation& s, double tol, long check, long hold, long max_steps);
};

}  // namespace crushlab
