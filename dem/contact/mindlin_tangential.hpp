// Tangential contact: incremental shear spring with Coulomb friction (PFC3D 3.1; docs/physics.md §1).
//
// Mindlin (1949) no-slip tangent stiffness: k_s = 8 G* a, a = sqrt(R* U). PFC3D 3.1 writes it as
// k_s = 2 (<G>^2 3(1-<nu>) R~)^{1/3} / (2-<nu>) F_n^{1/3}, identical with G* = <G>/(2(2-<nu>)).
// The linear tangential law uses a constant k_s instead; the update below is shared.
//
// Update per step (Cundall & Strack 1979; PFC): the stored global shear force F_s is first
// rotated onto the new contact plane (normal component removed, magnitude kept), then
// incremented by dF_s = k_s v_s dt (v_s: relative tangential velocity of body 2 w.r.t. body 1,
// so body 1 is dragged along), then limited by |F_s| <= mu F_n. Slip dissipation: slip_work().
#pragma once
#include <cmath>

#include "core/vec3.hpp"

namespace crushlab {

inline double mindlin_shear_stiffness(double g_star, double r_star, double overlap) {
  return 8.0 * g_star * std::sqrt(r_star * overlap);
}

// Energy a shear spring loses when it is reset from its trial force F_t = F_old + k_s v_s dt to
// F_new (Coulomb slip), consistent with the trapezoidal work of the spring force over the step's
// increment (the integrator's work):
//   (|F_t|^2 - |F_new|^2 - (F_t - F_new) . (F_t - F_old)) / (2 k_s) = (F_t - F_new) . (F_old + F_new) / (2 k_s).
// In steady sliding (F_old = F_new = mu F_n) it is mu F_n (|F_t| - mu F_n) / k_s, the force over the
// slip; it also books what a sudden drop of the limit takes from the spring (a contact unloading to
// nothing within a step; the dashpot's share under friction_limit = "total"), which the force over
// the slip alone left out (issue 30).
inline double slip_work(const Vec3& trial, const Vec3& old_force, const Vec3& new_force, double ks) {
  return ks > 0.0 ? dot(trial - new_force, old_force + new_force) / (2.0 * ks) : 0.0;
}

struct TangentialResponse {
  Vec3 shear;          // new elastic shear force on body 1 [N]
  double slip_work = 0;
  bool sliding = false;
};

inline TangentialResponse incremental_shear(const Vec3& old_shear, const Vec3& n, const Vec3& vs,
                                            double ks, double dt, double mu, double fn) {
  TangentialResponse r;
  // Rotate the old shear force onto the current contact plane, keeping its magnitude.
  Vec3 fs = old_shear;
  const double old2 = dot(fs, fs);
  if (old2 > 0.0) {
    fs -= dot(fs, n) * n;
    const double new2 = dot(fs, fs);
    if (new2 > 0.0) fs *= std::sqrt(old2 / new2);
  }
  const Vec3 rotated = fs;
  fs += (ks * dt) * vs;
  const double limit = mu * fn;
  const double mag2 = dot(fs, fs);
  if (mag2 > limit * limit) {
    const double mag = std::sqrt(mag2);
    r.sliding = true;
    const Vec3 trial = fs;
    fs *= (mag > 0.0 ? limit / mag : 0.0);
    r.slip_work = slip_work(trial, rotated, fs, ks);
  }
  r.shear = fs;
  return r;
}

}  // namespace crushlab
