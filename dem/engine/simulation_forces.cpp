// Simulation: the contact lists and the force evaluation (ball-ball pairs through the kernels of
// engine/pair_kernels*.cpp, parallel bonds, ball-wall contacts, clump loads).
#include "engine/simulation.hpp"

#include <algorithm>
#include <cmath>

#include "engine/pair_kernels.hpp"
#include "engine/simulation_internal.hpp"

namespace crushlab {
using namespace sim_detail;

void Simulation::reevaluate_contacts() {
  rebuild_contact_lists();
  // Forces at the current positions with a zero increment (dt = 0): nothing is booked as
  // dissipated and no shear spring is stretched.
  compute_forces(0.0);
  for (std::size_t w = 0; w < walls_.size(); ++w) wall_force_prev_[w] = -walls_[w].force;
}

void Simulation::rebuild_contact_lists() {
  // members of one clump are not listed (rigid: they never touch); releasing a clump rebuilds
  const bool grouped = clumps.size() > 0 && clumps.clump_of.size() == particles.size();
  neighbors_.build(particles, settings.skin, grouped ? clumps.clump_of.data() : nullptr);
  const std::size_t np = neighbors_.size();
  pair_load_.resize(np);
  pair_fn_.resize(np);
  pair_kn_.resize(np);
  pair_ks_.resize(np);
  pair_live_.assign(np, 1);  // the next force evaluation writes every pair once
  update_pair_types();
  for (Wall& w : walls_) build_wall_candidates(w);
}

void Simulation::update_pair_types() {
  const std::size_t np = neighbors_.size();
  pair_type_.resize(np);
  const int nmat = pair_table_.n;
  for (std::size_t k = 0; k < np; ++k) {
    const std::uint32_t i = neighbors_.first[k], j = neighbors_.second[k];
    pair_type_[k] = clumps.same_body(i, j) ? -1 : particles.material[i] * nmat + particles.material[j];
  }
}

void Simulation::build_wall_candidates(Wall& w) {
  std::vector<std::uint32_t> cand;
  const double skin = settings.skin;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const double s = w.distance(particles.position[i]);
    const double r = particles.radius[i];
    if (s < r + skin && (!w.finite || s > -r)) cand.push_back(static_cast<std::uint32_t>(i));
  }
  std::vector<ContactHistory> history(cand.size());
  std::size_t a = 0;
  for (std::size_t k = 0; k < cand.size(); ++k) {  // merge: keep history of surviving contacts
    while (a < w.candidates.size() && w.candidates[a] < cand[k]) ++a;
    if (a < w.candidates.size() && w.candidates[a] == cand[k]) history[k] = w.history[a];
  }
  w.candidates.swap(cand);
  w.history.swap(history);
  w.contact_force.assign(w.candidates.size(), Vec3{});
  w.reference_point = w.point;
}

