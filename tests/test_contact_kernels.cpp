// Contact kernels against closed forms (docs/physics.md §1, §3).
//
//  * hertz_normal / mindlin_shear_stiffness with the effective properties built by
//    ball_ball_properties() against PFC3D 3.1's written form (unequal radii and materials),
//    and ball_wall_properties() against the rigid-plane Hertz / Mindlin laws;
//  * evaluate_contact() for one pair: elastic shear increment, Coulomb limit, rotation of the
//    stored shear force onto a new contact plane, viscous damping and the no-tension clamp;
//  * restitution_from_damping_ratio() for a linear spring against the analytic solution of the
//    damped oscillator, with and without the engine's no-tension clamp, and the e <-> beta
//    round trip for both normal laws.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "contact/contact_model.hpp"
#include "contact/pair_properties.hpp"
#include "contact/viscous_damping.hpp"
#include "core/material.hpp"

namespace crushlab {
namespace {

// Relative tolerance of the closed-form identities: only rounding differs between the two
// algebraic forms (a few ulp per operation).
constexpr double kIdentityTol = 1e-12;

double rel_err(double a, double b) { return std::abs(a - b) / std::abs(b); }

Material material(double E, double nu, double mu = 0.5, double beta = 0.0) {
  Material m;
  m.young_modulus = E;
  m.poisson_ratio = nu;
  m.density = 2650;
  m.friction = mu;
  m.damping_ratio = beta;
  return m;
}

// PFC3D 3.1 (docs/physics.md §1): F = 2<G> sqrt(2 R~) / (3 (1-<nu>)) U^1.5, R~ = 2 Ra Rb / (Ra + Rb).
double pfc_normal_force(const Material& a, const Material& b, double ra, double rb, double U) {
  const double g = 0.5 * (a.shear_modulus() + b.shear_modulus());
  const double nu = 0.5 * (a.poisson_ratio + b.poisson_ratio);
  const double r_tilde = 2.0 * ra * rb / (ra + rb);
  return 2.0 * g * std::sqrt(2.0 * r_tilde) / (3.0 * (1.0 - nu)) * std::pow(U, 1.5);
}

// PFC3D 3.1: k_s = 2 (<G>^2 3 (1-<nu>) R~)^{1/3} / (2-<nu>) F^{1/3}.
double pfc_shear_stiffness(const Material& a, const Material& b, double ra, double rb, double F) {
  const double g = 0.5 * (a.shear_modulus() + b.shear_modulus());
  const double nu = 0.5 * (a.poisson_ratio + b.poisson_ratio);
  const double r_tilde = 2.0 * ra * rb / (ra + rb);
  return 2.0 * std::cbrt(g * g * 3.0 * (1.0 - nu) * r_tilde) / (2.0 - nu) * std::cbrt(F);
}

TEST(HertzMindlin, BallBallMatchesPfc31WrittenForm) {
  const Material a = material(90e9, 0.08), b = material(35e9, 0.31);
  const double ra = 0.2e-3, rb = 0.57e-3;
  for (const auto& [ma, mb] : {std::pair{a, b}, std::pair{b, a}, std::pair{a, a}, std::pair{b, b}}) {
    const PairProperties p = ball_ball_properties(ma, mb);
    const double r_star = ra * rb / (ra + rb);
    for (double U : {1e-9, 3.7e-8, 2e-6, 1.5e-5}) {
      const NormalResponse nr = hertz_normal(p.e_star, r_star, U);
      const double f_pfc = pfc_normal_force(ma, mb, ra, rb, U);
      EXPECT_LT(rel_err(nr.force, f_pfc), kIdentityTol) << "U = " << U;
      // tangent stiffness dF/dU = 3/2 F/U and stored energy int_0^U F = 2/5 F U, exactly
      EXPECT_LT(rel_err(nr.stiffness, 1.5 * f_pfc / U), kIdentityTol);
      EXPECT_LT(rel_err(nr.energy, 0.4 * f_pfc * U), kIdentityTol);
      const double ks = mindlin_shear_stiffness(p.g_star, r_star, U);
      EXPECT_LT(rel_err(ks, pfc_shear_stiffness(ma, mb, ra, rb, f_pfc)), kIdentityTol) << "U = " << U;
    }
  }
}

TEST(HertzMindlin, EqualMaterialsIsClassicalHertz) {
  // Same material: E* = E / (2 (1 - nu^2)) (docs/physics.md §1), G* = G / (2 (2 - nu)).
  const Material m = material(70e9, 0.22);
  const PairProperties p = ball_ball_properties(m, m);
  EXPECT_LT(rel_err(p.e_star, m.young_modulus / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio))), kIdentityTol);
  EXPECT_LT(rel_err(p.g_star, m.shear_modulus() / (2.0 * (2.0 - m.poisson_ratio))), kIdentityTol);
}

