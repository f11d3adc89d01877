// The SIMD pair and bond kernels against the scalar reference kernels (engine/pair_kernels.hpp), on
// random states: issue 26's kernel-level rule. Per law and option >= 10^5 random pair states
// (Hertz / linear normal, Mindlin / Mindlin-rescale / linear tangential, viscous damping on and
// off, both friction limits, overlaps from 1e-12 R to 0.1 R, sticking and sliding, pairs apart
// with and without a contact that just ended, pairs inside one clump) and >= 10^5 bond states
// (tension, compression, shear, twist, bending, states at and within 1e-12 of both failure
// thresholds, broken bonds, bonds inside a clump). Forces, torques, histories and energies must
// agree to 1e-12 of the state's scale; failure decisions must agree except within 1e-12 of a
// threshold. Both kernels perform the same IEEE operations (no FMA), so in practice they agree
// bit for bit, and the test also runs every SIMD target this CPU has and requires the same bits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "bonds/parallel_bond.hpp"
#include "contact/pair_properties.hpp"
#include "core/material.hpp"
#include "engine/pair_kernels.hpp"

using namespace crushlab;

namespace {

constexpr std::size_t kStates = 100000;

// Uniform numbers and directions from the engine's bits (the standard library's distributions
// differ between standard libraries; mt19937_64's output does not).
struct Random {
  explicit Random(std::uint64_t seed) : engine(seed) {}
  std::mt19937_64 engine;
  double operator()() { return static_cast<double>(engine() >> 11) * 0x1.0p-53; }  // [0, 1)
  Vec3 unit() {
    const double z = 2 * (*this)() - 1, phi = 2 * M_PI * (*this)(), s = std::sqrt(1 - z * z);
    return Vec3{s * std::cos(phi), s * std::sin(phi), z};
  }
};

double rel_diff(double a, double b, double scale) { return std::abs(a - b) / std::max(scale, 1e-300); }

// A pool of balls and a list of pairs between them, with random positions, motions and histories.
struct PairWorld {
  std::vector<Vec3> x, v, w;
  std::vector<double> r, m, inv_m;
  std::vector<std::uint32_t> first, second;
  std::vector<std::int32_t> type;
  std::vector<ContactHistory> hist;
  std::vector<PairLoad> load;
  std::vector<double> fn, kn, ks;
  std::vector<std::uint8_t> live;
  PairTable table;
  double force_scale = 0;
  std::vector<ParticleRecord> rec;

