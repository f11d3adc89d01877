// `crushlab fem <case.toml> [--output DIR] [--overwrite]` / `crushlab-fem ...`: the command
// front end of the FEM grain stress verifier. Reads and validates a small TOML case (every key
// typed and range checked, unknown keys rejected, errors as "<file>:<line>: <key>: <problem>
// (allowed: ...)", exit 1, nothing written), solves it (one run, or the cartesian product of
// the [study] lists in benchmark mode), and writes summary.json (+ VTU) atomically into the
// output directory (an existing result is only replaced with --overwrite).
// Metrics (per run): centre stress, the profile and maximum of the transverse stress along the
// loading axis, the max principal stress away from the loaded areas, each also as a
// coefficient of Jaeger's F/d^2 (2D: F/(d t)), and, for two opposite loads, the analytical
// reference (sphere series, analytic.hpp; Hondros for the disc).
#include "fem_command.hpp"
#include "io/build_info.hpp"

#include "analytic.hpp"
#include "grain_problem.hpp"
#include "io/case_error.hpp"
#include "io/checked_table.hpp"
#include "io/record_reader.hpp"
#include "io/json_writer.hpp"
#include "io/key_docs.hpp"
#include "io/results_folder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include <mpi.h>

namespace crushlab::fem {

namespace {

namespace fs = std::filesystem;
constexpr double pi = 3.14159265358979323846;
constexpr double inf = std::numeric_limits<double>::infinity();

}  // namespace

// The key table of FEM cases: the reader reads exactly these keys, `crushlab fem --keys` and
// docs/fem_check.md show them (io/key_docs.hpp).
const KeySchema& fem_case_keys() {
  static const KeySchema schema("fem", {
    {"name", "string", "file stem", kFolderNameRule, "case name; default output folder results/<name>"},
    {"grain.dimension", "integer", "3", "[2, 3]", "3: ball; 2: disc in plane stress (Brazilian test)"},
    {"grain.diameter", "number", "4e-3", "[1e-9, 10]", "grain diameter d [m]"},
    {"grain.thickness", "number", "1e-3", "[1e-9, 10]", "disc thickness t [m] (2D only)"},
    {"grain.young_modulus", "number", "90e9", "(0, inf)", "Young's modulus E [Pa] (the old spelling youngs_modulus is read with a warning)"},
    {"grain.poisson_ratio", "number", "0.08", "(-1, 0.5)", "Poisson's ratio"},
    {"mesh.fe_degree", "integer", "3", "[1, 4]", "polynomial degree of the displacement (Q_p)"},
    {"mesh.mapping_degree", "integer", "fe_degree", "[1, 4]", "degree of the curved-cell mapping"},
    {"mesh.generator", "string", "\"hyper_ball\"", "\"hyper_ball\", \"gmsh\"", "hyper_ball: deal.II's hexahedral ball (more accurate per DOF, docs/fem_check.md); gmsh: meshes/sphere.geo / disc.geo graded toward the loads"},
    {"mesh.global_refinements", "integer", "1 (gmsh: 0)", "[0, 6]", "uniform refinements of the coarse mesh"},
    {"mesh.local_refinements", "integer", "0; 2 with a point load", "[0, 12]", "graded refinement cycles toward each load (load point, cap edge circle); the default for a case with a point load is 2, which brings the centre stress within 1% of the closed form (docs/fem_check.md)"},
    {"mesh.local_refinement_factor", "number", "1.0", "(0, 10]", "refine cells whose centre is within factor x own diameter of the load point / cap edge (and cells overlapping a cap larger than its radius)"},
    {"mesh.gmsh_size_far", "number", "0.35 d (2D: 0.125 d)", "(0, d]", "gmsh: requested element size away from the loads [m] (cells after subdivision: about half)"},
    {"mesh.gmsh_size_load", "number", "0.1 d (2D: 0.025 d)", "(0, gmsh_size_far]", "gmsh: requested element size within a + size of each load point [m]"},
    {"mesh.gmsh_grading_distance", "number", "0.25 d", "[0, 2 d]", "gmsh: distance over which the size grows from gmsh_size_load to gmsh_size_far [m]"},
    {"mesh.gmsh_geo", "string", "meshes/sphere.geo (2D: disc.geo)", "existing file", "gmsh geometry (relative to the case file)"},
    {"mesh.gmsh_executable", "string", "\"gmsh\"", "not empty", "gmsh program (searched in PATH)"},
    {"load.type", "string", "\"diametral\"", "\"diametral\", \"contacts\"", "two opposite loads along load.axis, or the list [[load.contact]]"},
    {"load.force", "number", "required (diametral)", "(0, inf)", "force F on each of the two contacts [N]"},
    {"load.axis", "[3 numbers]", "[0, 0, 1] (2D: [0, 1, 0])", "finite, non-zero", "loading axis (diametral)"},
    {"load.profile", "string", "\"uniform\"", "\"uniform\", \"hertz\", \"point\"", "contact pressure: uniform normal pressure on a cap, Hertzian, nodal point force"},
    {"load.cap_half_angle_deg", "number", "-", "(0, 60]", "cap half-angle alpha [deg] (contact radius a = R sin alpha)"},
    {"load.contact_radius", "number", "-", "(0, 0.866 R]", "contact radius a [m] (instead of the angle)"},
    {"load.contact[].direction", "[3 numbers]", "required", "finite, non-zero", "outward direction of the contact point (contacts; at least two contacts)"},
    {"load.contact[].force", "number", "required", "(0, inf)", "force pushing inward [N] (along force_direction when given)"},
    {"load.contact[].force_direction", "[3 numbers]", "-direction", "finite, non-zero, pointing inward", "direction of the force on the grain: the cap carries p(x) times this unit vector (a contact with friction, as the DEM gives it); default a normal load"},
    {"load.contact[].profile", "string", "\"uniform\"", "\"uniform\", \"hertz\", \"point\"", "as load.profile, per contact"},
    {"load.contact[].cap_half_angle_deg", "number", "-", "(0, 60]", "as load.cap_half_angle_deg, per contact"},
    {"load.contact[].contact_radius", "number", "-", "(0, 0.866 R]", "as load.contact_radius, per contact"},
    {"solver.type", "string", "\"automatic\"", "\"automatic\", \"cg_amg\", \"direct\"", "linear solver: MUMPS direct up to solver.direct_max_dofs DOFs, else CG + BoomerAMG"},
    {"solver.direct_max_dofs", "integer", "60000", "[0, 10000000]", "largest system solved directly in automatic mode"},
    {"solver.tolerance", "number", "1e-10", "(0, 1e-3]", "relative residual of CG (true residual)"},
    {"solver.max_iterations", "integer", "10000", "[1, 1000000]", "CG iteration limit"},
    {"solver.amg_strong_threshold", "number", "0.6", "(0, 1)", "BoomerAMG strong threshold"},
    {"output.directory", "string", "results/<name>", "not empty", "output folder (--output overrides)"},
    {"output.vtu", "bool", "true", "", "write grain.pvtu/.vtu (displacement, stress, principal stresses)"},
    {"output.profile_points", "integer", "101", "[3, 100001]", "points of the loading-axis profile"},
    {"output.exclusion_distance", "number", "0.1 d", "[0, d)", "points closer than a + this to a load point are excluded from the away-from-load maximum"},
    {"output.max_relative_imbalance", "number", "1e-3", "[0, 1]", "largest allowed \\|sum F_i n_i\\|/max F of the given contact loads (the discrete resultant is reported, not checked)"},
    {"study.global_refinements", "[integers]", "-", "[0, 6] each", "benchmark mode: run every combination of the study lists"},
    {"study.local_refinements", "[integers]", "-", "[0, 12] each", "(study)"},
    {"study.fe_degrees", "[integers]", "-", "[1, 4] each", "(study)"},
    {"study.cap_half_angles_deg", "[numbers]", "-", "(0, 60] each", "(study; diametral uniform/hertz loads only)"},
    {"study.poisson_ratios", "[numbers]", "-", "(-1, 0.5) each", "(study)"},
  });
  return schema;
}

namespace {

// A finite, non-zero vector.
std::array<double, 3> direction(CheckedTable& t, const std::string& key, std::optional<Vec3> def) {
  const Vec3 v = t.vec3(key, def);
  if (!(norm(v) > 0)) t.fail(key, "must not be zero (allowed: [x, y, z], finite, not all zero)");
  return {v.x, v.y, v.z};
}

// Loads are kept with the angle/radius as given; the radius is resolved per run (R, alpha).
struct LoadSpec {
  std::array<double, 3> direction{0, 0, 1};
  std::array<double, 3> force_direction{0, 0, 0};  // zero: -direction
  double force = 0;
  PressureProfile profile = PressureProfile::uniform;
  double half_angle_deg = 0;  // > 0: given as angle
  double contact_radius = 0;  // > 0: given as radius
};

struct Case {
  std::string name, output_directory;
  GrainProblemParameters base;
  bool diametral = true;
  std::vector<LoadSpec> loads;  // diametral: the two loads
  std::vector<double> study_global, study_local, study_degree, study_angles, study_nu;
  bool exclusion_given = false;
};

PressureProfile profile_of(const std::string& s) {
  if (s == "hertz") return PressureProfile::hertz;
  if (s == "point") return PressureProfile::point;
  return PressureProfile::uniform;
}

const char* profile_name(PressureProfile p) {
  return p == PressureProfile::uniform ? "uniform" : p == PressureProfile::hertz ? "hertz" : "point";
}

LoadSpec read_load(CheckedTable& t, double radius, bool need_direction) {
  LoadSpec l;
  l.profile = profile_of(t.string("profile", "uniform", {"uniform", "hertz", "point"}));
  if (need_direction) l.direction = direction(t, "direction", std::nullopt);
  l.force = t.number("force", positive());
  const bool has_angle = t.has("cap_half_angle_deg"), has_radius = t.has("contact_radius");
  if (has_angle && has_radius) t.fail("contact_radius", "give either cap_half_angle_deg or contact_radius (allowed: one of them)");
  if (has_angle) l.half_angle_deg = t.number("cap_half_angle_deg", right_closed(0, 60));
  if (has_radius) l.contact_radius = t.number("contact_radius", right_closed(0, radius * std::sqrt(3.0) / 2));
  if (l.profile != PressureProfile::point && !has_angle && !has_radius)
    t.fail("", "cap_half_angle_deg missing for profile uniform/hertz (allowed: (0, 60] deg, or contact_radius (0, 0.866 R])");
  return l;
}

// The unknowns a case asks for, estimated before any mesh is made (an order of magnitude: a guard
// against cases no machine holds, checked by crushlab check too). Cells: hyper_ball 7 (2D: 5)
// coarse cells; gmsh about 25 (2D: 4) per h^dim, h growing linearly from gmsh_size_load at a load
// to gmsh_size_far over gmsh_grading_distance; x 2^dim per global refinement; local cycles add
// little. Memory per unknown: a matrix row of a Q_p element couples dim (2p + 1)^dim unknowns
// (12 bytes each), and the preconditioner about as much again.
void check_size(const Case& c, const std::string& file) {
  const GrainProblemParameters& p = c.base;
  const int dim = p.dim;
  const double d = p.diameter;
  double cells = dim == 3 ? 7 : 5;
  if (p.mesh_generator == MeshGenerator::gmsh) {
    const double k = dim == 3 ? 25 : 4, hf = p.gmsh_size_far, hl = p.gmsh_size_load, g = std::max(p.gmsh_grading_distance, hl);
    cells = k * (dim == 3 ? M_PI / 6 * d * d * d : M_PI / 4 * d * d) / std::pow(hf, dim);
    double shell = 0;  // half a ball (3D) or disc (2D) of radius g around each load, graded
    const int n = 200;
    for (int i = 0; i < n; ++i) {
      const double r = hl + (g - hl) * (i + 0.5) / n, h = hl + (hf - hl) * std::min(1.0, r / g);
      shell += (dim == 3 ? 2 * M_PI * r * r : M_PI * r) / std::pow(h, dim) * (g - hl) / n;
    }
    cells += k * c.loads.size() * shell;
    for (const LoadSpec& l : c.loads) {  // the region within a + size_load of a cap at size_load
      const double a = l.contact_radius > 0 ? l.contact_radius : 0.5 * d * std::sin(l.half_angle_deg * M_PI / 180);
      cells += k * (dim == 3 ? 2 * M_PI / 3 * std::pow(a + hl, 3) : M_PI / 2 * std::pow(a + hl, 2)) / std::pow(hl, dim);
    }
  }
  cells *= std::pow(2.0, dim * double(p.global_refinements));
  cells += double(c.loads.size()) * p.local_refinements * std::pow(2.0, 2 * dim);
  const unsigned q = p.fe_degree;
  const double dofs = cells * std::pow(double(q), dim) * dim;
  if (std::getenv("CRUSHLAB_FEM_SIZE_ESTIMATE")) std::fprintf(stderr, "%s: about %.3g cells, %.3g unknowns\n", file.c_str(), cells, dofs);
  check_memory_estimate(file + ": mesh (global_refinements " + std::to_string(p.global_refinements) + ", fe_degree " + std::to_string(q) +
                            (p.mesh_generator == MeshGenerator::gmsh ? ", gmsh sizes" : "") + ")",
                        dofs, 2 * 12.0 * dim * std::pow(2.0 * q + 1, dim), "unknowns (estimated)");
}

Case read_case(const std::string& file, const CaseOverrides& overrides = {}) {
  toml::table root = parse_case_file(file, nullptr, overrides);
  CheckedTable top(root, file, "", &fem_case_keys());
  Case c;
  c.name = top.string("name", fs::path(file).stem().string());
  check_folder_name(top, "name", c.name);
  toml::table empty;
  auto section = [&](const char* key) {
    auto t = top.table(key);
    return t ? *t : CheckedTable(empty, file, key, &fem_case_keys());
  };

  CheckedTable grain = section("grain");
  GrainProblemParameters& p = c.base;
  p.dim = static_cast<int>(grain.integer("dimension", 2, 3, 3));
  p.diameter = grain.number("diameter", closed(1e-9, 10.0), 4e-3);
  if (p.dim == 3 && grain.has("thickness")) grain.fail("thickness", "is only for grain.dimension = 2 (a disc)");
  p.thickness = grain.number("thickness", closed(1e-9, 10.0), 1e-3);
  grain.deprecated_alias("young_modulus", "youngs_modulus");
  p.young_modulus = grain.number("young_modulus", positive(), 90e9);
  p.poisson_ratio = grain.number("poisson_ratio", open(-1, 0.5), 0.08);
  grain.finish();
  const double R = p.diameter / 2;

  CheckedTable mesh = section("mesh");
  p.fe_degree = static_cast<unsigned>(mesh.integer("fe_degree", 1, 4, 3));
  p.mapping_degree = static_cast<unsigned>(mesh.integer("mapping_degree", 1, 4, p.fe_degree));
  const bool gmsh = mesh.string("generator", "hyper_ball", {"hyper_ball", "gmsh"}) == "gmsh";
  p.mesh_generator = gmsh ? MeshGenerator::gmsh : MeshGenerator::hyper_ball;
  if (gmsh) {
    const double d = p.diameter;
    p.gmsh_size_far = mesh.number("gmsh_size_far", right_closed(0, d), (p.dim == 3 ? 0.35 : 0.125) * d);
    p.gmsh_size_load = mesh.number("gmsh_size_load", right_closed(0, p.gmsh_size_far),
                                   std::min(p.gmsh_size_far, (p.dim == 3 ? 0.1 : 0.025) * d));
    p.gmsh_grading_distance = mesh.number("gmsh_grading_distance", closed(0, 2 * d), 0.25 * d);
    p.gmsh_executable = mesh.string("gmsh_executable", "gmsh");
    if (p.gmsh_executable.empty()) mesh.fail("gmsh_executable", "must not be empty (allowed: program name or path)");
    if (mesh.has("gmsh_geo")) {
      fs::path geo(mesh.string("gmsh_geo"));
      if (geo.is_relative()) geo = fs::path(file).parent_path() / geo;
      if (!fs::is_regular_file(geo)) mesh.fail("gmsh_geo", "no such file: " + geo.string() + " (allowed: an existing .geo file)");
      p.gmsh_geo_file = fs::absolute(geo).string();
    }
  } else {
    for (const char* k : {"gmsh_size_far", "gmsh_size_load", "gmsh_grading_distance", "gmsh_geo", "gmsh_executable"})
      if (mesh.has(k)) mesh.fail(k, "only with mesh.generator = \"gmsh\"");
  }
  p.global_refinements = static_cast<unsigned>(mesh.integer("global_refinements", 0, 6, gmsh ? 0 : 1));
  const bool local_given = mesh.has("local_refinements");
  p.local_refinements = static_cast<unsigned>(mesh.integer("local_refinements", 0, 12, 0));
  p.local_refinement_factor = mesh.number("local_refinement_factor", right_closed(0, 10), 1.0);
  mesh.finish();

  auto load = top.table("load");
  if (!load) top.fail("", "missing table [load] (allowed: [load] with type = \"diametral\" or \"contacts\")");
  c.diametral = load->string("type", "diametral", {"diametral", "contacts"}) == "diametral";
  if (c.diametral) {
    LoadSpec l = read_load(*load, R, false);
    l.direction = direction(*load, "axis", p.dim == 3 ? Vec3{0, 0, 1} : Vec3{0, 1, 0});
    if (p.dim == 2 && l.direction[2] != 0) load->fail("axis", "must lie in the x-y plane in 2D (allowed: [x, y, 0])");
    c.loads.push_back(l);
    for (auto& x : l.direction) x = -x;
    c.loads.push_back(l);
  } else {
    std::vector<CheckedTable> contacts = load->array_of_tables("contact");
    if (contacts.size() < 2) load->fail("contact", "needs at least two [[load.contact]] tables (allowed: >= 2 contacts)");
    for (CheckedTable& e : contacts) {
      LoadSpec l = read_load(e, R, true);
      if (e.has("force_direction")) {
        l.force_direction = direction(e, "force_direction", std::nullopt);
        const double dn = l.force_direction[0] * l.direction[0] + l.force_direction[1] * l.direction[1] + l.force_direction[2] * l.direction[2];
        if (!(dn < 0)) e.fail("force_direction", "must push into the grain (allowed: a vector with a negative component along direction)");
        if (p.dim == 2 && l.force_direction[2] != 0) e.fail("force_direction", "must lie in the x-y plane in 2D (allowed: [x, y, 0])");
      }
      if (p.dim == 2 && l.direction[2] != 0) e.fail("direction", "must lie in the x-y plane in 2D (allowed: [x, y, 0])");
      e.finish();
      c.loads.push_back(l);
    }
  }
  load->finish();
  // A point load is singular: without local cycles the default mesh misses the centre stress by
  // 2-3.4% (global 1, Q3); two graded cycles bring it within 1% (+0.36% at nu 0.08, +0.79% at
  // nu 0.25; docs/fem_check.md, test fem.DefaultMeshMeetsOnePercentForPointLoads).
  if (!local_given && std::any_of(c.loads.begin(), c.loads.end(), [](const LoadSpec& l) { return l.profile == PressureProfile::point; }))
    p.local_refinements = 2;

  CheckedTable solver = section("solver");
  const std::string type = solver.string("type", "automatic", {"automatic", "cg_amg", "direct"});
  p.solver_type = type == "cg_amg" ? SolverType::cg_amg : type == "direct" ? SolverType::direct : SolverType::automatic;
  p.direct_solver_max_dofs = static_cast<unsigned>(solver.integer("direct_max_dofs", 0, 10000000, 60000));
  p.solver_tolerance = solver.number("tolerance", right_closed(0, 1e-3), 1e-10);
  p.solver_max_iterations = static_cast<unsigned>(solver.integer("max_iterations", 1, 1000000, 10000));
  p.amg_strong_threshold = solver.number("amg_strong_threshold", open(0, 1), 0.6);
  solver.finish();

  CheckedTable out = section("output");
  c.output_directory = out.string("directory", "results/" + c.name);
  if (c.output_directory.empty()) out.fail("directory", "must not be empty");
  p.write_vtu = out.boolean("vtu", true);
  p.profile_points = static_cast<unsigned>(out.integer("profile_points", 3, 100001, 101));
  p.exclusion_distance = out.number("exclusion_distance", left_closed(0, p.diameter), 0.1 * p.diameter);
  p.max_relative_imbalance = out.number("max_relative_imbalance", closed(0, 1), 1e-3);
  out.finish();

  if (auto study = top.table("study")) {
    c.study_global = study->number_list("global_refinements", closed(0, 6), true);
    c.study_local = study->number_list("local_refinements", closed(0, 12), true);
    c.study_degree = study->number_list("fe_degrees", closed(1, 4), true);
    c.study_angles = study->number_list("cap_half_angles_deg", right_closed(0, 60));
    c.study_nu = study->number_list("poisson_ratios", open(-1, 0.5));
    if (!c.study_angles.empty() && !c.diametral)
      study->fail("cap_half_angles_deg", "only for load.type = \"diametral\"");
    if (!c.study_angles.empty() && c.loads[0].profile == PressureProfile::point)
      study->fail("cap_half_angles_deg", "needs load.profile uniform or hertz");
    study->finish();
  }
  top.finish();
  check_size(c, file);
  return c;
}

struct RunSpec { GrainProblemParameters prm; double alpha_deg = 0, contact_radius = 0; };

// Analytical centre / axis references for two opposite equal loads (NaN otherwise).
struct Reference { double centre_transverse = NAN, centre_axial = NAN; std::string source; };

Reference reference_for(const Case& c, const GrainProblemParameters& p) {
  Reference ref;
  if (!c.diametral) return ref;
  const ContactLoad& l = p.loads[0];
  const double R = p.diameter / 2;
  if (p.dim == 3) {
    if (l.profile == PressureProfile::point) {
      const double s = analytic::sphere_point_load_centre_coefficient(p.poisson_ratio) * l.force / (p.diameter * p.diameter);
      ref.centre_transverse = s;
      ref.source = "sphere series, point-load limit 21/(pi(7+5nu)) F/d^2";
      return ref;
    }
    const auto sol = l.profile == PressureProfile::uniform
                         ? analytic::SphereSeriesSolution::uniform_caps(R, p.young_modulus, p.poisson_ratio, l.force, std::asin(l.contact_radius / R), 2)
                         : analytic::SphereSeriesSolution::hertz_caps(R, p.young_modulus, p.poisson_ratio, l.force, l.contact_radius, 2);
    const auto s = sol.axis_stress(0.0);
    ref.centre_transverse = s[0];
    ref.centre_axial = s[1];
    ref.source = "sphere series (Lur'e), degrees 0 and 2";
  } else {
    const auto s = l.profile == PressureProfile::point
                       ? analytic::brazilian_point_load_loaded_diameter(l.force, R, p.thickness, 0.0)
                       : analytic::hondros_loaded_diameter(l.force, R, p.thickness, std::asin(l.contact_radius / R), 0.0);
    ref.centre_transverse = s[0];
    ref.centre_axial = s[1];
    ref.source = l.profile == PressureProfile::hertz ? "" : "Hondros 1959";
    if (l.profile == PressureProfile::hertz) ref = Reference{};
  }
  return ref;
}

std::vector<double> vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

void write_run(JsonWriter& j, const RunSpec& run, const GrainResults& r, const Reference& ref) {
  const GrainProblemParameters& p = run.prm;
  const double J = r.jaeger_stress;
  auto coef = [&](double s) { return J > 0 ? s / J : NAN; };
  j.begin_object();
  j.value("dimension", p.dim).value("diameter", p.diameter).value("poisson_ratio", p.poisson_ratio).value("young_modulus", p.young_modulus);
  j.value("fe_degree", p.fe_degree).value("global_refinements", p.global_refinements).value("local_refinements", p.local_refinements);
  if (run.alpha_deg > 0) j.value("cap_half_angle_deg", run.alpha_deg);
  j.begin_array("loads");
  for (const auto& l : p.loads) {
    j.begin_object().value("direction", vec(l.direction)).value("force", l.force).value("contact_radius", l.contact_radius);
    if (l.force_direction[0] != 0 || l.force_direction[1] != 0 || l.force_direction[2] != 0) j.value("force_direction", vec(l.force_direction));
    j.value("profile", profile_name(l.profile));
    j.end_object();
  }
  j.end_array();
  j.begin_object("mesh").value("generator", p.mesh_generator == MeshGenerator::gmsh ? "gmsh" : "hyper_ball");
  if (p.mesh_generator == MeshGenerator::gmsh) {
    j.value("gmsh_size_far", p.gmsh_size_far).value("gmsh_size_load", p.gmsh_size_load).value("gmsh_grading_distance", p.gmsh_grading_distance);
    j.value("msh_file", r.mesh_file.empty() ? "" : fs::path(r.mesh_file).filename().string());
  }
  j.value("cells", r.n_cells).value("dofs", r.n_dofs).value("h_min", r.h_min).value("h_max", r.h_max).end_object();
  j.begin_object("solver").value("type", r.direct_solver ? "MUMPS direct" : "CG + BoomerAMG").value("cg_iterations", r.cg_iterations);
  j.value("mpi_ranks", r.n_mpi_ranks).value("assemble_seconds", r.assemble_seconds);
  j.value("solve_seconds", r.solve_seconds).value("total_seconds", r.total_seconds).value("peak_rss_mb_per_rank", r.peak_rss_mb).end_object();
  j.begin_object("equilibrium").value("resultant_force", vec(r.applied_force)).value("resultant_moment", vec(r.applied_moment));
  j.value("relative_imbalance", r.relative_imbalance).value("nominal_relative_imbalance", r.nominal_relative_imbalance).end_object();
  j.value("reference_force_F", r.reference_force).value("jaeger_stress", J);
  j.value("jaeger_definition", p.dim == 3 ? "F/d^2" : "F/(d t)");
  j.begin_object("centre").value("stress_voigt_xx_yy_zz_yz_xz_xy", std::vector<double>(r.centre_stress.begin(), r.centre_stress.end()));
  j.value("sigma_transverse", r.centre_transverse).value("sigma_axial", r.centre_axial).value("coefficient", coef(r.centre_transverse));
  j.value("ratio_to_jaeger", coef(r.centre_transverse));
  if (std::isfinite(ref.centre_transverse)) {
    j.value("analytic_sigma_transverse", ref.centre_transverse).value("analytic_sigma_axial", ref.centre_axial);
    j.value("relative_error", r.centre_transverse / ref.centre_transverse - 1).value("analytic_source", ref.source);
  }
  j.end_object();
  j.begin_object("axis").value("max_sigma_transverse", r.axis_max_transverse).value("at_s", r.axis_max_transverse_s);
  j.value("max_resolved", r.axis_max_resolved).value("max_cells_below_surface", r.axis_max_cells_below_surface);
  j.value("coefficient", coef(r.axis_max_transverse)).value("ratio_to_jaeger", coef(r.axis_max_transverse));
  std::vector<double> s, st, sa, s1;
  for (const auto& pp : r.axis_profile) { s.push_back(pp.s); st.push_back(pp.sigma_transverse); sa.push_back(pp.sigma_axial); s1.push_back(pp.sigma_1); }
  j.value("s", s).value("sigma_transverse", st).value("sigma_axial", sa).value("sigma_1", s1).end_object();
  j.begin_object("max_principal_away_from_loads").value("value", r.max_principal_away);
  j.value("location", std::vector<double>(r.max_principal_away_location.begin(), r.max_principal_away_location.end()));
  j.value("exclusion_distance", p.exclusion_distance).value("excluded", "points within contact_radius + exclusion_distance of a load point");
  j.value("coefficient", coef(r.max_principal_away)).value("ratio_to_jaeger", coef(r.max_principal_away)).end_object();
  j.begin_object("max_principal_overall").value("value", r.max_principal_overall);
  j.value("location", std::vector<double>(r.max_principal_overall_location.begin(), r.max_principal_overall_location.end())).end_object();
  j.end_object();
}

// summary.json up to its list of runs
void begin_summary(JsonWriter& j, const std::string& case_file, const std::string& name, const CaseOverrides& overrides, std::size_t runs) {
  j.begin_object().value("case", fs::absolute(case_file).string()).value("name", name).value("tool", "crushlab fem (deal.II + PETSc)");
  write_build_json(j, "n/a (FEM verifier, no DEM kernels)");
  if (!overrides.empty()) j.value("overrides", override_list(overrides));
  j.value("mode", runs > 1 ? "study" : "single").begin_array("runs");
}

// The cap half-angle of the first load [deg] (0: a point load).
double first_cap_angle_deg(const GrainProblemParameters& p) {
  return p.loads[0].contact_radius > 0 ? std::asin(p.loads[0].contact_radius / (p.diameter / 2)) * 180 / pi : 0.0;
}

void usage(std::ostream& o) {
  o << "usage: crushlab fem <case.toml> [--output DIR] [--overwrite] [--set key.path=value ...]\n"
       "       crushlab fem --keys      (list every case key)\n";
}

}  // namespace

void check_fem_case(const std::string& file) { read_case(file); }

GrainProblemParameters grain_problem(const ContactsCase& c) {
  GrainProblemParameters p;  // the struct's defaults are the case keys' (solver, output, mesh factor)
  p.dim = 3;
  p.diameter = c.diameter, p.young_modulus = c.young_modulus, p.poisson_ratio = c.poisson_ratio;
  p.thickness = 1e-3;  // grain.thickness's default (unused in 3D)
  p.fe_degree = p.mapping_degree = c.fe_degree;
  p.global_refinements = c.global_refinements, p.local_refinements = c.local_refinements;
  p.loads = c.loads;
  p.exclusion_distance = c.exclusion_distance;
  p.write_vtu = c.vtu;
  return p;
}

std::string case_text(const ContactsCase& c) {
  char b[512];
  std::string t = "# " + c.comment + "\n";
  std::snprintf(b, sizeof b, "name = \"%s\"\n[grain]\ndimension = 3\ndiameter = %.17g\nyoung_modulus = %.17g\npoisson_ratio = %.17g\n",
                c.name.c_str(), c.diameter, c.young_modulus, c.poisson_ratio);
  t += b;
  std::snprintf(b, sizeof b, "[mesh]\nfe_degree = %u\nglobal_refinements = %u\nlocal_refinements = %u\n[load]\ntype = \"contacts\"\n",
                c.fe_degree, c.global_refinements, c.local_refinements);
  t += b;
  for (const ContactLoad& l : c.loads) {
    const auto& d = l.direction;
    std::snprintf(b, sizeof b, "[[load.contact]]\ndirection = [%.17g, %.17g, %.17g]\nforce = %.17g\nprofile = \"%s\"\ncontact_radius = %.17g\n",
                  d[0], d[1], d[2], l.force, profile_name(l.profile), l.contact_radius);
    t += b;
    const auto& u = l.force_direction;
    if (u[0] != 0 || u[1] != 0 || u[2] != 0) {
      std::snprintf(b, sizeof b, "force_direction = [%.17g, %.17g, %.17g]\n", u[0], u[1], u[2]);
      t += b;
    }
  }
  std::snprintf(b, sizeof b, "[output]\nvtu = %s\nexclusion_distance = %.17g\n", c.vtu ? "true" : "false", c.exclusion_distance);
  return t + b;
}

void write_fem_summary(const std::string& path, const std::string& case_file, const std::string& name, const GrainProblemParameters& p,
                       const GrainResults& r) {
  JsonWriter j;
  begin_summary(j, case_file, name, {}, 1);
  RunSpec run;
  run.prm = p;
  run.alpha_deg = first_cap_angle_deg(p);
  write_run(j, run, r, Reference{});  // no closed form for a set of contacts
  j.end_array().end_object();
  write_text_file(path, j.str());
}

int run_fem_command(const std::vector<std::string>& args) {
  const bool root = MpiSession::rank() == 0;
  std::string case_file, output;
  CaseOverrides overrides;  // --set key.path=value
  bool overwrite = false, check_only = false;  // --check: read and validate the case, write nothing (crushlab check)
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--keys") {
      if (root) std::cout << fem_case_keys().markdown_all();
      return 0;
    } else if (args[i] == "--overwrite") {
      overwrite = true;
    } else if (args[i] == "--set") {
      if (i + 1 >= args.size()) {
        if (root) std::cerr << "error: --set needs key.path=value\n";
        return 1;
      }
      try {
        overrides.push_back(parse_case_override(args[++i]));
      } catch (const CaseError& e) {
        if (root) std::cerr << "error: " << e.what() << "\n";
        return 1;
      }
    } else if (args[i] == "--check") {
      check_only = true;
    } else if (args[i] == "--output") {
      if (i + 1 >= args.size()) {
        if (root) std::cerr << "error: --output needs a folder\n";
        return 1;
      }
      output = args[++i];
      if (output.empty()) { if (root) std::cerr << "error: --output needs a non-empty path\n"; return 1; }
    } else if (args[i] == "-h" || args[i] == "--help") {
      if (root) usage(std::cout);
      return 0;
    } else if (!args[i].empty() && args[i][0] == '-') {
      if (root) { std::cerr << "error: unknown option " << args[i] << "\n"; usage(std::cerr); }
      return 1;
    } else if (case_file.empty()) {
      case_file = args[i];
    } else {
      if (root) {
        std::cerr << "error: crushlab fem takes one case file, got '" << args[i] << "' after '" << case_file << "'\n";
        usage(std::cerr);
      }
      return 1;
    }
  }
  if (case_file.empty()) {
    if (root) {
      std::cerr << "error: crushlab fem needs a case file\n";
      usage(std::cerr);
    }
    return 1;
  }

  Case c;
  try {
    if (!fs::exists(case_file)) throw CaseError(case_file + ": no such file");
    c = read_case(case_file, overrides);
  } catch (const CaseError& e) {
    if (root) std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  if (check_only) {
    if (root) std::cout << case_file << ": valid fem case\n";
    return 0;
  }
  if (!output.empty()) c.output_directory = output;
  try {
    check_results_folder(c.output_directory, overwrite);
    check_output_location(c.output_directory, "results folder");
  } catch (const CaseError& e) {
    if (root) std::cerr << "error: " << e.what() << "\n";
    return 1;
  }

  // Build the runs (one, or the cartesian product of the study lists).
  auto as_list = [](const std::vector<double>& v, double def) { return v.empty() ? std::vector<double>{def} : v; };
  std::vector<RunSpec> runs;
  const double R = c.base.diameter / 2;
  const double base_angle = c.loads[0].half_angle_deg;
  for (double g : as_list(c.study_global, c.base.global_refinements))
    for (double l : as_list(c.study_local, c.base.local_refinements))
      for (double deg : as_list(c.study_degree, c.base.fe_degree))
        for (double alpha : as_list(c.study_angles, base_angle))
          for (double nu : as_list(c.study_nu, c.base.poisson_ratio)) {
            RunSpec run;
            run.prm = c.base;
            run.prm.global_refinements = unsigned(g);
            run.prm.local_refinements = unsigned(l);
            if (!c.study_degree.empty()) run.prm.fe_degree = run.prm.mapping_degree = unsigned(deg);
            run.prm.poisson_ratio = nu;
            for (size_t k = 0; k < c.loads.size(); ++k) {
              const LoadSpec& s = c.loads[k];
              ContactLoad cl;
              cl.direction = s.direction;
              cl.force_direction = s.force_direction;
              cl.force = s.force;
              cl.profile = s.profile;
              const double angle = (c.diametral && !c.study_angles.empty()) ? alpha : s.half_angle_deg;
              cl.contact_radius = s.profile == PressureProfile::point ? 0.0
                                  : angle > 0                             ? R * std::sin(angle * pi / 180)
                                                                          : s.contact_radius;
              run.prm.loads.push_back(cl);
            }
            run.alpha_deg = first_cap_angle_deg(run.prm);
            runs.push_back(run);
          }

  // Write into a temporary sibling folder (created by rank 0, its name broadcast to all ranks,
  // which write their VTU pieces into it), moved into place when complete.
  std::unique_ptr<StagedFolder> staged;
  std::string tmp_name;
  int ok = 1;
  if (root) {
    try {
      staged = std::make_unique<StagedFolder>(c.output_directory, overwrite);
      tmp_name = staged->path();
    } catch (const std::exception& e) {
      std::cerr << "error: cannot create the results folder " << c.output_directory << ": " << e.what() << "\n";
      ok = 0;
    }
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!ok) return 1;
  {
    std::vector<char> buf(tmp_name.begin(), tmp_name.end());
    int n = static_cast<int>(buf.size());
    MPI_Bcast(&n, 1, MPI_INT, 0, MPI_COMM_WORLD);
    buf.resize(n);
    MPI_Bcast(buf.data(), n, MPI_CHAR, 0, MPI_COMM_WORLD);
    tmp_name.assign(buf.begin(), buf.end());
  }

  JsonWriter j;
  begin_summary(j, case_file, c.name, overrides, runs.size());
  try {
    for (size_t k = 0; k < runs.size(); ++k) {
      RunSpec& run = runs[k];
      if (runs.size() > 1) {
        run.prm.output_directory = tmp_name + "/run_" + std::to_string(k);
        if (root && run.prm.write_vtu) fs::create_directories(run.prm.output_directory);
      } else {
        run.prm.output_directory = tmp_name;
      }
      MPI_Barrier(MPI_COMM_WORLD);
      if (root)
        std::cout << "run " << k + 1 << "/" << runs.size() << ": dim " << run.prm.dim << ", Q" << run.prm.fe_degree << ", global "
                  << run.prm.global_refinements << ", local " << run.prm.local_refinements << ", nu " << run.prm.poisson_ratio
                  << (run.alpha_deg > 0 ? ", cap " + std::to_string(run.alpha_deg) + " deg" : std::string()) << std::endl;
      const GrainResults r = solve_grain_problem(run.prm);
      const Reference ref = reference_for(c, run.prm);
      if (root) {
        std::cout << "  dofs " << r.n_dofs << ", "
                  << (r.direct_solver ? std::string("direct solver (MUMPS)") : "CG " + std::to_string(r.cg_iterations) + " it")
                  << ", " << r.total_seconds << " s; centre "
                  << r.centre_transverse / r.jaeger_stress << " x Jaeger";
        if (!r.axis_max_resolved)
          std::cout << " (axis maximum not resolved: " << r.axis_max_cells_below_surface << " cells below the surface)";
        if (std::isfinite(ref.centre_transverse)) std::cout << " (analytic " << ref.centre_transverse / r.jaeger_stress << ")";
        std::cout << ", axis max " << r.axis_max_transverse / r.jaeger_stress << ", away-from-load max "
                  << r.max_principal_away / r.jaeger_stress << std::endl;
      }
      write_run(j, run, r, ref);
    }
  } catch (const std::exception& e) {
    if (root) std::cerr << "error: " << case_file << ": " << e.what() << "\n";
    return 1;  // the staged folder removes itself
  }
  j.end_array().end_object();
  if (root) {
    try {
      std::ofstream f(tmp_name + "/summary.json");
      f << j.str();
      f.close();
      if (!f) throw std::runtime_error(tmp_name + "/summary.json: write failed");
      staged->commit();
      std::cout << "results in " << c.output_directory << "/summary.json" << std::endl;
    } catch (const std::exception& e) {
      std::cerr << "error: cannot write the results to " << c.output_directory << ": " << e.what() << "\n";
      ok = 0;
    }
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return ok ? 0 : 1;
}

}  // namespace crushlab::fem

int crushlab_fem_main(int argc, char** argv) {
  crushlab::fem::MpiSession mpi(argc, argv);
  std::vector<std::string> args(argv + 1, argv + argc);
  return crushlab::fem::run_fem_command(args);
}
