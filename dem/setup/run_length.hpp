// How long a run may be (issue 30). Every protocol estimates the steps of each of its phases from
// the case before it computes anything — the command and `crushlab check` call the same estimate —
// and refuses a phase that cannot end (more than kMaxRunSteps) or whose duration rounds to no step
// at all, naming the file, the key and the bound.
#pragma once
#include <cstdio>
#include <string>

#include "io/case_error.hpp"

namespace crushlab {

// 1e9 steps: ~3 h of a 365-micrograin grain at 1e8 particle-steps/s.
constexpr double kMaxRunSteps = 1e9;

// A number as a message shows it (3 significant digits).
inline std::string short_number(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

// `what` (e.g. "[compression] platen_velocity = 1e-300 m/s") would take `steps` steps of `dt` s
// (`how`: "to max_strain x D = 5e-5 m"): refused above kMaxRunSteps (also NaN), `bound` saying
// what would do (e.g. "platen_velocity >= 1.2e-3 m/s at this time step").
inline void check_run_steps(const std::string& file, const std::string& what, double steps, double dt,
                            const std::string& how, const std::string& bound) {
  if (steps <= kMaxRunSteps) return;
  throw CaseError(file + ": " + what + " would take " + short_number(steps) + " steps of " + short_number(dt) + " s" +
                  (how.empty() ? "" : " " + how) + ": at most " + short_number(kMaxRunSteps) + " steps are allowed (" +
                  bound + ")");
}

// A phase of `duration` s run as round(duration / dt) steps must take at least one: refused when
// it rounds to none (duration < dt / 2), naming `key` and the time step's key.
inline void check_at_least_one_step(const std::string& file, const std::string& key, double duration, double dt,
                                    const std::string& dt_key, const std::string& alternative = "") {
  if (duration >= 0.5 * dt) return;
  throw CaseError(file + ": " + key + " = " + short_number(duration) + " s is shorter than half a time step (" + dt_key +
                  " = " + short_number(dt) + " s): it would run no step at all (" + key + " >= " + short_number(0.5 * dt) +
                  " s" + alternative + ")");
}

}  // namespace crushlab