  PairKernelData data(const ContactModel& model, double dt) {
    rec.resize(r.size());
    pack_records(x.data(), v.data(), w.data(), r.data(), inv_m.data(), m.data(), 0, r.size(), rec.data());
    PairKernelData a;
    a.records = rec.data();
    a.model = model;
    a.dt = dt;
    a.position = x.data(), a.velocity = v.data(), a.angular_velocity = w.data();
    a.radius = r.data(), a.mass = m.data(), a.inv_mass = inv_m.data();
    a.first = first.data(), a.second = second.data(), a.type = type.data(), a.props = table.props.data();
    a.history = hist.data(), a.load = load.data(), a.fn = fn.data(), a.kn = kn.data(), a.ks = ks.data();
    a.live = live.data();
    return a;
  }
};

PairWorld make_pairs(std::uint64_t seed, std::size_t pairs, bool linear) {
  Random u(seed);
  auto& rng = u.engine;
  auto unit = [&] { return u.unit(); };
  PairWorld W;
  std::vector<Material> mats(2);
  mats[0] = Material{"a", 90e9, 0.08, 2650, 0.55, 0.3, 2e6, 1.5e6};
  mats[1] = Material{"b", 70e9, 0.25, 2500, 0.3, 0.05, 5e5, 4e5};
  W.table = make_pair_table(mats);
  auto add_ball = [&](const Vec3& at) {
    const double r = 0.2e-3 + 1.3e-3 * u();
    W.r.push_back(r);
    W.m.push_back(2650 * 4.0 / 3.0 * M_PI * r * r * r);
    W.inv_m.push_back(u() < 0.05 ? 0.0 : 1.0 / W.m.back());  // some fixed balls
    W.x.push_back(at);
    W.v.push_back(unit() * (u() < 0.1 ? 0.0 : std::pow(10.0, -4 + 4 * u())));
    W.w.push_back(unit() * (u() < 0.1 ? 0.0 : std::pow(10.0, -2 + 5 * u())));
    return static_cast<std::uint32_t>(W.r.size() - 1);
  };
  const double E = 90e9;
  for (std::size_t k = 0; k < pairs; ++k) {
    // the first ball new, or (30 %) one of an earlier pair: balls recur (repeated gather indices)
    const std::uint32_t i = (k > 0 && u() < 0.3) ? W.first[rng() % k] : add_ball(Vec3{u(), u(), u()} * 1e-2);
    const std::uint32_t j = add_ball(Vec3{});
    // ball j placed against ball i: overlap log-uniform in [1e-12, 0.1] R_min, 20 % of the pairs apart
    const double rs = W.r[i] + W.r[j], rmin = std::min(W.r[i], W.r[j]);
    const double U = u() < 0.2 ? -rmin * u() * 0.05 : rmin * std::pow(10.0, -12 + 11 * u());
    W.x[j] = W.x[i] + unit() * (rs - U);
    W.first.push_back(i);
    W.second.push_back(j);
    const int mi = static_cast<int>(rng() % 2), mj = static_cast<int>(rng() % 2);
    W.type.push_back(u() < 0.02 ? -1 : mi * 2 + mj);
    // history: shear force up to twice the Coulomb limit of an overlap like this one (sticking and
    // sliding), the previous shear stiffness equal, near, above, below or zero, an old damping force
    ContactHistory h;
    const double Fn = linear ? 2e6 * std::abs(U) : 4.0 / 3.0 * E * std::sqrt(rmin * std::abs(U)) * std::abs(U);
    h.shear = unit() * (u() < 0.2 ? 0.0 : 2.0 * 0.55 * Fn * u());
    const double ks_guess = linear ? 1.5e6 : 8 * 30e9 * std::sqrt(rmin * std::abs(U) / 2);
    const double c = u();
    h.shear_stiffness = c < 0.2 ? 0.0 : ks_guess * (0.5 + u());
    h.damping_force = u() < 0.3 ? Vec3{} : unit() * Fn * 0.1 * u();
    W.hist.push_back(h);
    W.force_scale = std::max(W.force_scale, Fn);
  }
  W.load.assign(pairs, PairLoad{});
  W.fn.assign(pairs, 0.0);
  W.kn.assign(pairs, 0.0);
  W.ks.assign(pairs, 0.0);
  W.live.resize(pairs);
  for (std::size_t k = 0; k < pairs; ++k) W.live[k] = (u() < 0.8);
  for (std::size_t k = 0; k < pairs; ++k)  // a pair not live has a cleared history (the kernels' invariant)
    if (!W.live[k]) W.hist[k] = ContactHistory{};
  return W;
}

// Largest relative difference of two worlds after a kernel ran on each.
double pair_difference(const PairWorld& A, const PairWorld& B) {
  double worst = 0;
  auto vec = [&](const Vec3& a, const Vec3& b, double s) {
    worst = std::max({worst, rel_diff(a.x, b.x, s), rel_diff(a.y, b.y, s), rel_diff(a.z, b.z, s)});
  };
  for (std::size_t k = 0; k < A.first.size(); ++k) {
    const double s = std::max(A.force_scale * 1e-9, std::abs(A.fn[k]) + norm(A.load[k].force));
    vec(A.load[k].force, B.load[k].force, s);
    vec(A.load[k].torque_dir, B.load[k].torque_dir, s);
    vec(A.hist[k].shear, B.hist[k].shear, s);
    vec(A.hist[k].damping_force, B.hist[k].damping_force, s);
    worst = std::max(worst, rel_diff(A.fn[k], B.fn[k], s));
    worst = std::max(worst, rel_diff(A.load[k].arm_first, B.load[k].arm_first, A.r[A.first[k]]));
    worst = std::max(worst, rel_diff(A.load[k].arm_second, B.load[k].arm_second, A.r[A.second[k]]));
    worst = std::max(worst, rel_diff(A.kn[k], B.kn[k], std::abs(A.kn[k])));
    worst = std::max(worst, rel_diff(A.ks[k], B.ks[k], std::abs(A.ks[k])));
    worst = std::max(worst, rel_diff(A.hist[k].shear_stiffness, B.hist[k].shear_stiffness, std::abs(A.ks[k])));
    if (A.live[k] != B.live[k]) worst = std::max(worst, 1.0);
  }
  return worst;
}

bool same_bits(const PairWorld& A, const PairWorld& B) {
  const std::size_t n = A.first.size();
  return std::memcmp(A.load.data(), B.load.data(), n * sizeof(PairLoad)) == 0 &&
         std::memcmp(A.hist.data(), B.hist.data(), n * sizeof(ContactHistory)) == 0 &&
         std::memcmp(A.fn.data(), B.fn.data(), n * sizeof(double)) == 0 &&
         std::memcmp(A.kn.data(), B.kn.data(), n * sizeof(double)) == 0 &&
         std::memcmp(A.ks.data(), B.ks.data(), n * sizeof(double)) == 0 && A.live == B.live;
}

}  // namespace

