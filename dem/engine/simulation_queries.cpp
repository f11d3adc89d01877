// Simulation: what protocols ask of a run — energies, equilibrium, contacts, bonds, wall contacts,
// the finiteness check. Everything here reads the state; nothing changes it.
#include "engine/simulation.hpp"

#include <algorithm>
#include <cmath>

#include "engine/simulation_internal.hpp"

namespace crushlab {
using namespace sim_detail;

std::string Simulation::first_non_finite() const {
  const Particles& p = particles;
  auto bad = [](const Vec3& v) { return !(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)); };
  for (std::size_t i = 0; i < p.size(); ++i) {
    const char* what = bad(p.position[i])           ? "position"
                       : bad(p.velocity[i])         ? "velocity"
                       : bad(p.angular_velocity[i]) ? "angular velocity"
                       : bad(p.force[i])            ? "force"
                       : bad(p.torque[i])           ? "torque"
                       : !std::isfinite(p.radius[i]) ? "radius"
                                                    : nullptr;
    if (what)
      return std::string(what) + " of particle " + std::to_string(p.id[i]) + " at step " + std::to_string(steps_) +
             " (t = " + std::to_string(time_) + " s)";
  }
  for (const Wall& w : walls_)
    if (bad(w.point) || bad(w.force)) return "wall " + w.name + " at step " + std::to_string(steps_);
  return {};
}

double Simulation::kinetic_translation() const {
  double e = 0;
  const bool scaled = !inertia_factor_.empty();
  for (std::size_t i = 0; i < particles.size(); ++i)
    if (particles.inv_mass[i] > 0.0)
      e += 0.5 * (scaled ? inertia_factor_[i] * particles.mass[i] : particles.mass[i]) * norm2(particles.velocity[i]);
  for (std::size_t c = 0; c < clumps.size(); ++c) e += 0.5 * clumps.mass[c] * norm2(clumps.velocity[c]);
  return e;
}

double Simulation::kinetic_rotation() const {
  double e = 0;
  const bool scaled = !inertia_factor_.empty();
  for (std::size_t i = 0; i < particles.size(); ++i)
    if (particles.inv_inertia[i] > 0.0)
      e += 0.5 * (scaled ? inertia_factor_[i] * particles.inertia[i] : particles.inertia[i]) *
           norm2(particles.angular_velocity[i]);
  for (std::size_t c = 0; c < clumps.size(); ++c)
    if (clumps.active(c)) e += 0.5 * dot(clumps.world_angular_velocity(c), clumps.angular_momentum[c]);
  return e;
}

// Stored elastic energy of the contacts at the last force evaluation, from the current overlaps
// and shear springs (a state function: evaluated when asked, not every step). Same sums in the
// same order as a per-step evaluation would make.
double Simulation::contact_strain_energy() const {
  const Particles& p = particles;
  const ContactModel& model = settings.model;
  const std::size_t np = neighbors_.size();
  double strain = 0.0;
  for (std::size_t b = 0; b * kBlock < np; ++b) {
    double block = 0.0;
    const std::size_t end = std::min(np, (b + 1) * kBlock);
    for (std::size_t k = b * kBlock; k < end; ++k) {
      if (pair_kn_[k] <= 0.0) continue;
      const std::uint32_t i = neighbors_.first[k], j = neighbors_.second[k];
      const double ri = p.radius[i], rj = p.radius[j], rsum = ri + rj;
      const double U = rsum - std::sqrt(norm2(p.position[j] - p.position[i]));
      const ContactHistory& h = neighbors_.history[k];
      block += normal_response(model, pair_table_(p.material[i], p.material[j]), ri * rj / rsum, U).energy +
               shear_spring_energy(h);
    }
    strain += block;
  }
  const std::size_t nmat = materials.size();
  for_each_wall_contact(walls_, p, [&](std::size_t wi, std::size_t c, std::uint32_t i, double s, double r) {
    const ContactHistory& h = walls_[wi].history[c];
    strain += normal_response(model, wall_props_[wi * nmat + p.material[i]], r, r - s).energy + shear_spring_energy(h);
  });
  return strain;
}

// Stored energy of the intact bonds (not inside a rigid clump), evaluated when asked.
double Simulation::bond_strain_energy() const {
  double strain = 0.0;
  const std::size_t nbond = bonds.size();
  for (std::size_t blk = 0; blk * kBlock < nbond; ++blk) {
    double block = 0.0;
    const std::size_t end = std::min(nbond, (blk + 1) * kBlock);
    for (std::size_t b = blk * kBlock; b < end; ++b) {
      if (bonds.failure[b] != BondFailure::kIntact) continue;
      if (clumps.same_body(bonds.first[b], bonds.second[b])) continue;
      block += bond_energy(bonds.state[b], bond_section(bonds.radius[b]), bonds.kn[b], bonds.ks[b]);
    }
    strain += block;
  }
  return strain;
}

