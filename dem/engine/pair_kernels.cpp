// The reference kernels: one pair / one bond at a time through the laws themselves
// (evaluate_contact, evaluate_parallel_bond). The SIMD kernels (pair_kernels_simd.cpp) follow
// these lines operation by operation.
#include "engine/pair_kernels.hpp"

#include <cmath>

namespace crushlab {
namespace {

// dst = v component by component (a Vec3 copy compiled to two 8-byte stores and a 16-byte reload:
// a store-forwarding stall, perf's hottest instruction of these loops).
[[gnu::always_inline]] inline void store(Vec3& dst, const Vec3& v) {
  const double x = v.x, y = v.y, z = v.z;
  dst.x = x;
  dst.y = y;
  dst.z = z;
}

}  // namespace

void pack_records(const Vec3* position, const Vec3* velocity, const Vec3* angular_velocity, const double* radius,
                  const double* inv_mass, const double* mass, std::size_t begin, std::size_t end, ParticleRecord* records) {
  for (std::size_t i = begin; i < end; ++i) {
    const Vec3 x = position[i], v = velocity[i], w = angular_velocity[i];
    records[i] = ParticleRecord{x.x, x.y, x.z, radius[i], v.x, v.y, v.z, inv_mass[i], w.x, w.y, w.z, mass[i]};
  }
}

PairSums PairLaneSums::total() const {
  PairSums s;
  for (std::size_t l = 0; l < kSumLanes; ++l) {
    s.slip += slip[l];
    s.viscous += viscous[l];
    s.stiffness += stiffness[l];
  }
  return s;
}

PairSums evaluate_pairs_reference(const PairKernelData& a, std::size_t begin, std::size_t end) {
  PairLaneSums s;
  accumulate_pairs_reference(a, begin, begin, end, s);
  return s.total();
}

void accumulate_pairs_reference(const PairKernelData& a, std::size_t lane0, std::size_t begin, std::size_t end,
                                PairLaneSums& s) {
  for (std::size_t k = begin; k < end; ++k) {
    const std::size_t lane = (k - lane0) % kSumLanes;
    const std::uint32_t i = a.first[k], j = a.second[k];
    const Vec3 d = a.position[j] - a.position[i];
    const double ri = a.radius[i], rj = a.radius[j], rsum = ri + rj;
    const double dist2 = norm2(d);
    if (!(dist2 < rsum * rsum) || a.type[k] < 0) {  // apart, or two members of one clump (rigid)
      if (!a.live[k]) continue;  // apart and cleared already: nothing to write
      a.live[k] = 0;
      ContactHistory& h = a.history[k];
      if (!(h.damping_force == Vec3{}) || !(h.shear == Vec3{})) {  // just separated: what it still owes
        const Vec3 n = d / std::sqrt(dist2);
        const Vec3 v_rel = a.velocity[j] - a.velocity[i] - cross(rj * a.angular_velocity[j] + ri * a.angular_velocity[i], n);
        const ContactRelease rel = release_contact(h, v_rel, a.dt);
        s.viscous[lane] += rel.damping_work;
        s.slip[lane] += rel.slip_work;
      }
      h = ContactHistory{};
      a.load[k] = PairLoad{};
      a.fn[k] = a.kn[k] = a.ks[k] = 0.0;
      continue;
    }
    const double dist = std::sqrt(dist2);
    a.live[k] = 1;
    ContactGeometry g;
    g.normal = d / dist;
    g.overlap = rsum - dist;
    const double arm_i = ball_torque_arm(a.model, ri, g.overlap), arm_j = ball_torque_arm(a.model, rj, g.overlap);
    g.r_star = ri * rj / rsum;
    const double inv_m = a.inv_mass[i] + a.inv_mass[j];
    g.m_star = inv_m > 0.0 ? 1.0 / inv_m : a.mass[i] * a.mass[j] / (a.mass[i] + a.mass[j]);
    g.v_rel = a.velocity[j] - a.velocity[i] - cross(arm_j * a.angular_velocity[j] + arm_i * a.angular_velocity[i], g.normal);
    g.dt = a.dt;
    ContactHistory h = a.history[k];
    const ContactResult r = evaluate_contact(a.model, a.props[a.type[k]], g, h);
    a.history[k] = h;
    PairLoad& load = a.load[k];
    store(load.force, r.force);
    store(load.torque_dir, cross(g.normal, r.force));
    load.arm_first = arm_i;
    load.arm_second = arm_j;
    a.fn[k] = r.fn_total;
    a.kn[k] = r.kn;
    a.ks[k] = r.ks;
    s.slip[lane] += r.slip_work;
    s.viscous[lane] += r.damping_work;
    s.stiffness[lane] += r.stiffness_work;
  }
}

BondRangeFlags evaluate_bonds_reference(const BondKernelData& a, std::size_t begin, std::size_t end) {
  BondRangeFlags flags;
  for (std::size_t b = begin; b < end; ++b) {
    a.break_energy[b] = -1.0;  // >= 0 when the bond breaks in this step
    const std::uint32_t i = a.first[b], j = a.second[b];
    // broken, or inside one clump (rigid with it: no deformation, no force; its state is kept)
    if (a.failure[b] != BondFailure::kIntact || (a.clump_of[i] >= 0 && a.clump_of[i] == a.clump_of[j])) {
      a.force[b] = a.torque_first[b] = a.torque_second[b] = Vec3{};
      continue;
    }
    const Vec3 d = a.position[j] - a.position[i];
    const double dist = norm(d);
    const Vec3 n = d / dist;
    const double U = a.radius[i] + a.radius[j] - dist;  // < 0 for a gap
    const double arm_i = a.radius[i] - 0.5 * U, arm_j = a.radius[j] - 0.5 * U;
    // kinematics at mid-step, consistent with the velocities of this step
    const Vec3 n_mid = normalized(d - (0.5 * a.dt) * (a.velocity[j] - a.velocity[i]));
    const Vec3 v_rel = a.velocity[j] - a.velocity[i] - cross(arm_j * a.angular_velocity[j] + arm_i * a.angular_velocity[i], n_mid);
    const Vec3 w_rel = a.angular_velocity[j] - a.angular_velocity[i];
    flags.loaded = true;
    const BondKinematics kin{n, n_mid, v_rel, w_rel, arm_i, arm_j, a.dt};
    const BondResult res =
        evaluate_parallel_bond(kin, a.state[b], BondParameters{a.bond_radius[b], a.kn[b], a.ks[b], a.sigma_c[b], a.tau_c[b]});
    if (res.mode != BondFailure::kIntact) {
      a.break_energy[b] = res.released_energy;
      a.failure[b] = res.mode;
      flags.broke = true;
    }
    store(a.force[b], res.force);
    store(a.torque_first[b], res.torque_first);
    store(a.torque_second[b], res.torque_second);
  }
  return flags;
}

namespace {
inline double sign(double v) { return (v > 0.0) - (v < 0.0); }
}  // namespace

double kick_reference(const KickData& K, std::size_t begin, std::size_t end) {
  double dis_t[12] = {}, dis_r[12] = {};  // the lane of degree of freedom d of ball i: 3 ((i - begin) % 4) + d
  const double h = K.h, alpha = K.alpha;
  for (std::size_t i = begin; i < end; ++i) {
    const double hm = h * K.inv_mass[i], hi = h * K.inv_inertia[i];
    for (int d = 0; d < 3; ++d) {
      const std::size_t k = 3 * i + d, lane = 3 * ((i - begin) % 4) + d;
      const double f = K.force[k], v0 = K.velocity[k];
      const double fd = -alpha * std::abs(f) * sign(v0);
      const double v1 = v0 + (f + fd) * hm;
      K.velocity[k] = v1;
      dis_t[lane] -= (hm > 0.0 ? h : 0.0) * fd * 0.5 * (v0 + v1);
      const double t = K.torque[k], w0 = K.angular_velocity[k];
      const double td = -alpha * std::abs(t) * sign(w0);
      const double w1 = w0 + (t + td) * hi;
      K.angular_velocity[k] = w1;
      dis_r[lane] -= (hi > 0.0 ? h : 0.0) * td * 0.5 * (w0 + w1);
    }
  }
  double st = 0, sr = 0;
  for (int l = 0; l < 12; ++l) st += dis_t[l];
  for (int l = 0; l < 12; ++l) sr += dis_r[l];
  return st + sr;
}

}  // namespace crushlab
