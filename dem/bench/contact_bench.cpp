#include "bench/contact_bench.hpp"

#include <omp.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>

#include "contact/viscous_damping.hpp"
#include "engine/simulation.hpp"
#include "engine/time_step_policy.hpp"
#include "io/packing_file.hpp"

namespace crushlab {

namespace {

// Resident memory of this process [bytes] (Linux /proc/self/status VmRSS; 0 if unknown).
double resident_bytes() {
  std::ifstream f("/proc/self/status");
  std::string key;
  while (f >> key) {
    if (key == "VmRSS:") {
      double kb = 0;
      f >> kb;
      return kb * 1024.0;
    }
    std::getline(f, key);
  }
  return 0.0;
}

// The fixture of the LAMMPS input: the packing in its box of six rigid frictionless walls, the
// top one moving down at 0.01 m/s, gravity, E = 90 GPa, nu = 0.08, mu = 0.55, rho = 2650.
void set_up_fixture(const PackingFile& pk, Simulation& sim, bool viscous) {
  Material m;
  m.name = "bench";
  m.young_modulus = 90e9;
  m.poisson_ratio = 0.08;
  m.density = 2650;
  m.friction = 0.55;
  if (viscous) m.damping_ratio = damping_ratio_from_restitution(0.5, 1.5);
  sim.materials = {m};
  sim.particles.reserve(pk.radii.size());
  for (std::size_t i = 0; i < pk.radii.size(); ++i) sim.particles.add_sphere(pk.centres[i], pk.radii[i], m.density, 0);
  std::array<Wall, 6> box = box_walls(pk.box, {"x-", "x+", "y-", "y+", "base", "top"});
  box[5].velocity = {0, 0, -0.01};
  for (const Wall& w : box) sim.add_wall(w);
  sim.settings.model = {NormalLaw::kHertz, TangentialLaw::kMindlin, viscous ? DampingLaw::kViscous : DampingLaw::kNone};
  sim.settings.gravity = {0, 0, -9.81};
  sim.settings.skin = 5e-5;
}

PackingFile read_fixture(const std::string& path) {
  const PackingFile pk = read_packing_file(path);
  if (!pk.has_box) throw std::runtime_error(path + ": header has no 'box Lx Ly Lz'");
  return pk;
}

// Times o.steps steps after o.warmup and prints the figures common to both benchmarks.
double time_and_report(const char* name, Simulation& sim, const ContactBenchOptions& o, double bytes_before) {
  sim.run(o.warmup);
  const auto t_ph0 = sim.phase_times();
  const long builds0 = sim.neighbors().builds;
  const auto t0 = std::chrono::steady_clock::now();
  sim.run(o.steps);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& ph = sim.phase_times();
  const double n = static_cast<double>(sim.particles.size());
  const double rate = n * o.steps / wall_s;
  long wall_contacts = 0;
  for (const Wall& w : sim.walls()) wall_contacts += w.contacts;
  const auto eq = sim.equilibrium();
  std::printf("crushlab bench %s: %zu spheres, %ld steps (after %ld warm-up), %d thread(s), time step %.3g s\n", name,
              sim.particles.size(), o.steps, o.warmup, o.threads, sim.time_step());
  std::printf("  wall time            %.3f s\n", wall_s);
  std::printf("  particle-steps/s     %.3e\n", rate);
  std::printf("  contacts/particle    %.3f  (ball-ball %ld, ball-wall %ld; listed pairs %zu)\n",
              2.0 * (sim.ball_ball_contacts() + wall_contacts) / n, sim.ball_ball_contacts(), wall_contacts,
              sim.neighbors().size());
  if (sim.bonds.size() > 0)
    std::printf("  bonds/particle       %.3f  (%zu bonds, %ld intact at the end)\n", 2.0 * sim.bonds.size() / n,
                sim.bonds.size(), sim.bonds.intact());
  std::printf("  neighbour rebuilds   %ld\n", sim.neighbors().builds - builds0);
  std::printf("  time per phase       neighbour %.3f s, contact forces and gather %.3f s, bond forces %.3f s, integration %.3f s\n",
              ph.neighbor - t_ph0.neighbor, ph.forces - t_ph0.forces - (ph.bonds - t_ph0.bonds), ph.bonds - t_ph0.bonds,
              ph.integration - t_ph0.integration);
  std::printf("  ns per particle-step neighbour %.1f, contact forces and gather %.1f, bond forces %.1f, integration %.1f\n",
              1e9 * (ph.neighbor - t_ph0.neighbor) / (n * o.steps),
              1e9 * (ph.forces - t_ph0.forces - (ph.bonds - t_ph0.bonds)) / (n * o.steps),
              1e9 * (ph.bonds - t_ph0.bonds) / (n * o.steps), 1e9 * (ph.integration - t_ph0.integration) / (n * o.steps));
  std::printf("  memory per particle  %.0f bytes (resident set growth over the set-up and run)\n",
              (resident_bytes() - bytes_before) / n);
  std::printf("  top wall force       %.4e N, mean contact force %.4e N\n", sim.wall(sim.find_wall("top")).force.z, eq.mean_contact);
  return rate;
}

// Reads the packing, builds the fixture (sorted spatially), lets `prepare` finish the set-up
// (time step, damping, bonds, initialize()), then times and reports it.
double run_fixture(const char* name, const ContactBenchOptions& o, bool viscous,
                   const std::function<void(Simulation&)>& prepare) {
  const PackingFile pk = read_fixture(o.packing);
  omp_set_num_threads(o.threads);
  const double bytes0 = resident_bytes();
  Simulation sim;
  set_up_fixture(pk, sim, viscous);
  sim.sort_spatially();
  prepare(sim);
  return time_and_report(name, sim, o, bytes0);
}

}  // namespace

double run_contact_bench(const ContactBenchOptions& o) {
  return run_fixture("contacts", o, true, [](Simulation& sim) {
    sim.set_time_step(5e-8, "benchmark: fixed");
    sim.settings.local_damping = 0.0;
    sim.initialize();
  });
}

double run_bond_bench(const ContactBenchOptions& o) {
  return run_fixture("bonds", o, false, [](Simulation& sim) {
    // every touching pair (surfaces closer than 1e-3 of the mean radius) bonded with report Table 3
    double rmean = 0;
    for (double r : sim.particles.radius) rmean += r / sim.particles.size();
    BondProperties b;
    b.radius_multiplier = 0.5;
    b.normal_stiffness = b.shear_stiffness = 4.75e14;
    b.tensile_strength = b.shear_strength = 465e6;
    sim.bonds.install_at_contacts(sim.particles, 1e-3 * rmean, b);
    sim.settings.local_damping = 0.7;  // as the crushing tests
    sim.set_time_step(1.0, "provisional: replaced once contacts are known");
    sim.initialize();
    TimeStepPolicy policy;  // auto: 0.8 x the stability bound, as the crushing cases
    apply_time_step_policy(sim, policy, "time_step");
  });
}

}  // namespace crushlab
