// Clumps: rigid bodies made of member spheres (PFC "clumps"; report §1.3, §3.1 step 2, §4.1).
//
// Mass properties are those of the members summed (M = sum m_i, centre of mass, inertia tensor
// with the parallel-axis theorem): overlapping volumes are counted once per member, as PFC 3.1
// does; for bonded macrograins the overlaps are ~1% of a radius deep. The inertia tensor is
// diagonalised once (Eigen); the body frame is the principal frame, the orientation a unit
// quaternion (body -> world).
//
// Motion (engine): members are driven by their clump. Forces and torques on members are summed
// to the body, F = sum F_i, T = sum (x_i - X) x F_i + T_i; translation by velocity Verlet with
// the same local damping as balls; rotation through the world angular momentum L (dL = T dt)
// and an orientation update by the mid-step angular velocity w = R I^-1 R^T L (iterated), a
// second-order, time-symmetric scheme. Contacts between members of one clump are ignored.
#pragma once
#include <cstdint>
#include <vector>

#include "core/particles.hpp"
#include "core/quaternion.hpp"

namespace crushlab {

struct ClumpStore {
  // --- per clump ---
  std::vector<double> mass;
  std::vector<Vec3> principal_inertia;  // I_1, I_2, I_3 in the body frame [kg m^2]
  std::vector<Vec3> position, velocity, angular_momentum, angular_velocity;  // world
  std::vector<Quaternion> orientation;
  std::vector<Vec3> force, torque;      // summed from members at the last force evaluation
  std::vector<std::uint32_t> member_begin;  // members of clump c: members[member_begin[c] .. [c+1])
  std::vector<std::uint32_t> members;
  std::vector<Vec3> body_offset;            // member centre in the body frame, per entry of `members`
  // --- per particle (sized with the particles) ---
  std::vector<std::int32_t> clump_of;       // -1: free ball

  std::size_t size() const { return mass.size(); }
  bool active(std::size_t c) const { return member_begin[c + 1] > member_begin[c]; }
  // Are particles i and j members of one rigid clump (no contact or bond force between them)?
  bool same_body(std::size_t i, std::size_t j) const { return clump_of[i] >= 0 && clump_of[i] == clump_of[j]; }

  // Turns the given particles into one rigid clump (their velocities set its momentum);
  // makes the members kinematic in the particle store. Returns the clump index.
  std::size_t make_clump(Particles& p, const std::vector<std::uint32_t>& member_list);
  // Releases a clump: members become free balls with the clump's rigid-body velocities.
  void release(Particles& p, std::size_t c);
  // Sets member positions and velocities from the clump states.
  void update_members(Particles& p) const;
  Vec3 world_angular_velocity(std::size_t c) const;
  double kinetic_energy(std::size_t c) const;

  template <class IO>
  void visit_state(IO& io) {
    io(mass), io(principal_inertia), io(position), io(velocity), io(angular_momentum), io(angular_velocity);
    io(orientation), io(force), io(torque), io(member_begin), io(members), io(body_offset), io(clump_of);
    io(saved_inv_mass_), io(saved_inv_inertia_);
  }

 private:
  std::vector<double> saved_inv_mass_, saved_inv_inertia_;  // per particle, while clumped
};

}  // namespace crushlab
