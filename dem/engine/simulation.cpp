// Simulation: set-up, the step loop and the integration (velocity Verlet, clumps); the forces are in
// simulation_forces.cpp, the time-step estimate in simulation_stability.cpp, the queries in
// simulation_queries.cpp, the checkpoint state in simulation_checkpoint.cpp.
#include "engine/simulation.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "engine/pair_kernels.hpp"
#include "engine/simulation_internal.hpp"

namespace crushlab {
using namespace sim_detail;

const char* kernel_simd_target() { return kUseSimd ? simd_target_name() : "scalar reference (built with CRUSHLAB_SIMD=OFF)"; }

void Simulation::sort_spatially() {
  Particles& p = particles;
  const std::size_t n = p.size();
  if (n < 2) return;
  Vec3 lo = p.position[0], hi = p.position[0];
  double rmax = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], p.position[i][d]);
      hi[d] = std::max(hi[d], p.position[i][d]);
    }
    rmax = std::max(rmax, p.radius[i]);
  }
  // Morton (Z-order) key of cells of edge 2 r_max; ties keep the input order (stable sort).
  const double cell = 2.0 * rmax;
  auto spread = [](std::uint64_t v) {  // 21 bits -> every third bit
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  };
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t c[3];
    for (int d = 0; d < 3; ++d)
      c[d] = static_cast<std::uint64_t>(std::min(2097151.0, std::floor((p.position[i][d] - lo[d]) / cell)));
    key[i] = spread(c[0]) | spread(c[1]) << 1 | spread(c[2]) << 2;
  }
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
  p.permute(order);
}

void Simulation::initialize() {
  const std::size_t n = particles.size();
  if (materials.empty()) throw std::invalid_argument("simulation: no materials defined");
  if (const std::string bad = first_non_finite(); !bad.empty())
    throw std::invalid_argument("simulation: non-finite initial state: " + bad);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(particles.radius[i] > 0.0)) throw std::invalid_argument("simulation: particle radius must be > 0");
    if (particles.material[i] >= materials.size())
      throw std::invalid_argument("simulation: particle refers to an undefined material");
  }
  if (!(time_step_ > 0.0)) throw std::invalid_argument("simulation: time step must be > 0");
  if (!(settings.local_damping >= 0.0 && settings.local_damping < 1.0))
    throw std::invalid_argument("simulation: local damping must be in [0, 1)");
  if (settings.skin <= 0.0) {
    double rmax = 0.0;
    for (double r : particles.radius) rmax = std::max(rmax, r);
    settings.skin = 0.1 * rmax;
  }
  for (Wall& w : walls_) {
    w.normal = direction(w.normal);
    if (w.normal == Vec3{}) throw std::invalid_argument("simulation: wall '" + w.name + "' has a zero normal");
    if (w.finite) {
      w.axis_u = direction(w.axis_u);
      w.axis_u = direction(w.axis_u - dot(w.axis_u, w.normal) * w.normal);
      if (w.axis_u == Vec3{}) throw std::invalid_argument("simulation: wall '" + w.name + "' has axis_u along its normal");
      w.axis_v = cross(w.normal, w.axis_u);
    }
  }
  for (std::size_t b = 0; b < bonds.size(); ++b)
    if (bonds.first[b] >= n || bonds.second[b] >= n) throw std::invalid_argument("simulation: bond refers to a missing particle");
  bonds.index(n);
  if (clumps.clump_of.size() != n) clumps.clump_of.resize(n, -1);
  if (clumps.member_begin.empty()) clumps.member_begin.push_back(0);
  bond_force_.assign(bonds.size(), Vec3{});
  bond_torque_first_.assign(bonds.size(), Vec3{});
  bond_torque_second_.assign(bonds.size(), Vec3{});
  bond_break_energy_.assign(bonds.size(), 0.0);
  build_property_tables();
  wall_force_prev_.assign(walls_.size(), Vec3{});
  half_dt_ = 0.5 * time_step_;
  time_ = 0.0;
  steps_ = 0;
  energy_ = EnergyLedger{};
  for (std::size_t i = 0; i < particles.size(); ++i)  // a radius or density at the edge of double precision
    if (!(std::isnormal(particles.mass[i]) && particles.mass[i] > 0 && std::isnormal(particles.inertia[i]))) {
      char b[200];
      std::snprintf(b, sizeof b, "simulation: particle %ld has mass %g kg and moment of inertia %g kg m^2 (radius %g m): "
                    "not positive normal numbers", static_cast<long>(particles.id[i]), particles.mass[i], particles.inertia[i],
                    particles.radius[i]);
      throw std::invalid_argument(b);
    }
  // Initial forces at x0: springs of contacts present at the start begin unstretched.
  rebuild_contact_lists();
  for (std::size_t k = 0; k < neighbors_.size(); ++k) {  // a contact normal needs distinct centres
    const std::uint32_t i = neighbors_.first[k], j = neighbors_.second[k];
    const double d = norm(particles.position[j] - particles.position[i]);
    if (!(d > 1e-9 * (particles.radius[i] + particles.radius[j])))
      throw std::invalid_argument("simulation: particles " + std::to_string(particles.id[i]) + " and " +
                                  std::to_string(particles.id[j]) + " have the same centre (distance " +
                                  std::to_string(d) + " m): no contact normal");
  }
  reevaluate_contacts();
  energy_.initial = kinetic_translation() + kinetic_rotation() + contact_strain_energy() + bond_strain_energy();
  phase_times_ = PhaseTimes{};
  initialized_ = true;
}

