// Curve fits of the oedometer analysis (report §5; docs/oedometer.md "Analysis"):
//  - straight line by least squares (slope, intercept, R^2): K0 = slope of sigma_x(sigma_z) (R10);
//  - a continuous bilinear fit with its kink chosen by least squares over the data points (the
//    report finds a kink near 70 MPa);
//  - Bauer's compression law (Bauer 1996) e = e0 exp(-(p / h_s)^n), p = 3 p_s, by
//    Levenberg-Marquardt on (e0, ln h_s, n), with standard errors from s^2 (J^T J)^-1.
//    Its phases are analytic: in e against ln p the curvature -d2e/dx2 of the knee into clastic
//    hardening is largest at u = (p/h_s)^n = (3 - sqrt 5)/2 (the clastic yield stress
//    p_y = h_s 0.382^(1/n)), the slope steepest at u = 1 (p = h_s), and the turn towards the
//    limiting compression curve sharpest at u = (3 + sqrt 5)/2 (p_l = h_s 2.618^(1/n)).
#pragma once
#include <vector>

namespace crushlab {

struct LinearFit {
  double slope = 0, intercept = 0, r2 = 0;
  std::size_t n = 0;
};
LinearFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

// The line through the points before x first exceeds `x_max` (points in recording order): what a
// run stopped at x_max would have fitted. K0 against the end stress of a run (the regression is
// weighted towards its highest stresses, so runs ending at different stresses differ). Needs two
// or more such points (throws std::invalid_argument otherwise).
LinearFit fit_line_up_to(const std::vector<double>& x, const std::vector<double>& y, double x_max);
// How many points come before x first exceeds x_max (the points fit_line_up_to uses).
std::size_t points_up_to(const std::vector<double>& x, double x_max);

struct BilinearFit {
  double x_kink = 0;                 // where the two lines meet
  double slope_below = 0, slope_above = 0, y_kink = 0;
  double r2 = 0;
  std::size_t n = 0;
};
// At least `min_points` points on each side of the kink; throws std::invalid_argument with fewer
// than 2 min_points + 1 points.
BilinearFit fit_bilinear(const std::vector<double>& x, const std::vector<double>& y, std::size_t min_points = 3);

struct BauerFit {
  double e0 = 0, hs = 0, n = 0;          // hs in the unit of p
  double se_e0 = 0, se_hs = 0, se_n = 0; // standard errors
  double r2 = 0;
  int iterations = 0;
  bool converged = false;
  double yield() const;                  // p_y = hs ((3 - sqrt 5)/2)^(1/n)
  double limiting() const;               // p_l = hs ((3 + sqrt 5)/2)^(1/n)
  double value(double p) const;
};
// p > 0 and e > 0, at least 4 points; throws std::invalid_argument otherwise.
BauerFit fit_bauer(const std::vector<double>& p, const std::vector<double>& e);

}  // namespace crushlab
