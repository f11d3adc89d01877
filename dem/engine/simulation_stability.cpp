// Simulation: the time step and what bounds it — the critical (stability) estimate from the current
// springs, the shortest impact duration, inertia scaling.
#include "engine/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "engine/simulation_internal.hpp"

namespace crushlab {
using namespace sim_detail;

namespace {

// Rayleigh time step for Hertz contacts (docs/physics.md §3; e.g. Li, Xu & Thornton 2005):
// dt_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766).
double rayleigh_time_step(double r, const Material& m) {
  return M_PI * r * std::sqrt(m.density / m.shear_modulus()) / (0.1631 * m.poisson_ratio + 0.8766);
}

}  // namespace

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

void Simulation::set_time_step(double dt, std::string_view reason) {
  if (!(dt > 0.0)) throw std::invalid_argument("simulation: time step must be > 0");
  time_step_ = dt;
  half_dt_ = 0.5 * dt;
  time_step_reason_.assign(reason.data(), reason.size());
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
  for_each_wall_contact(walls_, p, [&](std::size_t wi, std::size_t, std::uint32_t i, double s, double r) {
    const PairProperties& pp = wall_props_[wi * nmat + p.material[i]];
    const double U = r - s;
    const double arm = settings.model.wall_torque_arm == WallTorqueArm::kContactPoint ? s : r;
    f(Spring{i, kWallSpring, normal_response(settings.model, pp, r, U).stiffness, shear_stiffness(settings.model, pp, r, U), arm,
             0.0, 0.0, 0.0, &pp});
  });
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
  for (const Wall& w : walls_) vwall = std::max(vwall, norm(w.velocity));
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
    for (std::size_t wi = 0; wi < walls_.size(); ++wi)
      tc = std::min(tc, duration(p.mass[i], p.radius[i], wall_props_[wi * nmat + m], vmax + vwall));
  }
  return tc;
}

}  // namespace crushlab