TEST(SimdKernels, PairKernelAgreesWithTheReferenceForEveryLawAndOption) {
  const NormalLaw normals[] = {NormalLaw::kHertz, NormalLaw::kLinear};
  const TangentialLaw tangentials[] = {TangentialLaw::kMindlin, TangentialLaw::kMindlinRescale, TangentialLaw::kLinear};
  const DampingLaw dampings[] = {DampingLaw::kNone, DampingLaw::kViscous};
  const FrictionLimit limits[] = {FrictionLimit::kElastic, FrictionLimit::kTotal};
  std::uint64_t seed = 1;
  for (NormalLaw nl : normals)
    for (TangentialLaw tl : tangentials)
      for (DampingLaw dl : dampings)
        for (FrictionLimit fl : limits)
        for (TorqueArm arm : {TorqueArm::kContactPoint, TorqueArm::kRadius}) {
          ContactModel model;
          model.normal = nl, model.tangential = tl, model.damping = dl, model.friction_limit = fl;
          model.ball_torque_arm = arm;
          const bool linear = nl == NormalLaw::kLinear;
          const PairWorld start = make_pairs(seed++, kStates + 5, linear);  // + 5: a remainder below 8
          PairWorld ref = start, simd = start;
          const double dt = 1e-8;
          const PairSums sr = evaluate_pairs_reference(ref.data(model, dt), 0, kStates + 5);
          const PairSums sv = evaluate_pairs_simd(simd.data(model, dt), 0, kStates + 5);
          SCOPED_TRACE(std::string(to_string(nl)) + " / " + to_string(tl) + " / " + to_string(dl) + " / " + to_string(fl) + " / " +
                       to_string(arm));
          EXPECT_LE(pair_difference(ref, simd), 1e-12);
          // stronger than the rule asks: the same operations give the same bits
          EXPECT_TRUE(same_bits(ref, simd));
          // the states exercise what they should: contacts, sliding, stiffness changes, separations
          long touching = 0;
          for (double k : ref.kn) touching += k > 0;
          EXPECT_GT(touching, static_cast<long>(kStates / 2));
          EXPECT_GT(sr.slip, 0.0);
          if (tl != TangentialLaw::kLinear) {
            EXPECT_NE(sr.stiffness, 0.0);
          }
          // energy sums: both add in four lanes, then the lanes in order: the same sums
          EXPECT_EQ(sr.slip, sv.slip);
          EXPECT_EQ(sr.viscous, sv.viscous);
          EXPECT_EQ(sr.stiffness, sv.stiffness);
          // every SIMD target of this CPU: the same bits as the best one
          for (std::int64_t t : simd_targets()) {
            use_simd_target(t);
            PairWorld other = start;
            const PairSums so = evaluate_pairs_simd(other.data(model, dt), 0, kStates + 5);
            EXPECT_TRUE(same_bits(other, simd)) << "target " << simd_target_name();
            EXPECT_EQ(so.slip, sv.slip);
            EXPECT_EQ(so.viscous, sv.viscous);
            EXPECT_EQ(so.stiffness, sv.stiffness);
          }
          use_simd_target(0);
        }
}

