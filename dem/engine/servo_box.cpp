#include "engine/servo_box.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace crushlab {
namespace {
constexpr const char* kNames[6] = {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"};
}

void ServoBox::add_walls(Simulation& s, const Vec3& lo, const Vec3& hi, double stress, double max_speed) {
  for (int d = 0; d < 3; ++d)
    for (int side = 0; side < 2; ++side) {
      Wall w;
      w.name = kNames[2 * d + side];
      w.point = side == 0 ? lo : hi;
      w.normal[d] = side == 0 ? 1.0 : -1.0;
      w.servo = true;
      w.target_stress = stress;
      w.max_speed = max_speed;
      s.add_wall(w);
    }
  update_areas(s);
}

std::array<WallHandle, 6> ServoBox::walls(const Simulation& s) {
  std::array<WallHandle, 6> h;
  for (int k = 0; k < 6; ++k) {
    h[k] = s.find_wall(kNames[k]);
    if (!h[k].valid()) throw std::logic_error(std::string("ServoBox: the simulation has no wall ") + kNames[k]);
  }
  return h;
}

Vec3 ServoBox::extents(const Simulation& s) {
  const std::array<WallHandle, 6> h = walls(s);
  Vec3 e;
  for (int d = 0; d < 3; ++d) e[d] = s.wall(h[2 * d + 1]).point[d] - s.wall(h[2 * d]).point[d];
  return e;
}

Vec3 ServoBox::low_corner(const Simulation& s) {
  const std::array<WallHandle, 6> h = walls(s);
  Vec3 c;
  for (int d = 0; d < 3; ++d) c[d] = s.wall(h[2 * d]).point[d];
  return c;
}

Vec3 ServoBox::axis_stresses(const Simulation& s) {
  const std::array<WallHandle, 6> h = walls(s);
  Vec3 m;
  for (int d = 0; d < 3; ++d) m[d] = 0.5 * (s.wall(h[2 * d]).stress() + s.wall(h[2 * d + 1]).stress());
  return m;
}

void ServoBox::update_areas(Simulation& s) {
  const std::array<WallHandle, 6> h = walls(s);
  const Vec3 e = extents(s);
  const double a[3] = {e.y * e.z, e.x * e.z, e.x * e.y};
  for (int d = 0; d < 3; ++d) s.wall(h[2 * d]).area = s.wall(h[2 * d + 1]).area = a[d];
}

double ServoBox::max_deviation(const Simulation& s) {
  double dev = 0.0;
  for (WallHandle h : walls(s)) dev = std::max(dev, std::abs(s.wall(h).stress() - s.wall(h).target_stress) / s.wall(h).target_stress);
  return dev;
}

long ServoBox::run_to_target(Simulation& s, double tol, long check, long hold, long max_steps) {
  long steps = 0, ok = 0;
  while (steps < max_steps) {
    for (long k = 0; k < check; ++k) {
      update_areas(s);
      s.step();
    }
    steps += check;
    ok = max_deviation(s) < tol ? ok + 1 : 0;
    if (ok >= hold) return steps;
  }
  return -1;
}

}  // namespace crushlab
