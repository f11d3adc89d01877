#include "bridge_case.hpp"

#include <filesystem>

#include "io/case_error.hpp"
#include "io/checked_table.hpp"

namespace crushlab {

namespace fs = std::filesystem;

const KeySchema& bridge_case_keys() {
  static const KeySchema schema("bridge", {
    {"name", "string", "file stem", "", "name; default output folder results/<name>"},
    {"dem.results", "string", "required", "a crushlab crush results folder", "the crushing series (results.h5 with the platen contacts of every test, summary.json), relative to the case file"},
    {"material.calibration", "string", "-", "a crushlab calibrate uniaxial results folder", "E and ν of the bonded material from the uniaxial virtual test (its summary.json); or give young_modulus and poisson_ratio"},
    {"material.young_modulus", "number", "-", "(0, inf)", "E of the continuum grain [Pa] (without material.calibration)"},
    {"material.poisson_ratio", "number", "-", "(-1, 0.5)", "ν of the continuum grain (without material.calibration)"},
    {"material.brazilian", "string", "-", "a crushlab calibrate Brazilian results folder", "σ_t of the bonded material, for the predicted crushing force F_pred = σ_t D² / c (only a disc that split gives one)"},
    {"material.tension", "string", "-", "a crushlab calibrate direct tension results folder", "instead of material.brazilian: σ_t from the direct tension test"},
    {"load.at", "string", "\"peak\"", "\"peak\", \"half_peak\"", "the platen contacts at the peak force, or at the record before it nearest half of it"},
    {"load.profile", "string", "\"uniform\"", "\"uniform\", \"hertz\"", "pressure on each contact's cap: uniform, or Hertzian"},
    {"load.radius_factor", "number", "1", "(0, 3]", "cap radius = this × the micrograin's radius (the footprint of the micrograin on the grain's surface)"},
    {"fem.fe_degree", "integer", "3", "[1, 4]", "Q_p of the FEM"},
    {"fem.global_refinements", "integer", "1", "[0, 4]", "uniform refinements of the FEM ball"},
    {"fem.local_refinements", "integer", "0", "[0, 6]", "graded refinements toward every cap"},
    {"fem.exclusion_distance", "number", "0.1", "[0, 1)", "× D: the largest principal tension away from the loads leaves out points closer than cap radius + this to a cap centre"},
    {"series.tests", "integer", "0", "[0, 100000]", "the first N valid tests (0: all)"},
    {"series.workers", "integer", "1", "[1, 64]", "FEM solves at a time (each one process)"},
    {"profile.crush_case", "string", "-", "the crushlab crush case of dem.results", "the series' case file (relative to this case): one test is replayed to its half-peak record for the DEM stress profile along the loading axis against the FEM one; without it, no profile"},
    {"profile.test", "integer", "-1", "-1 or a valid test's index", "the test replayed (-1: the valid test of the median peak force)"},
    {"profile.points", "integer", "11", "[3, 101]", "measurement spheres along the loading axis, evenly over |s| <= D/2 - their radius"},
    {"profile.sphere_radius", "number", "1/6", "(0, 0.4]", "× D: radius of each measurement sphere"},
    {"output.directory", "string", "results/<name>", "not empty", "results folder (never replaced without --overwrite)"},
  });
  return schema;
}

BridgeCase read_bridge_case(const std::string& path, const CaseOverrides& overrides) {
  BridgeCase c;
  c.file = path;
  toml::table root = parse_case_file(path, &c.text, overrides);
  CheckedTable top(root, path, "", &bridge_case_keys());
  c.name = top.string("name", fs::path(path).stem().string());
  auto rel = [&](const std::string& p) { return fs::path(p).is_relative() ? (fs::path(path).parent_path() / p).string() : p; };
  auto dt = top.table("dem");
  if (!dt) top.fail("", "missing required table [dem] (results = \"<crush results folder>\")");
  c.dem_results = rel(dt->string("results"));
  if (!fs::is_directory(c.dem_results)) dt->fail("results", c.dem_results + ": no such folder");
  if (!fs::exists(c.dem_results + "/results.h5") || !fs::exists(c.dem_results + "/summary.json"))
    dt->fail("results", c.dem_results + ": not a crushlab crush results folder (results.h5 and summary.json expected)");
  dt->finish();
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
  if (auto lt = top.table("load")) {
    c.at = lt->string("at", "peak", {"peak", "half_peak"});
    c.profile = lt->string("profile", "uniform", {"uniform", "hertz"});
    c.radius_factor = lt->number("radius_factor", right_closed(0, 3), 1.0);
    lt->finish();
  }
  if (auto ft = top.table("fem")) {
    c.fe_degree = ft->integer("fe_degree", 1, 4, 3);
    c.global_refinements = ft->integer("global_refinements", 0, 4, 1);
    c.local_refinements = ft->integer("local_refinements", 0, 6, 0);
    c.exclusion_distance = ft->number("exclusion_distance", left_closed(0, 1), 0.1);
    ft->finish();
  }
  if (auto st = top.table("series")) {
    c.tests = st->integer("tests", 0, 100000, 0);
    c.workers = st->integer("workers", 1, 64, 1);
    st->finish();
  }
  if (auto pt = top.table("profile")) {
    if (pt->has("crush_case")) {
      c.crush_case = rel(pt->string("crush_case"));
      if (!fs::is_regular_file(c.crush_case)) pt->fail("crush_case", c.crush_case + ": no such file");
    }
    c.profile_test = pt->integer("test", -1, 100000000, -1);
    c.profile_points = pt->integer("points", 3, 101, 11);
    c.profile_sphere_radius = pt->number("sphere_radius", right_closed(0, 0.4), 1.0 / 6);
    pt->finish();
  }
  c.output_directory = "results/" + c.name;
  if (auto ot = top.table("output")) {
    c.output_directory = ot->string("directory", c.output_directory);
    if (c.output_directory.empty()) ot->fail("directory", "must not be empty");
    ot->finish();
  }
  top.finish();
  return c;
}

}  // namespace crushlab
