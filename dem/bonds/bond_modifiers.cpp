#include "bonds/bond_modifiers.hpp"

#include <algorithm>
#include <limits>

#include "core/random.hpp"

namespace crushlab {

void randomize_strength_normal(BondStore& b, double cv, std::uint64_t seed, StrengthDraw draw, StrengthCut cut, double band,
                               const std::vector<std::uint8_t>* skip) {
  Rng rng(seed);
  NormalDraws normal;
  constexpr double kLimit = 0.05;
  const double lo = band > 0 ? std::max(kLimit, 1.0 - band) : kLimit;
  const double hi = band > 0 ? 1.0 + band : std::numeric_limits<double>::infinity();
  auto factor = [&] {
    double f = 1.0 + cv * normal(rng);
    if (cut == StrengthCut::kRedraw)
      while (f < lo || f > hi) f = 1.0 + cv * normal(rng);
    return std::clamp(f, lo, hi);
  };
  for (std::size_t k = 0; k < b.size(); ++k) {  // drawn for every bond, so bond k's value depends only on seed
    const double fn = factor();
    const double fs = draw == StrengthDraw::kIndependent ? factor() : fn;
    if (skip && (*skip)[k]) continue;
    b.sigma_c[k] *= fn;
    b.tau_c[k] *= fs;
  }
}

long deplete(BondStore& b, double fraction, std::uint64_t seed, bool stiffness_too, std::vector<std::uint8_t>* flags) {
  Rng rng(seed);
  long count = 0;
  if (flags) flags->assign(b.size(), 0);
  for (std::size_t k = 0; k < b.size(); ++k) {
    if (uniform01(rng) >= fraction) continue;
    b.sigma_c[k] *= 0.01;
    b.tau_c[k] *= 0.01;
    if (stiffness_too) {
      b.kn[k] *= 0.01;
      b.ks[k] *= 0.01;
    }
    if (flags) (*flags)[k] = 1;
    ++count;
  }
  return count;
}

long deplete_then_randomize(BondStore& b, double fraction, std::uint64_t seed, bool stiffness_too) {
  std::vector<std::uint8_t> depleted;
  const long n = deplete(b, fraction, seed, stiffness_too, &depleted);
  Rng rng(seed ^ 0x9e3779b97f4a7c15ULL);
  for (std::size_t k = 0; k < b.size(); ++k) {
    const double x = uniform(rng, -0.5, 0.5);
    if (depleted[k]) continue;
    b.sigma_c[k] *= 1.0 + x;
    b.tau_c[k] *= 1.0 + x;
  }
  return n;
}

void scale_strength(BondStore& b, double f) {
  for (std::size_t k = 0; k < b.size(); ++k) {
    b.sigma_c[k] *= f;
    b.tau_c[k] *= f;
  }
}

void scale_stiffness(BondStore& b, double f) {
  for (std::size_t k = 0; k < b.size(); ++k) {
    b.kn[k] *= f;
    b.ks[k] *= f;
  }
}

double stiffness_from_fracture_energy(double strength, double gamma) { return strength * strength / (4.0 * gamma); }

}  // namespace crushlab
