// Simulation's checkpoint state: every field of a run, in the order of the checkpoint format, so
// that a run continued from a checkpoint is bit-identical to one that never stopped. Files of earlier
// versions load unchanged (the pair loads are stored as four arrays, as they were). Included at the
// end of engine/simulation.hpp; the visitor (io/checkpoint_file.hpp's BinaryOut / BinaryIn, or any
// with the same call operator) writes or reads. After reading, call Simulation::restored().
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/simulation.hpp"

namespace crushlab {

template <class IO>
void Simulation::visit_state(IO& io) {
  particles.visit_state(io);
  std::uint64_t nm = materials.size(), nw = walls_.size();
  io(nm);
  // counts read before the file's hash is checked: a damaged one must not allocate gigabytes
  if (nm > (1u << 16)) throw std::runtime_error("a checkpoint with " + std::to_string(nm) + " materials");
  materials.resize(nm);
  for (Material& m : materials) {
    io(m.name), io(m.young_modulus), io(m.poisson_ratio), io(m.density), io(m.friction), io(m.damping_ratio);
    io(m.normal_stiffness), io(m.shear_stiffness);
  }
  io(nw);
  if (nw > (1u << 20)) throw std::runtime_error("a checkpoint with " + std::to_string(nw) + " walls");
  walls_.resize(nw);
  for (Wall& w : walls_) w.visit_state(io);
  bonds.visit_state(io);
  clumps.visit_state(io);
  io(settings.model), io(settings.gravity), io(settings.local_damping), io(time_step_), io(settings.skin);
  neighbors_.visit_state(io);
  {  // the pair loads in the file as four arrays (the format of earlier versions)
    std::vector<Vec3> force(pair_load_.size()), torque_dir(pair_load_.size());
    std::vector<double> arm_first(pair_load_.size()), arm_second(pair_load_.size());
    for (std::size_t k = 0; k < pair_load_.size(); ++k) {
      force[k] = pair_load_[k].force;
      torque_dir[k] = pair_load_[k].torque_dir;
      arm_first[k] = pair_load_[k].arm_first;
      arm_second[k] = pair_load_[k].arm_second;
    }
    io(force), io(torque_dir), io(arm_first), io(arm_second);
    // (read before the file's hash is checked: a damaged length must not index past an array)
    if (torque_dir.size() != force.size() || arm_first.size() != force.size() || arm_second.size() != force.size())
      throw std::runtime_error("the pair arrays have different lengths");
    pair_load_.resize(force.size());
    for (std::size_t k = 0; k < pair_load_.size(); ++k)
      pair_load_[k] = PairLoad{force[k], torque_dir[k], arm_first[k], arm_second[k]};
  }
  io(pair_fn_), io(pair_kn_);
  io(pair_ks_), io(bond_force_), io(bond_torque_first_), io(bond_torque_second_), io(bond_break_energy_);
  io(wall_force_prev_), io(time_), io(steps_), io(half_dt_), io(energy_), io(inertia_factor_);
}

}  // namespace crushlab
