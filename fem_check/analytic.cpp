// Series and closed-form references for the FEM verifier; see analytic.hpp for the equations
// and the references. Derivation of the sphere coefficients (axisymmetric, no body force):
// with w_n = r^n P_n(cos theta), both displacement fields have the form
//   u_r = F r^m P_n,  u_theta = Gc r^m dP_n/dtheta,
// u^(1): m = n - 1, F = n, Gc = 1;   u^(2): m = n + 1, F = a_n n + b_n, Gc = a_n.
// The axisymmetric strains of such a field are
//   e_rr = F m r^(m-1) P,  e_tt = r^(m-1) (Gc P_tt + F P),  e_pp = r^(m-1) (F P + Gc cot(t) P_t),
//   e_rt = 1/2 r^(m-1) (F + Gc (m - 1)) P_t,   tr e = r^(m-1) (F (m + 2) - Gc n (n + 1)) P,
// (Legendre: P_tt + cot(t) P_t = -n(n+1) P) and sigma = lambda tr(e) I + 2 G e. Requiring
// sigma_rt(R) = 0 and sigma_rr(R) = A_n P_n gives a 2x2 system per degree n >= 2; n = 0 is a
// uniform dilation; n = 1 (a net force) must vanish for equilibrium and is skipped.
#include "analytic.hpp"

#include <cmath>
#include <stdexcept>

namespace crushlab::fem::analytic {

namespace {
constexpr double pi = 3.14159265358979323846;

struct FieldShape { double m, F, Gc; };

// Spherical stress of one field shape at (r, theta) per unit coefficient.
SphericalStress field_stress(const FieldShape& f, int n, double r, double P, double Pt, double Ptt, double cotPt,
                             double lambda, double G) {
  const double s = std::pow(r, f.m - 1.0);
  const double err = f.F * f.m * P;
  const double ett = f.Gc * Ptt + f.F * P;
  const double epp = f.F * P + f.Gc * cotPt;
  const double ert = 0.5 * (f.F + f.Gc * (f.m - 1.0)) * Pt;
  const double tr = (f.F * (f.m + 2.0) - f.Gc * n * (n + 1.0)) * P;
  SphericalStress out;
  out.rr = s * (lambda * tr + 2 * G * err);
  out.tt = s * (lambda * tr + 2 * G * ett);
  out.pp = s * (lambda * tr + 2 * G * epp);
  out.rt = s * (2 * G * ert);
  return out;
}

FieldShape shape1(int n) { return {n - 1.0, double(n), 1.0}; }
FieldShape shape2(int n, double nu) {
  const double a = n + 5.0 - 4.0 * nu;
  const double b = -((4.0 * n + 2.0) * (1.0 - 2.0 * nu) + 2.0 * n);
  return {n + 1.0, a * n + b, a};
}
}  // namespace

void legendre(int nmax, double mu, std::vector<double>& p, std::vector<double>& dp, std::vector<double>& d2p) {
  p.assign(nmax + 2, 0.0);
  dp.assign(nmax + 2, 0.0);
  d2p.assign(nmax + 2, 0.0);
  p[0] = 1.0;
  p[1] = mu;
  dp[1] = 1.0;
  for (int n = 1; n <= nmax; ++n) {
    p[n + 1] = ((2.0 * n + 1.0) * mu * p[n] - n * p[n - 1]) / (n + 1.0);
    dp[n + 1] = dp[n - 1] + (2.0 * n + 1.0) * p[n];
    d2p[n + 1] = d2p[n - 1] + (2.0 * n + 1.0) * dp[n];
  }
  p.resize(nmax + 1);
  dp.resize(nmax + 1);
  d2p.resize(nmax + 1);
}

SphereSeriesSolution::SphereSeriesSolution(double radius, double E, double nu, std::vector<double> A)
    : R_(radius), G_(E / (2 * (1 + nu))), lambda_(E * nu / ((1 + nu) * (1 - 2 * nu))), nu_(nu), A_(std::move(A)) {
  const int N = nmax();
  c1_.assign(N + 1, 0.0);
  c2_.assign(N + 1, 0.0);
  // Traction of each shape at r = R per unit coefficient, with P_n factored out:
  // sigma_rr = R^(m-1) (lambda (F(m+2) - Gc n(n+1)) + 2 G F m) P_n,
  // sigma_rt = R^(m-1) G (F + Gc (m-1)) dP_n/dtheta.
  // Coefficients are computed for the unit sphere (r/R); stresses depend on r/R only.
  auto trr = [&](const FieldShape& f, int n) {
    return (lambda_ * (f.F * (f.m + 2) - f.Gc * n * (n + 1.0)) + 2 * G_ * f.F * f.m);
  };
  auto trt = [&](const FieldShape& f) { return G_ * (f.F + f.Gc * (f.m - 1)); };
  if (N >= 0) c2_[0] = A_[0] / trr(shape2(0, nu_), 0);
  for (int n = 2; n <= N; ++n) {
    const FieldShape s1 = shape1(n), s2 = shape2(n, nu_);
    const double a11 = trr(s1, n), a12 = trr(s2, n), a21 = trt(s1), a22 = trt(s2);
    const double det = a11 * a22 - a12 * a21;
    c1_[n] = A_[n] * a22 / det;
    c2_[n] = -A_[n] * a21 / det;
  }
}

SphereSeriesSolution SphereSeriesSolution::uniform_caps(double radius, double E, double nu, double force, double alpha,
                                                        int nmax) {
  if (!(alpha > 0 && alpha < pi / 2)) throw std::invalid_argument("cap half-angle must be in (0, pi/2)");
  const double x = std::cos(alpha);
  const double q = force / (pi * radius * radius * std::sin(alpha) * std::sin(alpha));
  std::vector<double> p, dp, d2p;
  legendre(nmax + 1, x, p, dp, d2p);
  std::vector<double> A(nmax + 1, 0.0);
  A[0] = -q * (1 - x);
  for (int n = 2; n <= nmax; n += 2) A[n] = -q * (p[n - 1] - p[n + 1]);
  return SphereSeriesSolution(radius, E, nu, std::move(A));
}

SphereSeriesSolution SphereSeriesSolution::hertz_caps(double radius, double E, double nu, double force, double a,
                                                      int nmax) {
  if (!(a > 0 && a < radius)) throw std::invalid_argument("contact radius must be in (0, R)");
  const double p0 = 3 * force / (2 * pi * a * a);
  // A_n = (2n+1) int_{cos alpha}^1 f(mu) P_n(mu) dmu (both caps, even n), substituting
  // rho = R sin(theta) = a sin(psi): f = -p0 cos(psi), dmu = a^2 sin(psi) cos(psi) / (R^2 mu) dpsi.
  std::vector<double> A(nmax + 1, 0.0);
  const int panels = 400, gp = 5;
  const double gx[gp] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
  const double gw[gp] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                         0.2369268850561891};
  std::vector<double> p, dp, d2p;
  const double h = (pi / 2) / panels;
  for (int k = 0; k < panels; ++k)
    for (int g = 0; g < gp; ++g) {
      const double psi = h * (k + 0.5 + 0.5 * gx[g]);
      const double w = 0.5 * h * gw[g];
      const double rho = a * std::sin(psi);
      const double mu = std::sqrt(1 - rho * rho / (radius * radius));
      const double jac = a * a * std::sin(psi) * std::cos(psi) / (radius * radius * mu);
      const double f = -p0 * std::cos(psi);
      legendre(nmax, mu, p, dp, d2p);
      for (int n = 0; n <= nmax; n += 2) A[n] += (2 * n + 1) * f * p[n] * jac * w;
    }
  return SphereSeriesSolution(radius, E, nu, std::move(A));
}

