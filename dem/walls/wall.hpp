// Wall: a rigid plane (infinite, or a finite rectangle) with prescribed translational velocity.
//
// Particles interact with the side the normal points to. Contacts use the ball's properties only
// (the wall is perfectly rigid, report §1.3) and the wall's own friction coefficient. A finite
// wall acts on a ball only while the ball's centre projects inside the rectangle; contacts with
// its edges and corners are not modelled.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "contact/contact_history.hpp"
#include "core/vec3.hpp"

namespace crushlab {

struct Wall {
  std::string name;
  Vec3 point;           // a point on the plane (the rectangle's centre for finite walls) [m]
  Vec3 normal;          // unit normal, pointing towards the particles
  Vec3 velocity;        // prescribed translational velocity [m/s]
  double friction = 0;  // Coulomb coefficient of ball-wall contacts
  bool finite = false;
  Vec3 axis_u, axis_v;  // in-plane unit axes of a finite wall (axis_v = normal x axis_u)
  double half_u = 0, half_v = 0;

  // --- optional servo control (PFC-style): each step the wall's normal velocity is set to
  //   v = G (sigma_target - sigma),   G = relaxation * area / (k_sum * dt)
  // where sigma = (force of the particles on the wall, along -normal) / area and k_sum is the sum
  // of the normal tangent stiffnesses of its contacts: with relaxation < 1 a step corrects at most
  // that fraction of the stress error, which keeps the servo stable. |v| <= max_speed.
  bool servo = false;
  double target_stress = 0;   // [Pa], compression > 0
  double area = 0;            // loaded area used for the stress [m^2] (set by the experiment)
  double relaxation = 0.5;    // (0, 1)
  double max_speed = 0;       // [m/s]

  // --- results, updated by the engine ---
  Vec3 force;           // force the particles exert on the wall at the current step [N]
  double work = 0;      // cumulative work done by the wall on the particles [J]
  int contacts = 0;     // balls touching it at the current step
  double sum_normal_force = 0, max_normal_force = 0;  // over its contacts [N]
  double stiffness_sum = 0;   // sum of the normal tangent stiffnesses of its contacts [N/m]
  double stress() const { return area > 0 ? -dot(force, normal) / area : 0.0; }

  // --- contact candidates (balls within r + skin), sorted, with their shear history ---
  std::vector<std::uint32_t> candidates;
  std::vector<ContactHistory> history;
  std::vector<Vec3> contact_force;  // per candidate: force of the wall on the ball at the last evaluation
  Vec3 reference_point;  // wall position at the last candidate build

  template <class IO>
  void visit_state(IO& io) {
    io(name), io(point), io(normal), io(velocity), io(friction), io(finite), io(axis_u), io(axis_v), io(half_u);
    io(half_v), io(servo), io(target_stress), io(area), io(relaxation), io(max_speed), io(force), io(work);
    io(contacts), io(sum_normal_force), io(max_normal_force), io(stiffness_sum), io(candidates), io(history);
    io(contact_force), io(reference_point);
  }

  // Signed distance of a point from the plane (> 0 on the particle side).
  double distance(const Vec3& x) const { return dot(x - point, normal); }
  bool covers(const Vec3& x) const {
    if (!finite) return true;
    const Vec3 d = x - point;
    return std::abs(dot(d, axis_u)) <= half_u && std::abs(dot(d, axis_v)) <= half_v;
  }
};

// The six plane walls of the box from the origin to `size`, normals pointing in, in the order
// x min, x max, y min, y max, base (z min), top (z max), named `names` in that order; at rest and
// frictionless until the caller sets them.
inline std::array<Wall, 6> box_walls(const Vec3& size, const std::array<const char*, 6>& names) {
  std::array<Wall, 6> w;
  for (int d = 0; d < 3; ++d)
    for (int side = 0; side < 2; ++side) {
      Wall& x = w[2 * d + side];
      x.name = names[2 * d + side];
      if (side == 1) x.point[d] = size[d];
      x.normal[d] = side == 0 ? 1.0 : -1.0;
    }
  return w;
}

}  // namespace crushlab
