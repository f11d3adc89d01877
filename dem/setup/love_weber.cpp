#include "setup/love_weber.hpp"

#include "engine/simulation.hpp"

namespace crushlab {

std::vector<PointForce> point_forces(const Simulation& sim) {
  std::vector<PointForce> f;
  const auto cc = sim.ball_ball_contact_list();
  for (std::size_t k = 0; k < cc.first.size(); ++k) {
    f.push_back({cc.first[k], cc.point[k], cc.force_on_first[k]});
    f.push_back({cc.second[k], cc.point[k], -1.0 * cc.force_on_first[k]});
  }
  const auto bb = sim.bond_force_list();
  for (std::size_t k = 0; k < bb.first.size(); ++k) {
    f.push_back({bb.first[k], bb.point[k], bb.force_on_first[k]});
    f.push_back({bb.second[k], bb.point[k], -1.0 * bb.force_on_first[k]});
  }
  const auto ww = sim.wall_contact_list();
  for (std::size_t k = 0; k < ww.particle.size(); ++k) f.push_back({ww.particle[k], ww.point[k], ww.force_on_particle[k]});
  return f;
}

std::vector<Sym3> love_weber_moments(const Simulation& sim) { return love_weber_moments(sim.particles.position, point_forces(sim)); }

}  // namespace crushlab
