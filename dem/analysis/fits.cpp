#include "analysis/fits.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace crushlab {

LinearFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.size() < 2) throw std::invalid_argument("fit_line: needs two or more (x, y) points");
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < x.size(); ++k) mx += x[k] / n, my += y[k] / n;
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sxx += (x[k] - mx) * (x[k] - mx);
    sxy += (x[k] - mx) * (y[k] - my);
    syy += (y[k] - my) * (y[k] - my);
  }
  if (!(sxx > 0)) throw std::invalid_argument("fit_line: all x equal");
  LinearFit f;
  f.n = x.size();
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  f.r2 = syy > 0 ? sxy * sxy / (sxx * syy) : 1.0;
  return f;
}

std::size_t points_up_to(const std::vector<double>& x, double x_max) {
  std::size_t end = 0;
  while (end < x.size() && !(x[end] > x_max)) ++end;
  return end;
}

LinearFit fit_line_up_to(const std::vector<double>& x, const std::vector<double>& y, double x_max) {
  const std::size_t end = std::min(points_up_to(x, x_max), y.size());
  return fit_line(std::vector<double>(x.begin(), x.begin() + end), std::vector<double>(y.begin(), y.begin() + end));
}

BilinearFit fit_bilinear(const std::vector<double>& x, const std::vector<double>& y, std::size_t min_points) {
  if (x.size() != y.size() || x.size() < 2 * min_points + 1)
    throw std::invalid_argument("fit_bilinear: needs at least " + std::to_string(2 * min_points + 1) + " points");
  std::vector<std::size_t> order(x.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  double my = 0;
  for (double v : y) my += v / y.size();
  double syy = 0;
  for (double v : y) syy += (v - my) * (v - my);
  BilinearFit best;
  double best_rss = std::numeric_limits<double>::infinity();
  // model y = a + b1 min(x - xk, 0) + b2 max(x - xk, 0): linear in (a, b1, b2) for a given xk
  for (std::size_t i = min_points; i + min_points < order.size(); ++i) {
    const double xk = x[order[i]];
    Eigen::MatrixXd A(x.size(), 3);
    Eigen::VectorXd b(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) {
      A(k, 0) = 1;
      A(k, 1) = std::min(x[k] - xk, 0.0);
      A(k, 2) = std::max(x[k] - xk, 0.0);
      b(k) = y[k];
    }
    const Eigen::Vector3d c = A.colPivHouseholderQr().solve(b);
    const double rss = (A * c - b).squaredNorm();
    if (rss < best_rss) {
      best_rss = rss;
      best.x_kink = xk;
      best.y_kink = c(0);
      best.slope_below = c(1);
      best.slope_above = c(2);
    }
  }
  best.n = x.size();
  best.r2 = syy > 0 ? 1 - best_rss / syy : 1.0;
  return best;
}

double BauerFit::value(double p) const { return e0 * std::exp(-std::pow(p / hs, n)); }
double BauerFit::yield() const { return hs * std::pow(0.5 * (3 - std::sqrt(5.0)), 1 / n); }
double BauerFit::limiting() const { return hs * std::pow(0.5 * (3 + std::sqrt(5.0)), 1 / n); }

BauerFit fit_bauer(const std::vector<double>& p, const std::vector<double>& e) {
  const std::size_t m = p.size();
  if (e.size() != m || m < 4) throw std::invalid_argument("fit_bauer: needs four or more (p, e) points");
  for (std::size_t k = 0; k < m; ++k)
    if (!(p[k] > 0) || !(e[k] > 0) || !std::isfinite(p[k]) || !std::isfinite(e[k]))
      throw std::invalid_argument("fit_bauer: p and e must be positive and finite");
  // start: e0 a little above the largest e, h_s at the median p, n = 0.5
  std::vector<double> ps = p;
  std::sort(ps.begin(), ps.end());
  Eigen::Vector3d th(1.02 * *std::max_element(e.begin(), e.end()), std::log(ps[m / 2]), 0.5);
  auto residuals = [&](const Eigen::Vector3d& t, Eigen::VectorXd& r, Eigen::MatrixXd* J) {
    r.resize(m);
    if (J) J->resize(m, 3);
    for (std::size_t k = 0; k < m; ++k) {
      const double u = std::exp(t(2) * (std::log(p[k]) - t(1)));
      const double f = t(0) * std::exp(-u);
      r(k) = f - e[k];
      if (J) {
        (*J)(k, 0) = std::exp(-u);
        (*J)(k, 1) = f * t(2) * u;
        (*J)(k, 2) = -f * u * (std::log(p[k]) - t(1));
      }
    }
  };
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  residuals(th, r, &J);
  double rss = r.squaredNorm(), lambda = 1e-3;
  BauerFit f;
  for (f.iterations = 0; f.iterations < 500; ++f.iterations) {
    const Eigen::Matrix3d JtJ = J.transpose() * J;
    const Eigen::Vector3d g = J.transpose() * r;
    Eigen::Matrix3d Aug = JtJ;
    for (int d = 0; d < 3; ++d) Aug(d, d) *= 1 + lambda;
    const Eigen::Vector3d step = Aug.ldlt().solve(-g);
    Eigen::Vector3d trial = th + step;
    trial(2) = std::max(trial(2), 1e-3);
    Eigen::VectorXd rt;
    residuals(trial, rt, nullptr);
    const double rss_t = rt.squaredNorm();
    if (rss_t < rss) {
      const bool small = step.norm() < 1e-12 * (1 + th.norm()) || (rss - rss_t) < 1e-15 * (1 + rss);
      th = trial;
      rss = rss_t;
      residuals(th, r, &J);
      lambda = std::max(lambda / 10, 1e-12);
      if (small) {
        f.converged = true;
        break;
      }
    } else {
      lambda *= 10;
      if (lambda > 1e12) {
        f.converged = true;  // no descent left: at the minimum (to round-off)
        break;
      }
    }
  }
  f.e0 = th(0);
  f.hs = std::exp(th(1));
  f.n = th(2);
  double my = 0;
  for (double v : e) my += v / m;
  double syy = 0;
  for (double v : e) syy += (v - my) * (v - my);
  f.r2 = syy > 0 ? 1 - rss / syy : 1.0;
  if (m > 3) {
    const Eigen::Matrix3d cov = (rss / double(m - 3)) * (J.transpose() * J).inverse();
    f.se_e0 = std::sqrt(std::max(0.0, cov(0, 0)));
    f.se_hs = f.hs * std::sqrt(std::max(0.0, cov(1, 1)));
    f.se_n = std::sqrt(std::max(0.0, cov(2, 2)));
  }
  return f;
}

}  // namespace crushlab
