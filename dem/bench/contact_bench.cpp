#include "bench/contact_bench.hpp"

#include <omp.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "contact/viscous_damping.hpp"
#include "engine/simulation.hpp"
#include "io/packing_file.hpp"

namespace crushlab {

double run_contact_bench(const ContactBenchOptions& o) {
  const PackingFile pk = read_packing_file(o.packing);
  if (!pk.has_box) throw std::runtime_error(o.packing + ": header has no 'box Lx Ly Lz'");
  omp_set_num_threads(o.threads);

  Simulation sim;
  Material m;
  m.name = "bench";
  m.young_modulus = 90e9;
  m.poisson_ratio = 0.08;
  m.density = 2650;
  m.friction = 0.55;
  m.damping_ratio = damping_ratio_from_restitution(0.5, 1.5);
  sim.materials = {m};
  sim.particles.reserve(pk.radii.size());
  for (std::size_t i = 0; i < pk.radii.size(); ++i) sim.particles.add_sphere(pk.centres[i], pk.radii[i], m.density, 0);
  auto wall = [&](const char* name, Vec3 point, Vec3 normal, Vec3 vel) {
    Wall w;
    w.name = name;
    w.point = point;
    w.normal = normal;
    w.velocity = vel;
    sim.walls.push_back(w);
  };
  const Vec3 L = pk.box;
  wall("x-", {0, 0, 0}, {1, 0, 0}, {});
  wall("x+", {L.x, 0, 0}, {-1, 0, 0}, {});
  wall("y-", {0, 0, 0}, {0, 1, 0}, {});
  wall("y+", {0, L.y, 0}, {0, -1, 0}, {});
  wall("base", {0, 0, 0}, {0, 0, 1}, {});
  wall("top", {0, 0, L.z}, {0, 0, -1}, {0, 0, -0.01});
  sim.settings.model = {NormalLaw::kHertz, TangentialLaw::kMindlin, DampingLaw::kViscous};
  sim.settings.gravity = {0, 0, -9.81};
  sim.settings.time_step = 5e-8;
  sim.settings.skin = 5e-5;
  sim.settings.local_damping = 0.0;
  sim.sort_spatially();
  sim.initialize();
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
  for (const Wall& w : sim.walls) wall_contacts += w.contacts;
  const auto eq = sim.equilibrium();
  std::printf("crushlab bench contacts: %zu spheres, %ld steps (after %ld warm-up), %d thread(s)\n",
              sim.particles.size(), o.steps, o.warmup, o.threads);
  std::printf("  wall time            %.3f s\n", wall_s);
  std::printf("  particle-steps/s     %.3e\n", rate);
  std::printf("  contacts/particle    %.3f  (ball-ball %ld, ball-wall %ld; listed pairs %zu)\n",
              2.0 * (sim.ball_ball_contacts() + wall_contacts) / n, sim.ball_ball_contacts(), wall_contacts,
              sim.neighbors().size());
  std::printf("  neighbour rebuilds   %ld\n", sim.neighbors().builds - builds0);
  std::printf("  time per phase       neighbour %.3f s, forces %.3f s, integration %.3f s\n",
              ph.neighbor - t_ph0.neighbor, ph.forces - t_ph0.forces, ph.integration - t_ph0.integration);
  std::printf("  top wall force       %.4e N, mean contact force %.4e N\n", sim.walls[5].force.z, eq.mean_contact);
  return rate;
}

}  // namespace crushlab
