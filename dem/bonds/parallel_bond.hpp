// Parallel bond (Potyondy & Cundall 2004, Int. J. Rock Mech. Min. Sci. 41:1329; PFC3D 3.1,
// Itasca 2003; report §1.3; docs/physics.md §2). A cylinder of cement of radius R = alpha_rad min(R_A, R_B)
// between two balls, acting in parallel with their contact law; installed stress-free.
//
//   A = pi R^2, I = pi R^4 / 4, J = pi R^4 / 2
//   dF_n = -k_n A dU_n          dF_s = -k_s A dU_s     (forces, incremental)
//   dM_n = -k_s J dtheta_n      dM_s = -k_n I dtheta_s (twisting and bending moments)
//   sigma_max = -F_n / A + |M_s| R / I      tau_max = |F_s| / A + |M_n| R / J
// The bond breaks in tension when sigma_max >= sigma_c, else in shear when tau_max >= tau_c
// (PFC checks tension first; the failure surface is a rectangle in sigma-tau space).
//
// Conventions here (as in contact_model.hpp): n from ball 1 to ball 2; F_n > 0 is compression;
// dU_n = v_n dt with v_n the normal relative velocity (> 0 opening), so opening builds tension;
// the shear force, the twisting and the bending moment are stored as acting ON BALL 1 and grow
// with the motion of ball 2 relative to ball 1 (ball 1 is dragged / twisted / bent along):
//   F_s += k_s A v_s dt,  M_n += k_s J (dtheta . n) n,  M_s += k_n I (dtheta - (dtheta . n) n),
//   dtheta = (w_2 - w_1) dt.  Ball 2 receives -F and -M (plus the lever arms of the force).
// Shear force and moments are rotated onto the new bond plane each step like the contact shear.
//
// `evaluate_parallel_bond()` is the law for one bond (as `evaluate_contact()` is for one contact,
// LAMMPS BPM's `elastic_forces()` / MUSEN's `CalculateSB`): increment, failure check, forces and
// torques on both balls, stored energy. The engine calls it in its bond loop; tests call it for
// a single bond without an engine.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/vec3.hpp"

