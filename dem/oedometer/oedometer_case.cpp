#include "oedometer/oedometer_case.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "io/case_error.hpp"
#include "io/checked_table.hpp"
#include "io/packing_file.hpp"
#include "io/record_reader.hpp"
#include "engine/simulation.hpp"
#include "engine/time_step_policy.hpp"
#include "setup/run_length.hpp"
#include "setup/shared_keys.hpp"

namespace crushlab {
namespace fs = std::filesystem;

const KeySchema& oedometer_case_keys() {
  static const KeySchema schema("oedometer", join({
    {{"name", "string", "file stem", "", "specimen name; default output folder results/<name>"},
     {"box.side", "number", "16e-3", "(0, inf), >= the largest grain", "side of the square base [m] (report §4: 16 mm)"},
     {"box.side_wall_friction", "number", "0", "[0, inf)", "μ of the four side walls (report: 0)"},
     {"box.base_friction", "number", "0", "[0, inf)", "μ of the base platen (report: 0)"},
     {"box.top_friction", "number", "0", "[0, inf)", "μ of the top platen (report: 0)"},
     {"box.wall_contact", "string", "\"rigid_hertz\"", "\"rigid_hertz\", \"pfc3d_3_1\"", "ball-wall (side walls and platens) contact law: the rigid plane F = 4/3 E/(1−ν²) √R U^(3/2) (textbook Hertz), or PFC3D 3.1's ball-ball law with the ball's properties and R̃ = R, F = 2G√(2R)/(3(1−ν)) U^(3/2) (report Eq. 8; 2.83x softer)"}},
    elastic_material_keys("material.", "required", "ball-ball Coulomb μ of the micrograins (report: 0.55; 'friction' series 0.4 / 0.3 / 0.2 / 0.0)"),
    bond_property_keys("bond."),
    {{"grain[].path", "string", "required", "a grain file", "a macrograin from `crushlab generate` (relative to the case file)"},
     {"grain[].count", "integer", "required", "[1, 100000]", "how many of it (report Table 13: dense 196 / 70 / 12 of 2 / 3 / 4 mm, loose 40 / 70 / 12)"}},
    bond_variation_keys("grain[].bond_variation."),
    {{"sedimentation.gravity", "number", "9.81", "(0, inf)", "g [m/s²], along −z"},
     {"sedimentation.local_damping", "number", "0.7", "[0, 1)", "local damping during sedimentation (report: PFC's default 0.7)"},
     {"sedimentation.damping_ratio", "number", "0.9", "[0, 1]", "viscous contact damping, normal and shear, fraction of critical (report: 0.9)"},
     {"sedimentation.equilibrium_ratio", "number", "1e-4", "(0, 1)", "equilibrium when the max or the mean unbalanced / contact force ratio is below this (report §4.1: 1e-4) ..."},
     {"sedimentation.confirm_steps", "integer", "2000", "[0, 1e9]", "... and still below it at every check during this many further steps (the report's unstable-state trap: a state passing through zero acceleration is not taken for equilibrium)"},
     {"sedimentation.check_interval", "integer", "200", "[1, 1e9]", "steps between equilibrium checks"},
     {"sedimentation.max_time", "number", "2", "(0, inf)", "simulated time limit of the sedimentation [s] (an error when reached)"},
     {"sedimentation.time_step", "number or \"auto\"", "\"auto\"", "(0, inf)", "\"auto\": safety 0.5 x the stable step of the grains as rigid clumps on Hertzian contacts (as the crushing drop)"},
     {"top_up.path", "string", "none", "a grain file", "optional: grains added at the lowest free places on the surface after sedimentation, then settled again (the report filled the corner voids of the dense specimen with 2 mm grains)"},
     {"top_up.count", "integer", "0", "[0, 100000]", "how many"}},
    bond_variation_keys("top_up.bond_variation."),
    {{"compression.platen_velocity", "number", "8e-3", "(0, inf)", "top platen speed in the loading substep [m/s] (report Table 14: 8 mm/s)"},
     {"compression.loading_time", "number", "0.02", "(0, inf)", "loading substep [s] (report: 0.02 s = 0.16 mm)"},
     {"compression.rest_time", "number", "0.002", "[0, inf)", "equilibration substep at rest [s] (report: 0.002 s)"},
     {"compression.final_height_ratio", "number", "0.375", "(0, 1)", "stop when the height is this times h0 (report: 0.375)"},
     {"compression.local_damping", "number", "0.7", "[0, 1)", "local damping during compression (PFC's default, kept by the report)"},
     {"compression.damping_ratio", "number", "0", "[0, 1]", "viscous contact damping during compression (report: 0; the 'cd' case 0.5)"},
     {"compression.time_step", "number or \"auto\"", "1e-6", "(0, inf)", "time step [s] (report: 1e-6 reference, 1e-7 'small timestep'); \"auto\": 0.8 x the stability bound (docs/physics.md §3), no scaling"},
     {"compression.inertia_scaling", "bool", "true", "not with time_step = \"auto\"", "scale each micrograin's inertial mass and moment of inertia by the smallest factor that makes it stable at time_step (gravity keeps the true mass); the factors are recorded"},
     {"compression.scaling_safety", "number", "0.5", "(0, 1]", "the scaled critical step of every ball is at least time_step / scaling_safety"},
     {"compression.scaling_interval", "integer", "100", "[1, 1e9]", "steps between updates of the scaling factors (the contacts stiffen under load)"},
     {"compression.max_load_steps", "integer", "1000", "[1, 100000]", "an error when the final height is not reached after this many load steps"},
     {"series.seed", "integer", "required", "[0, 2^62]", "seed of the grid assignment, the rotations and the bond variations"},
     {"output.directory", "string", "results/<name>", "not empty", "results folder (never replaced without --overwrite)"},
     {"output.record_interval", "integer", "1000", "[1, 1e9]", "steps between records (report: 1000 cycles)"},
     {"output.vtp_every", "integer", "10", "[0, 100000]", "ParaView snapshot every N load steps (0: only the first and the last)"},
     {"output.plots", "bool", "true", "", "write the SVG compression curves"},
     {"output.checkpoint_minutes", "number", "10", "[0, inf)", "wall-clock minutes between checkpoints during sedimentation and settling (<dir>.checkpoint/state.bin; --resume continues bit-identically); a checkpoint after every load step regardless; 0: none while settling"}},
  }));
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
  for (const OedometerGrainKind& k : c.grains) kind(k.grain, k.count);
  if (c.top_up_count > 0) kind(c.top_up_grain, c.top_up_count);
  const std::string& f = c.file;
  if (c.sedimentation_time_step > dt_stable)
    throw CaseError(f + ": sedimentation.time_step = " + g(c.sedimentation_time_step) + " s exceeds the stable step " +
                    g(dt_stable) + " s of the grains as rigid clumps on Hertzian contacts (\"auto\" takes half of it): lower it " +
                    "or use time_step = \"auto\"");
  const double dt_sed = c.sedimentation_time_step > 0 ? c.sedimentation_time_step : 0.5 * dt_stable;
  check_run_steps(f, "sedimentation.max_time = " + g(c.sedimentation_max_time) + " s", c.sedimentation_max_time / dt_sed,
                  dt_sed, "", "max_time <= " + g(kMaxRunSteps * dt_sed) + " s");
  const bool fixed = c.time_step > 0;
  const double dt = fixed ? c.time_step : largest_automatic_step(c.material, r_min);
  const std::string dt_what = fixed ? "(compression.time_step)" : "(the largest automatic compression.time_step)";
  if (fixed) {
    check_at_least_one_step(f, "compression.loading_time", c.loading_time, dt, "compression.time_step");
    if (c.rest_time > 0) check_at_least_one_step(f, "compression.rest_time", c.rest_time, dt, "compression.time_step", ", or 0");
  }
  check_run_steps(f, "compression.loading_time = " + g(c.loading_time) + " s", c.loading_time / dt, dt,
                  dt_what + " per load step", "loading_time <= " + g(kMaxRunSteps * dt) + " s");
  check_run_steps(f, "compression.rest_time = " + g(c.rest_time) + " s", c.rest_time / dt, dt, dt_what + " per load step",
                  "rest_time <= " + g(kMaxRunSteps * dt) + " s");
  const double travel = (1 - c.final_height_ratio) * v_solid / (c.side * c.side);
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

OedometerCase read_oedometer_case(const std::string& path, const CaseOverrides& overrides) {
  OedometerCase c;
  c.file = path;
  toml::table root = parse_case_file(path, &c.text, overrides);
  CheckedTable top(root, path, "", &oedometer_case_keys());
  c.name = top.string("name", fs::path(path).stem().string());
  toml::table empty;
  auto section = [&](const char* key) {
    auto t = top.table(key);
    return t ? *t : CheckedTable(empty, path, key, &oedometer_case_keys());
  };

  CheckedTable box = section("box");
  c.side = box.number("side", positive(), 16e-3);
  c.side_wall_friction = box.number("side_wall_friction", non_negative(), 0.0);
  c.base_friction = box.number("base_friction", non_negative(), 0.0);
  c.top_friction = box.number("top_friction", non_negative(), 0.0);
  c.wall_contact = box.string("wall_contact", "rigid_hertz", {"rigid_hertz", "pfc3d_3_1"}) == "rigid_hertz" ? WallLaw::kRigidHertz
                                                                                                          : WallLaw::kPfc31;
  box.finish();

  read_micrograin_tables(top, c.material, c.bond);

  double largest = 0, micrograins = 0;
  for (CheckedTable& gt : top.array_of_tables("grain")) {
    OedometerGrainKind k;
    read_grain_kind(gt, path, k.file, k.grain, k.diameter);
    k.count = gt.integer("count", 1, 100000);
    if (auto vt = gt.table("bond_variation")) {
      k.variation = read_bond_variation(*vt);
      vt->finish();
    }
    gt.finish();
    check_fits_the_box(gt, k.grain, c.side);
    largest = std::max(largest, k.diameter);
    micrograins += double(k.count) * k.grain.radii.size();
    c.grains.push_back(std::move(k));
  }
  if (c.grains.empty()) top.fail("", "no [[grain]] entries (at least one kind of grain with path and count)");

  CheckedTable sed = section("sedimentation");
  c.gravity = sed.number("gravity", positive(), 9.81);
  c.sedimentation_local_damping = sed.number("local_damping", left_closed(0.0, 1.0), 0.7);
  c.sedimentation_damping_ratio = sed.number("damping_ratio", closed(0.0, 1.0), 0.9);
  c.equilibrium_ratio = sed.number("equilibrium_ratio", open(0.0, 1.0), 1e-4);
  c.confirm_steps = sed.integer("confirm_steps", 0, 1'000'000'000, 2000);
  c.check_interval = sed.integer("check_interval", 1, 1'000'000'000, 200);
  c.sedimentation_max_time = sed.number("max_time", positive(), 2.0);
  if (const toml::node* n = sed.raw("time_step"); n && !(n->is_string() && *n->value<std::string>() == "auto"))
    c.sedimentation_time_step = sed.number("time_step", positive());
  sed.finish();

  if (auto tu = top.table("top_up")) {
    c.top_up_count = tu->integer("count", 0, 100000, 0);
    if (c.top_up_count > 0 || tu->has("path")) {
      read_grain_kind(*tu, path, c.top_up_file, c.top_up_grain, c.top_up_diameter);
      check_fits_the_box(*tu, c.top_up_grain, c.side);
    }
    if (auto vt = tu->table("bond_variation")) {
      c.top_up_variation = read_bond_variation(*vt);
      vt->finish();
    }
    tu->finish();
    micrograins += double(c.top_up_count) * c.top_up_grain.radii.size();
  }
  check_memory_estimate(path, micrograins, kBytesPerParticle, "micrograins");

  CheckedTable cp = section("compression");
  c.platen_velocity = cp.number("platen_velocity", positive(), 8e-3);
  c.loading_time = cp.number("loading_time", positive(), 0.02);
  c.rest_time = cp.number("rest_time", non_negative(), 0.002);
  c.final_height_ratio = cp.number("final_height_ratio", open(0.0, 1.0), 0.375);
  c.compression_local_damping = cp.number("local_damping", left_closed(0.0, 1.0), 0.7);
  c.compression_damping_ratio = cp.number("damping_ratio", closed(0.0, 1.0), 0.0);
  bool automatic = false;
  if (const toml::node* n = cp.raw("time_step"); n && n->is_string() && *n->value<std::string>() == "auto") {
    automatic = true;
    c.time_step = 0.0;
  } else {
    c.time_step = cp.number("time_step", positive(), 1e-6);
  }
  c.inertia_scaling = cp.boolean("inertia_scaling", !automatic);
  if (automatic && c.inertia_scaling) cp.fail("inertia_scaling", "needs a fixed time_step (with \"auto\" nothing is scaled)");
  c.scaling_safety = cp.number("scaling_safety", right_closed(0.0, 1.0), 0.5);
  c.scaling_interval = cp.integer("scaling_interval", 1, 1'000'000'000, 100);
  c.max_load_steps = cp.integer("max_load_steps", 1, 100000, 1000);
  cp.finish();

  auto st = top.table("series");
  if (!st) top.fail("", "missing required table [series] (seed)");
  c.seed = static_cast<std::uint64_t>(st->integer("seed", 0, (1L << 62)));
  st->finish();

  CheckedTable out = section("output");
  c.output_directory = out.string("directory", "results/" + c.name);
  if (c.output_directory.empty()) out.fail("directory", "must not be empty");
  c.record_interval = out.integer("record_interval", 1, 1'000'000'000, 1000);
  c.checkpoint_minutes = out.number("checkpoint_minutes", non_negative(), 10.0);
  c.vtp_every = out.integer("vtp_every", 0, 100000, 10);
  c.plots = out.boolean("plots", true);
  out.finish();
  top.finish();
  check_run_length(c);
  return c;
}

}  // namespace crushlab