void Simulation::compute_forces(double dt) {
  Particles& p = particles;
  const ContactModel model = settings.model;
  const std::size_t np = neighbors_.size();
  const std::size_t nb = (np + kBlock - 1) / kBlock;
  std::vector<double>& sums = block_scratch_;
  sums.assign(3 * nb, 0.0);  // slip, viscous, stiffness change per block
  const std::uint32_t* first = neighbors_.first.data();
  const std::uint32_t* second = neighbors_.second.data();
  ContactHistory* history = neighbors_.history.data();

  // 1. ball-ball contacts, a block of pairs at a time (no write to particle arrays: race-free)
  const std::size_t n = p.size();
  if (kUseSimd) {  // the balls packed as the SIMD kernels read them
    records_.resize(n);
    const std::size_t nrb = (n + kBlock - 1) / kBlock;
    for_each_index(nrb, parallel_worthwhile(n), [&](std::size_t b) {
      pack_records(p.position.data(), p.velocity.data(), p.angular_velocity.data(), p.radius.data(), p.inv_mass.data(),
                   p.mass.data(), b * kBlock, std::min(n, (b + 1) * kBlock), records_.data());
    });
  }
  PairKernelData pk;
  pk.records = records_.data();
  pk.model = model;
  pk.dt = dt;
  pk.position = p.position.data(), pk.velocity = p.velocity.data(), pk.angular_velocity = p.angular_velocity.data();
  pk.radius = p.radius.data(), pk.mass = p.mass.data(), pk.inv_mass = p.inv_mass.data();
  pk.first = first, pk.second = second, pk.type = pair_type_.data(), pk.props = pair_table_.props.data();
  pk.history = history, pk.load = pair_load_.data();
  pk.fn = pair_fn_.data(), pk.kn = pair_kn_.data(), pk.ks = pair_ks_.data(), pk.live = pair_live_.data();
  for_each_index(nb, parallel_worthwhile(np), [&](std::size_t b) {
    const std::size_t lo = b * kBlock, hi = std::min(np, (b + 1) * kBlock);
    const PairSums r = kUseSimd ? evaluate_pairs_simd(pk, lo, hi) : evaluate_pairs_reference(pk, lo, hi);
    sums[3 * b] = r.slip;
    sums[3 * b + 1] = r.viscous;
    sums[3 * b + 2] = r.stiffness;
  });
  for (std::size_t b = 0; b < nb; ++b) {
    energy_.dissipated_slip += sums[3 * b];
    energy_.dissipated_viscous += sums[3 * b + 1];
    energy_.work_shear_stiffness += sums[3 * b + 2];
  }

  // 2. parallel bonds, one bond at a time (race-free like the pairs)
  bool bond_loads = false;
  if (bonds.size() > 0) {
    const auto t0 = Clock::now();
    bond_loads = compute_bond_forces(dt);
    phase_times_.bonds += seconds_since(t0);
  }

  // 3. gather per particle, in canonical pair and bond order: contacts and bonds in one pass over
  // the particles (the contact sum first, the bond sum added to it: the same sums as two passes)
  const Vec3 g = settings.gravity;
  const std::uint32_t* row = neighbors_.row_begin.data();
  const std::uint32_t* col = neighbors_.col_begin.data();
  const std::uint32_t* colp = neighbors_.col_pair.data();
  for_each_index(n, parallel_worthwhile(n), [&](std::size_t i) {
    Vec3 f = p.mass[i] * g + p.applied_force[i], t;
    for (std::uint32_t k = row[i]; k < row[i + 1]; ++k) {
      const PairLoad& load = pair_load_[k];
      f += load.force;
      t += load.arm_first * load.torque_dir;
    }
    for (std::uint32_t c = col[i]; c < col[i + 1]; ++c) {
      const std::uint32_t k = colp[c];
      const PairLoad& load = pair_load_[k];
      f -= load.force;
      t += load.arm_second * load.torque_dir;
    }
    if (bond_loads) {
      Vec3 fb, tb;
      for (std::uint32_t k = bonds.begin[i]; k < bonds.begin[i + 1]; ++k) {
        const std::uint32_t b = bonds.pair_of[k];
        if (bonds.first[b] == i) {
          fb += bond_force_[b];
          tb += bond_torque_first_[b];
        } else {
          fb -= bond_force_[b];
          tb += bond_torque_second_[b];
        }
      }
      f += fb;
      t += tb;
    }
    p.force[i] = f;
    p.torque[i] = t;
  });

  // 4. ball-wall contacts (each ball at most once per wall: walls in order, serial)
  const std::size_t nmat = materials.size();
  for (std::size_t wi = 0; wi < walls_.size(); ++wi) {
    Wall& w = walls_[wi];
    Vec3 wall_force;
    int contacts = 0;
    double fn_sum = 0.0, fn_max = 0.0, k_sum = 0.0;
    for (std::size_t c = 0; c < w.candidates.size(); ++c) {
      const std::uint32_t i = w.candidates[c];
      const double s = w.distance(p.position[i]);
      const double r = p.radius[i];
      if (s >= r || !w.covers(p.position[i])) {
        if (!(w.history[c].damping_force == Vec3{}) || !(w.history[c].shear == Vec3{})) {  // just separated: what it still owes
          const double arm = model.wall_torque_arm == WallTorqueArm::kContactPoint ? s : r;
          const Vec3 v_rel = w.velocity - p.velocity[i] - cross(arm * p.angular_velocity[i], -w.normal);
          const ContactRelease rel = release_contact(w.history[c], v_rel, dt);
          energy_.dissipated_viscous += rel.damping_work;
          energy_.dissipated_slip += rel.slip_work;
        }
        w.history[c] = ContactHistory{};
        w.contact_force[c] = Vec3{};
        continue;
      }
      ContactGeometry geo;
      geo.normal = -w.normal;  // from the ball to the wall
      geo.overlap = r - s;
      geo.r_star = r;
      geo.m_star = p.mass[i];
      const double arm = model.wall_torque_arm == WallTorqueArm::kContactPoint ? s : r;
      geo.v_rel = w.velocity - p.velocity[i] - cross(arm * p.angular_velocity[i], geo.normal);
      geo.dt = dt;
      ContactHistory h = w.history[c];
      const ContactResult res = evaluate_contact(model, wall_props_[wi * nmat + p.material[i]], geo, h);
      w.history[c] = h;
      w.contact_force[c] = res.force;
      p.force[i] += res.force;
      p.torque[i] += arm * cross(geo.normal, res.force);
      wall_force -= res.force;
      fn_sum += res.fn_total;
      fn_max = std::max(fn_max, res.fn_total);
      k_sum += res.kn;
      energy_.dissipated_slip += res.slip_work;
      energy_.dissipated_viscous += res.damping_work;
      energy_.work_shear_stiffness += res.stiffness_work;
      ++contacts;
    }
    w.force = wall_force;
    w.contacts = contacts;
    w.sum_normal_force = fn_sum;
    w.max_normal_force = fn_max;
    w.stiffness_sum = k_sum;
  }
  if (clumps.size() > 0) sum_clump_loads();
}

