#include "crush/crush_case.hpp"

#include <filesystem>

#include "crush/single_grain_crush.hpp"
#include "io/checked_table.hpp"
#include "setup/bond_variation.hpp"
#include "setup/shared_keys.hpp"

namespace crushlab {

const KeySchema& crush_case_keys() {
  static const KeySchema schema("crush", join({
    {{"name", "string", "file stem", "", "series name; default output folder results/<name>"},
     {"grain.path", "string", "required", "a grain file", "macrograin from `crushlab generate` (relative to the case file; its `diameter_m` is D_macro)"}},
    elastic_material_keys("material.", "required", "ball-ball Coulomb μ (report: 0.55)"),
    bond_property_keys("bond."),
    bond_variation_keys("bond_variation."),
    {{"drop.gravity", "number", "9.81", "(0, inf)", "g [m/s²], along −z"},
     {"drop.gap", "number", "1e-6", "[0, inf)", "initial gap between the lowest micrograin and the base [m]"},
     {"drop.local_damping", "number", "0.7", "[0, 1)", "local damping of the clump during the drop"},
     {"drop.max_time", "number", "0.5", "(0, inf)", "simulated time limit of the drop [s]"},
     {"drop.settle_speed", "number", "1e-4", "(0, inf)", "at rest: |v| + |ω| D/2 below this [m/s] …"},
     {"drop.settle_force_ratio", "number", "1e-3", "(0, inf)", "… and |F|/(Mg), |T|/(Mg D/2) below this"},
     {"compression.platen_velocity", "number", "required", "(0, inf)", "[m/s] (report: 10 / 7.5 / 5 mm/s for 4 / 3 / 2 mm)"},
     {"compression.max_strain", "number", "required", "(0, 0.9)", "platen displacement / D_macro at the end (report: 0.05; Fig. 20: 0.25)"},
     {"compression.local_damping", "number", "0.7", "[0, 1)", "during compression"},
     {"compression.platen_friction", "number", "0", "[0, inf)", "μ of the platens (and lateral walls)"},
     {"compression.platen_contact", "string", "\"rigid_hertz\"", "\"rigid_hertz\", \"pfc3d_3_1\"", "ball-platen contact law: the rigid plane F = 4/3 E/(1−ν²) √R U^(3/2) (textbook Hertz), or PFC3D 3.1's ball-ball law with the ball's properties and R̃ = R, F = 2G√(2R)/(3(1−ν)) U^(3/2) (report Eq. 8; 2.83x softer)"},
     {"compression.lateral_walls", "bool", "false", "", "§3.4.5: four fixed walls touching the grain"}},
    time_step_keys("compression.", "time_step_safety × critical estimate, re-checked every 1000 steps"),
    {{"compression.sample_strain", "number", "1e-4", "[max_strain/1e6, max_strain/10]", "strain between samples of the curves"},
     {"compression.stop_below_peak", "number", "0", "[0, 1 − min_drop]",
      "> 0: stop when the force, after the post-peak drop, is below this fraction of the peak and the validity judge sees a fracture on the record so far (at least `validity.min_broken` of the bonds broken by the loading at the end of the drop: not after an asperity loss, not after release breaks of depleted bonds), checked at the samples; the peak must lie at least 2 `sample_strain` after the start (not the first touch)"},
     {"validity.min_drop", "number", "0.5", "(0, 1)", "the force must fall to (1 − min_drop) × peak after it"},
     {"validity.min_broken", "number", "0.02", "[0, 1)", "broken-bond ratio needed at the end of the drop"},
     {"validity.min_break_jump", "number", "0.25", "[0, 1)", "share of that breakage between the peak and the end of the drop"},
     {"series.tests", "integer", "required", "[1, 100000]", "n"},
     {"series.seed", "integer", "required", "[0, 2^62]", "series seed (test i uses SplitMix64 of it and i)"},
     {"series.workers", "integer", "0", "[0, 256]", "worker threads; 0: all cores"},
     {"output.directory", "string", "results/<name>", "not empty", "results folder (never replaced without `--overwrite`)"},
     {"output.plots", "bool", "true", "", "write the SVG plots and the ParaView snapshot"}},
  }));
  return schema;
}

CrushCase read_crush_case(const std::string& path, const CaseOverrides& overrides) {
  CrushCase c;
  c.file = path;
  toml::table root = parse_case_file(path, &c.text, overrides);
  CheckedTable top(root, path, "", &crush_case_keys());
  c.name = top.string("name", std::filesystem::path(path).stem().string());
  CrushTestSpec& t = c.test;

  // [grain]
  auto gt = top.table("grain");
  if (!gt) top.fail("", "missing required table [grain] (path = \"<grain file>\")");
  std::filesystem::path gf = gt->string("path");
  if (gf.is_relative()) gf = std::filesystem::path(path).parent_path() / gf;
  try {
    t.grain = read_grain_file(gf.string());
  } catch (const CaseError& e) {
    gt->fail("path", e.what());
  }
  t.grain_file = gf.string();
  if (t.grain.bonds.empty()) gt->fail("path", gf.string() + " holds no bonds: not a macrograin");
  if (!(t.grain.diameter > 0)) gt->fail("path", gf.string() + ": metadata 'diameter_m' missing (the grain's D_macro)");
  if (t.grain.cylinder) gt->fail("path", gf.string() + " is a cylinder specimen (metadata shape = cylinder, for crushlab calibrate), not a macrograin");
  t.grain_diameter = t.grain.diameter;
  gt->finish();

  // [material]: micrograins, [bond]: reference parallel bonds (report Table 3)
  read_micrograin_tables(top, t.material, t.bond);

  // [bond_variation] (optional)
  if (auto vt = top.table("bond_variation")) {
    t.variation = read_bond_variation(*vt);
    vt->finish();
  }

  // [drop] (optional)
  if (auto dt = top.table("drop")) {
    t.gravity = dt->number("gravity", positive(), t.gravity);
    t.drop_gap = dt->number("gap", non_negative(), t.drop_gap);
    t.drop_damping = dt->number("local_damping", left_closed(0.0, 1.0), t.drop_damping);
    t.drop_max_time = dt->number("max_time", positive(), t.drop_max_time);
    t.settle_speed = dt->number("settle_speed", positive(), t.settle_speed);
    t.settle_force_ratio = dt->number("settle_force_ratio", positive(), t.settle_force_ratio);
    dt->finish();
  }

  // [compression]
  auto ct = top.table("compression");
  if (!ct) top.fail("", "missing required table [compression] (platen_velocity, max_strain)");
  t.platen_velocity = ct->number("platen_velocity", positive());
  t.max_strain = ct->number("max_strain", open(0.0, 0.9));
  t.local_damping = ct->number("local_damping", left_closed(0.0, 1.0), t.local_damping);
  t.platen_friction = ct->number("platen_friction", non_negative(), 0.0);
  t.platen_contact = ct->string("platen_contact", "rigid_hertz", {"rigid_hertz", "pfc3d_3_1"}) == "rigid_hertz"
                         ? WallLaw::kRigidHertz
                         : WallLaw::kPfc31;
  t.lateral_walls = ct->boolean("lateral_walls", false);
  t.time_step = read_time_step_policy(*ct);
  t.sample_strain = ct->number("sample_strain", open(0.0, 0.1), t.sample_strain);
  if (t.sample_strain > t.max_strain / 10)
    ct->fail("sample_strain", "must be at most max_strain / 10 (a curve needs points)");
  if (t.sample_strain < t.max_strain / 1e6)
    ct->fail("sample_strain", "must be at least max_strain / 1e6 (a record of more than a million samples per test)");
  t.stop_below_peak = ct->number("stop_below_peak", left_closed(0.0, 1.0), 0.0);
  ct->finish();

  // [validity] (optional)
  if (auto vt = top.table("validity")) {
    t.min_drop = vt->number("min_drop", open(0.0, 1.0), t.min_drop);
    t.min_broken = vt->number("min_broken", left_closed(0.0, 1.0), t.min_broken);
    t.min_break_jump = vt->number("min_break_jump", left_closed(0.0, 1.0), t.min_break_jump);
    vt->finish();
  }
  if (t.stop_below_peak > 0 && t.stop_below_peak > 1.0 - t.min_drop)
    top.fail("compression.stop_below_peak", "must not exceed 1 - validity.min_drop (the drop must be seen)");

  // [series]
  auto st = top.table("series");
  if (!st) top.fail("", "missing required table [series] (tests, seed)");
  c.tests = st->integer("tests", 1, 100000);
  c.seed = static_cast<std::uint64_t>(st->integer("seed", 0, (1L << 62)));
  c.workers = static_cast<int>(st->integer("workers", 0, 256, 0));
  st->finish();

  read_output_table(top, c.name, c.output_directory, c.plots);  // [output] (optional)
  top.finish();
  check_crushing_test_length(t, c.seed, path);  // a test that cannot end is refused before it starts
  return c;
}

}  // namespace crushlab