namespace crushlab {

struct BondSection {
  double radius = 0, area = 0, inertia = 0, polar = 0;  // R, A, I, J
};

inline BondSection bond_section(double radius) {
  BondSection s;
  s.radius = radius;
  s.area = M_PI * radius * radius;
  s.inertia = 0.25 * M_PI * radius * radius * radius * radius;
  s.polar = 2.0 * s.inertia;
  return s;
}

enum class BondFailure : std::uint8_t { kIntact = 0, kTension = 1, kShear = 2 };

struct BondState {
  double normal_force = 0;  // F_n, compression > 0 [N]
  Vec3 shear_force;         // on ball 1 [N]
  double twist = 0;         // M_n . n on ball 1 [N m]
  Vec3 bending;             // M_s on ball 1 [N m]
};

// Peripheral stresses of the beam (tension positive).
inline double bond_max_tension(const BondState& b, const BondSection& s) {
  return -b.normal_force / s.area + norm(b.bending) * s.radius / s.inertia;
}
inline double bond_max_shear(const BondState& b, const BondSection& s) {
  return norm(b.shear_force) / s.area + std::abs(b.twist) * s.radius / s.polar;
}

// The failure test of the kernel, without roots or divisions (their latency was the hottest part
// of the bond loop). With A = pi R^2, R/I = 4/(pi R^3), R/J = 2/(pi R^3), multiplying by A R > 0:
//   sigma_max >= sigma_c  <=>  4 |M_s| >= R (sigma_c A + F_n)
//   tau_max   >= tau_c    <=>  R |F_s| >= R tau_c A - 2 |M_n|
// each side squared where the right-hand side is positive. Tension is checked first (PFC).
// Same decisions as comparing bond_max_tension / bond_max_shear with the strengths, up to rounding.
inline BondFailure bond_failure_mode(const BondState& b, const BondSection& s, double sigma_c, double tau_c) {
  const double rt = s.radius * (sigma_c * s.area + b.normal_force);
  if (rt <= 0.0 || 16.0 * dot(b.bending, b.bending) >= rt * rt) return BondFailure::kTension;
  const double rs = s.radius * tau_c * s.area - 2.0 * std::abs(b.twist);
  if (rs <= 0.0 || s.radius * s.radius * dot(b.shear_force, b.shear_force) >= rs * rs) return BondFailure::kShear;
  return BondFailure::kIntact;
}

// Strain energy stored in the bond [J].
inline double bond_energy(const BondState& b, const BondSection& s, double kn, double ks) {
  return b.normal_force * b.normal_force / (2 * kn * s.area) + dot(b.shear_force, b.shear_force) / (2 * ks * s.area) +
         b.twist * b.twist / (2 * ks * s.polar) + dot(b.bending, b.bending) / (2 * kn * s.inertia);
}

// How close an intact bond is to failing: max(sigma_max / sigma_c, tau_max / tau_c) [-] (>= 1:
// it fails). For output and tests; the kernel decides with bond_failure_mode().
inline double bond_failure_ratio(const BondState& b, const BondSection& s, double sigma_c, double tau_c) {
  return std::max(bond_max_tension(b, s) / sigma_c, bond_max_shear(b, s) / tau_c);
}

// Removes the normal component of a stored vector and keeps its magnitude.
inline Vec3 onto_plane(const Vec3& v, const Vec3& n) {
  const double m2 = dot(v, v);
  if (m2 == 0.0) return v;
  Vec3 w = v - dot(v, n) * n;
  const double w2 = dot(w, w);
  return w2 > 0.0 ? w * std::sqrt(m2 / w2) : Vec3{};
}

// One increment of the bond forces. n: bond axis at the end of the step (the stored vectors are
// rotated onto its plane); n_mid: the axis at mid-step, along which the increment is split
// (splitting along the end-of-step axis would make a rigid rotation stretch the bond, an error
// first order in w dt); v_rel: velocity of ball 2's surface minus ball 1's at the bond centre;
// w_rel = w_2 - w_1; kn, ks per unit area [Pa/m].
inline void bond_increment(BondState& b, const BondSection& s, double kn, double ks, const Vec3& n,
                           const Vec3& n_mid, const Vec3& v_rel, const Vec3& w_rel, double dt) {
  b.shear_force = onto_plane(b.shear_force, n);
  b.bending = onto_plane(b.bending, n);
  const double vn = dot(v_rel, n_mid);
  const Vec3 vs = v_rel - vn * n_mid;
  const double wn = dot(w_rel, n_mid);
  const Vec3 ws = w_rel - wn * n_mid;
  b.normal_force -= kn * s.area * vn * dt;
  b.shear_force += (ks * s.area * dt) * vs;
  b.twist += ks * s.polar * wn * dt;
  b.bending += (kn * s.inertia * dt) * ws;
}

// Kinematics of one bond in the current step (the engine computes them from the particle state).
struct BondKinematics {
  Vec3 normal;          // unit bond axis from ball 1 to ball 2 at the end of the step
  Vec3 normal_mid;      // the axis at mid-step (the increment is split along it)
  Vec3 v_rel;           // velocity of ball 2's surface minus ball 1's at the bond centre [m/s]
  Vec3 w_rel;           // w_2 - w_1 [rad/s]
  double arm_first = 0, arm_second = 0;  // lever arms of the force about the ball centres [m]
  double dt = 0;        // [s]
};

// Properties of one bond (BondStore holds them per bond).
struct BondParameters {
  double radius = 0;             // R [m]
  double kn = 0, ks = 0;         // stiffness per unit area [Pa/m]
  double sigma_c = 0, tau_c = 0; // tensile and shear strength [Pa]
};

struct BondResult {
  Vec3 force;                    // on ball 1 (ball 2 receives -force) [N]
  Vec3 torque_first, torque_second;  // [N m], lever arms included
  double strain_energy = 0;      // stored after this step (0 once broken) [J]
  double released_energy = 0;    // stored energy released by a failure in this step [J]
  BondFailure mode = BondFailure::kIntact;  // != kIntact: the bond failed in this step
};

// One step of an intact bond: increment, failure (tension first, then shear: PFC), and the loads
// it puts on its two balls. On failure the state is cleared and the stored energy released.
[[gnu::always_inline]] inline BondResult evaluate_parallel_bond(const BondKinematics& k, BondState& st,
                                                               const BondParameters& p) {
  BondResult r;
  const BondSection sec = bond_section(p.radius);
  bond_increment(st, sec, p.kn, p.ks, k.normal, k.normal_mid, k.v_rel, k.w_rel, k.dt);
  r.mode = bond_failure_mode(st, sec, p.sigma_c, p.tau_c);
  if (r.mode != BondFailure::kIntact) {
    r.released_energy = bond_energy(st, sec, p.kn, p.ks);
    st = BondState{};
    return r;
  }
  const Vec3& n = k.normal;
  r.force = -st.normal_force * n + st.shear_force;  // on ball 1
  const Vec3& f = r.force;
  const Vec3 moment = st.twist * n + st.bending;
  const Vec3 nxf = cross(n, f);
  r.torque_first = moment + k.arm_first * nxf;
  r.torque_second = -moment + k.arm_second * nxf;
  r.strain_energy = bond_energy(st, sec, p.kn, p.ks);
  return r;
}

}  // namespace crushlab