void Simulation::build_property_tables() {
  pair_table_ = make_pair_table(materials);
  wall_props_.clear();
  for (const Wall& w : walls_)
    for (const Material& m : materials) wall_props_.push_back(settings.model.wall_law == WallLaw::kRigidHertz
                                                                  ? ball_wall_properties(m, w.friction)
                                                                  : ball_wall_properties_pfc31(m, w.friction));
}

WallHandle Simulation::add_wall(const Wall& w) {
  if (initialized_) throw std::logic_error("Simulation::add_wall after initialize");
  walls_.push_back(w);
  return WallHandle(static_cast<std::uint32_t>(walls_.size() - 1));
}

WallHandle Simulation::find_wall(std::string_view name) const {
  for (std::size_t k = 0; k < walls_.size(); ++k)
    if (walls_[k].name == name) return WallHandle(static_cast<std::uint32_t>(k));
  return WallHandle();
}

void Simulation::restart_ledger() {
  energy_ = EnergyLedger{};
  for (Wall& w : walls_) w.work = 0.0;
  energy_.initial = kinetic_translation() + kinetic_rotation() + contact_strain_energy() + bond_strain_energy();
}

void Simulation::release_clump(std::size_t c, bool stop_motion) {
  const double before = kinetic_translation() + kinetic_rotation() + contact_strain_energy() + bond_strain_energy();
  if (stop_motion) {
    clumps.velocity[c] = clumps.angular_momentum[c] = clumps.angular_velocity[c] = Vec3{};
  }
  clumps.release(particles, c);
  // contacts between former members that overlap now push with their full elastic force
  reevaluate_contacts();
  energy_.initial += kinetic_translation() + kinetic_rotation() + contact_strain_energy() + bond_strain_energy() - before;
}

void Simulation::update_servo_walls() {
  for (Wall& w : walls_) {
    if (!w.servo) continue;
    const double error = w.target_stress - w.stress();
    double v = w.max_speed * (error > 0 ? 1.0 : -1.0);
    if (w.stiffness_sum > 0.0) {
      const double gain = w.relaxation * w.area / (w.stiffness_sum * time_step_);
      v = std::max(-w.max_speed, std::min(w.max_speed, gain * error));
    }
    w.velocity = v * w.normal;
  }
}

void Simulation::step() {
  if (!initialized_) throw std::logic_error("Simulation::step before initialize");
  update_servo_walls();
  // Every ball a member of a clump (a sedimenting oedometer specimen, the crushing drop): the
  // per-ball kick and drift change nothing — members have no inverse mass and drift_clumps puts
  // them back on their body — so only the bodies and the walls move (same numbers, ~20% less work).
  const bool only_clump_members = clumps.size() > 0 && clumps.members.size() == particles.size();
  PhaseClock clock;
  half_kick(only_clump_members);                  // 1. v += dt/2 a
  drift(only_clump_members);                      // 2. x += dt v, walls move
  clock.lap(phase_times_.integration);
  if (neighbors_.needs_rebuild(particles) || walls_need_rebuild()) rebuild_contact_lists();  // 3.
  clock.lap(phase_times_.neighbor);
  compute_forces(time_step_);                     // 4. forces at the new positions
  book_wall_work();
  clock.lap(phase_times_.forces);
  half_kick(only_clump_members);                  // 5. v += dt/2 a
  clock.lap(phase_times_.integration);
  time_ += time_step_;
  ++steps_;
}

void Simulation::half_kick(bool only_clump_members) {
  if (!only_clump_members) kick_balls();
  if (clumps.size() > 0) kick_clumps();
}

void Simulation::drift(bool only_clump_members) {
  if (!only_clump_members) drift_balls();  // moves every ball by v dt (and the walls) ...
  else move_walls();
  if (clumps.size() > 0) drift_clumps();   // ... then clump members are put back on their body
}

// Boundary work of each wall: trapezoidal rule for F_on_particles . v_wall dt.
void Simulation::book_wall_work() {
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const Vec3 f_on_particles = -walls_[w].force;
    const double dw = 0.5 * dot(wall_force_prev_[w] + f_on_particles, walls_[w].velocity) * time_step_;
    walls_[w].work += dw;
    energy_.work_walls += dw;
    wall_force_prev_[w] = f_on_particles;
  }
}

