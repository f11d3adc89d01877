#include "contact/viscous_damping.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace crushlab {
namespace {

// Dimensionless single contact: overlap xi(tau), impact speed 1, normal force xi^p (unit mass
// and stiffness constant), viscous repulsion c(xi) xi' with c = 2 beta sqrt(p xi^{p-1}) (the
// tangent stiffness of xi^p is p xi^{p-1}). The contact carries no tension.
double accel(double xi, double v, double beta, double p) {
  const double x = std::max(xi, 0.0);
  const double c = 2.0 * beta * std::sqrt(p * std::pow(x, p - 1.0));
  const double repulsion = std::pow(x, p) + c * v;
  return -std::max(repulsion, 0.0);
}

}  // namespace

double restitution_from_damping_ratio(double beta, double exponent) {
  if (beta <= 0.0) return 1.0;
  // RK4; the undamped contact lasts ~3.2 (Hertz) or pi (linear) in these units.
  const double h = 2e-4, tau_max = 200.0;
  double xi = 0.0, v = 1.0;
  for (double tau = 0.0; tau < tau_max; tau += h) {
    const double k1x = v, k1v = accel(xi, v, beta, exponent);
    const double k2x = v + 0.5 * h * k1v, k2v = accel(xi + 0.5 * h * k1x, k2x, beta, exponent);
    const double k3x = v + 0.5 * h * k2v, k3v = accel(xi + 0.5 * h * k2x, k3x, beta, exponent);
    const double k4x = v + h * k3v, k4v = accel(xi + h * k3x, k4x, beta, exponent);
    const double xn = xi + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double vnew = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (xn <= 0.0 && tau > 0.0) return std::max(0.0, -vnew);  // separation: rebound speed
    xi = xn;
    v = vnew;
  }
  return 0.0;  // still in contact: effectively no rebound
}

double damping_ratio_from_restitution(double e, double exponent) {
  if (!(e > 0.0 && e <= 1.0))
    throw std::invalid_argument("coefficient of restitution must be in (0, 1], got " + std::to_string(e));
  if (e == 1.0) return 0.0;
  // e(beta) decreases monotonically: bisection.
  double lo = 0.0, hi = 1.0;
  while (restitution_from_damping_ratio(hi, exponent) > e) hi *= 2.0;
  for (int it = 0; it < 60 && hi - lo > 1e-10; ++it) {
    const double mid = 0.5 * (lo + hi);
    (restitution_from_damping_ratio(mid, exponent) > e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace crushlab
