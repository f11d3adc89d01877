// Small set-up helpers shared by the engine physics and generation tests (header-only, test code only).
#pragma once
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "core/material.hpp"
#include "core/vec3.hpp"
#include "engine/simulation.hpp"
#include "generation/macrograin_generation.hpp"
#include "walls/wall.hpp"

namespace crushlab::test {

inline Material make_material(double E, double nu, double rho, double mu = 0.0, double beta = 0.0) {
  Material m;
  m.name = "test";
  m.young_modulus = E;
  m.poisson_ratio = nu;
  m.density = rho;
  m.friction = mu;
  m.damping_ratio = beta;
  return m;
}

inline Wall make_wall(const std::string& name, const Vec3& point, const Vec3& normal, double friction = 0.0) {
  Wall w;
  w.name = name;
  w.point = point;
  w.normal = normal;
  w.friction = friction;
  return w;
}

// Six infinite walls enclosing the box [lo, hi], normals pointing inwards. Order: x-, x+, y-, y+,
// base (z-), top (z+).
inline void add_box(Simulation& sim, const Vec3& lo, const Vec3& hi, double friction = 0.0) {
  sim.add_wall(make_wall("x-", lo, {1, 0, 0}, friction));
  sim.add_wall(make_wall("x+", hi, {-1, 0, 0}, friction));
  sim.add_wall(make_wall("y-", lo, {0, 1, 0}, friction));
  sim.add_wall(make_wall("y+", hi, {0, -1, 0}, friction));
  sim.add_wall(make_wall("base", lo, {0, 0, 1}, friction));
  sim.add_wall(make_wall("top", hi, {0, 0, -1}, friction));
}

// initialize() (with a provisional step), then the time step `fraction` x the critical step of the
// state as set up (before any contact: the Rayleigh bound of the balls).
inline void initialize_at_critical_fraction(Simulation& sim, double fraction) {
  sim.set_time_step(1.0, "test");
  sim.initialize();
  sim.set_time_step(fraction * sim.critical_time_step().critical, "test");
}

// nx x ny x nz spheres on a cubic lattice of spacing `a` starting at lo + a/2, radii uniform in
// [r_min, r_max] (r_max < a/2: no initial overlaps), each centre jittered by up to
// (a/2 - r) per axis, velocity components uniform in [-v, v]; deterministic for a seed.
inline void add_lattice_pack(Simulation& sim, const Vec3& lo, double a, int nx, int ny, int nz, double r_min,
                             double r_max, double density, double v, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double r = r_min + (r_max - r_min) * u01(rng);
        const double play = 0.5 * a - r;
        const Vec3 x{lo.x + (i + 0.5) * a + play * (2 * u01(rng) - 1), lo.y + (j + 0.5) * a + play * (2 * u01(rng) - 1),
                     lo.z + (k + 0.5) * a + play * (2 * u01(rng) - 1)};
        const Vec3 vel{v * (2 * u01(rng) - 1), v * (2 * u01(rng) - 1), v * (2 * u01(rng) - 1)};
        sim.particles.add_sphere(x, r, density, 0, vel);
      }
}

// A small macrograin to generate quickly (report §2): diameter D [m], micrograins 0.4–0.6 mm, a
// soft material (10 MPa), no progress output.
inline GenerationSpec small_grain(std::uint64_t seed, double diameter = 2e-3) {
  GenerationSpec g;
  g.name = "test";
  g.diameter = diameter;
  g.d_min = 0.4e-3;
  g.d_max = 0.6e-3;
  g.seed = seed;
  g.material.young_modulus = 10e6;
  g.material.poisson_ratio = 0.08;
  g.material.density = 2650;
  g.progress = false;
  return g;
}

inline double rel_err(double measured, double expected) {
  return std::abs(measured - expected) / std::abs(expected);
}

// One line per measured quantity, so that a test log shows the margin, not only pass/fail.
inline void report(const char* what, double measured, double expected, double tol) {
  std::printf("  %-44s measured %.9g  expected %.9g  rel.err %.2e  (tol %.1e)\n", what, measured, expected,
              rel_err(measured, expected), tol);
}

}  // namespace crushlab::test