TEST(HertzMindlin, BallWallIsRigidPlaneLaw) {
  // Rigid plane: F = 4/3 E/(1-nu^2) sqrt(R) U^1.5, k_s = 8 G/(2-nu) sqrt(R U).
  const Material m = material(90e9, 0.08);
  const PairProperties p = ball_wall_properties(m, 0.3);
  EXPECT_EQ(p.friction, 0.3);
  const double R = 0.35e-3;
  for (double U : {1e-9, 4e-7, 1e-5}) {
    const double f = 4.0 / 3.0 * m.young_modulus / (1.0 - m.poisson_ratio * m.poisson_ratio) * std::sqrt(R) *
                     std::pow(U, 1.5);
    EXPECT_LT(rel_err(hertz_normal(p.e_star, R, U).force, f), kIdentityTol);
    const double ks = 8.0 * m.shear_modulus() / (2.0 - m.poisson_ratio) * std::sqrt(R * U);
    EXPECT_LT(rel_err(mindlin_shear_stiffness(p.g_star, R, U), ks), kIdentityTol);
  }
}

TEST(HertzMindlin, PairConventions) {
  const Material a = material(90e9, 0.08, 0.55, 0.2), b = material(35e9, 0.31, 0.3, 0.6);
  const PairProperties ab = ball_ball_properties(a, b), ba = ball_ball_properties(b, a);
  EXPECT_EQ(ab.e_star, ba.e_star);
  EXPECT_EQ(ab.g_star, ba.g_star);
  EXPECT_EQ(ab.friction, 0.3);  // the smaller coefficient (PFC)
  EXPECT_DOUBLE_EQ(ab.beta_normal, 0.4);
}

// ---------------------------------------------------------------------------------------------
// evaluate_contact() for one pair: body 1 at the origin, n = +x towards body 2.

struct OnePair {
  PairProperties props;
  ContactGeometry geo;
  ContactModel model{NormalLaw::kHertz, TangentialLaw::kMindlin, DampingLaw::kNone};
  OnePair() {
    const Material m = material(90e9, 0.08, 0.5);
    props = ball_ball_properties(m, m);
    geo.normal = {1, 0, 0};
    geo.overlap = 2e-6;
    geo.r_star = 0.1e-3;
    geo.m_star = 1e-7;
    geo.dt = 1e-8;
  }
  double fn() const { return hertz_normal(props.e_star, geo.r_star, geo.overlap).force; }
  double ks() const { return mindlin_shear_stiffness(props.g_star, geo.r_star, geo.overlap); }
};

TEST(EvaluateContact, ElasticShearIncrementBelowCoulombLimit) {
  OnePair c;
  c.geo.v_rel = {-0.01, 0.02, -0.005};  // approaching, with a tangential part (0, 0.02, -0.005)
  ContactHistory h;
  const ContactResult r = evaluate_contact(c.model, c.props, c.geo, h);
  EXPECT_FALSE(r.sliding);
  EXPECT_LT(rel_err(r.fn_total, c.fn()), kIdentityTol);  // no damping: total = elastic
  // dF_s = k_s v_s dt on body 1 (dragged along by body 2)
  const Vec3 expect = (c.ks() * c.geo.dt) * Vec3{0, 0.02, -0.005};
  EXPECT_LT(norm(h.shear - expect), kIdentityTol * norm(expect));
  // total force on body 1: -F_n n + F_s
  EXPECT_LT(std::abs(r.force.x + c.fn()), kIdentityTol * c.fn());
  EXPECT_LT(norm(Vec3{0, r.force.y, r.force.z} - expect), kIdentityTol * norm(expect));
  EXPECT_EQ(r.slip_work, 0.0);
  // stored energy: Hertz 2/5 F U plus shear spring |F_s|^2 / (2 k_s)
  EXPECT_LT(rel_err(r.strain_energy, 0.4 * c.fn() * c.geo.overlap + norm2(expect) / (2 * c.ks())), kIdentityTol);
}

