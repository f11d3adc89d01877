#include "crush/crush_case.hpp"

#include <filesystem>

#include "crush/single_grain_crush.hpp"
#include "contact/law_keywords.hpp"
#include "io/checked_table.hpp"
#include "io/key_table.hpp"
#include "setup/bond_variation.hpp"
#include "setup/shared_keys.hpp"

namespace crushlab {

namespace {
const Keywords<InitialRotation>& initial_rotation_keywords() {
  static const Keywords<InitialRotation> k = {{"z_then_rotated_x", InitialRotation::kZThenRotatedX},
                                               {"uniform", InitialRotation::kUniform}};
  return k;
}

// Every key of a crushing case, once: the reader below walks it and crush_case_keys() documents it.
const Keys<CrushCase>& crush_keys() {
  using C = CrushCase;
  using T = CrushTestSpec;
  static const Keys<C> keys = concat<C>({
      {name_key<C>(&C::name, "series name; default output folder results/<name>"),
       documented<C>({"grain.path", "string", "required", "a grain file",
                      "macrograin from `crushlab generate` (relative to the case file; its `diameter_m` is D_macro)"})},
      nest(&C::test, concat<T>({
          nest(&T::material, elastic_material_keys("material.", "required", "ball-ball Coulomb μ (report: 0.55)")),
          nest(&T::bond, bond_property_keys("bond.")),
          nest(&T::variation, bond_variation_keys("bond_variation.")),
          {choice("drop.initial_rotation", &T::initial_rotation, initial_rotation_keywords(), "z_then_rotated_x",
                  "step 1's random rotation: the report's α0 about z then β0 about the rotated x axis, both uniform in "
                  "[-π, π] (its loading axes lie on one great circle of the grain, the y-z plane of the grain file), or "
                  "\"uniform\" (every orientation equally likely: α0, γ0 uniform, cos β0 uniform, R0 = Rz(α0) Rx(β0) Rz(γ0))"),
           number("drop.gravity", &T::gravity, positive(), "9.81", "g [m/s²], along −z"),
           number("drop.gap", &T::drop_gap, non_negative(), "1e-6", "initial gap between the lowest micrograin and the base [m]"),
           number("drop.local_damping", &T::drop_damping, left_closed(0.0, 1.0), "0.7", "local damping of the clump during the drop"),
           number("drop.max_time", &T::drop_max_time, positive(), "0.5", "simulated time limit of the drop [s]"),
           number("drop.settle_speed", &T::settle_speed, positive(), "1e-4", "at rest: |v| + |ω| D/2 below this [m/s] …"),
           number("drop.settle_force_ratio", &T::settle_force_ratio, positive(), "1e-3", "… and |F|/(Mg), |T|/(Mg D/2) below this"),
           number("compression.platen_velocity", &T::platen_velocity, positive(), "required",
                  "[m/s] (report: 10 / 7.5 / 5 mm/s for 4 / 3 / 2 mm)"),
           number("compression.max_strain", &T::max_strain, open(0.0, 0.9), "required",
                  "platen displacement / D_macro at the end (report: 0.05; Fig. 20: 0.25)"),
           number("compression.local_damping", &T::local_damping, left_closed(0.0, 1.0), "0.7", "during compression"),
           number("compression.platen_friction", &T::platen_friction, non_negative(), "0", "μ of the platens (and lateral walls)"),
           choice("compression.platen_contact", &T::platen_contact, wall_law_keywords(), "rigid_hertz",
                  std::string("ball-platen contact law: ") + kWallLawMeaning),
           flag("compression.lateral_walls", &T::lateral_walls, "false", "§3.4.5: four fixed walls touching the grain")},
          nest(&T::time_step, time_step_keys("compression.", "time_step_safety × critical estimate, re-checked every 1000 steps")),
          {number("compression.sample_strain", &T::sample_strain, open(0.0, 0.1), "1e-4", "strain between samples of the curves",
                  "[max_strain/1e6, max_strain/10]"),
           number("compression.stop_below_peak", &T::stop_below_peak, left_closed(0.0, 1.0), "0",
                  "> 0: stop when the force, after the post-peak drop, is below this fraction of the peak and the validity judge sees a fracture on the record so far (at least `validity.min_broken` of the bonds broken by the loading at the end of the drop: not after an asperity loss, not after release breaks of depleted bonds), checked at the samples; the peak must lie at least 2 `sample_strain` after the start (not the first touch)",
                  "[0, 1 − min_drop]"),
           number("validity.min_drop", &T::min_drop, open(0.0, 1.0), "0.5", "the force must fall to (1 − min_drop) × peak after it"),
           number("validity.min_broken", &T::min_broken, left_closed(0.0, 1.0), "0.02", "broken-bond ratio needed at the end of the drop"),
           number("validity.min_break_jump", &T::min_break_jump, left_closed(0.0, 1.0), "0.25",
                  "share of that breakage between the peak and the end of the drop")},
      })),
      {integer("series.tests", &C::tests, 1, 100000, "required", "n"),
       integer("series.seed", &C::seed, 0, 1L << 62, "required", "series seed (test i uses SplitMix64 of it and i)"),
       integer("series.workers", &C::workers, 0, 256, "0", "worker threads; 0: all cores"),
       documented<C>({"output.directory", "string", "results/<name>", "not empty", "results folder (never replaced without `--overwrite`)"}),
       documented<C>({"output.plots", "bool", "true", "", "write the SVG plots and the ParaView snapshot"}),
       documented<C>({"output.checkpoint_minutes", "number", "10", "[0, inf)",
                      "wall-clock minutes between checkpoints of a test in progress (<dir>.checkpoint/test_NNNN.in_progress; --resume continues it bit-identically, and may change this key); every finished test is checkpointed regardless; 0: none written within a test (one an earlier run left is still resumed)"})},
  });
  return keys;
}
}  // namespace

const KeySchema& crush_case_keys() { return case_schema("crush", crush_keys()); }

const std::vector<std::string>& crush_resume_limits() {
  static const std::vector<std::string> keys{"output.checkpoint_minutes"};
  return keys;
}

CrushCase read_crush_case(const std::string& path, const CaseOverrides& overrides) {
  CrushCase c;
  CaseFile<CrushCase> f(c, path, crush_case_keys(), crush_keys(), overrides);
  CheckedTable& top = f.top;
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

  if (auto vt = top.table("bond_variation")) {  // (optional)
    t.variation = read_bond_variation(*vt);
    vt->finish();
  }
  read_table(top, "drop", crush_keys(), c);
  CheckedTable ct = top.section("compression", "missing required table [compression] (platen_velocity, max_strain)");
  read_keys(ct, crush_keys(), c);
  if (t.sample_strain > t.max_strain / 10)
    ct.fail("sample_strain", "must be at most max_strain / 10 (a curve needs points)");
  if (t.sample_strain < t.max_strain / 1e6)
    ct.fail("sample_strain", "must be at least max_strain / 1e6 (a record of more than a million samples per test)");
  ct.finish();
  read_table(top, "validity", crush_keys(), c);
  if (t.stop_below_peak > 0 && t.stop_below_peak > 1.0 - t.min_drop)
    top.fail("compression.stop_below_peak", "must not exceed 1 - validity.min_drop (the drop must be seen)");
  read_table(top, "series", crush_keys(), c, "missing required table [series] (tests, seed)");

  read_output_table(top, c.name, c.output_directory, c.plots, &c.checkpoint_minutes);  // [output] (optional)
  top.finish();
  check_crushing_test_length(t, c.seed, path);  // a test that cannot end is refused before it starts
  return c;
}

}  // namespace crushlab
