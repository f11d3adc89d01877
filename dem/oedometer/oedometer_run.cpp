#include "oedometer/oedometer_run.hpp"
#include "core/random.hpp"
#include "setup/provenance.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>
#include <sstream>

#include "engine/simulation.hpp"
#include "engine/time_step_policy.hpp"
#include "io/case_error.hpp"
#include "io/checkpoint_file.hpp"
#include "io/hdf5_file.hpp"
#include "io/json_writer.hpp"
#include "io/results_folder.hpp"
#include "io/vtk_writer.hpp"
#include "oedometer/oedometer_measures.hpp"
#include "oedometer/oedometer_plots.hpp"
#include "oedometer/oedometer_records.hpp"

namespace crushlab {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

using namespace oedometer_column;

// --- everything a checkpoint holds --------------------------------------------------------------
// The protocol phase a checkpoint was written in (a killed run resumes there).
enum Phase : std::int32_t { kSedimentation = 1, kTopUpSettling = 2, kCompression = 3 };

struct State {
  Simulation sim;
  std::int32_t phase = kSedimentation;
  long settle_steps = 0, settle_below_since = -1;  // the equilibrium search in progress
  std::string rng_state;                            // the generator after the grid (for the top-up)
  std::vector<std::uint32_t> grain_of;  // per micrograin: its grain
  std::vector<std::uint16_t> kind_of;   // per grain: index of its kind (the top-up kind last)
  long load_steps_done = 0;
  double h0 = 0, e0 = 0, e_core0 = 0, solid_volume = 0, mean_diameter = 0, t_start = 0;
  double sedimentation_seconds = 0, compression_seconds = 0, particle_steps = 0;
  double weight = 0, settled_base_force = 0, settled_max_ratio = 0, settled_mean_ratio = 0;  // end of sedimentation
  long sedimentation_steps = 0;
  OedometerRecords records;
  std::vector<double> sed_time, sed_max_ratio, sed_mean_ratio;
  OedometerLoadSteps load_steps;  // end of each load step