EnergyLedger Simulation::energy() const {
  EnergyLedger e = energy_;
  e.strain_contacts = contact_strain_energy();
  e.strain_bonds = bond_strain_energy();
  e.kinetic_translation = kinetic_translation();
  e.kinetic_rotation = kinetic_rotation();
  return e;
}

EquilibriumMeasures Simulation::equilibrium() const {
  EquilibriumMeasures m;
  const Particles& p = particles;
  long free = 0;
  double sum_unbal = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.inv_mass[i] <= 0.0) continue;
    const double f = norm(p.force[i]);
    m.max_unbalanced = std::max(m.max_unbalanced, f);
    sum_unbal += f;
    ++free;
  }
  for (std::size_t c = 0; c < clumps.size(); ++c) {  // a clump is one body
    if (!clumps.active(c)) continue;
    const double f = norm(clumps.force[c]);
    m.max_unbalanced = std::max(m.max_unbalanced, f);
    sum_unbal += f;
    ++free;
  }
  double sum_contact = 0.0;
  for (std::size_t k = 0; k < neighbors_.size(); ++k) {
    if (pair_kn_[k] <= 0.0) continue;
    m.max_contact = std::max(m.max_contact, pair_fn_[k]);
    sum_contact += pair_fn_[k];
    ++m.contacts;
  }
  for (const Wall& w : walls_) {
    m.max_contact = std::max(m.max_contact, w.max_normal_force);
    sum_contact += w.sum_normal_force;
    m.contacts += w.contacts;
  }
  if (free > 0) m.mean_unbalanced = sum_unbal / free;
  if (m.contacts > 0) m.mean_contact = sum_contact / m.contacts;
  return m;
}

Simulation::PairState Simulation::pair_state(std::uint32_t i, std::uint32_t j) const {
  PairState s;
  const long k = neighbors_.find(i, j);
  if (k < 0 || pair_kn_[k] <= 0.0) return s;
  s.normal_force = pair_fn_[k];
  s.overlap = particles.radius[i] + particles.radius[j] - norm(particles.position[j] - particles.position[i]);
  s.force_on_first = (i < j) ? pair_load_[k].force : -pair_load_[k].force;
  return s;
}

std::vector<int> Simulation::contact_counts() const {
  std::vector<int> c(particles.size(), 0);
  for (std::size_t k = 0; k < neighbors_.size(); ++k)
    if (pair_kn_[k] > 0.0) {
      ++c[neighbors_.first[k]];
      ++c[neighbors_.second[k]];
    }
  return c;
}

namespace {
// The contact point of balls i and j, mid-overlap on the line of centres, and their overlap U
// (< 0 for a gap): where contacts and parallel bonds act.
Vec3 contact_point(const Particles& p, std::uint32_t i, std::uint32_t j, double& U) {
  const Vec3 d = p.position[j] - p.position[i];
  const double dist = norm(d);
  U = p.radius[i] + p.radius[j] - dist;
  return p.position[i] + ((p.radius[i] - 0.5 * U) / dist) * d;
}
}  // namespace

Simulation::ContactList Simulation::ball_ball_contact_list() const {
  ContactList c;
  const Particles& p = particles;
  for (std::size_t k = 0; k < neighbors_.size(); ++k) {
    if (pair_kn_[k] <= 0.0) continue;
    const std::uint32_t i = neighbors_.first[k], j = neighbors_.second[k];
    double U = 0;
    c.first.push_back(i);
    c.second.push_back(j);
    c.force_on_first.push_back(pair_load_[k].force);
    c.point.push_back(contact_point(p, i, j, U));
    c.overlap.push_back(U);
  }
  return c;
}

Simulation::BondForceList Simulation::bond_force_list() const {
  BondForceList c;
  const Particles& p = particles;
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    if (bonds.failure[b] != BondFailure::kIntact) continue;
    const std::uint32_t i = bonds.first[b], j = bonds.second[b];
    double U = 0;
    c.first.push_back(i);
    c.second.push_back(j);
    c.force_on_first.push_back(bond_force_[b]);
    c.point.push_back(contact_point(p, i, j, U));
  }
  return c;
}

Simulation::WallContactList Simulation::wall_contact_list() const {
  WallContactList c;
  const Particles& p = particles;
  for_each_wall_contact(walls_, p, [&](std::size_t wi, std::size_t k, std::uint32_t i, double s, double r) {
    const Wall& w = walls_[wi];
    c.wall.push_back(WallHandle(static_cast<std::uint32_t>(wi)));
    c.particle.push_back(i);
    c.force_on_particle.push_back(w.contact_force[k]);
    c.point.push_back(p.position[i] - s * w.normal);
    c.overlap.push_back(r - s);
  });
  return c;
}

Simulation::PairArrays Simulation::pair_arrays() const {
  return {neighbors_.first, neighbors_.second, pair_fn_, pair_kn_, pair_ks_, pair_load_};
}

long Simulation::ball_ball_contacts() const {
  long c = 0;
  for (double k : pair_kn_) c += (k > 0.0);
  return c;
}

}  // namespace crushlab
