#include "engine/simulation.hpp"

#include "engine/pair_kernels.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace crushlab {
namespace {

// The pair and bond kernels: SIMD (engine/pair_kernels_simd.cpp) unless built with CRUSHLAB_SIMD=OFF.
#if defined(CRUSHLAB_SIMD) && CRUSHLAB_SIMD == 0
constexpr bool kUseSimd = false;
#else
constexpr bool kUseSimd = true;
#endif

// Fixed block size of all reductions: partial sums per block, then a serial sum over blocks,
// so results do not depend on how OpenMP splits the loops.
constexpr std::size_t kBlock = 2048;

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Below this many particles (or pairs) a parallel region costs more than it saves, and on a
// loaded 2-core machine spinning threads can stall the run; such loops run serially.
constexpr std::size_t kParallelMin = 8192;
inline bool parallel_worthwhile(std::size_t items) { return items >= kParallelMin; }

// f(0) .. f(n-1), on the OpenMP team when `parallel` (static schedule), else in a plain loop:
// entering the OpenMP runtime with if(false) still costs ~5% of a small grain's step.
template <class F>
inline void for_each_index(std::size_t n, bool parallel, F&& f) {
  if (parallel) {
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) f(i);
  } else {
    for (std::size_t i = 0; i < n; ++i) f(i);
  }
}

inline double sign(double v) { return (v > 0.0) - (v < 0.0); }

// Rayleigh time step for Hertz contacts (docs/physics.md §3; e.g. Li, Xu & Thornton 2005):
// dt_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766).
double rayleigh_time_step(double r, const Material& m) {
  return M_PI * r * std::sqrt(m.density / m.shear_modulus()) / (0.1631 * m.poisson_ratio + 0.8766);
}

}  // namespace

const char* kernel_simd_target() { return kUseSimd ? simd_target_name() : "scalar reference (built with CRUSHLAB_SIMD=OFF)"; }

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
  for (const Wall& w : walls)
    if (bad(w.point) || bad(w.force)) return "wall " + w.name + " at step " + std::to_string(steps_);
  return {};
}