TEST(EvaluateContact, CoulombLimit) {
  OnePair c;
  const double limit = c.props.friction * c.fn();
  ContactHistory h;
  // drive the shear spring well past the limit: a tangential velocity whose increment is 3 limits
  const double v = 3.0 * limit / (c.ks() * c.geo.dt);
  c.geo.v_rel = {0, v * 0.6, v * 0.8};
  int sliding_steps = 0;
  for (int step = 0; step < 5; ++step) {
    const Vec3 before = h.shear;
    const ContactResult r = evaluate_contact(c.model, c.props, c.geo, h);
    ASSERT_LE(norm(h.shear), limit * (1 + kIdentityTol));  // |F_s| <= mu F_n, always
    ASSERT_TRUE(r.sliding);
    ++sliding_steps;
    EXPECT_LT(rel_err(norm(h.shear), limit), kIdentityTol);  // on the limit when sliding
    // direction of the trial force; dissipation: the trapezoidal work of the spring force over the
    // increment minus the change of its energy, (F_t - F_new) . (F_old + F_new) / (2 k_s) — in
    // steady sliding (every step after the first) mu F_n times the slip increment
    const Vec3 trial = before + (c.ks() * c.geo.dt) * c.geo.v_rel;
    EXPECT_LT(norm(h.shear / limit - trial / norm(trial)), 1e-12);
    const double expected = step == 0 ? 0.5 * limit * (norm(trial) - limit) / c.ks() : limit * (norm(trial) - limit) / c.ks();
    EXPECT_LT(rel_err(r.slip_work, expected), kIdentityTol);
  }
  EXPECT_EQ(sliding_steps, 5);
  // reversing the motion unloads elastically: the spring leaves the limit at once
  c.geo.v_rel = -0.1 * c.geo.v_rel;
  const ContactResult r = evaluate_contact(c.model, c.props, c.geo, h);
  EXPECT_FALSE(r.sliding);
  EXPECT_LT(rel_err(norm(h.shear), 0.7 * limit), kIdentityTol);
}

TEST(EvaluateContact, ShearRotationKeepsMagnitudeRemovesNormalPart) {
  OnePair c;
  // the contact plane has turned: the new normal is tilted by 0.3 rad about z
  const double a = 0.3;
  c.geo.normal = {std::cos(a), std::sin(a), 0};
  c.geo.v_rel = {};  // no increment: only the rotation acts
  const Vec3 old_shear{0, 2.0e-3, 1.0e-3};  // in the old plane (normal +x), below the limit
  ASSERT_LT(norm(old_shear), c.props.friction * c.fn());
  ContactHistory h;
  h.shear = old_shear;
  const ContactResult r = evaluate_contact(c.model, c.props, c.geo, h);
  EXPECT_FALSE(r.sliding);
  EXPECT_LT(std::abs(dot(h.shear, c.geo.normal)), kIdentityTol * norm(old_shear));
  EXPECT_LT(rel_err(norm(h.shear), norm(old_shear)), kIdentityTol);
  // and it is the projection onto the new plane, rescaled
  const Vec3 proj = old_shear - dot(old_shear, c.geo.normal) * c.geo.normal;
  EXPECT_LT(norm(h.shear - proj * (norm(old_shear) / norm(proj))), kIdentityTol * norm(old_shear));
}

TEST(EvaluateContact, ViscousDampingAndNoTensionClamp) {
  OnePair c;
  c.model.damping = DampingLaw::kViscous;
  c.props.beta_normal = c.props.beta_shear = 0.3;
  const double kn = 1.5 * c.fn() / c.geo.overlap;
  const double cn = 2.0 * 0.3 * std::sqrt(c.geo.m_star * kn);
  ContactHistory h;
  // approaching at 0.05 m/s: F = F_e + c_n |v_n|
  c.geo.v_rel = {-0.05, 0, 0};
  ContactResult r = evaluate_contact(c.model, c.props, c.geo, h);
  EXPECT_LT(rel_err(r.fn_total, c.fn() + cn * 0.05), kIdentityTol);
  // A damping force acts over two half steps; a fresh contact books the first half now and
  // the second with the next evaluation (history.damping_force).
  EXPECT_LT(rel_err(r.damping_work, 0.5 * cn * 0.05 * 0.05 * c.geo.dt), kIdentityTol);
  ContactHistory h2 = h;
  r = evaluate_contact(c.model, c.props, c.geo, h2);  // same state again: both halves
  EXPECT_LT(rel_err(r.damping_work, cn * 0.05 * 0.05 * c.geo.dt), kIdentityTol);
  // separating so fast that elastic - damping < 0: no tension, clamped at zero
  const double v_sep = 2.0 * c.fn() / cn;
  c.geo.v_rel = {v_sep, 0, 0};
  h = {};
  r = evaluate_contact(c.model, c.props, c.geo, h);
  EXPECT_EQ(r.fn_total, 0.0);
  EXPECT_EQ(r.force.x, 0.0);
  EXPECT_LT(rel_err(r.damping_work, 0.5 * c.fn() * v_sep * c.geo.dt), kIdentityTol);  // only what was applied
  // shear damping c_s v_s, c_s = 2 beta sqrt(m* k_s), while sticking
  c.geo.v_rel = {0, 1e-4, 0};
  h = {};
  r = evaluate_contact(c.model, c.props, c.geo, h);
  ASSERT_FALSE(r.sliding);
  const double cs = 2.0 * 0.3 * std::sqrt(c.geo.m_star * c.ks());
  EXPECT_LT(rel_err(r.force.y, c.ks() * c.geo.dt * 1e-4 + cs * 1e-4), kIdentityTol);
}