namespace {

struct BondWorld {
  std::vector<Vec3> x, v, w;
  std::vector<double> r;
  std::vector<std::int32_t> clump_of;
  std::vector<std::uint32_t> first, second;
  std::vector<double> R, kn, ks, sigma_c, tau_c;
  std::vector<BondState> state;
  std::vector<BondFailure> failure;
  std::vector<Vec3> force, t1, t2;
  std::vector<double> energy;
  std::vector<double> near_threshold;  // 1: the state was placed within 1e-12 of a threshold
  std::vector<ParticleRecord> rec;

  BondKernelData data(double dt) {
    const std::vector<double> ones(r.size(), 1.0);
    rec.resize(r.size());
    pack_records(x.data(), v.data(), w.data(), r.data(), ones.data(), ones.data(), 0, r.size(), rec.data());
    BondKernelData a;
    a.records = rec.data();
    a.dt = dt;
    a.position = x.data(), a.velocity = v.data(), a.angular_velocity = w.data(), a.radius = r.data();
    a.clump_of = clump_of.data(), a.first = first.data(), a.second = second.data();
    a.bond_radius = R.data(), a.kn = kn.data(), a.ks = ks.data(), a.sigma_c = sigma_c.data(), a.tau_c = tau_c.data();
    a.state = state.data(), a.failure = failure.data(), a.force = force.data(), a.torque_first = t1.data();
    a.torque_second = t2.data(), a.break_energy = energy.data();
    return a;
  }
};

BondWorld make_bonds(std::uint64_t seed, std::size_t bonds) {
  Random u(seed);
  auto& rng = u.engine;
  auto unit = [&] { return u.unit(); };
  BondWorld W;
  auto add_ball = [&](const Vec3& at) {
    W.r.push_back(0.1e-3 + 0.3e-3 * u());
    W.x.push_back(at);
    W.v.push_back(unit() * std::pow(10.0, -5 + 4 * u()));
    W.w.push_back(unit() * std::pow(10.0, -2 + 4 * u()));
    W.clump_of.push_back(u() < 0.05 ? static_cast<std::int32_t>(rng() % 2) : -1);
    return static_cast<std::uint32_t>(W.r.size() - 1);
  };
  for (std::size_t k = 0; k < bonds; ++k) {
    const std::uint32_t i = (k > 0 && u() < 0.3) ? W.first[rng() % k] : add_ball(Vec3{u(), u(), u()} * 1e-2);
    const std::uint32_t j = add_ball(Vec3{});
    const double rs = W.r[i] + W.r[j];
    W.x[j] = W.x[i] + unit() * (rs * (1 + 0.02 * (2 * u() - 1)));  // overlap or gap of up to 2 %
    W.first.push_back(i);
    W.second.push_back(j);
    const double R = 0.5 * std::min(W.r[i], W.r[j]);
    const BondSection s = bond_section(R);
    W.R.push_back(R);
    W.kn.push_back(4.75e14 * (0.5 + u()));
    W.ks.push_back(4.75e14 * (0.5 + u()));
    W.sigma_c.push_back(465e6 * (0.5 + u()));
    W.tau_c.push_back(465e6 * (0.5 + u()));
    // a state of one of five kinds: tension, compression, shear, twist, bending, mixed
    BondState st;
    const double Fc = W.sigma_c.back() * s.area;
    const int kind = static_cast<int>(rng() % 6);
    const double f = 1.2 * u();  // up to 20 % beyond the failure load
    st.normal_force = kind == 0 ? -f * Fc : kind == 1 ? 3 * f * Fc : (2 * u() - 1) * 0.3 * Fc;
    st.shear_force = unit() * ((kind == 2 || kind == 5) ? f * W.tau_c.back() * s.area : 0.1 * u() * Fc);
    st.twist = (kind == 3 || kind == 5 ? f : 0.1 * u()) * W.tau_c.back() * s.polar / R * (u() < 0.5 ? -1 : 1);
    st.bending = unit() * ((kind == 4 || kind == 5 ? f : 0.1 * u()) * W.sigma_c.back() * s.inertia / R);
    double near = 0;
    if (u() < 0.05) {  // put the state at a failure threshold (after the increment of this step it lies near it)
      const double ratio = bond_failure_ratio(st, s, W.sigma_c.back(), W.tau_c.back());
      if (ratio > 0) {
        st.shear_force *= 1.0 / ratio, st.twist *= 1.0 / ratio, st.bending *= 1.0 / ratio;
        if (st.normal_force < 0) st.normal_force *= 1.0 / ratio;
        near = 1;
      }
    }
    W.near_threshold.push_back(near);
    W.state.push_back(st);
    W.failure.push_back(u() < 0.05 ? BondFailure::kTension : BondFailure::kIntact);
  }
  W.force.assign(bonds, Vec3{});
  W.t1.assign(bonds, Vec3{});
  W.t2.assign(bonds, Vec3{});
  W.energy.assign(bonds, 0.0);
  return W;
}

}  // namespace

