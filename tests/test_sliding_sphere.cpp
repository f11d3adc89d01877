// A solid sphere thrown without spin onto a frictional plane (classical rigid-body mechanics):
// while it slides, friction mu m g decelerates it (dv/dt = -mu g) and spins it up
// (dw/dt = mu m g r / I = 5/2 mu g / r); slipping stops at t_s = 2 v0 / (7 mu g), after which it
// rolls at v = 5/7 v0 with w r = v.
//
// The sphere starts at rest on the wall at the static Hertz overlap (m g = 4/3 E* sqrt(R) U^1.5,
// E* = E/(1-nu^2)), so the normal force is m g from the first step and nothing bounces.
// Ball-wall friction is the wall's coefficient (Wall::friction); no damping of any kind.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/simulation.hpp"
#include "physics_test_util.hpp"

namespace crushlab {
namespace {

using namespace test;  // physics_test_util.hpp

// Tolerances: 1% on the sliding deceleration, the spin-up rate and the end of slipping (the
// brief allows 1-2%); 1% on the rolling speed 5/7 v0 and on w r = v. What limits them is the
// elastic shear spring (it needs a few steps to reach mu F_n and then oscillates around the
// rolling state with an amplitude ~ mu m g / sqrt(k_s m_eff)), not the integrator.
constexpr double kTol = 0.01;

// Least-squares slope of y(t).
double slope(const std::vector<double>& t, const std::vector<double>& y) {
  double st = 0, sy = 0, stt = 0, sty = 0;
  const double n = static_cast<double>(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    st += t[k];
    sy += y[k];
    stt += t[k] * t[k];
    sty += t[k] * y[k];
  }
  return (n * sty - st * sy) / (n * stt - st * st);
}

TEST(SlidingSphere, DeceleratesAtMuGThenRollsAtFiveSevenths) {
  const double r = 1e-3, E = 1e9, nu = 0.25, rho = 2500, mu = 0.3, g = 9.81, v0 = 0.2;
  const Material mat = make_material(E, nu, rho, 0.5);
  const double m = rho * 4.0 / 3.0 * M_PI * r * r * r;
  const double e_star = E / (1.0 - nu * nu);
  const double u_static = std::pow(3.0 * m * g / (4.0 * e_star * std::sqrt(r)), 2.0 / 3.0);

  Simulation sim;
  sim.materials = {mat};
  const WallHandle plane = sim.add_wall(make_wall("plane", {0, 0, 0}, {0, 0, 1}, mu));
  sim.particles.add_sphere({0, 0, r - u_static}, r, rho, 0, {v0, 0, 0});
  sim.settings.model = {NormalLaw::kHertz, TangentialLaw::kMindlin, DampingLaw::kNone};
  sim.settings.gravity = {0, 0, -g};
  sim.settings.local_damping = 0.0;
  sim.set_time_step(1e-7, "test");  // provisional: only to query the critical step
  sim.initialize();
  // min of the resting contact's sqrt(m/k), sqrt(I/k r^2) and the Rayleigh bound (which is the
  // smaller here); re-initialise with a tenth of it
  sim.set_time_step(0.1 * sim.critical_time_step().critical, "test");
  sim.initialize();
  // the static overlap carries the weight from the start; the overlap r - z of ~1.7e-8 m is
  // known to ulp(1e-3 m) = 2e-19 m, i.e. ~1e-11 relative: tolerance 1e-9
  ASSERT_LT(rel_err(-sim.wall(plane).force.z, m * g), 1e-9);

  const double t_slide = 2.0 * v0 / (7.0 * mu * g);
  const double t_end = 2.5 * t_slide;
  std::vector<double> ts, vs, ws;
  double t_stop = -1, max_vz = 0;
  while (sim.time() < t_end) {
    sim.step();
    const double t = sim.time(), v = sim.particles.velocity[0].x, w = sim.particles.angular_velocity[0].y;
    max_vz = std::max(max_vz, std::abs(sim.particles.velocity[0].z));
    if (t > 0.1 * t_slide && t < 0.9 * t_slide) {  // well inside the sliding phase
      ts.push_back(t);
      vs.push_back(v);
      ws.push_back(w);
    }
    if (t_stop < 0 && v - w * r <= 0.0) t_stop = t;  // slip velocity of the contact point vanishes
  }
  const double decel = -slope(ts, vs), spin_up = slope(ts, ws);
  std::printf("sliding sphere: %ld steps of %.3g s, %ld neighbour/wall rebuilds\n", sim.step_count(),
              sim.time_step(), sim.neighbors().builds);
  report("sliding deceleration [m/s^2]", decel, mu * g, kTol);
  report("spin-up rate [rad/s^2]", spin_up, 2.5 * mu * g / r, kTol);
  report("end of slipping [s]", t_stop, t_slide, kTol);
  EXPECT_LT(rel_err(decel, mu * g), kTol);
  EXPECT_LT(rel_err(spin_up, 2.5 * mu * g / r), kTol);
  EXPECT_LT(rel_err(t_stop, t_slide), kTol);

  // rolling: average the last 40% of the run over the shear spring's small oscillation
  double v_roll = 0, w_roll = 0, v_min = 1e9, v_max = -1e9;
  const long n_avg = static_cast<long>(0.4 * t_end / sim.time_step());
  for (long s = 0; s < n_avg; ++s) {
    sim.step();
    v_roll += sim.particles.velocity[0].x;
    w_roll += sim.particles.angular_velocity[0].y;
    v_min = std::min(v_min, sim.particles.velocity[0].x);
    v_max = std::max(v_max, sim.particles.velocity[0].x);
  }
  v_roll /= n_avg;
  w_roll /= n_avg;
  report("rolling speed [m/s]", v_roll, 5.0 / 7.0 * v0, kTol);
  report("w r [m/s]", w_roll * r, v_roll, kTol);
  std::printf("  rolling speed oscillates within [%.6g, %.6g]; max |v_z| %.3g m/s\n", v_min, v_max, max_vz);
  EXPECT_LT(rel_err(v_roll, 5.0 / 7.0 * v0), kTol);
  EXPECT_LT(rel_err(w_roll * r, v_roll), kTol);
  // every instant, not only on average
  EXPECT_LT(rel_err(v_min, 5.0 / 7.0 * v0), kTol);
  EXPECT_LT(rel_err(v_max, 5.0 / 7.0 * v0), kTol);
  // it stayed on the plane: no bounce (the vertical speed is ~0 to rounding)
  EXPECT_LT(max_vz, 1e-6 * v0);
  // it travelled far beyond skin/2: the contact lists were rebuilt many times on the way (the
  // survival of the wall's shear history across rebuilds is tested in test_neighbor_search)
  EXPECT_GT(sim.neighbors().builds, 10);
}

}  // namespace
}  // namespace crushlab
