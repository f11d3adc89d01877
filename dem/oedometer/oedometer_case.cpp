#include "oedometer/oedometer_case.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "io/case_error.hpp"
#include "contact/law_keywords.hpp"
#include "io/checked_table.hpp"
#include "io/key_table.hpp"
#include "io/packing_file.hpp"
#include "io/record_reader.hpp"
#include "engine/simulation.hpp"
#include "engine/time_step_policy.hpp"
#include "setup/run_length.hpp"
#include "setup/shared_keys.hpp"

namespace crushlab {
namespace fs = std::filesystem;

namespace {
using C = OedometerCase;
using G = OedometerGrainKind;

// Every key of an oedometer case, once (the reader below walks them; oedometer_case_keys() documents
// them): the case's own keys before and after [[grain]], and the keys of one [[grain]].
const Keys<C>& head_keys() {
  static const Keys<C> keys = concat<C>({
      {name_key<C>(&C::name, "specimen name; default output folder results/<name>"),
       number("box.side", &C::side, positive(), "16e-3", "side of the square base [m] (report §4: 16 mm)", "(0, inf), >= the largest grain"),
       number("box.side_wall_friction", &C::side_wall_friction, non_negative(), "0", "μ of the four side walls (report: 0)"),
       number("box.base_friction", &C::base_friction, non_negative(), "0", "μ of the base platen (report: 0)"),
       number("box.top_friction", &C::top_friction, non_negative(), "0", "μ of the top platen (report: 0)"),
       choice("box.wall_contact", &C::wall_contact, wall_law_keywords(), "rigid_hertz",
              std::string("ball-wall (side walls and platens) contact law: ") + kWallLawMeaning)},
      nest(&C::material, elastic_material_keys("material.", "required",
                                               "ball-ball Coulomb μ of the micrograins (report: 0.55; 'friction' series 0.4 / 0.3 / 0.2 / 0.0)")),
      nest(&C::bond, bond_property_keys("bond.")),
  });
  return keys;
}
const Keys<G>& grain_keys() {
  static const Keys<G> keys = concat<G>({
      {documented<G>({"grain[].path", "string", "required", "a grain file", "a macrograin from `crushlab generate` (relative to the case file)"}),
       integer("grain[].count", &G::count, 1, 100000, "required",
               "how many of it (report Table 13: dense 196 / 70 / 12 of 2 / 3 / 4 mm, loose 40 / 70 / 12)")},
      nest(&G::variation, bond_variation_keys("grain[].bond_variation.")),
  });
  return keys;
}
const Keys<C>& tail_keys() {
  static const Keys<C> keys = concat<C>({
      {number("sedimentation.gravity", &C::gravity, positive(), "9.81", "g [m/s²], along −z"),
       number("sedimentation.local_damping", &C::sedimentation_local_damping, left_closed(0.0, 1.0), "0.7",
              "local damping during sedimentation (report: PFC's default 0.7)"),
       number("sedimentation.damping_ratio", &C::sedimentation_damping_ratio, closed(0.0, 1.0), "0.9",
              "viscous contact damping, normal and shear, fraction of critical (report: 0.9)"),
       number("sedimentation.equilibrium_ratio", &C::equilibrium_ratio, open(0.0, 1.0), "1e-4",
              "equilibrium when the max or the mean unbalanced / contact force ratio is below this (report §4.1: 1e-4) ..."),
       integer("sedimentation.confirm_steps", &C::confirm_steps, 0, 1'000'000'000, "2000",
               "... and still below it at every check during this many further steps (the report's unstable-state trap: a state passing through zero acceleration is not taken for equilibrium)"),
       integer("sedimentation.check_interval", &C::check_interval, 1, 1'000'000'000, "200", "steps between equilibrium checks"),
       number("sedimentation.max_time", &C::sedimentation_max_time, positive(), "2",
              "simulated time limit of the sedimentation [s] (an error when reached)"),
       documented<C>({"sedimentation.time_step", "number or \"auto\"", "\"auto\"", "(0, inf)",
                      "\"auto\": safety 0.5 x the stable step of the grains as rigid clumps on Hertzian contacts (as the crushing drop)"},
                     [](CheckedTable& t, const std::string& k, C& c) {
                       if (const toml::node* n = t.raw(k); n && !is_auto(n)) c.sedimentation_time_step = t.number(k, positive());
                     }),
       documented<C>({"top_up.path", "string", "none", "a grain file",
                      "optional: grains added at the lowest free places on the surface after sedimentation, then settled again (the report filled the corner voids of the dense specimen with 2 mm grains)"}),
       integer("top_up.count", &C::top_up_count, 0, 100000, "0", "how many")},
      nest(&C::top_up_variation, bond_variation_keys("top_up.bond_variation.")),
      {number("compression.platen_velocity", &C::platen_velocity, positive(), "8e-3",
              "top platen speed in the loading substep [m/s] (report Table 14: 8 mm/s)"),
       number("compression.loading_time", &C::loading_time, positive(), "0.02", "loading substep [s] (report: 0.02 s = 0.16 mm)"),
       number("compression.rest_time", &C::rest_time, non_negative(), "0.002", "equilibration substep at rest [s] (report: 0.002 s)"),
       number("compression.final_height_ratio", &C::final_height_ratio, open(0.0, 1.0), "0.375",
              "stop when the height is this times h0 (report: 0.375)"),
       number("compression.local_damping", &C::compression_local_damping, left_closed(0.0, 1.0), "0.7",
              "local damping during compression (PFC's default, kept by the report)"),
       number("compression.damping_ratio", &C::compression_damping_ratio, closed(0.0, 1.0), "0",
              "viscous contact damping during compression (report: 0; the 'cd' case 0.5)"),
       documented<C>({"compression.time_step", "number or \"auto\"", "1e-6", "(0, inf)",
                      "time step [s] (report: 1e-6 reference, 1e-7 'small timestep'); \"auto\": 0.8 x the stability bound (docs/physics.md §3), no scaling"},
                     [](CheckedTable& t, const std::string& k, C& c) { c.time_step = is_auto(t.raw(k)) ? 0.0 : t.number(k, positive(), 1e-6); }),
       documented<C>({"compression.inertia_scaling", "bool", "true", "not with time_step = \"auto\"",
                      "scale each micrograin's inertial mass and moment of inertia by the smallest factor that makes it stable at time_step (gravity keeps the true mass); the factors are recorded"},
                     [](CheckedTable& t, const std::string& k, C& c) {
                       c.inertia_scaling = t.boolean(k, c.time_step > 0);
                       if (c.time_step == 0 && c.inertia_scaling) t.fail(k, "needs a fixed time_step (with \"auto\" nothing is scaled)");
                     }),
       number("compression.scaling_safety", &C::scaling_safety, right_closed(0.0, 1.0), "0.5",
              "the scaled critical step of every ball is at least time_step / scaling_safety"),
       integer("compression.scaling_interval", &C::scaling_interval, 1, 1'000'000'000, "100",
               "steps between updates of the scaling factors (the contacts stiffen under load)"),
       integer("compression.max_load_steps", &C::max_load_steps, 1, 100000, "1000",
               "an error when the final height is not reached after this many load steps"),
       integer("series.seed", &C::seed, 0, 1L << 62, "required", "seed of the grid assignment, the rotations and the bond variations"),
       output_directory_key<C>(&C::output_directory, &C::name, "results/<name>", "results folder (never replaced without --overwrite)"),
       integer("output.record_interval", &C::record_interval, 1, 1'000'000'000, "1000", "steps between records (report: 1000 cycles)"),
       integer("output.vtp_every", &C::vtp_every, 0, 100000, "10", "ParaView snapshot every N load steps (0: only the first and the last)"),
       flag("output.plots", &C::plots, "true", "write the SVG compression curves"),
       number("output.checkpoint_minutes", &C::checkpoint_minutes, non_negative(), "10",
              "wall-clock minutes between checkpoints during sedimentation and settling (<dir>.checkpoint/state.bin; --resume continues bit-identically); a checkpoint after every load step regardless; 0: none while settling")},
  });
  return keys;
}
}  // namespace

const KeySchema& oedometer_case_keys() {
  static const KeySchema schema("oedometer", join({docs(head_keys()), docs(grain_keys()), docs(tail_keys())}));
  return schema;
}

namespace {

// A grain file with its diameter, relative to the case file.
void read_grain_kind(CheckedTable& t, const std::string& case_path, std::string& file, GrainGeometry& g, double& D) {
  fs::path f = t.string("path");
  if (f.is_relative()) f = fs::path(case_path).parent_path() / f;
  try {
    g = read_grain_file(f.string());
  } catch (const CaseError& e) {
    t.fail("path", e.what());
  }
  if (g.bonds.empty()) t.fail("path", f.string() + " holds no bonds: not a macrograin");
  if (g.cylinder) t.fail("path", f.string() + " is a cylinder specimen (metadata shape = cylinder, for crushlab calibrate), not a macrograin");
  if (!(g.diameter > 0)) t.fail("path", f.string() + ": metadata 'diameter_m' missing (the grain's D_macro)");
  file = f.string();
  D = g.diameter;
}

// The grid's cells are cubes of the grain's true size, 2 max(|x_i| + r_i) (its balls reach beyond
// the nominal D_macro): the base must hold at least one, and at most 10,000 per row.
void check_fits_the_box(CheckedTable& t, const GrainGeometry& g, double side) {
  double reach = 0;
  for (std::size_t i = 0; i < g.radii.size(); ++i) reach = std::max(reach, norm(g.centres[i]) + g.radii[i]);
  char b[200];
  if (2 * reach > side) {
    std::snprintf(b, sizeof b, "the grain is %.6g m across (its balls' reach; D_macro %.6g m), more than box.side = %.6g m", 2 * reach,
                  g.diameter, side);
    t.fail("path", b);
  }
  if (side / (2 * reach) > 1e4) {
    std::snprintf(b, sizeof b, "box.side = %.6g m holds %.3g grains of %.6g m per row (allowed: at most 10,000)", side, side / (2 * reach),
                  2 * reach);
    t.fail("path", b);
  }
}

// The upper bound of an automatic compression step: kRayleighFraction x the Rayleigh step of the
// smallest micrograin, as the engine computes it (time_step_policy.hpp).
double largest_automatic_step(const Material& m, double r_min) {
  Simulation one;
  one.materials = {m};
  one.particles.add_sphere({}, r_min, m.density, 0);
  one.set_time_step(1.0, "provisional: the check initializes one grain");
  one.initialize();
  return kRayleighFraction * one.critical_time_step().rayleigh;
}

// Issue 30: the phases of the run must be able to end, estimated from the case alone (run_length.hpp).
//  - sedimentation: a fixed time_step above the clumps' stable step is refused (it blew up); at
//    most max_time / dt steps;
//  - compression: a load step's loading and rest substeps run round(duration / dt) steps with a
//    fixed step (at least one each); the platen travels at least (1 - final_height_ratio) x the
//    solid height V_s / A (h0 >= V_s / A: no specimen is denser than solid), which bounds from
//    below the loading steps (at the largest step the run can take) and the load steps.
void check_run_length(const OedometerCase& c) {
  const auto g = short_number;
  const OedometerStepPlan plan = plan_oedometer_steps(c);
  const double dt_stable = plan.stable_sedimentation_step;
  const std::string& f = c.file;
  if (c.sedimentation_time_step > dt_stable)
    throw CaseError(f + ": sedimentation.time_step = " + g(c.sedimentation_time_step) + " s exceeds the stable step " +
                    g(dt_stable) + " s of the grains as rigid clumps on Hertzian contacts (\"auto\" takes half of it): lower it " +
                    "or use time_step = \"auto\"");
  const double dt_sed = plan.sedimentation_step;
  check_run_steps(f, "sedimentation.max_time = " + g(c.sedimentation_max_time) + " s", c.sedimentation_max_time / dt_sed,
                  dt_sed, "", "max_time <= " + g(kMaxRunSteps * dt_sed) + " s");
  const bool fixed = c.time_step > 0;
  const double dt = plan.largest_compression_step;
  const std::string dt_what = fixed ? "(compression.time_step)" : "(the largest automatic compression.time_step)";
  if (fixed) {
    check_at_least_one_step(f, "compression.loading_time", c.loading_time, dt, "compression.time_step");
    if (c.rest_time > 0) check_at_least_one_step(f, "compression.rest_time", c.rest_time, dt, "compression.time_step", ", or 0");
  }
  check_run_steps(f, "compression.loading_time = " + g(c.loading_time) + " s", c.loading_time / dt, dt,
                  dt_what + " per load step", "loading_time <= " + g(kMaxRunSteps * dt) + " s");
  check_run_steps(f, "compression.rest_time = " + g(c.rest_time) + " s", c.rest_time / dt, dt, dt_what + " per load step",
                  "rest_time <= " + g(kMaxRunSteps * dt) + " s");
  const double travel = (1 - c.final_height_ratio) * plan.solid_height;
  check_run_steps(f, "compression.platen_velocity = " + g(c.platen_velocity) + " m/s", travel / (c.platen_velocity * dt), dt,
                  dt_what + " to travel at least (1 - final_height_ratio) x the solid height = " + g(travel) + " m",
                  "platen_velocity >= " + g(travel / (kMaxRunSteps * dt)) + " m/s");
  const double load_steps = travel / (c.platen_velocity * c.loading_time);
  if (!(load_steps <= c.max_load_steps))
    throw CaseError(f + ": compression.platen_velocity x loading_time = " + g(c.platen_velocity * c.loading_time) +
                    " m per load step needs at least " + g(load_steps) + " load steps to travel (1 - final_height_ratio) x " +
                    "the solid height = " + g(travel) + " m, more than compression.max_load_steps = " +
                    std::to_string(c.max_load_steps) + " (platen_velocity x loading_time >= " +
                    g(travel / c.max_load_steps) + " m, or more max_load_steps)");
}

}  // namespace

double specimen_micrograins(const OedometerCase& c) {
  double n = 0;
  for_each_grain_kind(c, [&](const GrainGeometry& g, long count) { n += double(count) * double(g.radii.size()); });
  return n;
}

OedometerStepPlan plan_oedometer_steps(const OedometerCase& c) {
  OedometerStepPlan plan;
  double v_solid = 0, r_min = 1e300, dt_stable = 1e300;
  auto kind = [&](const GrainGeometry& grain, long count) {
    double M = 0, r_max = 0;
    for (double r : grain.radii) {
      M += c.material.density * 4.0 / 3.0 * M_PI * r * r * r;
      r_max = std::max(r_max, r);
      r_min = std::min(r_min, r);
    }
    v_solid += count * M / c.material.density;
    dt_stable = std::min(dt_stable, clump_time_step(c.material, M, r_max, c.gravity, 1.0));
  };
  for_each_grain_kind(c, kind);
  plan.stable_sedimentation_step = dt_stable;
  plan.sedimentation_step = c.sedimentation_time_step > 0 ? c.sedimentation_time_step : 0.5 * dt_stable;
  plan.largest_compression_step = c.time_step > 0 ? c.time_step : largest_automatic_step(c.material, r_min);
  plan.solid_height = v_solid / (c.side * c.side);
  return plan;
}

double estimated_automatic_step(const OedometerCase& c) {
  double dt = 1e300;
  for_each_grain_kind(c, [&](const GrainGeometry& g, long) {
    Simulation one;
    one.materials = {c.material};
    for (std::size_t i = 0; i < g.radii.size(); ++i) one.particles.add_sphere(g.centres[i], g.radii[i], c.material.density, 0);
    BondStore bonds;
    for (const auto& [i, j] : g.bonds) bonds.add(one.particles, i, j, c.bond);
    one.bonds.append(bonds, 0);
    one.set_time_step(1.0, "provisional: the cost estimate initializes one grain");
    one.initialize();
    const TimeStepEstimate est = apply_time_step_policy(one, TimeStepPolicy{}, "compression.time_step");
    if (std::isfinite(est.critical)) dt = std::min(dt, one.time_step());
  });
  // no spring in any grain (no bond): the step's upper bound from the smallest micrograin
  return dt < 1e300 ? dt : plan_oedometer_steps(c).largest_compression_step;
}

OedometerCase read_oedometer_case(const std::string& path, const CaseOverrides& overrides) {
  OedometerCase c;
  CaseFile<OedometerCase> f(c, path, oedometer_case_keys(), head_keys(), overrides);
  CheckedTable& top = f.top;

  read_table(top, "box", head_keys(), c);

  read_micrograin_tables(top, c.material, c.bond);

  for (CheckedTable& gt : top.array_of_tables("grain")) {
    OedometerGrainKind k;
    read_grain_kind(gt, path, k.file, k.grain, k.diameter);
    read_keys(gt, grain_keys(), k);
    if (auto vt = gt.table("bond_variation")) {
      k.variation = read_bond_variation(*vt);
      vt->finish();
    }
    gt.finish();
    check_fits_the_box(gt, k.grain, c.side);
    c.grains.push_back(std::move(k));
  }
  if (c.grains.empty()) top.fail("", "no [[grain]] entries (at least one kind of grain with path and count)");

  read_table(top, "sedimentation", tail_keys(), c);

  if (auto tu = top.table("top_up")) {
    read_keys(*tu, tail_keys(), c);
    if (c.top_up_count > 0 || tu->has("path")) {
      read_grain_kind(*tu, path, c.top_up_file, c.top_up_grain, c.top_up_diameter);
      check_fits_the_box(*tu, c.top_up_grain, c.side);
    }
    if (auto vt = tu->table("bond_variation")) {
      c.top_up_variation = read_bond_variation(*vt);
      vt->finish();
    }
    tu->finish();
  }
  check_memory_estimate(path, specimen_micrograins(c), kBytesPerParticle, "micrograins");

  read_table(top, "compression", tail_keys(), c);
  read_table(top, "series", tail_keys(), c, "missing required table [series] (seed)");
  read_table(top, "output", tail_keys(), c);
  top.finish();
  check_run_length(c);
  return c;
}

}  // namespace crushlab