TEST(SimdKernels, BondKernelAgreesWithTheReferenceInEveryLoadingMode) {
  const std::size_t n = kStates + 3;
  const BondWorld start = make_bonds(7, n);
  BondWorld ref = start, simd = start;
  const double dt = 2e-9;
  const BondRangeFlags fr = evaluate_bonds_reference(ref.data(dt), 0, n);
  const BondRangeFlags fv = evaluate_bonds_simd(simd.data(dt), 0, n);
  EXPECT_EQ(fr.loaded, fv.loaded);
  EXPECT_EQ(fr.broke, fv.broke);
  double worst = 0;
  long disagreements = 0, broke = 0, tension = 0, shear = 0;
  for (std::size_t b = 0; b < n; ++b) {
    if (ref.failure[b] != simd.failure[b]) {
      // allowed only for a state placed within 1e-12 of a threshold
      if (!start.near_threshold[b]) ++disagreements;
      continue;
    }
    broke += ref.energy[b] >= 0;
    tension += ref.energy[b] >= 0 && ref.failure[b] == BondFailure::kTension;
    shear += ref.energy[b] >= 0 && ref.failure[b] == BondFailure::kShear;
    const BondSection s = bond_section(ref.R[b]);
    const double F = ref.sigma_c[b] * s.area, T = F * ref.R[b];
    auto vec = [&](const Vec3& a, const Vec3& c, double sc) {
      worst = std::max({worst, rel_diff(a.x, c.x, sc), rel_diff(a.y, c.y, sc), rel_diff(a.z, c.z, sc)});
    };
    vec(ref.force[b], simd.force[b], F);
    vec(ref.t1[b], simd.t1[b], T);
    vec(ref.t2[b], simd.t2[b], T);
    vec(ref.state[b].shear_force, simd.state[b].shear_force, F);
    vec(ref.state[b].bending, simd.state[b].bending, T);
    worst = std::max({worst, rel_diff(ref.state[b].normal_force, simd.state[b].normal_force, F),
                      rel_diff(ref.state[b].twist, simd.state[b].twist, T),
                      rel_diff(ref.energy[b], simd.energy[b], std::max(1e-30, std::abs(ref.energy[b])))});
  }
  EXPECT_EQ(disagreements, 0);
  EXPECT_LE(worst, 1e-12);
  // stronger than the rule asks: the same operations give the same bits
  EXPECT_EQ(std::memcmp(ref.state.data(), simd.state.data(), n * sizeof(BondState)), 0);
  EXPECT_EQ(std::memcmp(ref.force.data(), simd.force.data(), n * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(ref.t1.data(), simd.t1.data(), n * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(ref.t2.data(), simd.t2.data(), n * sizeof(Vec3)), 0);
  EXPECT_TRUE(ref.failure == simd.failure);
  // the states exercise both failure modes and intact bonds
  EXPECT_GT(tension, 1000);
  EXPECT_GT(shear, 1000);
  EXPECT_LT(broke, static_cast<long>(n) * 3 / 4);
  for (std::int64_t t : simd_targets()) {
    use_simd_target(t);
    BondWorld other = start;
    evaluate_bonds_simd(other.data(dt), 0, n);
    EXPECT_EQ(std::memcmp(other.state.data(), simd.state.data(), n * sizeof(BondState)), 0) << simd_target_name();
    EXPECT_EQ(std::memcmp(other.force.data(), simd.force.data(), n * sizeof(Vec3)), 0) << simd_target_name();
    EXPECT_EQ(std::memcmp(other.t1.data(), simd.t1.data(), n * sizeof(Vec3)), 0) << simd_target_name();
    EXPECT_EQ(std::memcmp(other.t2.data(), simd.t2.data(), n * sizeof(Vec3)), 0) << simd_target_name();
    EXPECT_EQ(std::memcmp(other.energy.data(), simd.energy.data(), n * sizeof(double)), 0) << simd_target_name();
    EXPECT_TRUE(other.failure == simd.failure) << simd_target_name();
  }
  use_simd_target(0);
}

TEST(SimdKernels, TheTargetIsNamed) {
  EXPECT_GT(std::strlen(simd_target_name()), 0u);
  EXPECT_FALSE(simd_targets().empty());
}

// The half kick with local damping: SIMD and reference give the same velocities and dissipation.
TEST(SimdKernels, DampedHalfKickAgreesWithTheReference) {
  Random r01(11);
  auto u = [&] { return 2 * r01() - 1; };
  const std::size_t n = kStates + 3;  // a remainder of three balls
  std::vector<double> v(3 * n), w(3 * n), f(3 * n), t(3 * n), im(n), ii(n);
  for (std::size_t k = 0; k < 3 * n; ++k) {
    v[k] = (k % 17 == 0) ? 0.0 : u();  // some degrees of freedom at rest: sign 0
    w[k] = (k % 13 == 0) ? 0.0 : 100 * u();
    f[k] = 1e-3 * u();
    t[k] = 1e-7 * u();
  }
  for (std::size_t i = 0; i < n; ++i) {
    im[i] = (i % 29 == 0) ? 0.0 : 1e4 * (1 + u());  // some fixed balls
    ii[i] = (i % 31 == 0) ? 0.0 : 1e10 * (1 + u());
  }
  const std::vector<double> v_start = v;
  std::vector<double> v2 = v, w2 = w;
  const KickData a{5e-9, 0.7, v.data(), w.data(), f.data(), t.data(), im.data(), ii.data()};
  const KickData b{5e-9, 0.7, v2.data(), w2.data(), f.data(), t.data(), im.data(), ii.data()};
  const double er = kick_reference(a, 0, n), es = kick_simd(b, 0, n);
  EXPECT_GT(er, 0.0);  // local damping dissipates
  EXPECT_EQ(er, es);
  EXPECT_EQ(std::memcmp(v.data(), v2.data(), v.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(w.data(), w2.data(), w.size() * sizeof(double)), 0);
  // the velocity change is the damped force's, F + F_d with F_d = -0.7 |F| sign(v) (PFC local damping)
  for (std::size_t k = 0; k < 3 * n; k += 997) {
    const double v0 = v_start[k], s = (v0 > 0) - (v0 < 0);
    EXPECT_NEAR(v2[k], v0 + 5e-9 * (f[k] - 0.7 * std::abs(f[k]) * s) * im[k / 3], 1e-15 * (std::abs(v0) + 1));
  }
}
