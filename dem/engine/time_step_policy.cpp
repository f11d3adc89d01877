#include "engine/time_step_policy.hpp"

#include <algorithm>
#include <cmath>

#include "contact/hertz_normal.hpp"
#include "contact/pair_properties.hpp"
#include <cstdio>

namespace crushlab {

TimeStepEstimate apply_time_step_policy(Simulation& sim, const TimeStepPolicy& policy, const std::string& key) {
  if (!policy.automatic && sim.time_step() != policy.fixed) sim.set_time_step(policy.fixed, "fixed: " + key);
  TimeStepEstimate est = sim.critical_time_step();
  if (policy.steps_per_impact > 0) est.impact_duration = sim.impact_duration();
  if (!std::isfinite(est.critical)) return est;
  if (policy.automatic) {
    // safety x the stability bound (a rigorous lower bound of 2/omega_max), and for Hertz
    // materials at most min(safety, 0.5) x the Rayleigh step (the impact guard; as before 2026-12)
    double dt = std::min(policy.safety * est.stability, std::min(policy.safety, kRayleighFraction) * est.rayleigh);
    if (policy.steps_per_impact > 0 && std::isfinite(est.impact_duration))
      dt = std::min(dt, est.impact_duration / policy.steps_per_impact);
    if (!(dt > 0.0) || !std::isfinite(dt)) {  // velocities, stiffnesses or sizes beyond what a step resolves
      char b[240];
      std::snprintf(b, sizeof b, "%s = \"auto\" came out as %g s (stability bound %g s, impact duration %g s): the case's "
                    "velocities, stiffnesses or sizes are beyond what a time step resolves", key.c_str(), dt, est.stability,
                    est.impact_duration);
      throw TimeStepError(b);
    }
    sim.set_time_step(dt, "automatic: " + key);
  } else if (policy.fixed > est.critical && !policy.force) {
    char b[200];
    std::snprintf(b, sizeof b, "%s = %g s exceeds the ", key.c_str(), policy.fixed);
    throw TimeStepError(b + est.describe(sim.particles) + " at t = " + std::to_string(sim.time()) +
                        " s; lower it, use time_step = \"auto\", or set force_time_step = true");
  }
  return est;
}

double clump_time_step(const Material& m, double M, double rmax, double gravity, double safety) {
  const PairProperties wall = ball_wall_properties(m, 0.0);
  const double F_ref = 1000 * M * std::max(gravity, 1e-3);
  const double k = hertz_normal(wall.e_star, rmax, hertz_overlap(wall.e_star, rmax, F_ref)).stiffness;
  return safety * std::sqrt(0.4 * M / k);
}

}  // namespace crushlab
