#include "bridge_case.hpp"

#include <filesystem>

#include "io/case_error.hpp"
#include "io/checked_table.hpp"
#include "io/key_table.hpp"
#include "setup/shared_keys.hpp"

namespace crushlab {

namespace fs = std::filesystem;

namespace {
using C = BridgeCase;

// A path of the case, relative to the case file's folder.
std::string relative_to_case(const CheckedTable& t, const std::string& p) {
  return fs::path(p).is_relative() ? (fs::path(t.file()).parent_path() / p).string() : p;
}

// Every key of a bridge case, once: the reader below walks it and bridge_case_keys() documents it.
const Keys<C>& bridge_keys() {
  static const Keys<C> keys = {
      name_key<C>(&C::name, "name; default output folder results/<name>"),
      documented<C>({"dem.results", "string", "required", "a crushlab crush results folder", "the crushing series (results.h5 with the platen contacts of every test, summary.json), relative to the case file"},
                    [](CheckedTable& t, const std::string& k, C& c) {
                      c.dem_results = relative_to_case(t, t.string(k));
                      if (!fs::is_directory(c.dem_results))
                        t.fail(k, c.dem_results + (fs::exists(c.dem_results) ? ": is a file, not a folder (allowed: a crushlab crush results folder)"
                                                                             : ": no such folder"));
                      if (!fs::exists(c.dem_results + "/results.h5") || !fs::exists(c.dem_results + "/summary.json"))
                        t.fail(k, c.dem_results + ": not a crushlab crush results folder (results.h5 and summary.json expected)");
                    }),
      documented<C>({"material.calibration", "string", "-", "a crushlab calibrate uniaxial results folder", "E and ν of the bonded material from the uniaxial virtual test (its summary.json); or give young_modulus and poisson_ratio"}),
      documented<C>({"material.young_modulus", "number", "-", "(0, inf)", "E of the continuum grain [Pa] (without material.calibration)"}),
      documented<C>({"material.poisson_ratio", "number", "-", "(-1, 0.5)", "ν of the continuum grain (without material.calibration)"}),
      documented<C>({"material.brazilian", "string", "-", "a crushlab calibrate Brazilian results folder", "σ_t of the bonded material, for the predicted crushing force F_pred = σ_t D² / c (only a disc that split gives one)"}),
      documented<C>({"material.tension", "string", "-", "a crushlab calibrate direct tension results folder", "instead of material.brazilian: σ_t from the direct tension test"}),
      one_of("load.at", &C::at, {"peak", "half_peak"}, "peak", "the platen contacts at the peak force, or at the record before it nearest half of it"),
      one_of("load.profile", &C::profile, {"uniform", "hertz"}, "uniform", "pressure on each contact's cap: uniform, or Hertzian"),
      number("load.radius_factor", &C::radius_factor, right_closed(0, 3), "1", "cap radius = this × the micrograin's radius (the footprint of the micrograin on the grain's surface)"),
      integer("fem.fe_degree", &C::fe_degree, 1, 4, "3", "Q_p of the FEM"),
      integer("fem.global_refinements", &C::global_refinements, 0, 4, "1", "uniform refinements of the FEM ball"),
      integer("fem.local_refinements", &C::local_refinements, 0, 6, "0", "graded refinements toward every cap"),
      number("fem.exclusion_distance", &C::exclusion_distance, left_closed(0, 1), "0.1", "× D: the largest principal tension away from the loads leaves out points closer than cap radius + this to a cap centre"),
      integer("series.tests", &C::tests, 0, 100000, "0", "the first N valid tests (0: all)"),
      integer("series.workers", &C::workers, 1, 64, "1", "read for older cases; the FEM solves run one at a time in the bridge's process"),
      documented<C>({"profile.crush_case", "string", "-", "the crushlab crush case of dem.results", "the series' case file (relative to this case): one test is replayed to its half-peak record for the DEM stress profile along the loading axis against the FEM one; without it, no profile"},
                    [](CheckedTable& t, const std::string& k, C& c) {
                      if (!t.has(k)) return;
                      c.crush_case = relative_to_case(t, t.string(k));
                      if (!fs::is_regular_file(c.crush_case)) t.fail(k, c.crush_case + ": no such file");
                    }),
      integer("profile.test", &C::profile_test, -1, 100000000, "-1", "the test replayed (-1: the valid test of the median peak force)", "-1 or a valid test's index"),
      integer("profile.points", &C::profile_points, 3, 101, "11", "measurement spheres along the loading axis, evenly over |s| <= D/2 - their radius"),
      number("profile.sphere_radius", &C::profile_sphere_radius, right_closed(0, 0.4), "1/6", "× D: radius of each measurement sphere"),
      output_directory_key<C>(&C::output_directory, &C::name, "results/<name>", "results folder (never replaced without --overwrite)"),
  };
  return keys;
}
}  // namespace

const KeySchema& bridge_case_keys() { return case_schema("bridge", bridge_keys()); }

BridgeCase read_bridge_case(const std::string& path, const CaseOverrides& overrides) {
  BridgeCase c;
  CaseFile<BridgeCase> f(c, path, bridge_case_keys(), bridge_keys(), overrides);
  CheckedTable& top = f.top;
  read_table(top, "dem", bridge_keys(), c, "missing required table [dem] (results = \"<crush results folder>\")");
  auto rel = [&](const std::string& p) { return relative_to_case(top, p); };
  auto mt = top.table("material");
  if (!mt) top.fail("", "missing required table [material] (calibration, or young_modulus and poisson_ratio)");
  if (mt->has("calibration")) {
    if (mt->has("young_modulus") || mt->has("poisson_ratio"))
      mt->fail("calibration", "give either calibration or young_modulus and poisson_ratio, not both");
    c.calibration = rel(mt->string("calibration"));
    if (!fs::exists(c.calibration + "/summary.json")) mt->fail("calibration", c.calibration + "/summary.json: missing (a crushlab calibrate results folder)");
  } else {
    c.young_modulus = mt->number("young_modulus", positive());
    c.poisson_ratio = mt->number("poisson_ratio", open(-1, 0.5));
  }
  if (mt->has("brazilian") && mt->has("tension")) mt->fail("tension", "give either brazilian or tension, not both");
  if (mt->has("tension")) {
    c.tension = rel(mt->string("tension"));
    if (!fs::exists(c.tension + "/summary.json")) mt->fail("tension", c.tension + "/summary.json: missing (a crushlab calibrate results folder)");
  }
  if (mt->has("brazilian")) {
    c.brazilian = rel(mt->string("brazilian"));
    if (!fs::exists(c.brazilian + "/summary.json")) mt->fail("brazilian", c.brazilian + "/summary.json: missing (a crushlab calibrate results folder)");
  }
  mt->finish();
  for (const char* section : {"load", "fem", "series", "profile", "output"}) read_table(top, section, bridge_keys(), c);
  top.finish();
  return c;
}

}  // namespace crushlab
