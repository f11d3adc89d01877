// The SIMD pair and bond kernels (pair_kernels.hpp): Google Highway, compiled for every x86 target
// (SSE4, AVX2, AVX-512, ...) by foreach_target.h and dispatched at run time to the widest the CPU has.
//
// Each kernel works on four pairs / bonds at a time: loads the records of the four lanes, evaluates the law lane by lane with the operations of the
// reference (pair_kernels.cpp -> evaluate_contact / evaluate_parallel_bond, in the same order, no
// FMA), selects the results of the lanes that are in contact / intact, and writes them back. The
// branches of the reference become selects: both sides are computed, the reference's side is kept.
// Energy sums are accumulated per lane (4 lanes on every target) and added in lane order at the end,
// so they are the same on every target too.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "engine/pair_kernels_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <cmath>
#include <cstddef>
#include <cstring>

#include "engine/pair_kernels.hpp"

HWY_BEFORE_NAMESPACE();
namespace crushlab {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Four pairs / bonds at a time, in 256-bit vectors (AVX2 and AVX-512 targets). AMD's gathers are
// microcoded (measured on this Zen 4: a kernel of 36 gathers per 8 pairs ran at 0.8x the scalar
// reference), so a lane's data are loaded as whole records — 4 doubles of a ball, of a contact
// history, of a bond state — and transposed into field vectors with unpack/permute shuffles.
#if HWY_TARGET == HWY_AVX2 || HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
#define CRUSHLAB_SIMD_KERNELS 1
#else
#define CRUSHLAB_SIMD_KERNELS 0  // narrower targets (SSE4, ...) run the reference
#endif

#if CRUSHLAB_SIMD_KERNELS
constexpr std::size_t kLanes = 4;
using D = hn::FixedTag<double, kLanes>;
using V = hn::Vec<D>;
using M = hn::Mask<D>;

struct V3 {
  V x, y, z;
};
HWY_INLINE V3 add(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
HWY_INLINE V3 sub(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
HWY_INLINE V3 mul(const V3& a, V s) { return {a.x * s, a.y * s, a.z * s}; }  // Vec3 * s (and s * Vec3)
HWY_INLINE V3 quot(const V3& a, V s) { return {a.x / s, a.y / s, a.z / s}; }
HWY_INLINE V dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
HWY_INLINE V3 cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
HWY_INLINE V3 select(M m, const V3& a, const V3& b) {
  return {hn::IfThenElse(m, a.x, b.x), hn::IfThenElse(m, a.y, b.y), hn::IfThenElse(m, a.z, b.z)};
}
HWY_INLINE V3 select_or_zero(M m, const V3& a) {
  return {hn::IfThenElseZero(m, a.x), hn::IfThenElseZero(m, a.y), hn::IfThenElseZero(m, a.z)};
}
// std::max(0.0, x): x where 0 < x, else 0 (also for a NaN x, like std::max)
HWY_INLINE V max_zero(D d, V x) { return hn::IfThenElse(hn::Lt(hn::Zero(d), x), x, hn::Zero(d)); }

// 4x4 transpose: r[l] holds four fields of lane l -> r[f] holds field f of the four lanes (and back).
HWY_INLINE void transpose(D d, V& r0, V& r1, V& r2, V& r3) {
  const V t0 = hn::InterleaveLower(d, r0, r1), t1 = hn::InterleaveUpper(d, r0, r1);
  const V t2 = hn::InterleaveLower(d, r2, r3), t3 = hn::InterleaveUpper(d, r2, r3);
  r0 = hn::ConcatLowerLower(d, t2, t0);
  r1 = hn::ConcatLowerLower(d, t3, t1);
  r2 = hn::ConcatUpperUpper(d, t2, t0);
  r3 = hn::ConcatUpperUpper(d, t3, t1);
}
// Four doubles at offset `at` of the records of four lanes, as four field vectors.
HWY_INLINE void load_fields(D d, const double* const base[kLanes], std::size_t at, V& f0, V& f1, V& f2, V& f3) {
  f0 = hn::LoadU(d, base[0] + at), f1 = hn::LoadU(d, base[1] + at), f2 = hn::LoadU(d, base[2] + at), f3 = hn::LoadU(d, base[3] + at);
  transpose(d, f0, f1, f2, f3);
}
HWY_INLINE void store_fields(D d, V f0, V f1, V f2, V f3, double* const base[kLanes], std::size_t at) {
  transpose(d, f0, f1, f2, f3);
  hn::StoreU(f0, d, base[0] + at), hn::StoreU(f1, d, base[1] + at), hn::StoreU(f2, d, base[2] + at), hn::StoreU(f3, d, base[3] + at);
}

// A ball as the kernels read it (the engine's ParticleRecord: x y z r | vx vy vz 1/m | wx wy wz m).
struct Ball {
  V3 x, v, w;
  V r, inv_m, m;
};
HWY_INLINE Ball load_balls(D d, const double* rec, const std::uint32_t* idx) {
  const double* const p[kLanes] = {rec + 12 * std::size_t{idx[0]}, rec + 12 * std::size_t{idx[1]},
                                   rec + 12 * std::size_t{idx[2]}, rec + 12 * std::size_t{idx[3]}};
  Ball b;
  load_fields(d, p, 0, b.x.x, b.x.y, b.x.z, b.r);
  load_fields(d, p, 4, b.v.x, b.v.y, b.v.z, b.inv_m);
  load_fields(d, p, 8, b.w.x, b.w.y, b.w.z, b.m);
  return b;
}

static_assert(sizeof(ContactHistory) == 7 * sizeof(double), "ContactHistory: 7 packed doubles");
static_assert(sizeof(PairProperties) == 7 * sizeof(double), "PairProperties: 7 packed doubles");
static_assert(sizeof(BondState) == 8 * sizeof(double), "BondState: 8 packed doubles");
static_assert(sizeof(PairLoad) == 8 * sizeof(double), "PairLoad: 8 packed doubles");
static_assert(kSumLanes == kLanes, "the energy sums' lanes are the vector's");
static_assert(sizeof(ParticleRecord) == 12 * sizeof(double), "ParticleRecord: 12 packed doubles");

// --- pairs ---------------------------------------------------------------------------------------

PairSums PairsSimd(const PairKernelData& a, std::size_t begin, std::size_t end) {
  const D d;
  const ContactModel& model = a.model;
  const bool hertz = model.normal == NormalLaw::kHertz;
  const bool mindlin = model.tangential != TangentialLaw::kLinear;
  const bool rescale = model.tangential == TangentialLaw::kMindlinRescale;
  const bool viscous = model.damping == DampingLaw::kViscous;
  const bool radius_arm = model.ball_torque_arm == TorqueArm::kRadius;
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0), half = hn::Set(d, 0.5);
  const V dt = hn::Set(d, a.dt), half_dt = hn::Set(d, 0.5 * a.dt);
  const double* rec = &a.records[0].x;
  const double* props = &a.props[0].e_star;  // per type: e_star g_star mu beta_n beta_s kn_lin ks_lin
  V acc_slip = zero, acc_visc = zero, acc_stiff = zero;

  std::size_t k = begin;
  for (; k + kLanes <= end; k += kLanes) {
    const Ball bi = load_balls(d, rec, a.first + k), bj = load_balls(d, rec, a.second + k);
    const V3 dv = sub(bj.x, bi.x);
    const V rsum = bi.r + bj.r;
    const V dist2 = dot(dv, dv);
    const bool type_ok[kLanes] = {a.type[k] >= 0, a.type[k + 1] >= 0, a.type[k + 2] >= 0, a.type[k + 3] >= 0};
    const M lt = hn::Lt(dist2, rsum * rsum);
    std::uint32_t live4;
    std::memcpy(&live4, a.live + k, sizeof live4);
    if (hn::AllFalse(d, lt) && live4 == 0) continue;  // apart and cleared: nothing to write
    alignas(32) double ok[kLanes];
    for (std::size_t l = 0; l < kLanes; ++l) ok[l] = type_ok[l] ? 1.0 : 0.0;
    const M touch = hn::And(lt, hn::Gt(hn::Load(d, ok), zero));
    // geometry (every lane; the lanes apart are dropped below)
    const V dist = hn::Sqrt(dist2);
    const V3 n = quot(dv, dist);
    const V U = rsum - dist;
    const V arm_i = radius_arm ? bi.r : bi.r - half * U, arm_j = radius_arm ? bj.r : bj.r - half * U;  // ball_torque_arm()
    const V r_star = bi.r * bj.r / rsum;
    const V inv_m = bi.inv_m + bj.inv_m;
    const V m_star = hn::IfThenElse(hn::Gt(inv_m, zero), one / inv_m, bi.m * bj.m / (bi.m + bj.m));
    const V3 v_rel = sub(sub(bj.v, bi.v), cross(add(mul(bj.w, arm_j), mul(bi.w, arm_i)), n));
    // pair properties (of type 0 for a lane of no type: dropped anyway) and history
    const double* pp[kLanes];
    for (std::size_t l = 0; l < kLanes; ++l) pp[l] = props + 7 * std::size_t(type_ok[l] ? a.type[k + l] : 0);
    V e_star, g_star, mu, beta_n, beta_s, kn_lin, ks_lin;
    load_fields(d, pp, 0, e_star, g_star, mu, beta_n);
    load_fields(d, pp, 3, beta_n, beta_s, kn_lin, ks_lin);
    double* hist = &a.history[k].shear.x;  // per pair: shear xyz, shear_stiffness, damping xyz
    double* const hp[kLanes] = {hist, hist + 7, hist + 14, hist + 21};
    V3 shear, damp_old;
    V ks_old;
    load_fields(d, hp, 0, shear.x, shear.y, shear.z, ks_old);
    load_fields(d, hp, 3, ks_old, damp_old.x, damp_old.y, damp_old.z);
    const V3 shear_old = shear;  // as stored (the release of a contact that ends)

    // --- evaluate_contact, friction_limit = "elastic" --------------------------------------------
    // normal sub-model
    V kn, fn;
    if (hertz) {
      const V root = hn::Sqrt(r_star * U);
      kn = hn::Set(d, 2.0) * e_star * root;
      fn = hn::Set(d, 2.0 / 3.0) * kn * U;
    } else {
      kn = kn_lin;
      fn = kn * U;
    }
    // damping sub-model (normal part)
    const V vn = dot(v_rel, n);
    V fn_damp = zero;
    if (viscous) fn_damp = hn::Neg(hn::Set(d, 2.0) * beta_n * hn::Sqrt(m_star * kn)) * vn;
    const V fn_total = max_zero(d, fn + fn_damp);
    const V fn_damp_applied = fn_total - fn;
    // tangential sub-model
    const V3 vs = sub(v_rel, mul(n, vn));
    const V ks = mindlin ? hn::Set(d, 8.0) * g_star * hn::Sqrt(r_star * U) : ks_lin;
    const M changed = hn::And(hn::Gt(ks_old, zero), hn::Ne(ks, ks_old));
    V stiffness_work;
    {
      const V f2 = dot(shear, shear);
      const V scale = rescale ? hn::IfThenElse(hn::Lt(ks, ks_old), ks / ks_old, one) : one;
      stiffness_work = hn::IfThenElseZero(changed, half * f2 * (scale * scale / ks - one / ks_old));
      shear = select(changed, mul(shear, scale), shear);
    }
    // incremental_shear(h.shear, n, vs, ks, dt, mu, F_n,elastic)
    V3 fs = shear;
    {
      const V old2 = dot(fs, fs);
      const V3 fr = sub(fs, mul(n, dot(fs, n)));
      const V new2 = dot(fr, fr);
      const V3 fr2 = select(hn::Gt(new2, zero), mul(fr, hn::Sqrt(old2 / new2)), fr);
      fs = select(hn::Gt(old2, zero), fr2, fs);
    }
    const V3 rotated = fs;
    fs = add(fs, mul(vs, ks * dt));
    const V limit = mu * fn;
    const V mag2 = dot(fs, fs);
    const M sliding = hn::Gt(mag2, limit * limit);
    V slip_work = zero;
    if (!hn::AllFalse(d, hn::And(sliding, touch))) {
      const V mag = hn::Sqrt(mag2);
      const V3 trial = fs;
      const V f = hn::IfThenElse(hn::Gt(mag, zero), limit / mag, zero);
      fs = select(sliding, mul(fs, f), fs);
      // slip_work(trial, rotated, fs, ks) (mindlin_tangential.hpp)
      slip_work = hn::IfThenElseZero(hn::And(sliding, hn::Gt(ks, zero)),
                                     dot(sub(trial, fs), add(rotated, fs)) / (hn::Set(d, 2.0) * ks));
    }
    V3 fs_damp{zero, zero, zero};
    if (viscous) {
      const V cs = hn::Set(d, 2.0) * beta_s * hn::Sqrt(m_star * ks);
      fs_damp = select_or_zero(hn::Not(sliding), mul(vs, cs));
    }
    const V3 f_damp = add(mul(n, hn::Neg(fn_damp_applied)), fs_damp);
    const V damping_work = half_dt * dot(add(f_damp, damp_old), v_rel);
    const V3 force = add(add(mul(n, hn::Neg(fn_total)), fs), fs_damp);
    const V3 torque_dir = cross(n, force);

    // the lanes apart: zeros, and what a contact that just ended still owes (release_contact: the
    // second half of its damping work, its spring's energy and the second half of the spring's
    // work; computed with the arms of the reference's separation branch: the radii)
    const M damp_left = hn::Or(hn::Or(hn::Ne(damp_old.x, zero), hn::Ne(damp_old.y, zero)), hn::Ne(damp_old.z, zero));
    const M shear_left = hn::Or(hn::Or(hn::Ne(shear_old.x, zero), hn::Ne(shear_old.y, zero)), hn::Ne(shear_old.z, zero));
    const M ended = hn::AndNot(touch, hn::Or(damp_left, shear_left));
    V tail = zero, tail_slip = zero;
    if (!hn::AllFalse(d, ended)) {
      const V3 v_apart = sub(sub(bj.v, bi.v), cross(add(mul(bj.w, bj.r), mul(bi.w, bi.r)), n));
      tail = hn::IfThenElseZero(ended, half_dt * dot(damp_old, v_apart));
      const V energy = hn::IfThenElse(hn::Gt(ks_old, zero), dot(shear_old, shear_old) / (hn::Set(d, 2.0) * ks_old), zero);
      tail_slip = hn::IfThenElseZero(ended, energy + half_dt * dot(shear_old, v_apart));
    }
    acc_slip = acc_slip + hn::IfThenElse(touch, slip_work, tail_slip);
    acc_visc = acc_visc + hn::IfThenElse(touch, damping_work, tail);
    acc_stiff = acc_stiff + hn::IfThenElseZero(touch, stiffness_work);
    // results: the pair loads, the history, F_n, k_n, k_s
    const V3 f_out = select_or_zero(touch, force), t_out = select_or_zero(touch, torque_dir);
    double* load = &a.load[k].force.x;
    double* const lp[kLanes] = {load, load + 8, load + 16, load + 24};
    store_fields(d, f_out.x, f_out.y, f_out.z, t_out.x, lp, 0);
    store_fields(d, t_out.y, t_out.z, hn::IfThenElseZero(touch, arm_i), hn::IfThenElseZero(touch, arm_j), lp, 4);
    const V3 h_shear = select_or_zero(touch, fs), h_damp = select_or_zero(touch, f_damp);
    const V ks_out = hn::IfThenElseZero(touch, ks);
    store_fields(d, h_shear.x, h_shear.y, h_shear.z, ks_out, hp, 0);
    store_fields(d, ks_out, h_damp.x, h_damp.y, h_damp.z, hp, 3);
    hn::StoreU(hn::IfThenElseZero(touch, fn_total), d, a.fn + k);
    hn::StoreU(hn::IfThenElseZero(touch, kn), d, a.kn + k);
    hn::StoreU(ks_out, d, a.ks + k);
    alignas(32) double on[kLanes];
    hn::Store(hn::IfThenElseZero(touch, one), d, on);
    for (std::size_t l = 0; l < kLanes; ++l) a.live[k + l] = on[l] != 0.0;
  }
  // the lane sums, the remainder added to its lanes, then the lanes in order (as the reference)
  PairLaneSums lanes;
  hn::StoreU(acc_slip, d, lanes.slip);
  hn::StoreU(acc_visc, d, lanes.viscous);
  hn::StoreU(acc_stiff, d, lanes.stiffness);
  accumulate_pairs_reference(a, begin, k, end, lanes);
  return lanes.total();
}

// --- bonds ---------------------------------------------------------------------------------------

// onto_plane(v, n): v without its normal component, its magnitude kept
HWY_INLINE V3 onto_plane(D d, const V3& v, const V3& n) {
  const V zero = hn::Zero(d);
  const V m2 = dot(v, v);
  const V3 w = sub(v, mul(n, dot(v, n)));
  const V w2 = dot(w, w);
  const V3 r = select_or_zero(hn::Gt(w2, zero), mul(w, hn::Sqrt(m2 / w2)));
  return select(hn::Eq(m2, zero), v, r);
}

BondRangeFlags BondsSimd(const BondKernelData& a, std::size_t begin, std::size_t end) {
  const D d;
  const V zero = hn::Zero(d), half = hn::Set(d, 0.5), two = hn::Set(d, 2.0);
  const V dt = hn::Set(d, a.dt), half_dt = hn::Set(d, 0.5 * a.dt);
  const double* rec = &a.records[0].x;
  BondRangeFlags flags;

  std::size_t b = begin;
  for (; b + kLanes <= end; b += kLanes) {
    alignas(32) double active[kLanes];
    bool any = false;
    for (std::size_t l = 0; l < kLanes; ++l) {
      const std::uint32_t i = a.first[b + l], j = a.second[b + l];
      const bool on = a.failure[b + l] == BondFailure::kIntact && !(a.clump_of[i] >= 0 && a.clump_of[i] == a.clump_of[j]);
      active[l] = on ? 1.0 : 0.0;
      any |= on;
    }
    if (!any) {
      for (std::size_t l = b; l < b + kLanes; ++l) {
        a.break_energy[l] = -1.0;
        a.force[l] = a.torque_first[l] = a.torque_second[l] = Vec3{};
      }
      continue;
    }
    flags.loaded = true;
    const M on = hn::Gt(hn::Load(d, active), zero);
    const Ball bi = load_balls(d, rec, a.first + b), bj = load_balls(d, rec, a.second + b);
    const V3 dv = sub(bj.x, bi.x);
    const V dist = hn::Sqrt(dot(dv, dv));
    const V3 n = quot(dv, dist);
    const V U = bi.r + bj.r - dist;
    const V arm_i = bi.r - half * U, arm_j = bj.r - half * U;
    const V3 dm = sub(dv, mul(sub(bj.v, bi.v), half_dt));
    const V3 n_mid = quot(dm, hn::Sqrt(dot(dm, dm)));
    const V3 v_rel = sub(sub(bj.v, bi.v), cross(add(mul(bj.w, arm_j), mul(bi.w, arm_i)), n_mid));
    const V3 w_rel = sub(bj.w, bi.w);
    // parameters and state
    const V R = hn::LoadU(d, a.bond_radius + b);
    const V kn = hn::LoadU(d, a.kn + b), ks = hn::LoadU(d, a.ks + b);
    const V sigma_c = hn::LoadU(d, a.sigma_c + b), tau_c = hn::LoadU(d, a.tau_c + b);
    double* st = &a.state[b].normal_force;  // per bond: F_n, shear xyz, twist, bending xyz
    double* const sp[kLanes] = {st, st + 8, st + 16, st + 24};
    V nf0, twist0;
    V3 shear0, bend0;
    load_fields(d, sp, 0, nf0, shear0.x, shear0.y, shear0.z);
    load_fields(d, sp, 4, twist0, bend0.x, bend0.y, bend0.z);
    // bond_section(R)
    const V area = hn::Set(d, M_PI) * R * R;
    const V inertia = hn::Set(d, 0.25 * M_PI) * R * R * R * R;
    const V polar = two * inertia;
    // bond_increment
    V3 shear = onto_plane(d, shear0, n), bend = onto_plane(d, bend0, n);
    const V vn = dot(v_rel, n_mid);
    const V3 vs = sub(v_rel, mul(n_mid, vn));
    const V wn = dot(w_rel, n_mid);
    const V3 ws = sub(w_rel, mul(n_mid, wn));
    const V nf = nf0 - kn * area * vn * dt;
    shear = add(shear, mul(vs, ks * area * dt));
    const V twist = twist0 + ks * polar * wn * dt;
    bend = add(bend, mul(ws, kn * inertia * dt));
    // bond_failure_mode: tension first, then shear
    const V rt = R * (sigma_c * area + nf);
    const M tension = hn::Or(hn::Le(rt, zero), hn::Ge(hn::Set(d, 16.0) * dot(bend, bend), rt * rt));
    const V rs = R * tau_c * area - two * hn::Abs(twist);
    const M shear_fail = hn::AndNot(tension, hn::Or(hn::Le(rs, zero), hn::Ge(R * R * dot(shear, shear), rs * rs)));
    const M failed = hn::And(on, hn::Or(tension, shear_fail));
    const M carries = hn::AndNot(failed, on);
    // loads of an intact bond
    const V3 f = add(mul(n, hn::Neg(nf)), shear);
    const V3 moment = add(mul(n, twist), bend);
    const V3 nxf = cross(n, f);
    const V3 t1 = add(moment, mul(nxf, arm_i));
    const V3 t2 = add(V3{hn::Neg(moment.x), hn::Neg(moment.y), hn::Neg(moment.z)}, mul(nxf, arm_j));
    // state: the new one while intact, zero once failed, the old one where the bond is not active
    const V3 sh_out = select(on, select_or_zero(carries, shear), shear0);
    const V3 b_out = select(on, select_or_zero(carries, bend), bend0);
    store_fields(d, hn::IfThenElse(on, hn::IfThenElseZero(carries, nf), nf0), sh_out.x, sh_out.y, sh_out.z, sp, 0);
    store_fields(d, hn::IfThenElse(on, hn::IfThenElseZero(carries, twist), twist0), b_out.x, b_out.y, b_out.z, sp, 4);
    // loads (Vec3 arrays: lane by lane) and failures
    alignas(32) double out[9][kLanes];
    const V3 f_out = select_or_zero(carries, f), t1_out = select_or_zero(carries, t1), t2_out = select_or_zero(carries, t2);
    hn::Store(f_out.x, d, out[0]), hn::Store(f_out.y, d, out[1]), hn::Store(f_out.z, d, out[2]);
    hn::Store(t1_out.x, d, out[3]), hn::Store(t1_out.y, d, out[4]), hn::Store(t1_out.z, d, out[5]);
    hn::Store(t2_out.x, d, out[6]), hn::Store(t2_out.y, d, out[7]), hn::Store(t2_out.z, d, out[8]);
    for (std::size_t l = 0; l < kLanes; ++l) {
      a.force[b + l] = Vec3{out[0][l], out[1][l], out[2][l]};
      a.torque_first[b + l] = Vec3{out[3][l], out[4][l], out[5][l]};
      a.torque_second[b + l] = Vec3{out[6][l], out[7][l], out[8][l]};
      a.break_energy[b + l] = -1.0;
    }
    if (!hn::AllFalse(d, failed)) {  // released energy (bond_energy) and the mode, tension first
      const V energy = nf * nf / (two * kn * area) + dot(shear, shear) / (two * ks * area) +
                       twist * twist / (two * ks * polar) + dot(bend, bend) / (two * kn * inertia);
      alignas(32) double e[kLanes], mode[kLanes];
      hn::Store(energy, d, e);
      hn::Store(hn::IfThenElseZero(hn::And(failed, tension), hn::Set(d, 1.0)) +
                    hn::IfThenElseZero(hn::And(failed, shear_fail), two),
                d, mode);
      for (std::size_t l = 0; l < kLanes; ++l) {
        if (mode[l] == 0.0) continue;
        a.break_energy[b + l] = e[l];
        a.failure[b + l] = mode[l] == 1.0 ? BondFailure::kTension : BondFailure::kShear;
        flags.broke = true;
      }
    }
  }
  const BondRangeFlags rest = evaluate_bonds_reference(a, b, end);
  flags.loaded |= rest.loaded;
  flags.broke |= rest.broke;
  return flags;
}

// --- the half kick with local damping --------------------------------------------------------

// One 4-lane slice of the degrees of freedom (velocity or angular velocity) of four balls.
HWY_INLINE V kick_slice(D d, V x0, V f, V hm, V hsel, V alpha, V& acc) {
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
  const V sign = hn::IfThenElseZero(hn::Gt(x0, zero), one) - hn::IfThenElseZero(hn::Lt(x0, zero), one);
  const V fd = hn::Neg(alpha) * hn::Abs(f) * sign;
  const V x1 = x0 + (f + fd) * hm;
  acc = acc - hsel * fd * hn::Set(d, 0.5) * (x0 + x1);
  return x1;
}

double KickSimd(const KickData& K, std::size_t begin, std::size_t end) {
  const D d;
  const V h = hn::Set(d, K.h), alpha = hn::Set(d, K.alpha), zero = hn::Zero(d);
  // the per-ball factor of lane q of the twelve degrees of freedom of four balls
  alignas(32) static constexpr std::int64_t kSpread[3][4] = {{0, 0, 0, 1}, {1, 1, 2, 2}, {2, 3, 3, 3}};
  const auto s0 = hn::SetTableIndices(d, kSpread[0]), s1 = hn::SetTableIndices(d, kSpread[1]),
             s2 = hn::SetTableIndices(d, kSpread[2]);
  V acc_t[3] = {zero, zero, zero}, acc_r[3] = {zero, zero, zero};
  std::size_t i = begin;
  for (; i + 4 <= end; i += 4) {
    const V hm4 = h * hn::LoadU(d, K.inv_mass + i), hi4 = h * hn::LoadU(d, K.inv_inertia + i);
    const V hsm4 = hn::IfThenElseZero(hn::Gt(hm4, zero), h), hsi4 = hn::IfThenElseZero(hn::Gt(hi4, zero), h);
    const decltype(s0) spread[3] = {s0, s1, s2};
    for (std::size_t q = 0; q < 3; ++q) {
      const std::size_t k = 3 * i + 4 * q;
      hn::StoreU(kick_slice(d, hn::LoadU(d, K.velocity + k), hn::LoadU(d, K.force + k), hn::TableLookupLanes(hm4, spread[q]),
                            hn::TableLookupLanes(hsm4, spread[q]), alpha, acc_t[q]),
                 d, K.velocity + k);
      hn::StoreU(kick_slice(d, hn::LoadU(d, K.angular_velocity + k), hn::LoadU(d, K.torque + k),
                            hn::TableLookupLanes(hi4, spread[q]), hn::TableLookupLanes(hsi4, spread[q]), alpha, acc_r[q]),
                 d, K.angular_velocity + k);
    }
  }
  // the remaining balls (fewer than four) into the same lanes, then the lanes in order (as the reference)
  alignas(32) double dis_t[12], dis_r[12];
  for (std::size_t q = 0; q < 3; ++q) hn::Store(acc_t[q], d, dis_t + 4 * q), hn::Store(acc_r[q], d, dis_r + 4 * q);
  for (std::size_t b = i; b < end; ++b) {
    const double hm = K.h * K.inv_mass[b], hi = K.h * K.inv_inertia[b];
    for (int c = 0; c < 3; ++c) {
      const std::size_t k = 3 * b + c, lane = 3 * (b - i) + c;
      const double f = K.force[k], v0 = K.velocity[k];
      const double fd = -K.alpha * std::abs(f) * ((v0 > 0.0) - (v0 < 0.0));
      const double v1 = v0 + (f + fd) * hm;
      K.velocity[k] = v1;
      dis_t[lane] -= (hm > 0.0 ? K.h : 0.0) * fd * 0.5 * (v0 + v1);
      const double t = K.torque[k], w0 = K.angular_velocity[k];
      const double td = -K.alpha * std::abs(t) * ((w0 > 0.0) - (w0 < 0.0));
      const double w1 = w0 + (t + td) * hi;
      K.angular_velocity[k] = w1;
      dis_r[lane] -= (hi > 0.0 ? K.h : 0.0) * td * 0.5 * (w0 + w1);
    }
  }
  double st = 0, sr = 0;
  for (int l = 0; l < 12; ++l) st += dis_t[l];
  for (int l = 0; l < 12; ++l) sr += dis_r[l];
  return st + sr;
}

#else  // CRUSHLAB_SIMD_KERNELS

PairSums PairsSimd(const PairKernelData& a, std::size_t begin, std::size_t end) {
  return evaluate_pairs_reference(a, begin, end);
}
BondRangeFlags BondsSimd(const BondKernelData& a, std::size_t begin, std::size_t end) {
  return evaluate_bonds_reference(a, begin, end);
}
double KickSimd(const KickData& k, std::size_t begin, std::size_t end) { return kick_reference(k, begin, end); }

#endif  // CRUSHLAB_SIMD_KERNELS
#undef CRUSHLAB_SIMD_KERNELS

}  // namespace HWY_NAMESPACE
}  // namespace crushlab
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace crushlab {

HWY_EXPORT(PairsSimd);
HWY_EXPORT(BondsSimd);
HWY_EXPORT(KickSimd);

double kick_simd(const KickData& k, std::size_t begin, std::size_t end) {
  return HWY_DYNAMIC_DISPATCH(KickSimd)(k, begin, end);
}

bool simd_covers(const ContactModel& m) { return m.friction_limit == FrictionLimit::kElastic; }

PairSums evaluate_pairs_simd(const PairKernelData& a, std::size_t begin, std::size_t end) {
  if (!simd_covers(a.model)) return evaluate_pairs_reference(a, begin, end);
  return HWY_DYNAMIC_DISPATCH(PairsSimd)(a, begin, end);
}

BondRangeFlags evaluate_bonds_simd(const BondKernelData& a, std::size_t begin, std::size_t end) {
  return HWY_DYNAMIC_DISPATCH(BondsSimd)(a, begin, end);
}

const char* simd_target_name() {
  const std::int64_t t = hwy::SupportedTargets() & HWY_TARGETS;
  return hwy::TargetName(t & -t);  // the lowest bit is the best target: the one dispatched to
}

std::vector<std::int64_t> simd_targets() { return hwy::SupportedAndGeneratedTargets(); }
void use_simd_target(std::int64_t target) { hwy::SetSupportedTargetsForTest(target); }

}  // namespace crushlab
#endif  // HWY_ONCE
