// ContactModel: a contact law composed of a normal, a tangential and a damping sub-model,
// in the spirit of LAMMPS' GRANULAR `granular_model` (normal / damping / tangential slots).
//
// The force maths lives in small stateless functions (hertz_normal.hpp, linear_normal.hpp,
// mindlin_tangential.hpp, viscous_damping.hpp). `evaluate_contact()` composes them for one pair;
// the engine calls it in its inner loop (inlined, a switch on two enums, no virtual call) and
// tests / the bridge call the very same function for a single pair.
//
// Conventions: body 1 and body 2; the unit normal n points from 1 to 2; the overlap U > 0 when
// touching; the relative velocity is that of body 2's surface minus body 1's at the contact
// point. The returned force acts on body 1 (body 2 receives its negative).
#pragma once
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "contact/contact_history.hpp"
#include "contact/hertz_normal.hpp"
#include "contact/linear_normal.hpp"
#include "contact/mindlin_tangential.hpp"
#include "contact/viscous_damping.hpp"
#include "core/vec3.hpp"

namespace crushlab {

enum class NormalLaw : std::uint8_t { kHertz, kLinear };
// kMindlin: PFC3D 3.1 (the stored shear force is kept when k_s changes);
// kMindlinRescale: like LAMMPS' `mindlin_rescale/force` (when the contact unloads, k_s drops and
// the stored shear force itself is scaled by k_s,new / k_s,old, so a closed load cycle creates no
// energy; LAMMPS' plain `mindlin_rescale` rescales the stored tangential displacement instead).
enum class TangentialLaw : std::uint8_t { kMindlin, kMindlinRescale, kLinear };
enum class DampingLaw : std::uint8_t { kNone, kViscous };
// The Coulomb limit |F_s| <= mu F_n, with F_n
//   kElastic: the elastic normal force only (PFC3D 3.1, Itasca 2003: the dashpot acts in
//             parallel and is not part of the slip criterion) — the report's experiments;
//   kTotal:   the total normal force, elastic + viscous, clamped at 0 (LAMMPS GRANULAR's
//             Fncrit = |F_n,total|; Chung & Ooi 2011's benchmark solutions).
// With viscous damping they differ: in a sliding impact kElastic gives ~4% less friction impulse.
enum class FrictionLimit : std::uint8_t { kElastic, kTotal };
// Lever arm of a contact force about a ball's centre (wall_torque_arm, ball_torque_arm):
//   kContactPoint: the distance to the contact point, R - U against a wall plane, R - U/2 in a
//                  ball-ball contact (the force acts at the middle of the overlap);
//   kRadius:       R (rigid-body theory of impacts, e.g. Chung & Ooi 2011 test 6–8).
enum class TorqueArm : std::uint8_t { kContactPoint, kRadius };
using WallTorqueArm = TorqueArm;
// Ball-wall law (pair_properties.hpp): the rigid plane (F = 4/3 E/(1-nu^2) sqrt(R) U^{3/2},
// textbook), or PFC3D 3.1's ball-ball law with the ball's properties and R~ = R (2.83x softer).
enum class WallLaw : std::uint8_t { kRigidHertz, kPfc31 };

struct ContactModel {
  NormalLaw normal = NormalLaw::kHertz;
  TangentialLaw tangential = TangentialLaw::kMindlin;
  DampingLaw damping = DampingLaw::kNone;
  FrictionLimit friction_limit = FrictionLimit::kElastic;
  TorqueArm wall_torque_arm = TorqueArm::kContactPoint;
  TorqueArm ball_torque_arm = TorqueArm::kContactPoint;
  WallLaw wall_law = WallLaw::kRigidHertz;
};

// Effective properties of one interacting pair of materials (ball-ball or ball-wall), built once
// at set-up (contact/pair_properties.cpp). Hertz/Mindlin in effective-modulus form:
//   F_n = 4/3 E* sqrt(R* U) U,  k_s = 8 G* sqrt(R* U)
// with E*, G* chosen so that this is exactly PFC3D 3.1's law (docs/physics.md §1).
struct PairProperties {
  double e_star = 0.0;        // effective Young modulus E* [Pa]
  double g_star = 0.0;        // effective shear modulus G* [Pa]
  double friction = 0.0;      // Coulomb mu [-]
  double beta_normal = 0.0;   // viscous damping, fraction of critical [-]
  double beta_shear = 0.0;
  double kn_linear = 0.0;     // linear law stiffnesses [N/m]
  double ks_linear = 0.0;
};

// Geometry and kinematics of one contact at the current step.
struct ContactGeometry {
  Vec3 normal;          // unit, from body 1 to body 2
  double overlap = 0;   // U [m], > 0 in contact
  double r_star = 0;    // effective radius R* = R1 R2 / (R1 + R2) (R1 for a rigid wall) [m]
  double m_star = 0;    // effective mass m1 m2 / (m1 + m2) (m1 for a wall) [kg]
  Vec3 v_rel;           // velocity of 2's surface minus 1's at the contact point [m/s]
  double dt = 0;        // time step [s]
};

struct ContactResult {
  Vec3 force;                  // total force on body 1 [N]
  double fn_elastic = 0;       // elastic normal force magnitude (compression > 0) [N]
  double fn_total = 0;         // elastic + damping normal force after the no-tension clamp [N]
  double kn = 0, ks = 0;       // current tangent stiffnesses [N/m]
  double strain_energy = 0;    // normal + shear elastic energy [J]
  double slip_work = 0;        // energy dissipated by Coulomb slip this step [J]
  double damping_work = 0;     // energy dissipated by viscous damping this step [J]
  // Change of the stored shear energy |F_s|^2/(2 k_s) caused by the change of k_s alone this
  // step (> 0: energy created). Not a physical source: PFC's incremental Mindlin law keeps F_s
  // while k_s follows the overlap; the ledger books it so the balance closes.
  double stiffness_work = 0;
  bool sliding = false;
};

// The normal sub-model of the pair at overlap U > 0: force, tangent stiffness, energy.
[[gnu::always_inline]] inline NormalResponse normal_response(const ContactModel& model, const PairProperties& p, double r_star, double U) {
  return model.normal == NormalLaw::kHertz ? hertz_normal(p.e_star, r_star, U) : linear_normal(p.kn_linear, U);
}
// The tangent stiffness of the tangential sub-model at overlap U > 0 [N/m].
[[gnu::always_inline]] inline double shear_stiffness(const ContactModel& model, const PairProperties& p, double r_star, double U) {
  return model.tangential == TangentialLaw::kLinear ? p.ks_linear : mindlin_shear_stiffness(p.g_star, r_star, U);
}

// Lever arm of a ball of radius R in a ball-ball contact of overlap U (ball_torque_arm).
[[gnu::always_inline]] inline double ball_torque_arm(const ContactModel& model, double radius, double overlap) {
  return model.ball_torque_arm == TorqueArm::kRadius ? radius : radius - 0.5 * overlap;
}

// Energy stored in a contact's shear spring, |F_s|^2 / (2 k_s) [J].
[[gnu::always_inline]] inline double shear_spring_energy(const ContactHistory& h) {
  return h.shear_stiffness > 0.0 ? dot(h.shear, h.shear) / (2.0 * h.shear_stiffness) : 0.0;
}

// What a contact's ledger still owes when it ends (the history is dropped at the first step apart,
// v_rel the relative velocity of that step): the second half of its last damping force's work, and
// the shear spring's energy, released as slip, with the second half of the spring force's work
// (both as the trapezoidal rule of the integrator has them). Under friction_limit = "total" the
// spring may hold the dashpot's share at separation (see evaluate_contact): ~100 % of a damped
// sliding impact's input went missing when this was not booked.
struct ContactRelease {
  double damping_work = 0, slip_work = 0;
};
[[gnu::always_inline]] inline ContactRelease release_contact(const ContactHistory& h, const Vec3& v_rel, double dt) {
  return {0.5 * dt * dot(h.damping_force, v_rel), shear_spring_energy(h) + 0.5 * dt * dot(h.shear, v_rel)};
}

// Evaluates the composed law for one contact and updates its history. U > 0 is required.
// Forced inline: it is the body of the engine's pair loop (a call per contact cost ~30%).
[[gnu::always_inline]] inline ContactResult evaluate_contact(const ContactModel& model, const PairProperties& p,
                                      const ContactGeometry& g, ContactHistory& h) {
  ContactResult r;
  const Vec3& n = g.normal;
  const double U = g.overlap;

  // --- normal sub-model --------------------------------------------------------------------
  NormalResponse nr = normal_response(model, p, g.r_star, U);
  r.fn_elastic = nr.force;
  r.kn = nr.stiffness;

  // --- damping sub-model (normal part) -------------------------------------------------------
  const double vn = dot(g.v_rel, n);  // > 0: bodies separating
  double fn_damp = 0.0, cs = 0.0;
  if (model.damping == DampingLaw::kViscous) {
    fn_damp = -viscous_coefficient(p.beta_normal, g.m_star, nr.stiffness) * vn;
  }
  // The contact carries no tension: clamp elastic + damping repulsion at zero.
  r.fn_total = std::max(0.0, nr.force + fn_damp);
  const double fn_damp_applied = r.fn_total - nr.force;

  // --- tangential sub-model --------------------------------------------------------------------
  const Vec3 vs = g.v_rel - vn * n;
  r.ks = shear_stiffness(model, p, g.r_star, U);
  const double ks_old = h.shear_stiffness;
  if (ks_old > 0.0 && r.ks != ks_old) {
    const double f2 = dot(h.shear, h.shear);
    double scale = 1.0;
    if (model.tangential == TangentialLaw::kMindlinRescale && r.ks < ks_old) scale = r.ks / ks_old;
    r.stiffness_work = 0.5 * f2 * (scale * scale / r.ks - 1.0 / ks_old);
    h.shear *= scale;
  }
  h.shear_stiffness = r.ks;
  Vec3 fs_damp;
  if (model.friction_limit == FrictionLimit::kElastic) {
    // PFC3D 3.1: the elastic shear spring slips at mu F_n,elastic; the shear dashpot acts in
    // parallel only while the contact sticks.
    TangentialResponse tr = incremental_shear(h.shear, n, vs, r.ks, g.dt, p.friction, nr.force);
    h.shear = tr.shear;
    r.sliding = tr.sliding;
    r.slip_work = tr.slip_work;
    if (model.damping == DampingLaw::kViscous && !tr.sliding) {
      cs = viscous_coefficient(p.beta_shear, g.m_star, r.ks);
      fs_damp = cs * vs;
    }
  } else {
    // Total: spring + dashpot together limited by mu F_n,total (LAMMPS GRANULAR's mindlin: when
    // |F_s,spring + F_s,damp| > mu F_n the sum is scaled to mu F_n and the spring set to the
    // scaled sum minus the dashpot force). The dashpot force stays applied in full (its work is
    // booked as viscous below); the spring is reset from its trial force to the scaled sum minus
    // the dashpot force, which can be far from the trial (a dashpot force above mu F_n, e.g. at the
    // first step of a sliding impact: the spring then takes -F_damp, a negative slip work). Its
    // slip work is that reset's (slip_work(), as in the elastic limit); booking mu F_n over the
    // slip instead counted the dashpot's share twice and missed the reset's energy (up to 400 %
    // of a damped sliding impact's input, issue 30; tests/test_ledger_options.cpp).
    TangentialResponse tr = incremental_shear(h.shear, n, vs, r.ks, g.dt, std::numeric_limits<double>::infinity(), 1.0);
    if (model.damping == DampingLaw::kViscous) {
      cs = viscous_coefficient(p.beta_shear, g.m_star, r.ks);
      fs_damp = cs * vs;
    }
    Vec3 total = tr.shear + fs_damp;
    const double limit = p.friction * r.fn_total, mag2 = dot(total, total);
    if (mag2 > limit * limit) {
      total *= limit / std::sqrt(mag2);
      const Vec3 spring = total - fs_damp;
      r.slip_work = slip_work(tr.shear, tr.shear - (r.ks * g.dt) * vs, spring, r.ks);  // old: rotated onto this plane
      tr.shear = spring;
      r.sliding = true;
    }
    h.shear = tr.shear;
  }
  // Dissipation by the damping force F_d (on body 1): rate F_d . v_rel. F_d acts in the second
  // half kick of this step and the first of the next, i.e. on dt/2 (v_rel(n+1/2) + v_rel(n+3/2)):
  // book the first half now and the second half (with the stored F_d) at the next step. This
  // matches the integrator's kinetic-energy change exactly.
  const Vec3 f_damp = -fn_damp_applied * n + fs_damp;
  r.damping_work = 0.5 * g.dt * dot(f_damp + h.damping_force, g.v_rel);
  h.damping_force = f_damp;

  r.force = -r.fn_total * n + h.shear + fs_damp;
  r.strain_energy = nr.energy + shear_spring_energy(h);
  return r;
}

const char* to_string(NormalLaw);
const char* to_string(TangentialLaw);
const char* to_string(DampingLaw);
const char* to_string(FrictionLimit);
const char* to_string(TorqueArm);
const char* to_string(WallLaw);

}  // namespace crushlab
