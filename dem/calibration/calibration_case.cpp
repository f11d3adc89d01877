#include "calibration/calibration_case.hpp"

#include <algorithm>
#include <filesystem>

#include "io/case_error.hpp"
#include "io/checked_table.hpp"
#include "setup/shared_keys.hpp"
#include "calibration/calibration_run.hpp"

namespace crushlab {

namespace fs = std::filesystem;

const KeySchema& calibration_case_keys() {
  static const KeySchema schema("calibration", join({
    {{"name", "string", "file stem", "", "test name; default output folder results/<name>"},
     {"specimen.path", "string", "path or lattice", "a cylinder specimen file", "a cylinder from `crushlab generate` with grain.shape = \"cylinder\" (relative to the case file): axis z, its diameter_m and height_m"},
     {"specimen.lattice", "integer array", "path or lattice", "3 integers in [2, 100]", "instead: a simple cubic lattice of nx × ny × nz equal spheres, bonded to their 6 neighbours (the verification specimen: E = k_n π (α R)² / s by hand, ν = 0)"},
     {"specimen.lattice_radius", "number", "required with lattice", "[1e-9, 1]", "radius R of the lattice spheres [m]"},
     {"specimen.lattice_gap", "number", "1e-3", "[0, 0.1]", "spacing s = 2 R (1 + gap): a gap keeps the Hertz contacts open, so only the bonds carry load"}},
    docs(elastic_material_keys("material.", "required", "ball-ball Coulomb μ (report: 0.55)")),
    docs(bond_property_keys("bond.")),
    {{"test.kind", "string", "required", "\"uniaxial\", \"brazilian\", \"tension\"", "uniaxial compression of the specimen along its axis between two platens; or the Brazilian test: the cylinder (a disc, thickness = height_m) lies with its axis along y and is loaded across a diameter (z); or direct tension: the micrograins within test.grip_length of either end are held by grips (kinematic: the base grip fixed, the top one pulled along +z)"},
     {"test.platen_velocity", "number", "required", "(0, inf)", "speed of the top platen (tension: of the top grip) [m/s] (the base is fixed)"},
     {"test.grip_length", "number", "2 r_max", "(0, 0.3 × specimen height]", "tension: micrograins whose centre lies within this distance of the lowest / highest centre belong to the base / top grip [m]"},
     {"test.max_strain", "number", "0.02", "(0, 0.5)", "platen displacement / initial height (Brazilian: / D) at which the test ends"},
     {"test.stop_below_peak", "number", "0.5", "[0, 1)", "> 0: the test ends when the load, after its peak, falls below this fraction of it ..."},
     {"test.stop_min_broken", "number", "0.01", "[0, 1)", "... once at least this share of the bonds is broken (a fracture: a few bonds breaking under a loading point drop the load for a moment, then it climbs again)"},
     {"test.modulus_window", "number array", "[0.1, 0.5]", "0 <= a < b <= 1", "uniaxial: E and ν fitted to the records before the peak whose stress lies in [a, b] × the peak stress"},
     {"test.local_damping", "number", "0.7", "[0, 1)", "local damping (PFC's default)"},
     {"test.platen_friction", "number", "0", "[0, inf)", "μ of the platens"},
     {"test.platen_contact", "string", "\"rigid_hertz\"", "\"rigid_hertz\", \"pfc3d_3_1\"", "ball-platen contact law, as in the crushing test"},
     {"test.record_interval", "integer", "200", "[1, 1e9]", "steps between records"},
     {"test.settle_ratio", "number", "1e-4", "(0, 1)", "after the release (the generated specimen's micrograins overlap slightly: locked-in forces), the specimen settles free until the mean unbalanced / contact force ratio is below this"},
     {"test.settle_max_time", "number", "0.05", "(0, inf)", "simulated time limit of that settling [s] (an error when reached)"},
     {"test.profile_points", "integer", "7", "[1, 101]", "Brazilian: measurement spheres along the loaded diameter (stress profile against Hondros)"}},
    docs(time_step_keys("test.", "time_step_safety × critical estimate, re-checked every 1000 steps")),
    {{"output.directory", "string", "results/<name>", "not empty", "results folder (never replaced without `--overwrite`)"},
     {"output.plots", "bool", "true", "", "write the SVG plots"}},
  }));
  return schema;
}

const char* calibration_test_name(CalibrationTest t) {
  return t == CalibrationTest::kUniaxial ? "uniaxial" : t == CalibrationTest::kBrazilian ? "brazilian" : "tension";
}

CalibrationCase read_calibration_case(const std::string& path, const CaseOverrides& overrides) {
  CalibrationCase c;
  c.file = path;
  toml::table root = parse_case_file(path, &c.text, overrides);
  CheckedTable top(root, path, "", &calibration_case_keys());
  c.name = top.string("name", fs::path(path).stem().string());

  // [specimen]
  auto st = top.table("specimen");
  if (!st) top.fail("", "missing required table [specimen] (path = \"<cylinder file>\" or lattice = [nx, ny, nz])");
  if (st->has("path") == st->has("lattice")) st->fail("", "give exactly one of path (a cylinder specimen file) and lattice");
  if (st->has("path")) {
    fs::path f = st->string("path");
    if (f.is_relative()) f = fs::path(path).parent_path() / f;
    try {
      c.specimen = read_grain_file(f.string());
    } catch (const CaseError& e) {
      st->fail("path", e.what());
    }
    if (!c.specimen.cylinder)
      st->fail("path", f.string() + " is not a cylinder specimen (metadata shape = cylinder; make one with crushlab generate, grain.shape = \"cylinder\")");
    if (c.specimen.bonds.empty()) st->fail("path", f.string() + " holds no bonds");
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const Vec3& x : c.specimen.centres)
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[a]), hi[a] = std::max(hi[a], x[a]);
    for (int a = 0; a < 3; ++a)
      if (!(hi[a] > lo[a]))
        st->fail("path", f.string() + ": its micrograin centres do not spread along " + std::string(1, "xyz"[a]) +
                             " (a specimen needs extent along all three axes)");
    c.specimen_file = f.string();
  } else {
    c.lattice = true;
    const std::vector<double> n = st->number_list("lattice", closed(2, 100), true);
    if (n.size() != 3) st->fail("lattice", "needs 3 integers [nx, ny, nz]");
    for (int k = 0; k < 3; ++k) c.lattice_count[k] = static_cast<long>(n[k]);
    c.lattice_radius = st->number("lattice_radius", closed(1e-9, 1.0));
    c.lattice_gap = st->number("lattice_gap", closed(0, 0.1), c.lattice_gap);
  }
  if (!c.lattice && (st->has("lattice_radius") || st->has("lattice_gap")))
    st->fail(st->has("lattice_radius") ? "lattice_radius" : "lattice_gap", "is only for a lattice specimen");
  st->finish();

  read_micrograin_tables(top, c.material, c.bond);

  // [test]
  auto tt = top.table("test");
  if (!tt) top.fail("", "missing required table [test] (kind, platen_velocity)");
  const std::string kind = tt->string("kind", std::nullopt, {"uniaxial", "brazilian", "tension"});
  c.test = kind == "uniaxial" ? CalibrationTest::kUniaxial : kind == "brazilian" ? CalibrationTest::kBrazilian : CalibrationTest::kTension;
  if (c.test == CalibrationTest::kBrazilian && c.lattice)
    tt->fail("kind", "the Brazilian test needs a cylinder specimen (specimen.path), not a lattice");
  c.platen_velocity = tt->number("platen_velocity", positive());
  c.max_strain = tt->number("max_strain", open(0.0, 0.5), c.max_strain);
  c.stop_below_peak = tt->number("stop_below_peak", left_closed(0.0, 1.0), c.stop_below_peak);
  c.stop_min_broken = tt->number("stop_min_broken", left_closed(0.0, 1.0), c.stop_min_broken);
  if (tt->has("modulus_window")) {
    const std::vector<double> w = tt->numbers("modulus_window", 2, closed(0, 1));
    if (!(w[0] < w[1])) tt->fail("modulus_window", "needs a < b");
    c.modulus_window = {w[0], w[1]};
  }
  c.local_damping = tt->number("local_damping", left_closed(0.0, 1.0), c.local_damping);
  c.platen_friction = tt->number("platen_friction", non_negative(), 0.0);
  c.platen_contact = tt->string("platen_contact", "rigid_hertz", {"rigid_hertz", "pfc3d_3_1"}) == "rigid_hertz"
                         ? WallLaw::kRigidHertz
                         : WallLaw::kPfc31;
  c.record_interval = tt->integer("record_interval", 1, 1'000'000'000, c.record_interval);
  c.settle_ratio = tt->number("settle_ratio", open(0.0, 1.0), c.settle_ratio);
  c.settle_max_time = tt->number("settle_max_time", positive(), c.settle_max_time);
  c.profile_points = tt->integer("profile_points", 1, 101, c.profile_points);
  {  // the specimen's extent along z (its axis) bounds the grips
    double lo = 1e300, hi = -1e300, rmax = 0;
    if (c.lattice) {
      const double s = 2 * c.lattice_radius * (1 + c.lattice_gap);
      lo = 0, hi = (c.lattice_count[2] - 1) * s, rmax = c.lattice_radius;
    } else {
      for (std::size_t i = 0; i < c.specimen.radii.size(); ++i)
        lo = std::min(lo, c.specimen.centres[i].z), hi = std::max(hi, c.specimen.centres[i].z), rmax = std::max(rmax, c.specimen.radii[i]);
    }
    if (tt->has("grip_length")) {
      if (c.test != CalibrationTest::kTension) tt->fail("grip_length", "is only for test.kind = \"tension\"");
      c.grip_length = tt->number("grip_length", right_closed(0.0, 0.3 * (hi - lo)));
    } else if (c.test == CalibrationTest::kTension) {
      c.grip_length = std::min(2 * rmax, 0.3 * (hi - lo));
    }
    if (c.test == CalibrationTest::kTension) {  // both grips hold micrograins and some are free (as place_grips finds them)
      long base = 0, top = 0, free = 0;
      auto count = [&](double z) { (z <= lo + c.grip_length ? base : z >= hi - c.grip_length ? top : free) += 1; };
      if (c.lattice)
        for (long k = 0; k < c.lattice_count[2]; ++k) count(lo + k * 2 * c.lattice_radius * (1 + c.lattice_gap));
      else
        for (const Vec3& x : c.specimen.centres) count(x.z);
      if (!base || !top || !free)
        tt->fail("grip_length", "test.grip_length = " + exact_number(c.grip_length) + " m" + (tt->has("grip_length") ? "" : " (the default)") +
                                    " leaves " + std::to_string(base) + " / " + std::to_string(top) + " / " + std::to_string(free) +
                                    (c.lattice ? " layers" : " micrograins") + " in the base grip / top grip / free (allowed: some in each; a longer specimen or a shorter grip)");
    }
  }
  c.time_step = read_time_step_policy(*tt);
  tt->finish();

  read_output_table(top, c.name, c.output_directory, c.plots);
  top.finish();
  check_calibration_run_length(c);
  return c;
}

}  // namespace crushlab