std::string TimeStepEstimate::describe(const Particles& p) const {
  std::ostringstream s;
  s << "critical time step " << critical << " s ("
    << (from_contacts ? "from current contact stiffnesses"
                      : hertz ? "Rayleigh bound of the Hertz law" : "bound of the material's linear springs, no contact yet");
  if (limiting_particle >= 0)
    s << "; limited by particle " << p.id[limiting_particle] << " of radius " << p.radius[limiting_particle]
      << " m";
  s << ")";
  return s.str();
}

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
  if (!(settings.time_step > 0.0)) throw std::invalid_argument("simulation: time step must be > 0");
  if (!(settings.local_damping >= 0.0 && settings.local_damping < 1.0))
    throw std::invalid_argument("simulation: local damping must be in [0, 1)");
  if (settings.skin <= 0.0) {
    double rmax = 0.0;
    for (double r : particles.radius) rmax = std::max(rmax, r);
    settings.skin = 0.1 * rmax;
  }
  for (Wall& w : walls) {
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
  pair_table_ = make_pair_table(materials);
  wall_props_.clear();
  for (const Wall& w : walls)
    for (const Material& m : materials) wall_props_.push_back(settings.model.wall_law == WallLaw::kRigidHertz
                                                                  ? ball_wall_properties(m, w.friction)
                                                                  : ball_wall_properties_pfc31(m, w.friction));
  wall_force_prev_.assign(walls.size(), Vec3{});
  half_dt_ = 0.5 * settings.time_step;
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

void Simulation::restored() {
  pair_table_ = make_pair_table(materials);
  wall_props_.clear();
  for (const Wall& w : walls)
    for (const Material& m : materials) wall_props_.push_back(settings.model.wall_law == WallLaw::kRigidHertz
                                                                  ? ball_wall_properties(m, w.friction)
                                                                  : ball_wall_properties_pfc31(m, w.friction));
  pair_live_.assign(neighbors_.size(), 1);
  update_pair_types();
  initialized_ = true;
}

void Simulation::restart_ledger() {
  energy_ = EnergyLedger{};
  for (Wall& w : walls) w.work = 0.0;
  energy_.initial = kinetic_translation() + kinetic_rotation() + contact_strain_energy() + bond_strain_energy();
}

void Simulation::reevaluate_contacts() {
  rebuild_contact_lists();
  // Forces at the current positions with a zero increment (dt = 0): nothing is booked as
  // dissipated and no shear spring is stretched.
  const double dt = settings.time_step;
  settings.time_step = 0.0;
  compute_forces();
  settings.time_step = dt;
  for (std::size_t w = 0; w < walls.size(); ++w) wall_force_prev_[w] = -walls[w].force;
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

void Simulation::set_time_step(double dt) {
  if (!(dt > 0.0)) throw std::invalid_argument("simulation: time step must be > 0");
  settings.time_step = dt;
  half_dt_ = 0.5 * dt;
}

void Simulation::update_servo_walls() {
  for (Wall& w : walls) {
    if (!w.servo) continue;
    const double error = w.target_stress - w.stress();
    double v = w.max_speed * (error > 0 ? 1.0 : -1.0);
    if (w.stiffness_sum > 0.0) {
      const double gain = w.relaxation * w.area / (w.stiffness_sum * settings.time_step);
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
  auto t0 = Clock::now();
  if (!only_clump_members) half_kick();
  if (clumps.size() > 0) kick_clumps();
  if (!only_clump_members) drift();          // moves every ball by v dt ...
  else move_walls();
  if (clumps.size() > 0) drift_clumps();     // ... then clump members are put back on their body
  phase_times_.integration += seconds_since(t0);

  t0 = Clock::now();
  if (neighbors_.needs_rebuild(particles) || walls_need_rebuild()) rebuild_contact_lists();
  phase_times_.neighbor += seconds_since(t0);

  t0 = Clock::now();
  compute_forces();
  // Boundary work of each wall: trapezoidal rule for F_on_particles . v_wall dt.
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Vec3 f_on_particles = -walls[w].force;
    const double dw = 0.5 * dot(wall_force_prev_[w] + f_on_particles, walls[w].velocity) * settings.time_step;
    walls[w].work += dw;
    energy_.work_walls += dw;
    wall_force_prev_[w] = f_on_particles;
  }
  phase_times_.forces += seconds_since(t0);

  t0 = Clock::now();
  if (!only_clump_members) half_kick();
  if (clumps.size() > 0) kick_clumps();
  phase_times_.integration += seconds_since(t0);
  time_ += settings.time_step;
  ++steps_;
}

void Simulation::half_kick() {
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

void Simulation::drift() {
  const std::size_t n = particles.size();
  const std::size_t nb = (n + kBlock - 1) / kBlock;
  block_scratch_.assign(2 * nb, 0.0);
  const double dt = settings.time_step;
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
  for (Wall& w : walls) w.point += settings.time_step * w.velocity;
}

bool Simulation::walls_need_rebuild() const {
  const double lim2 = 0.25 * neighbors_.skin * neighbors_.skin;
  for (const Wall& w : walls)
    if (norm2(w.point - w.reference_point) > lim2) return true;
  return false;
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
  for (Wall& w : walls) build_wall_candidates(w);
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

void Simulation::compute_forces() {
  Particles& p = particles;
  const ContactModel model = settings.model;
  const double dt = settings.time_step;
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
    bond_loads = compute_bond_forces();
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
  for (std::size_t wi = 0; wi < walls.size(); ++wi) {
    Wall& w = walls[wi];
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
  const double dt = settings.time_step;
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

bool Simulation::compute_bond_forces() {
  Particles& p = particles;
  const double dt = settings.time_step;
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

std::vector<double> Simulation::inertia_factors_for(double dt, double safety) const {
  const Particles& p = particles;
  std::vector<double> k_trans, k_rot, f(p.size(), 1.0);
  bool any = false;
  accumulate_stiffness(k_trans, k_rot, any);
  const bool hertz = settings.model.normal == NormalLaw::kHertz;
  for (std::size_t i = 0; i < p.size(); ++i) {
    // stable at dt when dt <= safety sqrt(f m / k): f = (dt / (safety sqrt(m / k)))^2 = k (dt/safety)^2 / m
    const double s2 = (dt / safety) * (dt / safety);
    if (k_trans[i] > 0.0) f[i] = std::max(f[i], k_trans[i] * s2 / p.mass[i]);
    if (k_rot[i] > 0.0) f[i] = std::max(f[i], k_rot[i] * s2 / p.inertia[i]);
    // and the next impact: the Rayleigh step of the scaled ball (density f rho: dt_R sqrt(f))
    if (hertz) {
      const double r = dt / (safety * rayleigh_time_step(p.radius[i], materials[p.material[i]]));
      f[i] = std::max(f[i], r * r);
    }
  }
  return f;
}

void Simulation::set_inertia_scaling(const std::vector<double>& factor) {
  Particles& p = particles;
  if (!factor.empty() && factor.size() != p.size()) throw std::invalid_argument("simulation: one inertia factor per particle");
  inertia_factor_ = factor;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double f = factor.empty() ? 1.0 : factor[i];
    if (!(f >= 1.0)) throw std::invalid_argument("simulation: inertia factors must be >= 1");
    if (p.inv_mass[i] > 0.0) p.inv_mass[i] = 1.0 / (f * p.mass[i]);
    if (p.inv_inertia[i] > 0.0) p.inv_inertia[i] = 1.0 / (f * p.inertia[i]);
  }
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
  for (std::size_t wi = 0; wi < walls.size(); ++wi) {
    const Wall& w = walls[wi];
    for (std::size_t c = 0; c < w.candidates.size(); ++c) {
      const std::uint32_t i = w.candidates[c];
      const double s = w.distance(p.position[i]), r = p.radius[i];
      if (s >= r || !w.covers(p.position[i])) continue;
      const ContactHistory& h = w.history[c];
      strain += normal_response(model, wall_props_[wi * nmat + p.material[i]], r, r - s).energy + shear_spring_energy(h);
    }
  }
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

template <class F>
void Simulation::for_each_spring(F&& f) const {
  const Particles& p = particles;
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    if (bonds.failure[b] != BondFailure::kIntact) continue;
    const std::uint32_t i = bonds.first[b], j = bonds.second[b];
    if (clumps.same_body(i, j)) continue;  // inside one rigid clump: carries no force
    const BondSection sec = bond_section(bonds.radius[b]);
    f(Spring{i, j, bonds.kn[b] * sec.area, bonds.ks[b] * sec.area, p.radius[i], p.radius[j], bonds.kn[b] * sec.inertia,
             bonds.ks[b] * sec.polar, nullptr});
  }
  for (std::size_t k = 0; k < neighbors_.size(); ++k) {
    if (pair_kn_[k] <= 0.0) continue;
    const std::uint32_t i = neighbors_.first[k], j = neighbors_.second[k];
    f(Spring{i, j, pair_kn_[k], pair_ks_[k], pair_load_[k].arm_first, pair_load_[k].arm_second, 0.0, 0.0,
             &pair_table_(p.material[i], p.material[j])});
  }
  // wall contacts: stiffness from the current overlap
  const std::size_t nmat = materials.size();
  for (std::size_t wi = 0; wi < walls.size(); ++wi) {
    const Wall& w = walls[wi];
    for (std::uint32_t i : w.candidates) {
      const double s = w.distance(p.position[i]), r = p.radius[i];
      if (s >= r || !w.covers(p.position[i])) continue;
      const PairProperties& pp = wall_props_[wi * nmat + p.material[i]];
      const double U = r - s;
      const double arm = settings.model.wall_torque_arm == WallTorqueArm::kContactPoint ? s : r;
      f(Spring{i, kWallSpring, normal_response(settings.model, pp, r, U).stiffness, shear_stiffness(settings.model, pp, r, U), arm,
               0.0, 0.0, 0.0, &pp});
    }
  }
}

void Simulation::accumulate_stiffness(std::vector<double>& k_trans, std::vector<double>& k_rot, bool& any) const {
  const std::size_t n = particles.size();
  k_trans.assign(n, 0.0);
  k_rot.assign(n, 0.0);
  any = false;
  // translation k_n + k_s; rotation k_s a^2 (+ a bond's k_s J + k_n I) (docs/physics.md §3)
  for_each_spring([&](const Spring& s) {
    if (s.j == kWallSpring) {
      any = true;
      k_trans[s.i] += s.kn + s.ks;
      k_rot[s.i] += s.ks * s.arm_i * s.arm_i;
      return;
    }
    if (s.props) any = true;  // a contact (bonds carry no properties)
    const double kt = s.kn + s.ks, kr = s.twist + s.bend;
    k_trans[s.i] += kt;
    k_trans[s.j] += kt;
    k_rot[s.i] += kr + s.ks * s.arm_i * s.arm_i;
    k_rot[s.j] += kr + s.ks * s.arm_j * s.arm_j;
  });
}

TimeStepEstimate Simulation::critical_time_step() const {
  // Stability of the velocity-Verlet (central-difference) integrator for the system linearised
  // at the current state: dt < 2 / omega_max, omega_max^2 the largest eigenvalue of
  // M^-1/2 K M^-1/2 (6 DOF per ball: translation scaled by sqrt(m), rotation by sqrt(I)).
  // Block Gershgorin bounds it from above without an eigen-solve:
  //   omega_max^2 <= max_b sum_b' ||K~_bb'||
  // (Feingold & Varga 1962; docs/physics.md §3). Per contact or bond between balls i and j, with
  // normal and shear stiffness Kn, Ks [N/m], lever arms a_i, a_j and s_b = sqrt(1/m_b + a_b^2/I_b):
  // the normal spring acts on (n, 0), each shear spring on (t, a n x t) — mutually orthogonal
  // directions — so ||K~_ij|| = max(Kn / sqrt(m_i m_j), Ks s_i s_j) exactly; a bond's bending and
  // twisting springs (k_n I, k_s J) add max(.)/sqrt(I_i I_j). A wall is a body of infinite mass
  // (only the diagonal block). For two balls on one normal spring the bound is the exact
  // omega^2 = Kn (1/m_i + 1/m_j). Viscous contact damping of ratio zeta lowers the limit to
  // (2 / omega) (sqrt(1 + zeta^2) - zeta) (Belytschko & Hughes 1983, central difference).
  // For Hertz materials the Rayleigh step pi R sqrt(rho/G)/(0.1631 nu + 0.8766) bounds it too: a
  // ball resting under a small load has a tiny Hertz stiffness that says nothing about the next
  // collision. Clump members are judged as free balls (conservative: a clump is heavier).
  const Particles& p = particles;
  const std::size_t n = p.size();
  std::vector<double> row(n, 0.0);
  auto member = [&](std::uint32_t i) { return i < clumps.clump_of.size() && clumps.clump_of[i] >= 0; };
  auto free_ball = [&](std::uint32_t i) { return p.inv_mass[i] > 0.0 || p.inv_inertia[i] > 0.0 || member(i); };
  // 1/m and 1/I of a ball, zero for a fixed degree of freedom (infinite mass)
  auto inv_m = [&](std::uint32_t i) { return p.inv_mass[i] > 0.0 || member(i) ? 1.0 / p.mass[i] : 0.0; };
  auto inv_i = [&](std::uint32_t i) { return p.inv_inertia[i] > 0.0 || member(i) ? 1.0 / p.inertia[i] : 0.0; };
  auto add_pair = [&](std::uint32_t i, std::uint32_t j, double kn, double ks, double ai, double aj, double krot) {
    const double mi = inv_m(i), mj = inv_m(j), ii = inv_i(i), ij = inv_i(j);
    const double si = std::sqrt(mi + ai * ai * ii), sj = std::sqrt(mj + aj * aj * ij);
    const double diag_i = std::max(kn * mi, ks * si * si) + krot * ii;
    const double diag_j = std::max(kn * mj, ks * sj * sj) + krot * ij;
    const double off = std::max(kn * std::sqrt(mi * mj), ks * si * sj) + krot * std::sqrt(ii * ij);
    row[i] += diag_i + off;
    row[j] += diag_j + off;
  };
  bool any = false;
  double zeta = 0.0;
  const bool viscous = settings.model.damping == DampingLaw::kViscous;
  for_each_spring([&](const Spring& s) {
    const bool wall = s.j == kWallSpring;
    if (wall && !free_ball(s.i)) return;  // a fixed ball on a wall: no degree of freedom, no say in the damping
    if (s.props) {  // a contact or a wall contact
      any = true;
      if (viscous) zeta = std::max({zeta, s.props->beta_normal, s.props->beta_shear});
    }
    if (!wall) return add_pair(s.i, s.j, s.kn, s.ks, s.arm_i, s.arm_j, std::max(s.bend, s.twist));
    const std::uint32_t i = s.i;  // a wall: a body of infinite mass, only the diagonal block
    row[i] += std::max(s.kn * inv_m(i), s.ks * (inv_m(i) + s.arm_i * s.arm_i * inv_i(i)));
  });
  const double damping_factor = std::sqrt(1.0 + zeta * zeta) - zeta;
  TimeStepEstimate est;
  est.critical = std::numeric_limits<double>::infinity();
  est.from_contacts = false;
  const bool hertz = settings.model.normal == NormalLaw::kHertz;
  est.hertz = hertz;
  for (std::size_t i = 0; i < n; ++i) {
    const Material& m = materials[p.material[i]];
    const double dt_contacts = row[i] > 0.0 ? 2.0 / std::sqrt(row[i]) * damping_factor
                                            : std::numeric_limits<double>::infinity();
    double dt_bound = std::numeric_limits<double>::infinity();
    if (hertz) dt_bound = rayleigh_time_step(p.radius[i], m);
    else if (!any && m.normal_stiffness + m.shear_stiffness > 0.0)  // linear law, no contact yet: its springs
      dt_bound = 2.0 / std::sqrt(2.0 * std::max(m.normal_stiffness, 3.5 * m.shear_stiffness) / p.mass[i]);
    const double dt_i = std::min(dt_contacts, dt_bound);
    // Hertz: the Rayleigh step is its own bound (the impact guard); linear: before any contact
    // the bound of the material's springs is the stability bound (else it would be infinite)
    est.stability = std::min(est.stability, hertz ? dt_contacts : std::min(dt_contacts, dt_bound));
    if (hertz) est.rayleigh = std::min(est.rayleigh, dt_bound);
    if (dt_i < est.critical) {
      est.critical = dt_i;
      est.limiting_particle = static_cast<long>(i);
      est.from_contacts = dt_contacts <= dt_bound;
    }
  }
  return est;
}

double Simulation::impact_duration() const {
  const Particles& p = particles;
  double vmax = 0.0, vwall = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) vmax = std::max(vmax, norm(p.velocity[i]));
  for (std::size_t c = 0; c < clumps.size(); ++c) vmax = std::max(vmax, norm(clumps.velocity[c]));
  for (const Wall& w : walls) vwall = std::max(vwall, norm(w.velocity));
  double tc = std::numeric_limits<double>::infinity();
  if (!(vmax + vwall > 0.0)) return tc;  // nothing moves: no impact (a moving wall makes one)
  const bool hertz = settings.model.normal == NormalLaw::kHertz;
  auto duration = [&](double m_star, double r_star, const PairProperties& pp, double v) {
    if (!(v > 0.0)) return std::numeric_limits<double>::infinity();
    if (hertz) return 2.868 * std::pow(m_star * m_star / (r_star * pp.e_star * pp.e_star * v), 0.2);
    return pp.kn_linear > 0 ? M_PI * std::sqrt(m_star / pp.kn_linear) : std::numeric_limits<double>::infinity();
  };
  const std::size_t nmat = materials.size();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::uint16_t m = p.material[i];
    tc = std::min(tc, duration(0.5 * p.mass[i], 0.5 * p.radius[i], pair_table_(m, m), 2.0 * vmax));
    for (std::size_t wi = 0; wi < walls.size(); ++wi)
      tc = std::min(tc, duration(p.mass[i], p.radius[i], wall_props_[wi * nmat + m], vmax + vwall));
  }
  return tc;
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
  for (const Wall& w : walls) {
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
  for (std::size_t wi = 0; wi < walls.size(); ++wi) {
    const Wall& w = walls[wi];
    for (std::size_t k = 0; k < w.candidates.size(); ++k) {
      const std::uint32_t i = w.candidates[k];
      const double s = w.distance(p.position[i]), r = p.radius[i];
      if (s >= r || !w.covers(p.position[i])) continue;
      c.wall.push_back(static_cast<std::uint32_t>(wi));
      c.particle.push_back(i);
      c.force_on_particle.push_back(w.contact_force[k]);
      c.point.push_back(p.position[i] - s * w.normal);
      c.overlap.push_back(r - s);
    }
  }
  return c;
}

long Simulation::ball_ball_contacts() const {
  long c = 0;
  for (double k : pair_kn_) c += (k > 0.0);
  return c;
}

}  // namespace crushlab