// ---------------------------------------------------------------------------------------------
// Restitution of a linear spring-dashpot, unit mass and stiffness, impact speed 1:
//   x'' + 2 beta x' + x = 0, x(0) = 0, x'(0) = 1, x = e^{-beta t} sin(w t) / w, w = sqrt(1-beta^2).
// Without the clamp the contact ends at x = 0, t = pi/w: e0 = exp(-beta pi / w).
// With the engine's no-tension clamp it ends when x + 2 beta x' = 0, i.e. at w t* = pi - atan(2 beta w /
// (1 - 2 beta^2)) (the branch in (pi/2, pi)), after which the bodies fly apart at constant speed:
// e_clamp = -x'(t*). For small beta e_clamp / e0 ~ exp(2 beta^2): the clamp is NOT a small effect.
double linear_restitution_unclamped(double beta) {
  return std::exp(-beta * M_PI / std::sqrt(1.0 - beta * beta));
}

double linear_restitution_clamped(double beta) {
  const double w = std::sqrt(1.0 - beta * beta);
  const double t = std::atan2(2.0 * beta * w, -(1.0 - 2.0 * beta * beta)) / w;  // angle in (pi/2, pi]
  return -std::exp(-beta * t) * (std::cos(w * t) - beta / w * std::sin(w * t));
}

// Tolerance of the engine's RK4 integration of the one-contact ODE against the closed forms.
constexpr double kRestitutionTol = 1e-4;

TEST(Restitution, LinearSpringMatchesClampedClosedForm) {
  // the engine's own definition (with clamp), over the whole under-damped range
  for (double beta : {0.005, 0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 0.99}) {
    const double e = restitution_from_damping_ratio(beta, 1.0);
    EXPECT_NEAR(e, linear_restitution_clamped(beta), kRestitutionTol) << "beta " << beta;
  }
}

TEST(Restitution, LinearSpringMatchesTextbookFormulaOnlyForTinyBeta) {
  // e0 = exp(-beta pi / sqrt(1-beta^2)) (no clamp) is matched within 1e-4 only while the clamp's
  // effect, ~ 2 beta^2 e0, is below it: beta <~ 0.007.
  for (double beta : {0.001, 0.003, 0.005}) {
    EXPECT_NEAR(restitution_from_damping_ratio(beta, 1.0), linear_restitution_unclamped(beta), kRestitutionTol)
        << "beta " << beta;
  }
  // Beyond that the clamp raises e, by (relative) 0.5% at beta 0.05, 2.0% at 0.1, 8.6% at 0.2,
  // 21% at 0.3, 83% at 0.5 — the closed form above reproduces it, checked here so the numbers in
  // this comment cannot go stale.
  const std::vector<std::pair<double, double>> table = {
      {0.05, 0.00502}, {0.1, 0.0203}, {0.2, 0.0857}, {0.3, 0.211}, {0.5, 0.831}};
  for (const auto& [beta, rel] : table) {
    const double e = restitution_from_damping_ratio(beta, 1.0), e0 = linear_restitution_unclamped(beta);
    EXPECT_NEAR(e / e0 - 1.0, rel, 0.01 * rel) << "beta " << beta;
  }
}

TEST(Restitution, RoundTripBothLaws) {
  // damping_ratio_from_restitution inverts restitution_from_damping_ratio (bisection to 1e-10 in
  // beta; e changes by ~1 per unit beta): tolerance 1e-7.
  for (double p : {1.0, 1.5}) {
    for (double e = 0.1; e < 0.99; e += 0.1) {
      const double beta = damping_ratio_from_restitution(e, p);
      EXPECT_GT(beta, 0.0);
      EXPECT_NEAR(restitution_from_damping_ratio(beta, p), e, 1e-7) << "p " << p << " e " << e;
    }
    EXPECT_EQ(damping_ratio_from_restitution(1.0, p), 0.0);
    EXPECT_THROW(damping_ratio_from_restitution(0.0, p), std::invalid_argument);
    EXPECT_THROW(damping_ratio_from_restitution(1.2, p), std::invalid_argument);
  }
  // linear law: the inverse of the clamped closed form
  for (double beta : {0.1, 0.4}) {
    EXPECT_NEAR(damping_ratio_from_restitution(linear_restitution_clamped(beta), 1.0), beta, 1e-4);
  }
}

}  // namespace
}  // namespace crushlab