void Simulation::sum_clump_loads() {
  const Particles& p = particles;
  for (std::size_t c = 0; c < clumps.size(); ++c) {
    Vec3 f, t;
    for (std::uint32_t k = clumps.member_begin[c]; k < clumps.member_begin[c + 1]; ++k) {
      const std::uint32_t i = clumps.members[k];
      f += p.force[i];
      t += cross(p.position[i] - clumps.position[c], p.force[i]) + p.torque[i];
    }
    clumps.force[c] = f;
    clumps.torque[c] = t;
  }
}

bool Simulation::compute_bond_forces(double dt) {
  Particles& p = particles;
  const std::size_t nbond = bonds.size();
  const std::size_t nb = (nbond + kBlock - 1) / kBlock;
  bond_block_flags_.assign(nb, 0);
  BondKernelData bk;
  bk.dt = dt;
  bk.records = records_.data();
  bk.position = p.position.data(), bk.velocity = p.velocity.data(), bk.angular_velocity = p.angular_velocity.data();
  bk.radius = p.radius.data(), bk.clump_of = clumps.clump_of.data();
  bk.first = bonds.first.data(), bk.second = bonds.second.data(), bk.bond_radius = bonds.radius.data();
  bk.kn = bonds.kn.data(), bk.ks = bonds.ks.data(), bk.sigma_c = bonds.sigma_c.data(), bk.tau_c = bonds.tau_c.data();
  bk.state = bonds.state.data(), bk.failure = bonds.failure.data();
  bk.force = bond_force_.data(), bk.torque_first = bond_torque_first_.data(), bk.torque_second = bond_torque_second_.data();
  bk.break_energy = bond_break_energy_.data();
  for_each_index(nb, parallel_worthwhile(nbond), [&](std::size_t blk) {
    const std::size_t lo = blk * kBlock, hi = std::min(nbond, (blk + 1) * kBlock);
    const BondRangeFlags f = kUseSimd ? evaluate_bonds_simd(bk, lo, hi) : evaluate_bonds_reference(bk, lo, hi);
    bond_block_flags_[blk] = (f.loaded ? kBlockLoaded : 0) | (f.broke ? kBlockBroke : 0);
  });
  // breakage record, in bond order (deterministic), over the blocks where some bond broke
  for (std::size_t blk = 0; blk < nb; ++blk) {
    if (!(bond_block_flags_[blk] & kBlockBroke)) continue;
    const std::size_t end = std::min(nbond, (blk + 1) * kBlock);
    for (std::size_t b = blk * kBlock; b < end; ++b) {
      if (bond_break_energy_[b] < 0.0) continue;
      const std::uint32_t i = bonds.first[b], j = bonds.second[b];
      const Vec3 centre = p.position[i] + (p.radius[i] / (p.radius[i] + p.radius[j])) * (p.position[j] - p.position[i]);
      bonds.breaks.push_back({static_cast<std::uint32_t>(b), bonds.failure[b], time_ + dt, centre, bond_break_energy_[b]});
      energy_.released_bonds += bond_break_energy_[b];
    }
  }
  // nothing to gather when every intact bond lies inside a clump
  return std::any_of(bond_block_flags_.begin(), bond_block_flags_.end(), [](unsigned char f) { return f & kBlockLoaded; });
}

}  // namespace crushlab