SphericalStress SphereSeriesSolution::stress(double r_phys, double theta) const {
  const int N = nmax();
  const double r = r_phys / R_;
  const double mu = std::cos(theta), st = std::sin(theta);
  std::vector<double> p, dp, d2p;
  legendre(N, mu, p, dp, d2p);
  SphericalStress s;
  for (int n = 0; n <= N; ++n) {
    if (c1_[n] == 0.0 && c2_[n] == 0.0) continue;
    const double P = p[n], Pt = -st * dp[n], Ptt = -mu * dp[n] + st * st * d2p[n], cotPt = -mu * dp[n];
    if (n >= 1 && c1_[n] != 0.0) {
      const SphericalStress f = field_stress(shape1(n), n, r, P, Pt, Ptt, cotPt, lambda_, G_);
      s.rr += c1_[n] * f.rr; s.tt += c1_[n] * f.tt; s.pp += c1_[n] * f.pp; s.rt += c1_[n] * f.rt;
    }
    if (c2_[n] != 0.0) {
      const SphericalStress f = field_stress(shape2(n, nu_), n, r, P, Pt, Ptt, cotPt, lambda_, G_);
      s.rr += c2_[n] * f.rr; s.tt += c2_[n] * f.tt; s.pp += c2_[n] * f.pp; s.rt += c2_[n] * f.rt;
    }
  }
  return s;
}

std::array<double, 2> SphereSeriesSolution::axis_stress(double z) const {
  // On the axis sigma_rr is the axial stress and sigma_tt = sigma_pp the transverse one.
  // r^(m-1) with r = |z| and theta = 0 or pi; at z = 0 only n = 0, 2 survive (limits).
  const double r = std::abs(z);
  if (r < 1e-14 * R_) {
    const double tiny = 1e-9 * R_;
    const SphericalStress s = stress(tiny, 0.0);
    return {s.tt, s.rr};
  }
  const SphericalStress s = stress(r, z > 0 ? 0.0 : pi);
  return {s.tt, s.rr};
}

double SphereSeriesSolution::surface_traction(double theta) const {
  std::vector<double> p, dp, d2p;
  legendre(nmax(), std::cos(theta), p, dp, d2p);
  double s = 0;
  for (int n = 0; n <= nmax(); ++n) s += A_[n] * p[n];
  return s;
}

double sphere_point_load_centre_coefficient(double nu) { return 21.0 / (pi * (7.0 + 5.0 * nu)); }

std::array<double, 2> hondros_loaded_diameter(double P, double R, double t, double alpha, double r) {
  const double p = P / (2 * R * t * std::sin(alpha));
  const double rho2 = (r / R) * (r / R);
  const double first = (1 - rho2) * std::sin(2 * alpha) / (1 - 2 * rho2 * std::cos(2 * alpha) + rho2 * rho2);
  const double second = std::atan((1 + rho2) / (1 - rho2) * std::tan(alpha));
  return {2 * p / pi * (first - second), -2 * p / pi * (first + second)};
}

std::array<double, 2> brazilian_point_load_loaded_diameter(double P, double R, double t, double r) {
  const double D = 2 * R;
  return {2 * P / (pi * D * t), -2 * P / (pi * t) * (1 / (R - r) + 1 / (R + r) - 1 / D)};
}

}  // namespace crushlab::fem::analytic