void Simulation::kick_balls() {
  const std::size_t n = particles.size();
  if (n == 0) return;
  const std::size_t nb = (n + kBlock - 1) / kBlock;
  block_scratch_.assign(nb, 0.0);
  const double h = half_dt_, alpha = settings.local_damping;
  Particles& p = particles;
  // Flat views of the Vec3 arrays (three packed doubles each): component loops vectorise.
  double* vel = &p.velocity[0].x;
  double* omg = &p.angular_velocity[0].x;
  const double* frc = &p.force[0].x;
  const double* trq = &p.torque[0].x;
  if (alpha == 0.0) {  // no local damping: plain kick
    for_each_index(n, parallel_worthwhile(n), [&](std::size_t i) {
      const double hm = h * p.inv_mass[i], hi = h * p.inv_inertia[i];
      for (int d = 0; d < 3; ++d) {
        vel[3 * i + d] += frc[3 * i + d] * hm;
        omg[3 * i + d] += trq[3 * i + d] * hi;
      }
    });
    return;
  }
  const KickData kd{h, alpha, vel, omg, frc, trq, p.inv_mass.data(), p.inv_inertia.data()};
  for_each_index(nb, parallel_worthwhile(n), [&](std::size_t b) {
    const std::size_t lo = b * kBlock, hi = std::min(n, (b + 1) * kBlock);
    block_scratch_[b] = kUseSimd ? kick_simd(kd, lo, hi) : kick_reference(kd, lo, hi);
  });
  for (double d : block_scratch_) energy_.dissipated_local += d;
}

void Simulation::drift_balls() {
  const std::size_t n = particles.size();
  const std::size_t nb = (n + kBlock - 1) / kBlock;
  block_scratch_.assign(2 * nb, 0.0);
  const double dt = time_step_;
  const Vec3 g = settings.gravity;
  Particles& p = particles;
  for_each_index(nb, parallel_worthwhile(n), [&](std::size_t b) {
    double work_g = 0.0, work_a = 0.0;
    const std::size_t end = std::min(n, (b + 1) * kBlock);
    for (std::size_t i = b * kBlock; i < end; ++i) {
      const Vec3 dx = dt * p.velocity[i];
      p.position[i] += dx;
      if (p.inv_mass[i] > 0.0) {
        work_g += p.mass[i] * dot(g, dx);
        work_a += dot(p.applied_force[i], dx);
      }
    }
    block_scratch_[2 * b] = work_g;
    block_scratch_[2 * b + 1] = work_a;
  });
  for (std::size_t b = 0; b < nb; ++b) {
    energy_.work_gravity += block_scratch_[2 * b];
    energy_.work_applied += block_scratch_[2 * b + 1];
  }
  move_walls();
}

void Simulation::move_walls() {
  for (Wall& w : walls_) w.point += time_step_ * w.velocity;
}

bool Simulation::walls_need_rebuild() const {
  const double lim2 = 0.25 * neighbors_.skin * neighbors_.skin;
  for (const Wall& w : walls_)
    if (norm2(w.point - w.reference_point) > lim2) return true;
  return false;
}

void Simulation::kick_clumps() {
  const double h = half_dt_, alpha = settings.local_damping;
  for (std::size_t c = 0; c < clumps.size(); ++c) {
    if (!clumps.active(c)) continue;
    const double M = clumps.mass[c];
    const Vec3 f = clumps.force[c], t = clumps.torque[c];
    Vec3& v = clumps.velocity[c];
    const Vec3 w0 = clumps.angular_velocity[c];
    Vec3 td;
    for (int d = 0; d < 3; ++d) {  // local damping per degree of freedom of the body
      const double fd = -alpha * std::abs(f[d]) * sign(v[d]);
      const double v0 = v[d];
      v[d] += h * (f[d] + fd) / M;
      energy_.dissipated_local -= h * fd * 0.5 * (v0 + v[d]);
      td[d] = -alpha * std::abs(t[d]) * sign(w0[d]);
    }
    clumps.angular_momentum[c] += h * (t + td);
    clumps.angular_velocity[c] = clumps.world_angular_velocity(c);
    energy_.dissipated_local -= h * dot(td, 0.5 * (w0 + clumps.angular_velocity[c]));
  }
  clumps.update_members(particles);
}

void Simulation::drift_clumps() {
  const double dt = time_step_;
  for (std::size_t c = 0; c < clumps.size(); ++c) {
    if (!clumps.active(c)) continue;
    const Vec3 dx = dt * clumps.velocity[c];
    clumps.position[c] += dx;
    energy_.work_gravity += clumps.mass[c] * dot(settings.gravity, dx);
    // orientation: rotate by the mid-step angular velocity (fixed-point iteration)
    const Quaternion q0 = clumps.orientation[c];
    Vec3 w = clumps.angular_velocity[c];
    for (int it = 0; it < 4; ++it) {
      clumps.orientation[c] = (Quaternion::from_rotation_vector(0.5 * dt * w) * q0).normalized();
      w = clumps.world_angular_velocity(c);
    }
    clumps.orientation[c] = (Quaternion::from_rotation_vector(dt * w) * q0).normalized();
    clumps.angular_velocity[c] = clumps.world_angular_velocity(c);
  }
  clumps.update_members(particles);
}

}  // namespace crushlab
