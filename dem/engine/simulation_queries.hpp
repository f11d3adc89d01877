// What a Simulation reports to protocols (engine/simulation_queries.cpp): the balance of forces, the
// contacts, bonds and wall contacts at the last force evaluation. Plain data: copies that stay valid
// whatever the run does next.
#pragma once
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"
#include "engine/wall_handle.hpp"

namespace crushlab {

struct EquilibriumMeasures {
  double max_unbalanced = 0, mean_unbalanced = 0;  // |sum of forces| per free ball [N]
  double max_contact = 0, mean_contact = 0;        // normal contact force over contacts [N]
  long contacts = 0;
  double max_ratio() const { return max_contact > 0 ? max_unbalanced / max_contact : 0.0; }
  double mean_ratio() const { return mean_contact > 0 ? mean_unbalanced / mean_contact : 0.0; }
};

// Normal force (after damping and clamp) and overlap of one ball-ball pair, 0 if apart.
struct PairState {
  double normal_force = 0, overlap = 0;
  Vec3 force_on_first;
};

// The ball-ball contacts at the last force evaluation (internal indices, first < second): total
// force on the first ball, contact point (mid-overlap on the line of centres), overlap.
struct ContactList {
  std::vector<std::uint32_t> first, second;
  std::vector<Vec3> force_on_first, point;
  std::vector<double> overlap;
};

// The ball-wall contacts: the wall, the particle (internal index), force of the wall on the ball,
// contact point on the wall plane, overlap.
struct WallContactList {
  std::vector<WallHandle> wall;
  std::vector<std::uint32_t> particle;
  std::vector<Vec3> force_on_particle, point;
  std::vector<double> overlap;
};

// The intact parallel bonds at the last force evaluation: particles (internal indices), the bond
// force on the first ball (the couple left out) and the bond centre x_i + (R_i - U/2) n.
struct BondForceList {
  std::vector<std::uint32_t> first, second;
  std::vector<Vec3> force_on_first, point;
};

}  // namespace crushlab
