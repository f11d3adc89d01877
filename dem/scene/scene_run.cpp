#include "scene/scene_run.hpp"
#include "setup/provenance.hpp"

#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <map>
#include <set>

#include "engine/time_step_policy.hpp"
#include "io/case_error.hpp"
#include "io/hdf5_file.hpp"
#include "io/json_writer.hpp"
#include "io/checked_table.hpp"
#include "io/results_folder.hpp"
#include "io/checkpoint_file.hpp"
#include "io/vtk_writer.hpp"

namespace crushlab {
namespace {

// The stop reason (and summary status "incomplete") of a run whose simulation.stop_at_equilibrium
// was not met by the end of its duration.
const char* const kEquilibriumNotReached = "duration reached before equilibrium (simulation.stop_at_equilibrium not met)";
// A run whose energy ledger residual exceeds this fraction of the input is reported (a warning and
// energy_J.ledger_closes = false), not failed: the state is finite, its accuracy is in question.
constexpr double kLedgerTolerance = 0.05;
bool ledger_closes(const EnergyLedger& e) { return std::abs(e.relative_error()) <= kLedgerTolerance; }
}  // namespace

namespace fs = std::filesystem;
namespace {

// Column store of the sampled time series.
struct Series {
  std::vector<std::string> names;
  std::vector<std::string> units;
  std::vector<std::vector<double>> columns;
  std::map<std::string, std::size_t> index;
  void add(const std::string& name, double v, const char* unit) {
    auto it = index.find(name);
    if (it == index.end()) {
      it = index.emplace(name, names.size()).first;
      names.push_back(name);
      units.push_back(unit);
      columns.emplace_back();
    }
    columns[it->second].push_back(v);
  }
  template <class IO>
  void visit(IO& io) {
    std::uint64_t n = names.size();
    io(n);
    names.resize(n), units.resize(n), columns.resize(n);
    for (std::uint64_t k = 0; k < n; ++k) io(names[k]), io(units[k]), io(columns[k]);
    index.clear();
    for (std::size_t k = 0; k < names.size(); ++k) index[names[k]] = k;
  }
};

// What a checkpoint of a scene run holds besides the engine.
struct RunState {
  Series series;
  double wall_seconds = 0;          // of the runs before this one
  std::vector<double> vtp_times;    // simulated time of each ParaView snapshot
  template <class IO>
  void visit(IO& io) {
    series.visit(io);
    io(wall_seconds), io(vtp_times);
  }
};
const char kRunMagic[8] = {'R', 'U', 'N', 'C', 'K', 'P', 'T', '1'};

std::string numbered(const char* prefix, long n, const char* ext) {
  char b[64];
  std::snprintf(b, sizeof b, "%s%09ld%s", prefix, n, ext);
  return b;
}

// A dump's contact points, the force on `side` split into its parts along the unit normal and
// across it, and the overlaps, under `group`.
void write_contact_forces(Hdf5File& h5, const std::string& group, const std::string& side,
                          const std::vector<Vec3>& point, const std::vector<Vec3>& force,
                          const std::vector<Vec3>& normal, const std::vector<double>& overlap) {
  std::vector<Vec3> fn, ft;
  for (std::size_t k = 0; k < force.size(); ++k) {
    const Vec3 n = normal[k], f = force[k];
    fn.push_back(dot(f, n) * n);
    ft.push_back(f - dot(f, n) * n);
  }
  h5.write(group + "/point", point, "m");
  h5.write(group + "/normal_force_on_" + side, fn, "N");
  h5.write(group + "/tangential_force_on_" + side, ft, "N");
  h5.write(group + "/overlap", overlap, 1, "m");
}

// One dump: particles and contacts with user ids, forces split into normal and tangential parts.
void write_dump(const std::string& path, const Simulation& s) {
  const Particles& p = s.particles;
  const std::string tmp = path + ".tmp";
  {
    Hdf5File h5(tmp);
    write_build(h5);
    h5.number_attribute("/", "time_s", s.time());
    h5.number_attribute("/", "step", static_cast<double>(s.step_count()));
    h5.write("/particles/id", std::vector<std::int64_t>(p.id.begin(), p.id.end()));
    h5.write("/particles/position", p.position, "m");
    h5.write("/particles/velocity", p.velocity, "m/s");
    h5.write("/particles/angular_velocity", p.angular_velocity, "rad/s");
    h5.write("/particles/radius", p.radius, 1, "m");
    std::set<std::pair<std::uint32_t, std::uint32_t>> bonded;
    for (std::size_t b = 0; b < s.bonds.size(); ++b)
      if (s.bonds.failure[b] == BondFailure::kIntact) bonded.insert({s.bonds.first[b], s.bonds.second[b]});
    const Simulation::ContactList c = s.ball_ball_contact_list();
    std::vector<std::int64_t> a, b, bd;
    std::vector<Vec3> normal;
    for (std::size_t k = 0; k < c.first.size(); ++k) {
      const std::uint32_t i = c.first[k], j = c.second[k];
      a.push_back(p.id[i]);
      b.push_back(p.id[j]);
      bd.push_back(bonded.count({std::min(i, j), std::max(i, j)}) ? 1 : 0);
      normal.push_back(normalized(p.position[j] - p.position[i]));
    }
    h5.write("/contacts/first", a);
    h5.write("/contacts/second", b);
    write_contact_forces(h5, "/contacts", "first", c.point, c.force_on_first, normal, c.overlap);
    h5.write("/contacts/bonded", bd);
    const Simulation::WallContactList w = s.wall_contact_list();
    std::vector<std::int64_t> wi, pi;
    std::vector<Vec3> wall_normal;
    for (std::size_t k = 0; k < w.wall.size(); ++k) {
      wi.push_back(w.wall[k].index());
      pi.push_back(p.id[w.particle[k]]);
      wall_normal.push_back(s.wall(w.wall[k]).normal);
    }
    h5.write("/wall_contacts/wall", wi);
    h5.write("/wall_contacts/particle", pi);
    write_contact_forces(h5, "/wall_contacts", "particle", w.point, w.force_on_particle, wall_normal, w.overlap);
    h5.close();
  }
  fs::rename(tmp, path);
}

void sample(const SceneCase& c, const Simulation& s, double dt, Series& out) {
  out.add("time", s.time(), "s");
  out.add("step", static_cast<double>(s.step_count()), "-");
  out.add("time_step", dt, "s");
  out.add("contacts/ball_ball", static_cast<double>(s.ball_ball_contacts()), "-");
  if (c.output.energy) {
    const EnergyLedger e = s.energy();
    out.add("energy/kinetic_translation", e.kinetic_translation, "J");
    out.add("energy/kinetic_rotation", e.kinetic_rotation, "J");
    out.add("energy/strain_contacts", e.strain_contacts, "J");
    out.add("energy/dissipated_local", e.dissipated_local, "J");
    out.add("energy/dissipated_viscous", e.dissipated_viscous, "J");
    out.add("energy/dissipated_slip", e.dissipated_slip, "J");
    out.add("energy/work_gravity", e.work_gravity, "J");
    out.add("energy/work_walls", e.work_walls, "J");
    out.add("energy/work_shear_stiffness", e.work_shear_stiffness, "J");
    out.add("energy/residual", e.residual(), "J");
  }
  if (c.output.walls) {
    for (const Wall& w : s.walls()) {
      const std::string p = "walls/" + w.name + "/";
      out.add(p + "force_x", w.force.x, "N");
      out.add(p + "force_y", w.force.y, "N");
      out.add(p + "force_z", w.force.z, "N");
      out.add(p + "work", w.work, "J");
      out.add(p + "position", dot(w.point, w.normal), "m");
      out.add(p + "contacts", w.contacts, "-");
    }
  }
  if (c.output.equilibrium) {
    const EquilibriumMeasures q = s.equilibrium();
    out.add("equilibrium/max_unbalanced_over_max_contact", q.max_ratio(), "-");
    out.add("equilibrium/mean_unbalanced_over_mean_contact", q.mean_ratio(), "-");
  }
  if (s.bonds.size() > 0) {
    out.add("bonds/intact", static_cast<double>(s.bonds.intact()), "-");
    out.add("bonds/broken_tension", static_cast<double>(s.bonds.broken(BondFailure::kTension)), "-");
    out.add("bonds/broken_shear", static_cast<double>(s.bonds.broken(BondFailure::kShear)), "-");
    out.add("energy/strain_bonds", s.energy().strain_bonds, "J");
    out.add("energy/released_bonds", s.energy().released_bonds, "J");
  }
  if (c.output.pairs.empty()) return;
  const std::vector<std::uint32_t> internal = s.particles.index_of_id();  // user index -> internal
  for (auto [i, j] : c.output.pairs) {
    const auto st = s.pair_state(internal[i], internal[j]);
    const std::string p = "pairs/" + std::to_string(i) + "_" + std::to_string(j) + "/";
    out.add(p + "normal_force", st.normal_force, "N");
    out.add(p + "overlap", st.overlap, "m");
  }
}

void write_results(const std::string& dir, const SceneCase& c, const Simulation& s, const Series& series,
                   const TimeStepEstimate& est, double wall_seconds, const std::string& stop_reason) {
  {
    Hdf5File h5(dir + "/results.h5");
    write_build(h5);
    h5.attribute("/", "crushlab_case", c.text);
    h5.attribute("/", "case_file", c.file);
    for (std::size_t k = 0; k < series.names.size(); ++k)
      h5.write("/series/" + series.names[k], series.columns[k], 1, series.units[k]);
    // Final state in the user's particle order (the engine may have sorted them spatially).
    Particles p = s.particles;
    std::vector<std::uint32_t> order = p.index_of_id();
    p.permute(order);
    h5.write("/final/position", p.position, "m");
    h5.write("/final/velocity", p.velocity, "m/s");
    h5.write("/final/angular_velocity", p.angular_velocity, "rad/s");
    h5.write("/final/force", p.force, "N");
    h5.write("/final/radius", p.radius, 1, "m");
    std::vector<std::int64_t> id(p.id.begin(), p.id.end()), mat(p.material.begin(), p.material.end());
    h5.write("/final/id", id);
    h5.write("/final/material", mat);
    h5.close();
  }
  write_particles_vtp(dir + "/particles_final.vtp", s.particles);
  if (s.bonds.size() > 0)
    write_bonded_vtp(dir + "/bonds_final.vtp", s.particles.position, s.particles.radius, s.bonds.pairs(), s.bonds.failure_codes());

  const EnergyLedger e = s.energy();
  const EquilibriumMeasures q = s.equilibrium();
  JsonWriter j;
  j.begin_object();
  write_build(j);
  j.value("crushlab_version", build_info().version);
  j.value("case", c.name);
  j.value("case_file", c.file);
  j.value("seed", c.seed);
  j.value("status", stop_reason.rfind("failed", 0) == 0 ? "failed" : stop_reason == kEquilibriumNotReached ? "incomplete" : "completed");
  j.value("stop_reason", stop_reason);
  j.value("particles", static_cast<long>(s.particles.size()));
  j.value("steps", s.step_count());
  j.value("simulated_time_s", s.time());
  j.value("time_step_s", s.time_step());
  j.value("time_step_mode", c.time_step.automatic ? "auto" : "fixed");
  j.value("critical_time_step_s", est.critical);
  j.value("critical_time_step_limited_by_particle", est.limiting_particle >= 0 ? static_cast<long>(s.particles.id[est.limiting_particle]) : -1L);
  j.value("contact_model", std::string(to_string(s.settings.model.normal)) + "/" + to_string(s.settings.model.tangential) + "/" + to_string(s.settings.model.damping));
  j.value("friction_limit", to_string(s.settings.model.friction_limit));
  j.value("wall_torque_arm", to_string(s.settings.model.wall_torque_arm));
  j.value("ball_torque_arm", to_string(s.settings.model.ball_torque_arm));
  j.value("impact_duration_estimate_s", est.impact_duration);
  j.value("steps_per_impact", std::isfinite(est.impact_duration) ? est.impact_duration / s.time_step() : -1.0);
  j.begin_object("energy_J");
  j.value("kinetic_translation", e.kinetic_translation).value("kinetic_rotation", e.kinetic_rotation);
  j.value("strain_contacts", e.strain_contacts).value("dissipated_local", e.dissipated_local);
  j.value("dissipated_viscous", e.dissipated_viscous).value("dissipated_slip", e.dissipated_slip);
  j.value("work_gravity", e.work_gravity).value("work_walls", e.work_walls).value("initial", e.initial);
  j.value("work_shear_stiffness", e.work_shear_stiffness);
  j.value("strain_bonds", e.strain_bonds).value("released_bonds", e.released_bonds).value("work_applied", e.work_applied);
  j.value("residual", e.residual()).value("relative_error", e.relative_error());
  j.value("ledger_closes", ledger_closes(e));
  j.end_object();
  j.begin_array("walls");
  for (const Wall& w : s.walls()) {
    j.begin_object().value("name", w.name).value("force_N", std::vector<double>{w.force.x, w.force.y, w.force.z});
    j.value("work_J", w.work).value("contacts", w.contacts).end_object();
  }
  j.end_array();
  j.begin_object("equilibrium");
  j.value("max_unbalanced_over_max_contact", q.max_ratio()).value("mean_unbalanced_over_mean_contact", q.mean_ratio());
  j.value("contacts", q.contacts).end_object();
  if (s.bonds.size() > 0) {
    j.begin_object("bonds").value("total", static_cast<long>(s.bonds.size())).value("intact", s.bonds.intact());
    j.value("broken_tension", s.bonds.broken(BondFailure::kTension)).value("broken_shear", s.bonds.broken(BondFailure::kShear));
    j.end_object();
  }
  j.begin_object("performance");
  j.value("wall_time_s", wall_seconds).value("threads", omp_get_max_threads());
  j.value("particle_steps_per_s", wall_seconds > 0 ? s.particles.size() * double(s.step_count()) / wall_seconds : 0.0);
  j.end_object();
  j.begin_array("outputs");
  for (const char* f : {"results.h5", "summary.json", "particles_final.vtp"}) j.begin_object().value("file", f).end_object();
  j.end_array();
  j.end_object();
  write_text_file(dir + "/summary.json", j.str());
}

void print_balance(const Simulation& s) {
  const EnergyLedger e = s.energy();
  std::printf("energy balance [J]\n");
  std::printf("  kinetic (translation + rotation) %12.5e\n", e.kinetic());
  std::printf("  strain energy in contacts        %12.5e\n", e.strain_contacts);
  if (s.bonds.size() > 0) {
    std::printf("  strain energy in bonds           %12.5e\n", e.strain_bonds);
    std::printf("  released by broken bonds         %12.5e\n", e.released_bonds);
  }
  std::printf("  dissipated: local damping        %12.5e\n", e.dissipated_local);
  std::printf("              viscous damping      %12.5e\n", e.dissipated_viscous);
  std::printf("              friction slip        %12.5e\n", e.dissipated_slip);
  std::printf("  initial (kinetic + strain)       %12.5e\n", e.initial);
  std::printf("  work of gravity                  %12.5e\n", e.work_gravity);
  if (e.work_applied != 0.0) std::printf("  work of applied forces           %12.5e\n", e.work_applied);
  for (const Wall& w : s.walls()) std::printf("  work of wall %-19s %12.5e\n", w.name.c_str(), w.work);
  std::printf("  shear stiffness change (Mindlin) %12.5e\n", e.work_shear_stiffness);
  std::printf("  residual (stored + dissipated - input) %.3e  = %.3f %% of the input\n", e.residual(),
              100 * e.relative_error());
}

// The time-step policy of the case, with its error as a case error.
TimeStepEstimate check_time_step(SceneCase& c) {
  try {
    return apply_time_step_policy(c.sim, c.time_step, "simulation.time_step");
  } catch (const TimeStepError& e) {
    throw CaseError(c.file + ": " + e.what());
  } catch (const std::invalid_argument& e) {  // the engine refused the step it was given
    throw CaseError(c.file + ": simulation.time_step: " + e.what());
  }
}

// Hand-placed particles deep inside each other, or cut by a wall's face through their centre,
// start with forces no time step resolves (a step of 1e-15 s, or an explosion): refused, naming
// them. Members of one clump and bonded pairs overlap by design; a ball may press on a wall.
// (A centre further behind a wall than its radius does not touch it: a ball beyond the wall.)
void check_initial_overlaps(const SceneCase& c) {
  const Simulation& s = c.sim;
  const Particles& p = s.particles;
  std::set<std::pair<std::uint32_t, std::uint32_t>> bonded;
  for (std::size_t b = 0; b < s.bonds.size(); ++b)
    bonded.insert({std::min(s.bonds.first[b], s.bonds.second[b]), std::max(s.bonds.first[b], s.bonds.second[b])});
  const Simulation::ContactList cl = s.ball_ball_contact_list();
  char b[260];
  for (std::size_t k = 0; k < cl.first.size(); ++k) {
    const std::uint32_t i = cl.first[k], j = cl.second[k];
    if (s.clumps.same_body(i, j) || bonded.count({std::min(i, j), std::max(i, j)})) continue;
    if (cl.overlap[k] > 0.5 * std::min(p.radius[i], p.radius[j])) {
      std::snprintf(b, sizeof b, ": particles %ld and %ld overlap by %g m at the start, more than half the smaller radius "
                    "(allowed: at most %g m; members of one clump or bonded pairs may overlap)",
                    static_cast<long>(p.id[i]), static_cast<long>(p.id[j]), cl.overlap[k], 0.5 * std::min(p.radius[i], p.radius[j]));
      throw CaseError(c.file + b);
    }
  }
  for (const Wall& w : s.walls())
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3 r = p.position[i] - w.point;
      if (w.finite && (std::abs(dot(r, w.axis_u)) > w.half_u || std::abs(dot(r, w.axis_v)) > w.half_v)) continue;
      const double dist = dot(r, w.normal);
      if (dist <= 0 && dist > -p.radius[i]) {  // the wall's face through or beyond the ball's centre
        std::snprintf(b, sizeof b, ": particle %ld's centre lies %g m behind the face of wall '%s' at the start (allowed: "
                      "centres in front of it, on the side its normal points to)", static_cast<long>(p.id[i]), -dist, w.name.c_str());
        throw CaseError(c.file + b);
      }
    }
}

// The engine ready to run: spatial sort (plain ball scenes), clumps, initial forces, time step.
TimeStepEstimate set_up(SceneCase& c, int threads, bool report = true) {
  Simulation& s = c.sim;
  // Spatial sorting renumbers particles; bonds and clumps refer to case-file indices, so only
  // plain ball scenes are sorted.
  if (s.bonds.size() == 0 && c.clumps_to_make.empty()) s.sort_spatially();
  for (const auto& members : c.clumps_to_make) s.clumps.make_clump(s.particles, members);
  if (c.time_step.automatic) s.set_time_step(1.0, "provisional: replaced once contacts are known");
  try {
    s.initialize();
  } catch (const std::invalid_argument& e) {
    throw CaseError(c.file + ": " + e.what());
  }
  check_initial_overlaps(c);
  const TimeStepEstimate est = check_time_step(c);
  if (!std::isfinite(est.critical) && c.time_step.automatic)
    throw CaseError(c.file + ": simulation.time_step = \"auto\" needs contact stiffnesses; give a time step");
  if (s.time_step() > c.duration)
    throw CaseError(c.file + ": simulation.time_step: the automatic time step " + exact_number(s.time_step()) +
                    " s is longer than simulation.duration = " + exact_number(c.duration) +
                    " s: the run would be a single step (allowed: a duration of at least one time step)");
  if (!report) return est;
  std::printf("case %s: %zu particles, %zu walls, %zu materials, contact %s/%s/%s, %d thread(s)\n", c.name.c_str(),
              s.particles.size(), s.walls().size(), s.materials.size(), to_string(s.settings.model.normal),
              to_string(s.settings.model.tangential), to_string(s.settings.model.damping), threads);
  std::printf("time step %g s (%s); %s\n", s.time_step(), c.time_step.automatic ? "auto" : "fixed",
              est.describe(s.particles).c_str());
  std::fflush(stdout);
  return est;
}

// Steps to the duration (or to equilibrium, or to a non-finite state), sampling every
// output.interval steps, re-checking the time step, with progress and ETA. Returns why it stopped.
std::string run_loop(SceneCase& c, const RunOptions& o, RunState& state, const std::string& ck, TimeStepEstimate& est,
                     double& wall_seconds) {
  Simulation& s = c.sim;
  Series& series = state.series;
  if (series.columns.empty()) sample(c, s, s.time_step(), series);
  const auto t0 = std::chrono::steady_clock::now();
  auto last_checkpoint = t0;
  auto last_print = t0;
  std::string stop_reason = "duration reached";
  while (s.time() < c.duration * (1 - 1e-12)) {  // the first step at or after the duration (1e-12: the sum of the steps)
    s.step();
    const long n = s.step_count();
    if (n % c.time_step_check_interval == 0) {
      try {
        est = check_time_step(c);
      } catch (const CaseError& e) {  // the state outgrew the time step: the results so far, marked failed
        stop_reason = std::string("failed: ") + e.what();
        break;
      }
    }
    if (c.output.dump_interval > 0 && n % c.output.dump_interval == 0) write_dump(ck + "/dumps/" + numbered("dump_", n, ".h5"), s);
    if (c.output.vtp_interval > 0 && n % c.output.vtp_interval == 0) {
      write_particles_vtp(ck + "/" + numbered("particles_", n, ".vtp"), s.particles);
      state.vtp_times.push_back(s.time());
    }
    if (c.output.checkpoint_minutes > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint).count() > 60 * c.output.checkpoint_minutes) {
      last_checkpoint = std::chrono::steady_clock::now();
      state.wall_seconds += std::chrono::duration<double>(last_checkpoint - t0).count();
      write_checkpoint_file(ck + "/state.bin", kRunMagic, [&](BinaryOut& out) { s.visit_state(out), state.visit(out); });
      state.wall_seconds -= std::chrono::duration<double>(last_checkpoint - t0).count();
    }
    if (n % c.output.interval == 0) {
      sample(c, s, s.time_step(), series);
      if (const std::string bad = s.first_non_finite(); !bad.empty()) {
        stop_reason = "failed: non-finite " + bad;
        break;
      }
      if (const EnergyLedger e = s.energy(); !std::isfinite(e.residual())) {
        stop_reason = "failed: non-finite energy (the ledger residual is " + std::to_string(e.residual()) + " J at step " +
                      std::to_string(n) + ")";
        break;
      }
      if (c.stop_at_equilibrium > 0) {
        const EquilibriumMeasures q = s.equilibrium();
        if (q.contacts > 0 && (q.max_ratio() < c.stop_at_equilibrium || q.mean_ratio() < c.stop_at_equilibrium)) {
          stop_reason = "equilibrium reached";
          break;
        }
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (o.progress && std::chrono::duration<double>(now - last_print).count() > 5.0) {
      last_print = now;
      const double elapsed = std::chrono::duration<double>(now - t0).count();
      const double frac = s.time() / c.duration;
      const EquilibriumMeasures q = s.equilibrium();
      std::fprintf(stderr, "[%5.1f%%] step %ld  t = %.4e s  unbalanced/contact max %.2e mean %.2e  elapsed %s  ETA %s\n",
                   100 * frac, n, s.time(), q.max_ratio(), q.mean_ratio(), format_duration(elapsed).c_str(),
                   format_duration(elapsed * (1 - frac) / std::max(frac, 1e-9)).c_str());
    }
  }
  if (s.step_count() % c.output.interval != 0) sample(c, s, s.time_step(), series);
  if (c.stop_at_equilibrium > 0 && stop_reason == "duration reached") stop_reason = kEquilibriumNotReached;  // say so
  wall_seconds = state.wall_seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stop_reason;
}

void print_summary(const Simulation& s, const std::string& stop_reason, double wall_seconds) {
  std::printf("finished: %s after %ld steps, t = %.5e s, %.2f s wall, %.3e particle-steps/s\n", stop_reason.c_str(),
              s.step_count(), s.time(), wall_seconds, s.particles.size() * double(s.step_count()) / std::max(wall_seconds, 1e-9));
  const EquilibriumMeasures q = s.equilibrium();
  std::printf("equilibrium: max unbalanced / max contact force %.3e, mean unbalanced / mean contact force %.3e\n",
              q.max_ratio(), q.mean_ratio());
  if (s.bonds.size() > 0)
    std::printf("bonds: %zu, intact %ld, broken in tension %ld, in shear %ld\n", s.bonds.size(), s.bonds.intact(),
                s.bonds.broken(BondFailure::kTension), s.bonds.broken(BondFailure::kShear));
  for (const Wall& w : s.walls())
    std::printf("wall %-10s force (%.5e, %.5e, %.5e) N, %d contacts\n", w.name.c_str(), w.force.x, w.force.y, w.force.z, w.contacts);
  print_balance(s);
}

// Threads of a run: the command line's (> 0), else the case's, else every core.
int scene_threads(const SceneCase& c, int requested) {
  return requested > 0 ? requested : (c.threads > 0 ? c.threads : omp_get_num_procs());
}

}  // namespace

TimeStepEstimate set_up_scene(SceneCase& c, int threads, bool report) {
  const int t = scene_threads(c, threads);
  omp_set_num_threads(t);
  return set_up(c, t, report);
}

void check_scene(SceneCase& c) {
  omp_set_num_threads(1);
  set_up(c, 1);
}

std::string run_scene(SceneCase& c, const RunOptions& o) {
  const std::string dir = o.output.empty() ? c.output.directory : o.output;
  const std::string ck = checkpoint_folder_path(dir);
  const bool resume = settle_checkpoint_folder(ck, dir, c.text, c.file, o.overwrite, o.resume, {"state.bin"}, "this case");
  check_results_folder(dir, o.overwrite);
  check_output_location(dir, "results folder");
  remove_stale_partials(dir);
  const int threads = scene_threads(c, o.threads);
  omp_set_num_threads(threads);
  RunState state;
  TimeStepEstimate est;
  if (resume) {
    read_checkpoint_file(ck + "/state.bin", kRunMagic, "crushlab run checkpoint", [&](BinaryIn& in) {
      c.sim.visit_state(in), state.visit(in);
    });
    c.sim.restored();
    est = c.sim.critical_time_step();  // the time step itself is part of the state: not re-chosen
    est.impact_duration = c.sim.impact_duration();
    std::printf("resuming %s at step %ld (t = %.6g s)\n", c.name.c_str(), c.sim.step_count(), c.sim.time());
  } else {
    est = set_up(c, threads);
    create_checkpoint_folder(ck, c.text);
    if (c.output.dump_interval > 0) fs::create_directories(ck + "/dumps");
  }
  std::string stop_reason;
  try {
    double wall_seconds = 0;
    stop_reason = run_loop(c, o, state, ck, est, wall_seconds);
    print_summary(c.sim, stop_reason, wall_seconds);
    write_results_folder(dir, o.overwrite, [&](const std::string& tmp) {
      write_results(tmp, c, c.sim, state.series, est, wall_seconds, stop_reason);
      // dumps and ParaView snapshots of the run, with a PVD time series
      if (c.output.dump_interval > 0) {  // a dumps/ folder only when dumps were asked for
        fs::create_directories(tmp + "/dumps");
        for (const auto& e : fs::directory_iterator(ck + "/dumps"))
          if (e.path().extension() == ".h5") fs::copy_file(e.path(), tmp + "/dumps/" + e.path().filename().string());
      }
      std::vector<std::string> vtps;
      for (const auto& e : fs::directory_iterator(ck))
        if (e.path().extension() == ".vtp") vtps.push_back(e.path().filename().string());
      std::sort(vtps.begin(), vtps.end());
      std::string pvd = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
      for (std::size_t k = 0; k < vtps.size(); ++k) {
        fs::copy_file(ck + "/" + vtps[k], tmp + "/" + vtps[k]);
        const double t = k < state.vtp_times.size() ? state.vtp_times[k] : 0.0;
        pvd += "<DataSet timestep=\"" + std::to_string(t) + "\" file=\"" + vtps[k] + "\"/>\n";
      }
      pvd += "<DataSet timestep=\"" + std::to_string(c.sim.time()) + "\" file=\"particles_final.vtp\"/>\n</Collection>\n</VTKFile>\n";
      write_text_file(tmp + "/particles.pvd", pvd);
    });
  } catch (...) {
    // nothing to resume without a state: the checkpoint folder goes; with one it stays
    std::error_code ec;
    if (!fs::exists(ck + "/state.bin")) fs::remove_all(ck, ec);
    else std::fprintf(stderr, "note: the state of the run is kept in %s: --resume continues it, --overwrite starts afresh\n", ck.c_str());
    throw;
  }
  fs::remove_all(ck);
  std::printf("results: %s/{results.h5, summary.json, particles_final.vtp, particles.pvd%s}\n", dir.c_str(),
              c.output.dump_interval > 0 ? ", dumps/" : "");
  if (stop_reason == kEquilibriumNotReached) {
    const EquilibriumMeasures q = c.sim.equilibrium();
    std::fprintf(stderr, "warning: %s: simulation.stop_at_equilibrium = %g was not met within simulation.duration = %g s "
                 "(unbalanced / contact force at the end: max %.3e, mean %.3e; summary.json status \"incomplete\"): the "
                 "results are of an unsettled state; a longer duration lets it settle\n",
                 c.file.c_str(), c.stop_at_equilibrium, c.duration, q.max_ratio(), q.mean_ratio());
  }
  if (const EnergyLedger e = c.sim.energy(); !ledger_closes(e))
    std::fprintf(stderr, "warning: %s: the energy ledger does not close: residual %.3g %% of the input (more than %.0f %%; "
                 "summary.json energy_J.ledger_closes = false): the time step does not resolve the run's velocities or "
                 "stiffnesses; lower time_step (or time_step_safety), or raise steps_per_impact\n",
                 c.file.c_str(), 100 * e.relative_error(), 100 * kLedgerTolerance);
  if (stop_reason.rfind("failed", 0) == 0)
    throw RunFailed(c.file + ": the run " + stop_reason + "; the results up to that sample are in " + dir +
                    " (summary.json status \"failed\")");
  return dir;
}

}  // namespace crushlab
