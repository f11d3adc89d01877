#include "analysis/weibull.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace crushlab {
namespace {

// Ordinary least squares y = slope x + intercept with centred (two-pass) sums, so points lying
// exactly on a line give the line to rounding error. R² = 1 − SS_res/SS_tot.
struct Line {
  double slope, intercept, r2;
};

Line least_squares(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= n;
  my /= n;
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double dx = x[i] - mx, dy = y[i] - my;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  Line l;
  l.slope = sxy / sxx;
  l.intercept = my - l.slope * mx;
  double ss_res = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - (l.slope * x[i] + l.intercept);
    ss_res += r * r;
  }
  l.r2 = syy > 0.0 ? 1.0 - ss_res / syy : 1.0;
  return l;
}

void require_positive(const std::vector<double>& v, const char* what, const char* where) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]) || !(v[i] > 0.0))
      throw std::invalid_argument(std::string(where) + ": " + what + " #" + std::to_string(i) + " is " +
                                  std::to_string(v[i]) + ", must be finite and > 0");
}

}  // namespace

double WeibullFit::survival_at_force(double F) const { return F <= 0.0 ? 1.0 : std::exp(-std::pow(F / F0, m)); }

double WeibullFit::survival_at_strength(double sigma) const {
  return sigma <= 0.0 ? 1.0 : std::exp(-std::pow(sigma / sigma0, m));
}

WeibullFit fit_weibull(const std::vector<double>& peak_forces, double d) {
  const char* where = "Weibull fit";
  if (peak_forces.size() < 2)
    throw std::invalid_argument(std::string(where) + ": needs at least 2 values, got " +
                                std::to_string(peak_forces.size()));
  if (!std::isfinite(d) || !(d > 0.0))
    throw std::invalid_argument(std::string(where) + ": diameter must be finite and > 0, got " + std::to_string(d));
  require_positive(peak_forces, "value", where);

  WeibullFit w;
  w.n = peak_forces.size();
  w.diameter = d;
  w.force = peak_forces;
  std::sort(w.force.begin(), w.force.end());
  if (w.force.front() == w.force.back())
    throw std::invalid_argument(std::string(where) + ": all " + std::to_string(w.n) +
                                " values are equal, the Weibull plot has no slope");

  // Empirical survival probability of the i-th smallest, P_s(i) = 1 − i/(n+1) (McDowell 2001;
  // the report's i/(n+1) counted from the largest), and the Weibull-plot coordinates.
  const double n = static_cast<double>(w.n);
  for (std::size_t i = 0; i < w.n; ++i) {
    const double ps = 1.0 - static_cast<double>(i + 1) / (n + 1.0);
    w.survival.push_back(ps);
    w.ln_force.push_back(std::log(w.force[i]));
    w.ln_ln_inv_ps.push_back(std::log(-std::log(ps)));
  }

  // ln ln(1/P_s) = m ln F − m ln F0: slope m, zero crossing at ln F0.
  const Line l = least_squares(w.ln_force, w.ln_ln_inv_ps);
  w.m = l.slope;
  w.intercept = l.intercept;
  w.F0 = std::exp(-l.intercept / l.slope);
  w.sigma0 = w.F0 / (d * d);
  w.r2_weibull_plot = l.r2;

  // R² of the fitted curve P_s(F) = exp[−(F/F0)^m] against the empirical P_s(i).
  double mean_ps = 0.0;
  for (double p : w.survival) mean_ps += p;
  mean_ps /= n;
  double ss_res = 0.0, ss_tot = 0.0;
  for (std::size_t i = 0; i < w.n; ++i) {
    const double r = w.survival[i] - w.survival_at_force(w.force[i]);
    ss_res += r * r;
    ss_tot += (w.survival[i] - mean_ps) * (w.survival[i] - mean_ps);
  }
  w.r2_survival = 1.0 - ss_res / ss_tot;

  // Jaeger strengths σ_i = F_i/d² (R1): mean, sample standard deviation, standard error; and
  // the mean of the fitted Weibull law, E[σ] = σ0 Γ(1 + 1/m).
  double sum = 0.0;
  for (double F : w.force) sum += F / (d * d);
  w.sigma_mean = sum / n;
  double ss = 0.0;
  for (double F : w.force) ss += (F / (d * d) - w.sigma_mean) * (F / (d * d) - w.sigma_mean);
  w.sigma_std = std::sqrt(ss / (n - 1.0));
  w.sigma_sem = w.sigma_std / std::sqrt(n);
  w.sigma_mean_weibull = w.sigma0 * std::tgamma(1.0 + 1.0 / w.m);
  return w;
}

WeibullFit fit_weibull_strengths(const std::vector<double>& strengths) { return fit_weibull(strengths, 1.0); }

double SizeEffectFit::sigma0_at(double D) const { return prefactor * std::pow(D, b); }

SizeEffectFit fit_size_effect(const std::vector<double>& D, const std::vector<double>& sigma0) {
  const char* where = "size-effect fit";
  if (D.size() != sigma0.size())
    throw std::invalid_argument(std::string(where) + ": " + std::to_string(D.size()) + " diameters but " +
                                std::to_string(sigma0.size()) + " strengths");
  if (D.size() < 2)
    throw std::invalid_argument(std::string(where) + ": needs at least 2 series, got " + std::to_string(D.size()));
  require_positive(D, "diameter", where);
  require_positive(sigma0, "sigma0", where);
  if (std::all_of(D.begin(), D.end(), [&](double x) { return x == D.front(); }))
    throw std::invalid_argument(std::string(where) + ": all diameters are equal");
  std::vector<double> x, y;
  for (std::size_t k = 0; k < D.size(); ++k) x.push_back(std::log(D[k])), y.push_back(std::log(sigma0[k]));
  // ln σ0 = b ln D + ln A
  const Line l = least_squares(x, y);
  SizeEffectFit f;
  f.n = D.size();
  f.b = l.slope;
  f.prefactor = std::exp(l.intercept);
  f.r2 = l.r2;
  return f;
}

double weibull_size_exponent(double m) { return -3.0 / m; }

double weibull_sigma0_at(double D, double sigma0_ref, double D_ref, double m) {
  return sigma0_ref * std::pow(D / D_ref, weibull_size_exponent(m));
}

}  // namespace crushlab
