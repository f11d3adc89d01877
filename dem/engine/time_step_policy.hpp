// How a run chooses its time step; shared by scene runs (scene/scene_run.cpp) and
// crushing tests (crush/single_grain_crush.cpp).
//   automatic: dt = min(safety x stability bound, min(safety, 0.5) x Rayleigh step) from
//              Simulation::critical_time_step(), re-evaluated during the run as the contact
//              stiffnesses change;
//   fixed:     the user's dt, rejected when it exceeds the critical estimate unless forced.
// Central-difference stability needs dt < 2/omega_max. The stability bound is 2/omega_G with
// omega_G^2 >= omega_max^2 the block-Gershgorin bound on the mass-scaled stiffness of the current
// contacts and bonds (docs/physics.md §3): a rigorous lower bound of the stable step, so the
// default safety is 0.8 (until 2026-12 the per-ball sqrt(m/k) estimate x 0.5 was used, about
// 0.53x the present default step for a bonded grain). The Rayleigh step bounds Hertz impacts.
#pragma once
#include <stdexcept>
#include <string>

#include "engine/simulation.hpp"

namespace crushlab {

struct TimeStepPolicy {
  bool automatic = true;
  double safety = 0.8;   // automatic: fraction of the stability bound
  double fixed = 0.0;    // [s], when !automatic
  bool force = false;    // allow a fixed dt above the estimate
  // automatic: also dt <= (estimated impact duration) / steps_per_impact, so that a collision is
  // resolved by at least that many steps (accuracy, not stability: the stability bound alone
  // resolved a Hertz impact with 6-14 steps, contact time +1.8%); 0 switches it off.
  double steps_per_impact = 50;
};

// Largest fraction of the Rayleigh step an automatic step takes (Hertz materials; a smaller
// time_step_safety lowers it too).
constexpr double kRayleighFraction = 0.5;

// A fixed time step above the critical estimate (the message names the case key and the ball).
struct TimeStepError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Sets sim's time step by the policy and returns the estimate it used. `key` is the case key of
// the time step (e.g. "compression.time_step"), quoted in the error. Without any stiffness yet
// (estimate infinite) an automatic policy leaves the step unchanged and a fixed one sets it.
TimeStepEstimate apply_time_step_policy(Simulation& sim, const TimeStepPolicy& policy, const std::string& key);

// Stable time step of a rigid clump of mass M resting on Hertzian contacts: a member of the
// largest radius r carrying F_ref = 1000 M g on a rigid wall has k = dF/dU at the Hertz overlap
// of F_ref (ball-wall law, docs/physics.md §1); translation sqrt(M/k) and rotation about a lever
// D/2, sqrt(I/(k D^2/4)) with I ~ 0.4 M D^2/4, give dt = safety sqrt(0.4 M/k). Bonds inside a
// clump carry no force (engine).
double clump_time_step(const Material& m, double clump_mass, double max_member_radius, double gravity, double safety);

}  // namespace crushlab