  template <class IO>
  void visit(IO& io) {
    sim.visit_state(io);
    io(phase), io(settle_steps), io(settle_below_since), io(rng_state);
    io(grain_of), io(kind_of), io(load_steps_done), io(h0), io(e0), io(e_core0), io(solid_volume), io(mean_diameter);
    io(t_start), io(sedimentation_seconds), io(compression_seconds), io(particle_steps), io(sedimentation_steps);
    io(weight), io(settled_base_force), io(settled_max_ratio), io(settled_mean_ratio);
    for (auto& c : records.col) io(c);
    io(sed_time), io(sed_max_ratio), io(sed_mean_ratio);
    OedometerLoadSteps::each(load_steps, [&](const char*, const char*, std::vector<double>& v) { io(v); });
  }
};

// The six walls of the cell (add_walls), found by name: the same after a checkpoint was read.
struct CellWalls {
  WallHandle x_min, x_max, y_min, y_max, base, top;
};
CellWalls cell_walls(const Simulation& sim) {
  return {sim.find_wall("x_min"), sim.find_wall("x_max"), sim.find_wall("y_min"),
          sim.find_wall("y_max"), sim.find_wall("base"),  sim.find_wall("top")};
}
const char kMagic[8] = {'O', 'E', 'D', 'O', 'C', 'K', '0', '2'};

double extent(const GrainGeometry& g) {
  double e = 0;
  for (std::size_t i = 0; i < g.radii.size(); ++i) e = std::max(e, norm(g.centres[i]) + g.radii[i]);
  return e;  // radius of the sphere around the grain centre that holds every ball
}

// Uniformly distributed rotation (Shoemake 1992, "Uniform random rotations").
Quaternion uniform_rotation(Rng& rng) {
  const double u1 = uniform01(rng), u2 = uniform01(rng), u3 = uniform01(rng);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return Quaternion{b * std::cos(2 * M_PI * u3), a * std::sin(2 * M_PI * u2), a * std::cos(2 * M_PI * u2),
                    b * std::sin(2 * M_PI * u3)}
      .normalized();
}

// Adds one grain (rotated, centred at x) as a clump with its varied bonds; returns the clump.
void add_grain(const OedometerCase& c, State& s, const GrainGeometry& g, const BondVariation& v, std::uint16_t kind,
               const Vec3& x, const Quaternion& q, std::uint64_t seed) {
  Simulation& sim = s.sim;
  const std::uint32_t base = static_cast<std::uint32_t>(sim.particles.size());
  const std::uint32_t grain = static_cast<std::uint32_t>(s.kind_of.size());
  std::vector<std::uint32_t> members;
  for (std::size_t i = 0; i < g.radii.size(); ++i) {
    members.push_back(static_cast<std::uint32_t>(sim.particles.add_sphere(x + q.rotate(g.centres[i]), g.radii[i],
                                                                          c.material.density, 0)));
    s.grain_of.push_back(grain);
  }
  BondStore own;
  for (const auto& [i, j] : g.bonds) own.add(sim.particles, base + i, base + j, c.bond);
  apply_bond_variation(own, v, seed);
  sim.bonds.append(own, 0);
  s.kind_of.push_back(kind);
  sim.clumps.make_clump(sim.particles, members);
}

// The six walls: four frictionless side walls, the base at z = 0 and the top platen (first far above).
void add_walls(const OedometerCase& c, Simulation& sim, double top_z) {
  std::array<Wall, 6> box = box_walls({c.side, c.side, top_z}, {"x_min", "x_max", "y_min", "y_max", "base", "top"});
  for (int k = 0; k < 4; ++k) box[k].friction = c.side_wall_friction;
  box[4].friction = c.base_friction;
  box[5].friction = c.top_friction;
  for (const Wall& w : box) sim.add_wall(w);
}

// --- step 1: the cell grid -------------------------------------------------------------------
void place_grains_in_cell_grid(const OedometerCase& c, State& s, Rng& rng) {
  double cell = 0;
  for (const auto& k : c.grains) cell = std::max(cell, 2 * extent(k.grain));
  cell *= 1.0 + 1e-6;  // no two grains touch
  const long per_row = std::max(1L, static_cast<long>(std::floor(c.side / cell)));
  std::vector<std::uint16_t> kinds;
  for (std::size_t k = 0; k < c.grains.size(); ++k) kinds.insert(kinds.end(), c.grains[k].count, static_cast<std::uint16_t>(k));
  shuffle(kinds, rng);
  const double margin = 0.5 * (c.side - per_row * cell);  // the grid centred on the base
  const long per_layer = per_row * per_row;
  // said before the placement (a tall column of many grains takes a while to place)
  const long layers = (static_cast<long>(kinds.size()) + per_layer - 1) / per_layer;
  std::printf("cell grid: %ld x %ld cells of %.3g mm per layer, %ld layers (%.3g m tall): placing %zu grains ...\n", per_row,
              per_row, cell * 1e3, layers, layers * cell, kinds.size());
  std::fflush(stdout);
  for (std::size_t n = 0; n < kinds.size(); ++n) {
    const long layer = static_cast<long>(n) / per_layer, in = static_cast<long>(n) % per_layer;
    const Vec3 x{margin + (in % per_row + 0.5) * cell, margin + (in / per_row + 0.5) * cell, (layer + 0.5) * cell + 1e-6};
    const Quaternion q = uniform_rotation(rng);
    const OedometerGrainKind& k = c.grains[kinds[n]];
    add_grain(c, s, k.grain, k.variation, kinds[n], x, q, splitmix64(c.seed ^ (0x5eedULL + n)));
  }
  add_walls(c, s.sim, layers * cell + 10 * cell);
  std::printf("  placed: %zu grains, %zu micrograins, %zu bonds\n", kinds.size(), s.sim.particles.size(), s.sim.bonds.size());
}

void write_checkpoint(const std::string& ck, State& s);
void write_vtp(const std::string& path, const State& s);

// A look at a settling specimen (ParaView), next to each settling checkpoint: the micrograins
// with their bonds (settling.vtp) and one point per grain (settling_grains.vtp) with its speed,
// velocity and unbalanced force over its weight, so a grain that is still falling, rattling or
// creeping can be found. Written to a temporary name and renamed (a kill leaves the old one).
void write_settling_snapshot(const std::string& ck, const State& s, double gravity) {
  const Simulation& sim = s.sim;
  std::vector<Vec3> x, v;
  std::vector<double> speed, ratio;
  for (std::size_t k = 0; k < sim.clumps.size(); ++k) {
    if (!sim.clumps.active(k)) continue;
    x.push_back(sim.clumps.position[k]);
    v.push_back(sim.clumps.velocity[k]);
    speed.push_back(norm(sim.clumps.velocity[k]));
    ratio.push_back(norm(sim.clumps.force[k]) / (sim.clumps.mass[k] * gravity));
  }
  write_points_vtp(ck + "/settling_grains.vtp.tmp", x,
                   {{"speed", speed, {}}, {"velocity", {}, v}, {"unbalanced_over_weight", ratio, {}}});
  write_vtp(ck + "/settling.vtp.tmp", s);
  std::filesystem::rename(ck + "/settling_grains.vtp.tmp", ck + "/settling_grains.vtp");
  std::filesystem::rename(ck + "/settling.vtp.tmp", ck + "/settling.vtp");
}

// Equilibrium (report §4.1): the max or the mean unbalanced / contact force ratio below `ratio`
// at a check, and at every check during `confirm` more steps; otherwise go on. Returns the steps.
// A checkpoint every output.checkpoint_minutes (at a check, so a resumed search is bit-identical).
long settle(const OedometerCase& c, State& s, const char* what, const std::string& ck, const OedometerOptions& o) {
  Simulation& sim = s.sim;
  const auto t0 = Clock::now();
  const double seconds_before = s.sedimentation_seconds;
  auto last_print = t0, last_checkpoint = t0;
  while (true) {
    sim.run(c.check_interval);
    s.settle_steps += c.check_interval;
    s.sedimentation_steps += c.check_interval;
    s.particle_steps += double(c.check_interval) * sim.particles.size();
    s.sedimentation_seconds = seconds_before + seconds_since(t0);
    const EquilibriumMeasures q = sim.equilibrium();
    s.sed_time.push_back(sim.time());
    s.sed_max_ratio.push_back(q.max_ratio());
    s.sed_mean_ratio.push_back(q.mean_ratio());
    if (const std::string bad = sim.first_non_finite(); !bad.empty())
      throw RunFailed(c.file + ": " + what + ": non-finite " + bad);
    const bool below = q.contacts > 0 && (q.max_ratio() < c.equilibrium_ratio || q.mean_ratio() < c.equilibrium_ratio);
    if (!below) s.settle_below_since = -1;
    else if (s.settle_below_since < 0) s.settle_below_since = s.settle_steps;
    if (s.settle_below_since >= 0 && s.settle_steps - s.settle_below_since >= c.confirm_steps) break;
    if (sim.time() > c.sedimentation_max_time)
      throw RunFailed(c.file + ": " + what + " did not reach equilibrium within sedimentation.max_time = " +
                      std::to_string(c.sedimentation_max_time) + " s (ratios max " + std::to_string(q.max_ratio()) +
                      ", mean " + std::to_string(q.mean_ratio()) + ")");
    if (c.checkpoint_minutes > 0 && seconds_since(last_checkpoint) > 60 * c.checkpoint_minutes) {
      write_checkpoint(ck, s);
      write_settling_snapshot(ck, s, c.gravity);
      last_checkpoint = Clock::now();
    }
    if (o.progress && seconds_since(last_print) > 10) {
      last_print = Clock::now();
      std::fflush(stdout);  // the header lines (stdout) before the progress (stderr) in one file
      // what is still moving: the fastest body and the kinetic energy (a pile that creeps, a
      // grain still falling or one rattling in a void look alike in the ratios alone)
      double vmax = 0, zmax = 0;
      for (std::size_t k = 0; k < sim.clumps.size(); ++k)
        if (sim.clumps.active(k)) {
          vmax = std::max(vmax, norm(sim.clumps.velocity[k]));
          zmax = std::max(zmax, sim.clumps.position[k].z);
        }
      std::fprintf(stderr,
                   "  %s: t = %.4f s, unbalanced/contact max %.2e mean %.2e, kinetic %.2e J, fastest grain %.2e m/s, "
                   "highest grain centre %.2f mm, %.0f s\n",
                   what, sim.time(), q.max_ratio(), q.mean_ratio(), sim.energy().kinetic(), vmax,
                   zmax * 1e3, s.sedimentation_seconds);
    }
  }
  const long steps = s.settle_steps;
  s.settle_steps = 0;
  s.settle_below_since = -1;
  return steps;
}

// --- step 2: sedimentation of the grains as clumps ----------------------------------------------
void start_sedimentation(const OedometerCase& c, State& s) {
  Simulation& sim = s.sim;
  sim.materials = {c.material};
  sim.materials[0].damping_ratio = c.sedimentation_damping_ratio;
  sim.settings.model = {NormalLaw::kHertz, TangentialLaw::kMindlin,
                        c.sedimentation_damping_ratio > 0 ? DampingLaw::kViscous : DampingLaw::kNone};
  sim.settings.model.wall_law = c.wall_contact;
  sim.settings.gravity = {0, 0, -c.gravity};
  sim.settings.local_damping = c.sedimentation_local_damping;
  double dt = c.sedimentation_time_step;
  if (!(dt > 0)) {
    dt = 1e300;
    for (std::size_t k = 0; k < sim.clumps.size(); ++k) {
      double rmax = 0;
      for (std::uint32_t m = sim.clumps.member_begin[k]; m < sim.clumps.member_begin[k + 1]; ++m)
        rmax = std::max(rmax, sim.particles.radius[sim.clumps.members[m]]);
      dt = std::min(dt, clump_time_step(c.material, sim.clumps.mass[k], rmax, c.gravity, 0.5));
    }
  }
  sim.set_time_step(dt, "sedimentation: sedimentation.time_step or the clumps' Hertz estimate");
  sim.initialize();
  std::printf("sedimentation: clumps under gravity, time step %.3g s, local damping %.2f, viscous %.2f\n", dt,
              c.sedimentation_local_damping, c.sedimentation_damping_ratio);
}

void sediment(const OedometerCase& c, State& s, const std::string& ck, const OedometerOptions& o) {
  const Simulation& sim = s.sim;
  const long steps = settle(c, s, "sedimentation", ck, o);
  const EquilibriumMeasures q = sim.equilibrium();
  std::printf("  settled after %ld steps (t = %.4f s): unbalanced/contact max %.2e mean %.2e\n", steps, sim.time(),
              q.max_ratio(), q.mean_ratio());
}

// --- step 3 (optional): more grains at the lowest free places, then settled again ---------------
void add_top_up_grains(const OedometerCase& c, State& s) {
  Simulation& sim = s.sim;
  Rng rng;
  std::istringstream(s.rng_state) >> rng;
  const double R = extent(c.top_up_grain);
  // candidate columns on a grid of spacing R/2; the height at which a sphere of radius R first
  // touches a micrograin or the base when lowered there
  std::vector<Vec3> obstacles_x = sim.particles.position;
  std::vector<double> obstacles_r = sim.particles.radius;
  const double step = 0.5 * R;
  for (long n = 0; n < c.top_up_count; ++n) {
    Vec3 best{0, 0, 1e300};
    for (double x = R; x <= c.side - R + 1e-12; x += step)
      for (double y = R; y <= c.side - R + 1e-12; y += step) {
        double z = R;
        for (std::size_t i = 0; i < obstacles_x.size(); ++i) {
          const double dx = obstacles_x[i].x - x, dy = obstacles_x[i].y - y, reach = R + obstacles_r[i];
          const double d2 = dx * dx + dy * dy;
          if (d2 < reach * reach) z = std::max(z, obstacles_x[i].z + std::sqrt(reach * reach - d2));
        }
        if (z < best.z) best = {x, y, z};
      }
    best.z += 1e-6 * R;
    const std::uint16_t kind = static_cast<std::uint16_t>(c.grains.size());
    add_grain(c, s, c.top_up_grain, c.top_up_variation, kind, best, uniform_rotation(rng),
              splitmix64(c.seed ^ (0x70bULL + n)));
    obstacles_x.push_back(best);
    obstacles_r.push_back(R);
  }
  sim.initialize();  // the new micrograins, bonds and clumps join the engine (contact histories kept)
  std::printf("top-up: %ld grains of %s added at the lowest free places\n", c.top_up_count, c.top_up_file.c_str());
}

double solid_volume(const Particles& p) {
  double v = 0;
  for (double r : p.radius) v += 4.0 / 3.0 * M_PI * r * r * r;
  return v;
}

double height(const Simulation& sim) {
  const CellWalls W = cell_walls(sim);
  return sim.wall(W.top).point.z - sim.wall(W.base).point.z;
}

double core_void_ratio(const OedometerCase& c, const Simulation& sim) {
  return core_void_ratio(c.side, height(sim), sim.particles.position, sim.particles.radius);
}

// The normal forces of the specimen on the walls.
WallLoads wall_loads(const Simulation& sim) {
  const CellWalls W = cell_walls(sim);
  auto load = [&](WallHandle h) { return -dot(sim.wall(h).force, sim.wall(h).normal); };
  WallLoads f;
  f.x_min = load(W.x_min), f.x_max = load(W.x_max), f.y_min = load(W.y_min), f.y_max = load(W.y_max);
  f.base = load(W.base), f.top = load(W.top);
  return f;
}

double broken_bond_ratio(const BondStore& b) {
  return broken_ratio(b.broken(BondFailure::kTension) + b.broken(BondFailure::kShear), b.size());
}

// The settled specimen before the platen: its weight against the base force (they agree when
// it is at rest: the side walls are frictionless) and the equilibrium ratios.
void measure_settled(const OedometerCase& c, State& s) {
  const Simulation& sim = s.sim;
  double m = 0;
  for (double x : sim.particles.mass) m += x;
  s.weight = m * c.gravity;
  const Wall& base = sim.wall(cell_walls(sim).base);
  s.settled_base_force = -dot(base.force, base.normal);
  const EquilibriumMeasures q = sim.equilibrium();
  s.settled_max_ratio = q.max_ratio();
  s.settled_mean_ratio = q.mean_ratio();
  std::printf("settled specimen: weight %.6g N, base force %.6g N (relative difference %.2e)\n", s.weight,
              s.settled_base_force, std::abs(s.settled_base_force - s.weight) / s.weight);
}

// --- step 4: the top platen on the uppermost micrograin ---------------------------------------
void place_top_platen(const OedometerCase& c, State& s) {
  Simulation& sim = s.sim;
  double zt = 0;
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    zt = std::max(zt, sim.particles.position[i].z + sim.particles.radius[i]);
  sim.wall(cell_walls(sim).top).point = {0, 0, zt};
  sim.refresh_contacts();
  s.h0 = zt;
  s.solid_volume = solid_volume(sim.particles);
  s.e0 = specimen_void_ratio(c.side, s.h0, s.solid_volume);
  s.e_core0 = core_void_ratio(c, sim);
  double d = 0;
  for (double r : sim.particles.radius) d += 2 * r / sim.particles.size();
  s.mean_diameter = d;
  std::printf("specimen: h0 = %.4f mm, void ratio %.3f, core void ratio %.3f, %zu micrograins, %zu bonds\n", s.h0 * 1e3,
              s.e0, s.e_core0, sim.particles.size(), sim.bonds.size());
}

// --- step 5: release the clumps, set the compression damping ------------------------------------
void release_grains(const OedometerCase& c, State& s) {
  Simulation& sim = s.sim;
  for (std::size_t k = 0; k < sim.clumps.size(); ++k)
    if (sim.clumps.active(k)) sim.release_clump(k, true);
  sim.materials[0].damping_ratio = c.compression_damping_ratio;
  sim.settings.model.damping = c.compression_damping_ratio > 0 ? DampingLaw::kViscous : DampingLaw::kNone;
  sim.settings.local_damping = c.compression_local_damping;
  sim.materials_changed();
  if (c.time_step > 0) sim.set_time_step(c.time_step, "fixed: compression.time_step");
  if (c.inertia_scaling) sim.set_inertia_scaling(sim.inertia_factors_for(c.time_step, c.scaling_safety));
  else if (!(c.time_step > 0)) apply_time_step_policy(sim, TimeStepPolicy{}, "compression.time_step");
  else {
    const TimeStepEstimate est = sim.critical_time_step();
    if (c.time_step > est.critical)
      throw CaseError(c.file + ": compression.time_step = " + std::to_string(c.time_step) + " s exceeds the " +
                      est.describe(sim.particles) + "; set compression.inertia_scaling = true or lower it");
  }
  sim.restart_ledger();
  s.t_start = sim.time();
}

// One record of the state (report §4.2 quantities; Eq. 6, 7).
void record(const OedometerCase& c, State& s, long load_step, bool loading) {
  Simulation& sim = s.sim;
  const double h = height(sim);
  const SpecimenStresses st = specimen_stresses(c.side, h, wall_loads(sim));
  const double sz = st.z;
  const EnergyLedger e = sim.energy();
  const EquilibriumMeasures q = sim.equilibrium();
  std::vector<double> f = sim.inertia_scaling();
  double fmin = 1, fmed = 1, fmax = 1;
  if (!f.empty()) {
    std::sort(f.begin(), f.end());
    fmin = f.front(), fmed = f[f.size() / 2], fmax = f.back();
  }
  const double rate = loading ? c.platen_velocity / h : 0.0;
  const double strain = e.strain_contacts + e.strain_bonds;
  std::array<double, kColumns> v{};
  v[kTime] = sim.time() - s.t_start;
  v[kStep] = static_cast<double>(sim.step_count());
  v[kLoadStep] = static_cast<double>(load_step);
  v[kHeight] = h;
  v[kSigmaTop] = st.top;
  v[kSigmaBottom] = st.bottom;
  v[kSigmaZ] = sz;
  v[kDeltaSigmaZ] = st.delta_z;
  v[kSigmaX] = st.x;
  v[kSigmaY] = st.y;
  v[kVoidRatio] = specimen_void_ratio(c.side, h, s.solid_volume);
  v[kCoreVoidRatio] = core_void_ratio(c, sim);
  v[kBrokenTension] = broken_ratio(sim.bonds.broken(BondFailure::kTension), sim.bonds.size());
  v[kBrokenShear] = broken_ratio(sim.bonds.broken(BondFailure::kShear), sim.bonds.size());
  const Wall& top = sim.wall(cell_walls(sim).top);
  v[kTopContacts] = top.contacts;
  v[kWorkTop] = top.work;
  v[kKinetic] = e.kinetic();
  v[kStrainContacts] = e.strain_contacts;
  v[kStrainBonds] = e.strain_bonds;
  v[kReleasedBonds] = e.released_bonds;
  v[kDissipatedLocal] = e.dissipated_local;
  v[kDissipatedViscous] = e.dissipated_viscous;
  v[kDissipatedSlip] = e.dissipated_slip;
  v[kEnergyResidual] = e.residual();
  v[kMaxRatio] = q.max_ratio();
  v[kMeanRatio] = q.mean_ratio();
  v[kFactorMin] = fmin;
  v[kFactorMedian] = fmed;
  v[kFactorMax] = fmax;
  // inertial number I = eps_dot d sqrt(rho_eff / sigma_z) (GDR MiDi 2004), rho_eff = rho x median factor
  v[kInertialNumber] = sz > 0 ? rate * s.mean_diameter * std::sqrt(c.material.density * fmed / sz) : NAN;
  v[kKineticOverStrain] = strain > 0 ? e.kinetic() / strain : NAN;
  for (int k = 0; k < kColumns; ++k) s.records.col[k].push_back(v[k]);
}

// Runs a substep of `duration` (platen already set): with a fixed time step round(duration/dt)
// steps, with the automatic one until the simulated time has advanced by `duration` (the step
// changes as the contacts stiffen); records and updates the scaling factors on schedule; stops
// early once the height reaches `h_stop` (returns false then).
bool advance(const OedometerCase& c, State& s, double duration, double h_stop, long load_step, bool loading) {
  Simulation& sim = s.sim;
  const bool fixed = c.time_step > 0;
  const long n = fixed ? std::lround(duration / c.time_step) : 0;
  const double t_end = sim.time() + duration;
  for (long k = 0; fixed ? k < n : sim.time() < t_end - 0.5 * sim.time_step(); ++k) {
    sim.step();
    const long step = sim.step_count();
    if (c.inertia_scaling && step % c.scaling_interval == 0)
      sim.set_inertia_scaling(sim.inertia_factors_for(c.time_step, c.scaling_safety));
    else if (!(c.time_step > 0) && step % 1000 == 0)
      apply_time_step_policy(sim, TimeStepPolicy{}, "compression.time_step");
    if (step % c.record_interval == 0) {
      if (const std::string bad = sim.first_non_finite(); !bad.empty())
        throw RunFailed(c.file + ": compression, load step " + std::to_string(load_step) + ": non-finite " + bad);
      record(c, s, load_step, loading);
    }
    s.particle_steps += static_cast<double>(sim.particles.size());
    if (loading && height(sim) <= h_stop) return false;
  }
  return true;
}

// --- snapshots and checkpoints ------------------------------------------------------------------
void write_snapshot(const std::string& path, const State& s) {
  const Simulation& sim = s.sim;
  const std::string tmp = path + ".tmp";
  {
    Hdf5File h5(tmp, Hdf5Layout::kCompact);  // float32, deflated: ~90 of them per run
    h5.write("/particles/position", sim.particles.position, "m");
    h5.write("/particles/velocity", sim.particles.velocity, "m/s");
    h5.write("/particles/radius", sim.particles.radius, 1, "m");
    h5.write("/particles/grain", std::vector<std::int64_t>(s.grain_of.begin(), s.grain_of.end()));
    std::vector<std::int64_t> bf, bs, state;
    for (std::size_t b = 0; b < sim.bonds.size(); ++b) {
      bf.push_back(sim.bonds.first[b]);
      bs.push_back(sim.bonds.second[b]);
      state.push_back(static_cast<std::int64_t>(sim.bonds.failure[b]));
    }
    h5.write("/bonds/first", bf);
    h5.write("/bonds/second", bs);
    h5.write("/bonds/state", state);  // 0 intact, 1 broken in tension, 2 broken in shear
    const Simulation::ContactList cl = sim.ball_ball_contact_list();
    std::set<std::pair<std::uint32_t, std::uint32_t>> bonded;
    for (std::size_t b = 0; b < sim.bonds.size(); ++b)
      if (sim.bonds.failure[b] == BondFailure::kIntact) bonded.insert({sim.bonds.first[b], sim.bonds.second[b]});
    std::vector<std::int64_t> cf(cl.first.begin(), cl.first.end()), cs(cl.second.begin(), cl.second.end()), cb;
    for (std::size_t k = 0; k < cl.first.size(); ++k) cb.push_back(bonded.count({cl.first[k], cl.second[k]}) ? 1 : 0);
    h5.write("/contacts/first", cf);
    h5.write("/contacts/second", cs);
    h5.write("/contacts/force_on_first", cl.force_on_first, "N");
    h5.write("/contacts/point", cl.point, "m");
    h5.write("/contacts/overlap", cl.overlap, 1, "m");
    h5.write("/contacts/bonded", cb);
    h5.number_attribute("/", "time_s", sim.time() - s.t_start);
    h5.number_attribute("/", "height_m", height(sim));
    h5.close();
  }
  sync_file(tmp);
  fs::rename(tmp, path);
}

void write_checkpoint(const std::string& ck, State& s) {
  write_checkpoint_file(ck + "/state.bin", kMagic, [&](BinaryOut& o) { s.visit(o); });
}

// --- results ------------------------------------------------------------------------------------
void write_vtp(const std::string& path, const State& s) {
  write_bonded_vtp(path, s.sim.particles.position, s.sim.particles.radius, s.sim.bonds.pairs(), s.sim.bonds.failure_codes());
}

void write_results(const OedometerCase& c, const State& s, const std::string& dir, const std::string& ck,
                   bool overwrite, int threads) {
  std::vector<std::string> files = {"records.h5", "records.csv", "summary.json", "snapshots/"};
  write_results_folder(dir, overwrite, [&](const std::string& tmp) {
    {
      Hdf5File h5(tmp + "/records.h5");
      write_build(h5);
      h5.attribute("/", "crushlab_case", c.text);
      h5.attribute("/", "case_file", c.file);
      write_records_h5(h5, s.records);
      h5.write("/sedimentation/time", s.sed_time, 1, "s");
      h5.write("/sedimentation/max_ratio", s.sed_max_ratio, 1, "-");
      h5.write("/sedimentation/mean_ratio", s.sed_mean_ratio, 1, "-");
      write_load_steps_h5(h5, s.load_steps);
      h5.write("/specimen/grain_of_micrograin", std::vector<std::int64_t>(s.grain_of.begin(), s.grain_of.end()));
      h5.write("/specimen/kind_of_grain", std::vector<std::int64_t>(s.kind_of.begin(), s.kind_of.end()));
      h5.close();
    }
    write_text_file(tmp + "/records.csv", records_csv(s.records));
    fs::create_directories(tmp + "/snapshots");
    // the load-step snapshots step_NNNN.{h5,vtp} (the checkpoint folder also holds state.bin and
    // the settling snapshots, which stay behind)
    auto load_step_file = [](const fs::path& f, const char* ext) {
      const std::string stem = f.stem().string();
      return f.extension() == ext && stem.size() > 5 && stem.compare(0, 5, "step_") == 0 &&
             std::all_of(stem.begin() + 5, stem.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
    };
    for (const auto& e : fs::directory_iterator(ck))
      if (load_step_file(e.path(), ".h5")) fs::copy_file(e.path(), tmp + "/snapshots/" + e.path().filename().string());
    // ParaView: the snapshots kept as VTP, with a PVD time series
    std::string pvd = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
    for (const auto& e : fs::directory_iterator(ck))
      if (load_step_file(e.path(), ".vtp")) {
        fs::copy_file(e.path(), tmp + "/" + e.path().filename().string());
        const std::string name = e.path().filename().string();
        pvd += "<DataSet timestep=\"" + std::to_string(std::stol(e.path().stem().string().substr(5))) + "\" file=\"" + name + "\"/>\n";
        files.push_back(name);
      }
    pvd += "</Collection>\n</VTKFile>\n";
    write_text_file(tmp + "/specimen.pvd", pvd);
    files.push_back("specimen.pvd");
    if (c.plots) {
      plot_compression_curves(s.records, c.name, tmp + "/compression.svg");
      if (fs::exists(tmp + "/compression.svg")) files.push_back("compression.svg");
    }
    const OedometerRecords& r = s.records;
    const std::size_t last = r.size() ? r.size() - 1 : 0;
    JsonWriter j;
    j.begin_object().value("crushlab_version", build_info().version).value("case", c.name).value("case_file", c.file);
    write_build(j);
    j.value("seed", static_cast<long>(c.seed)).value("side_m", c.side);
    j.begin_array("grains");
    for (std::size_t k = 0; k < c.grains.size(); ++k)
      j.begin_object().value("file", c.grains[k].file).value("count", c.grains[k].count).end_object();
    if (c.top_up_count > 0) j.begin_object().value("file", c.top_up_file).value("count", c.top_up_count).value("top_up", true).end_object();
    j.end_array();
    j.value("micrograins", static_cast<long>(s.sim.particles.size())).value("bonds", static_cast<long>(s.sim.bonds.size()));
    j.value("h0_m", s.h0).value("initial_void_ratio", s.e0).value("initial_core_void_ratio", s.e_core0);
    j.value("load_steps", s.load_steps_done).value("records", static_cast<long>(r.size()));
    if (r.size() > 0) {
      j.value("final_height_m", r.col[kHeight][last]).value("final_sigma_z_Pa", r.col[kSigmaZ][last]);
      j.value("final_void_ratio", r.col[kVoidRatio][last]).value("final_core_void_ratio", r.col[kCoreVoidRatio][last]);
      j.value("final_broken_ratio", r.col[kBrokenTension][last] + r.col[kBrokenShear][last]);
      j.value("inertia_factor_median_final", r.col[kFactorMedian][last]);
    }
    j.value("time_step_s", s.sim.time_step()).value("inertia_scaling", c.inertia_scaling);
    j.begin_object("sedimentation").value("steps", s.sedimentation_steps);
    if (!s.sed_time.empty())
      j.value("time_s", s.sed_time.back()).value("final_max_ratio", s.sed_max_ratio.back()).value("final_mean_ratio", s.sed_mean_ratio.back());
    j.value("weight_N", s.weight).value("base_force_N", s.settled_base_force);
    j.value("equilibrium_max_ratio", s.settled_max_ratio).value("equilibrium_mean_ratio", s.settled_mean_ratio);
    j.value("wall_time_s", s.sedimentation_seconds).end_object();
    j.begin_object("performance").value("compression_wall_time_s", s.compression_seconds).value("threads", threads);
    j.value("particle_steps", s.particle_steps);
    j.value("particle_steps_per_s", s.particle_steps / std::max(1e-9, s.sedimentation_seconds + s.compression_seconds)).end_object();
    j.begin_array("outputs");
    for (const auto& f : files) j.begin_object().value("file", f).end_object();
    j.end_array().end_object();
    write_text_file(tmp + "/summary.json", j.str());
  });
}

// --- step 6: compression in load steps ------------------------------------------------------------
void compress(const OedometerCase& c, State& s, const std::string& ck, const OedometerOptions& o) {
  Simulation& sim = s.sim;
  const double h_stop = c.final_height_ratio * s.h0;
  const auto t0 = Clock::now();
  const double seconds_before = s.compression_seconds;
  const long limit = o.max_load_steps > 0 ? std::min(o.max_load_steps, c.max_load_steps) : c.max_load_steps;
  if (s.load_steps_done == 0 && s.records.size() == 0) record(c, s, 0, false);
  while (height(sim) > h_stop * (1 + 1e-9)) {
    if (s.load_steps_done >= limit) {
      if (o.max_load_steps > 0) break;  // a trial run: stop here
      throw RunFailed(c.file + ": the final height was not reached after compression.max_load_steps = " +
                      std::to_string(c.max_load_steps) + " load steps");
    }
    const long k = s.load_steps_done + 1;
    const CellWalls W = cell_walls(sim);
    sim.wall(W.top).velocity = {0, 0, -c.platen_velocity};
    const bool more = advance(c, s, c.loading_time, h_stop, k, true);
    sim.wall(W.top).velocity = {};
    advance(c, s, c.rest_time, h_stop, k, false);
    (void)more;
    s.load_steps_done = k;
    const double h = height(sim);
    const double sz = specimen_stresses(c.side, h, wall_loads(sim)).z;
    const double broken = broken_bond_ratio(sim.bonds);
    s.load_steps.sigma_z.push_back(sz);
    s.load_steps.void_ratio.push_back(specimen_void_ratio(c.side, h, s.solid_volume));
    s.load_steps.core_void_ratio.push_back(core_void_ratio(c, sim));
    s.load_steps.broken_ratio.push_back(broken);
    s.compression_seconds = seconds_before + seconds_since(t0);
    write_snapshot(ck + "/" + oedometer_step_name(k) + ".h5", s);
    if (c.vtp_every > 0 && k % c.vtp_every == 0) write_vtp(ck + "/" + oedometer_step_name(k) + ".vtp", s);
    write_checkpoint(ck, s);
    if (o.progress) {
      std::fflush(stdout);
      const double frac = std::min(1.0, (s.h0 - h) / (s.h0 - h_stop));
      const double el = s.compression_seconds;
      std::fprintf(stderr, "[load step %3ld] h = %.4f mm (%.1f%% of the way), sigma_z = %.4g kPa, e = %.3f, e_core = %.3f, broken %.2f%%, elapsed %s, ETA %s\n",
                   k, h * 1e3, 100 * frac, sz * 1e-3, s.load_steps.void_ratio.back(), s.load_steps.core_void_ratio.back(), 100 * broken,
                   format_duration(el).c_str(), format_duration(frac > 0 ? el * (1 - frac) / frac : 0).c_str());
    }
  }
  write_vtp(ck + "/" + oedometer_step_name(s.load_steps_done) + ".vtp", s);  // the last state
}

}  // namespace

const std::vector<std::string>& oedometer_resume_limits() {
  static const std::vector<std::string> keys{"sedimentation.max_time", "compression.max_load_steps", "output.checkpoint_minutes"};
  return keys;
}

std::string run_oedometer(const OedometerCase& c, const OedometerOptions& o) {
  const std::string dir = o.output.empty() ? c.output_directory : o.output;
  const std::string ck = checkpoint_folder_path(dir);
  const bool resume = settle_checkpoint_folder(ck, dir, c.text, c.file, o.overwrite, o.resume, {"state.bin"}, "this test",
                                               oedometer_resume_limits());
  check_results_folder(dir, o.overwrite);
  check_output_location(dir, "results folder");
  remove_stale_partials(dir);
  const int threads = o.threads > 0 ? o.threads : omp_get_num_procs();
  omp_set_num_threads(threads);
  State s;
  const StatelessCheckpointGuard guard(ck, "state.bin");
  if (resume) {
    read_checkpoint_file(ck + "/state.bin", kMagic, "crushlab oedometer checkpoint", [&](BinaryIn& i) { s.visit(i); });
    // strict (issue 30): a compression checkpoint holds the snapshot of every load step done,
    // from step 0 (the released specimen) on; one missing gives results the report refuses
    for (long k = 0; s.phase == kCompression && k <= s.load_steps_done; ++k)
      if (!fs::exists(ck + "/" + oedometer_step_name(k) + ".h5"))
        throw CaseError(ck + "/" + oedometer_step_name(k) + ".h5: missing: the checkpoint after load step " +
                        std::to_string(s.load_steps_done) + " holds no snapshot of load step " + std::to_string(k) +
                        ", it cannot be resumed" + kStartAfreshHint);
    s.sim.restored();
    if (s.phase == kCompression)
      std::printf("resuming %s after load step %ld (h = %.4f mm)\n", c.name.c_str(), s.load_steps_done, height(s.sim) * 1e3);
    else
      std::printf("resuming %s in %s at t = %.4f s\n", c.name.c_str(),
                  s.phase == kSedimentation ? "the sedimentation" : "the top-up settling", s.sim.time());
  } else {
    create_checkpoint_folder(ck, c.text);
    std::printf("oedometer %s: box %.3g mm, %d thread(s)\n", c.name.c_str(), c.side * 1e3, threads);
    Rng rng(c.seed);
    place_grains_in_cell_grid(c, s, rng);
    std::ostringstream r;
    r << rng;
    s.rng_state = r.str();
    start_sedimentation(c, s);
  }
  if (s.phase == kSedimentation) {
    sediment(c, s, ck, o);
    if (c.top_up_count > 0) add_top_up_grains(c, s);
    s.phase = kTopUpSettling;
  }
  if (s.phase == kTopUpSettling) {
    if (c.top_up_count > 0) settle(c, s, "top-up settling", ck, o);
    measure_settled(c, s);
    place_top_platen(c, s);
    release_grains(c, s);
    s.phase = kCompression;
    write_snapshot(ck + "/" + oedometer_step_name(0) + ".h5", s);
    write_vtp(ck + "/" + oedometer_step_name(0) + ".vtp", s);
    write_checkpoint(ck, s);
    std::printf("compression: %s time step %.3g s%s, load steps of %.4g s at %.4g mm/s and %.4g s at rest, to h = %.3f h0\n",
                c.time_step > 0 ? "fixed" : "automatic", s.sim.time_step(),
                c.inertia_scaling ? " with inertia scaling" : "", c.loading_time, c.platen_velocity * 1e3, c.rest_time,
                c.final_height_ratio);
  }
  std::fflush(stdout);
  compress(c, s, ck, o);
  write_results(c, s, dir, ck, o.overwrite, threads);
  fs::remove_all(ck);
  const OedometerRecords& r = s.records;
  std::printf("finished after %ld load steps: h = %.4f mm, sigma_z = %.4g kPa, e = %.3f, e_core = %.3f, broken %.2f%%; %.3g particle-steps/s\n",
              s.load_steps_done, r.col[kHeight].back() * 1e3, r.col[kSigmaZ].back() * 1e-3, r.col[kVoidRatio].back(),
              r.col[kCoreVoidRatio].back(), 100 * (r.col[kBrokenTension].back() + r.col[kBrokenShear].back()),
              s.particle_steps / std::max(1e-9, s.sedimentation_seconds + s.compression_seconds));
  std::printf("results: %s/{records.h5, records.csv, summary.json, snapshots/, specimen.pvd, compression.svg}\n", dir.c_str());
  return dir;
}

}  // namespace crushlab
