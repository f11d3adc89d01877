#include "calibration/calibration_case.hpp"

#include <algorithm>
#include <filesystem>

#include "io/case_error.hpp"
#include "contact/law_keywords.hpp"
#include "io/checked_table.hpp"
#include "io/key_table.hpp"
#include "setup/shared_keys.hpp"
#include "calibration/calibration_run.hpp"

namespace crushlab {

namespace fs = std::filesystem;

namespace {
using C = CalibrationCase;

const Keywords<CalibrationTest>& test_keywords() {
  static const Keywords<CalibrationTest> k = {
      {"uniaxial", CalibrationTest::kUniaxial}, {"brazilian", CalibrationTest::kBrazilian}, {"tension", CalibrationTest::kTension}};
  return k;
}

// Every key of a calibration case, once: the reader below walks it and calibration_case_keys() documents it.
const Keys<C>& calibration_keys() {
  static const Keys<C> keys = concat<C>({
      {name_key<C>(&C::name, "test name; default output folder results/<name>"),
       documented<C>({"specimen.path", "string", "path or lattice", "a cylinder specimen file", "a cylinder from `crushlab generate` with grain.shape = \"cylinder\" (relative to the case file): axis z, its diameter_m and height_m"}),
       documented<C>({"specimen.lattice", "integer array", "path or lattice", "3 integers in [2, 100]", "instead: a simple cubic lattice of nx × ny × nz equal spheres, bonded to their 6 neighbours (the verification specimen: E = k_n π (α R)² / s by hand, ν = 0)"}),
       documented<C>({"specimen.lattice_radius", "number", "required with lattice", "[1e-9, 1]", "radius R of the lattice spheres [m]"}),
       documented<C>({"specimen.lattice_gap", "number", "1e-3", "[0, 0.1]", "spacing s = 2 R (1 + gap): a gap keeps the Hertz contacts open, so only the bonds carry load"})},
      nest(&C::material, elastic_material_keys("material.", "required", "ball-ball Coulomb μ (report: 0.55)")),
      nest(&C::bond, bond_property_keys("bond.")),
      {choice("test.kind", &C::test, test_keywords(), "required", "uniaxial compression of the specimen along its axis between two platens; or the Brazilian test: the cylinder (a disc, thickness = height_m) lies with its axis along y and is loaded across a diameter (z); or direct tension: the micrograins within test.grip_length of either end are held by grips (kinematic: the base grip fixed, the top one pulled along +z)"),
       number("test.platen_velocity", &C::platen_velocity, positive(), "required", "speed of the top platen (tension: of the top grip) [m/s] (the base is fixed)"),
       documented<C>({"test.grip_length", "number", "2 r_max", "(0, 0.3 × specimen height]", "tension: micrograins whose centre lies within this distance of the lowest / highest centre belong to the base / top grip [m]"}),
       number("test.max_strain", &C::max_strain, open(0.0, 0.5), "0.02", "platen displacement / initial height (Brazilian: / D) at which the test ends"),
       number("test.stop_below_peak", &C::stop_below_peak, left_closed(0.0, 1.0), "0.5", "> 0: the test ends when the load, after its peak, falls below this fraction of it ..."),
       number("test.stop_min_broken", &C::stop_min_broken, left_closed(0.0, 1.0), "0.01", "... once at least this share of the bonds is broken (a fracture: a few bonds breaking under a loading point drop the load for a moment, then it climbs again)"),
       documented<C>({"test.modulus_window", "number array", "[0.1, 0.5]", "0 <= a < b <= 1", "uniaxial: E and ν fitted to the records before the peak whose stress lies in [a, b] × the peak stress"},
                     [](CheckedTable& t, const std::string& k, C& c) {
                       if (!t.has(k)) return;
                       const std::vector<double> w = t.numbers(k, 2, closed(0, 1));
                       if (!(w[0] < w[1])) t.fail(k, "needs a < b");
                       c.modulus_window = {w[0], w[1]};
                     }),
       number("test.local_damping", &C::local_damping, left_closed(0.0, 1.0), "0.7", "local damping (PFC's default)"),
       number("test.platen_friction", &C::platen_friction, non_negative(), "0", "μ of the platens"),
       choice("test.platen_contact", &C::platen_contact, wall_law_keywords(), "rigid_hertz", "ball-platen contact law, as in the crushing test"),
       integer("test.record_interval", &C::record_interval, 1, 1'000'000'000, "200", "steps between records"),
       number("test.settle_ratio", &C::settle_ratio, open(0.0, 1.0), "1e-4", "after the release (the generated specimen's micrograins overlap slightly: locked-in forces), the specimen settles free until the mean unbalanced / contact force ratio is below this"),
       number("test.settle_max_time", &C::settle_max_time, positive(), "0.05", "simulated time limit of that settling [s] (an error when reached)"),
       integer("test.profile_points", &C::profile_points, 1, 101, "7", "Brazilian: measurement spheres along the loaded diameter (stress profile against Hondros)")},
      nest(&C::time_step, time_step_keys("test.", "time_step_safety × critical estimate, re-checked every 1000 steps")),
      {documented<C>({"output.directory", "string", "results/<name>", "not empty", "results folder (never replaced without `--overwrite`)"}),
       documented<C>({"output.plots", "bool", "true", "", "write the SVG plots"})},
  });
  return keys;
}
}  // namespace

const KeySchema& calibration_case_keys() { return case_schema("calibration", calibration_keys()); }

const char* calibration_test_name(CalibrationTest t) { return word_of(test_keywords(), t); }

CalibrationCase read_calibration_case(const std::string& path, const CaseOverrides& overrides) {
  CalibrationCase c;
  CaseFile<CalibrationCase> f(c, path, calibration_case_keys(), calibration_keys(), overrides);
  CheckedTable& top = f.top;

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
  CheckedTable tt = top.section("test", "missing required table [test] (kind, platen_velocity)");
  read_keys(tt, calibration_keys(), c);
  if (c.test == CalibrationTest::kBrazilian && c.lattice)
    tt.fail("kind", "the Brazilian test needs a cylinder specimen (specimen.path), not a lattice");
  {  // the specimen's extent along z (its axis) bounds the grips
    double lo = 1e300, hi = -1e300, rmax = 0;
    if (c.lattice) {
      const double s = 2 * c.lattice_radius * (1 + c.lattice_gap);
      lo = 0, hi = (c.lattice_count[2] - 1) * s, rmax = c.lattice_radius;
    } else {
      for (std::size_t i = 0; i < c.specimen.radii.size(); ++i)
        lo = std::min(lo, c.specimen.centres[i].z), hi = std::max(hi, c.specimen.centres[i].z), rmax = std::max(rmax, c.specimen.radii[i]);
    }
    if (tt.has("grip_length")) {
      if (c.test != CalibrationTest::kTension) tt.fail("grip_length", "is only for test.kind = \"tension\"");
      c.grip_length = tt.number("grip_length", right_closed(0.0, 0.3 * (hi - lo)));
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
        tt.fail("grip_length", "test.grip_length = " + exact_number(c.grip_length) + " m" + (tt.has("grip_length") ? "" : " (the default)") +
                                    " leaves " + std::to_string(base) + " / " + std::to_string(top) + " / " + std::to_string(free) +
                                    (c.lattice ? " layers" : " micrograins") + " in the base grip / top grip / free (allowed: some in each; a longer specimen or a shorter grip)");
    }
  }
  tt.finish();

  read_output_table(top, c.name, c.output_directory, c.plots);
  top.finish();
  check_calibration_run_length(c);
  return c;
}

}  // namespace crushlab
