// Linear normal spring: F_n = k_n U, W = 1/2 k_n U^2 (PFC "linear model", Itasca 2003).
#pragma once
#include "contact/hertz_normal.hpp"

namespace crushlab {

inline NormalResponse linear_normal(double kn, double overlap) {
  NormalResponse r;
  r.stiffness = kn;
  r.force = kn * overlap;
  r.energy = 0.5 * r.force * overlap;
  return r;
}

}  // namespace crushlab
