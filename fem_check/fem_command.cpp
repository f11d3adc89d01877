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

#include "analytic.hpp"
#include "grain_problem.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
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

struct CaseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Key reference (printed by --keys, kept in sync with docs/fem_check.md).
struct KeyDoc { const char *key, *type, *def, *allowed, *meaning; };
const KeyDoc key_docs[] = {
    {"name", "string", "file stem", "", "case name; default output folder results/<name>"},
    {"grain.dimension", "integer", "3", "2, 3", "3: ball; 2: disc in plane stress (Brazilian test)"},
    {"grain.diameter", "number", "4e-3", "(0, inf)", "grain diameter d [m]"},
    {"grain.thickness", "number", "1e-3", "(0, inf)", "disc thickness t [m] (2D only)"},
    {"grain.youngs_modulus", "number", "90e9", "(0, inf)", "Young's modulus E [Pa]"},
    {"grain.poisson_ratio", "number", "0.08", "(-1, 0.5)", "Poisson's ratio"},
    {"mesh.fe_degree", "integer", "3", "[1, 4]", "polynomial degree of the displacement (Q_p)"},
    {"mesh.mapping_degree", "integer", "fe_degree", "[1, 4]", "degree of the curved-cell mapping"},
    {"mesh.generator", "string", "\"hyper_ball\"", "hyper_ball, gmsh", "hyper_ball: deal.II's hexahedral ball (more accurate per DOF, docs/fem_check.md); gmsh: meshes/sphere.geo / disc.geo graded toward the loads"},
    {"mesh.global_refinements", "integer", "1 (gmsh: 0)", "[0, 6]", "uniform refinements of the coarse mesh"},
    {"mesh.local_refinements", "integer", "0", "[0, 12]", "graded refinement cycles toward each load (load point, cap edge circle)"},
    {"mesh.local_refinement_factor", "number", "1.0", "(0, 10]", "refine cells whose centre is within factor x own diameter of the load point / cap edge (and cells overlapping a cap larger than its radius)"},
    {"mesh.gmsh_size_far", "number", "0.35 d (2D: 0.125 d)", "(0, d]", "gmsh: requested element size away from the loads [m] (cells after subdivision: about half)"},
    {"mesh.gmsh_size_load", "number", "0.1 d (2D: 0.025 d)", "(0, gmsh_size_far]", "gmsh: requested element size within a + size of each load point [m]"},
    {"mesh.gmsh_grading_distance", "number", "0.25 d", "[0, 2 d]", "gmsh: distance over which the size grows from gmsh_size_load to gmsh_size_far [m]"},
    {"mesh.gmsh_geo", "string", "meshes/sphere.geo (2D: disc.geo)", "existing file", "gmsh geometry (relative to the case file)"},
    {"mesh.gmsh_executable", "string", "\"gmsh\"", "", "gmsh program (searched in PATH)"},
    {"load.type", "string", "\"diametral\"", "diametral, contacts", "two opposite loads along load.axis, or the list [[load.contact]]"},
    {"load.force", "number", "required (diametral)", "(0, inf)", "force F on each of the two contacts [N]"},
    {"load.axis", "[3 numbers]", "[0, 0, 1] (2D: [0, 1, 0])", "non-zero", "loading axis (diametral)"},
    {"load.profile", "string", "\"uniform\"", "uniform, hertz, point", "contact pressure: uniform normal pressure on a cap, Hertzian, nodal point force"},
    {"load.cap_half_angle_deg", "number", "-", "(0, 60]", "cap half-angle alpha [deg] (contact radius a = R sin alpha)"},
    {"load.contact_radius", "number", "-", "(0, 0.866 R]", "contact radius a [m] (instead of the angle)"},
    {"load.contact[].direction", "[3 numbers]", "required", "non-zero", "outward direction of the contact point (contacts)"},
    {"load.contact[].force", "number", "required", "(0, inf)", "normal force pushing inward [N]"},
    {"load.contact[].profile / cap_half_angle_deg / contact_radius", "", "as load.*", "", "per contact"},
    {"solver.type", "string", "\"automatic\"", "automatic, cg_amg, direct", "linear solver: MUMPS direct up to solver.direct_max_dofs DOFs, else CG + BoomerAMG"},
    {"solver.direct_max_dofs", "integer", "60000", "[0, 10000000]", "largest system solved directly in automatic mode"},
    {"solver.tolerance", "number", "1e-10", "(0, 1e-3]", "relative residual of CG (true residual)"},
    {"solver.max_iterations", "integer", "10000", "[1, 1000000]", "CG iteration limit"},
    {"solver.amg_strong_threshold", "number", "0.6", "(0, 1)", "BoomerAMG strong threshold"},
    {"output.directory", "string", "results/<name>", "", "output folder (--output overrides)"},
    {"output.vtu", "bool", "true", "", "write grain.pvtu/.vtu (displacement, stress, principal stresses)"},
    {"output.profile_points", "integer", "101", "[3, 100001]", "points of the loading-axis profile"},
    {"output.exclusion_distance", "number", "0.1 d", "[0, d)", "points closer than a + this to a load point are excluded from the away-from-load maximum"},
    {"output.max_relative_imbalance", "number", "1e-3", "[0, 1]", "largest allowed |sum F_i n_i|/max F of the given contact loads (the discrete resultant is reported, not checked)"},
    {"study.global_refinements", "[integers]", "-", "[0, 6] each", "benchmark mode: run every combination of the study lists"},
    {"study.local_refinements", "[integers]", "-", "[0, 12] each", ""},
    {"study.fe_degrees", "[integers]", "-", "[1, 4] each", ""},
    {"study.cap_half_angles_deg", "[numbers]", "-", "(0, 60] each", "(diametral only)"},
    {"study.poisson_ratios", "[numbers]", "-", "(-1, 0.5) each", ""},
};

std::string where(const std::string& file, const toml::node* n) {
  std::ostringstream s;
  s << file << ":" << (n ? n->source().begin.line : 0);
  return s.str();
}

class Reader {
 public:
  Reader(std::string file, const toml::table& root) : file_(std::move(file)), root_(root) {}

  [[noreturn]] void fail(const toml::node* n, const std::string& key, const std::string& problem,
                         const std::string& allowed) const {
    std::ostringstream s;
    s << where(file_, n) << ": " << key << ": " << problem;
    if (!allowed.empty()) s << " (allowed: " << allowed << ")";
    throw CaseError(s.str());
  }

  // Reject keys of `t` not in `allowed`.
  void only(const toml::table& t, const std::string& prefix, const std::set<std::string>& allowed) const {
    for (const auto& [k, v] : t) {
      const std::string key(k.str());
      if (!allowed.count(key)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(&v, prefix + key, "unknown key", list);
      }
    }
  }

  const toml::table* table(const toml::table& parent, const std::string& key, const std::string& path) const {
    const toml::node* n = parent.get(key);
    if (!n) return nullptr;
    if (!n->is_table()) fail(n, path, "must be a table", "[" + path + "]");
    return n->as_table();
  }

  double number(const toml::table* t, const std::string& key, const std::string& path, double def, double lo, double hi,
                bool lo_open, bool hi_open, bool required = false) const {
    const toml::node* n = t ? t->get(key) : nullptr;
    std::ostringstream range;
    range << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    if (!n) {
      if (required) fail(t, path, "missing", range.str());
      return def;
    }
    if (!n->is_number()) fail(n, path, "must be a number", range.str());
    const double v = n->value<double>().value();
    if (!std::isfinite(v) || (lo_open ? v <= lo : v < lo) || (hi_open ? v >= hi : v > hi)) {
      std::ostringstream p;
      p << "value " << v << " out of range";
      fail(n, path, p.str(), range.str());
    }
    return v;
  }

  long integer(const toml::table* t, const std::string& key, const std::string& path, long def, long lo, long hi) const {
    const toml::node* n = t ? t->get(key) : nullptr;
    const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (!n) return def;
    if (!n->is_integer()) fail(n, path, "must be an integer", range);
    const long v = n->value<int64_t>().value();
    if (v < lo || v > hi) fail(n, path, "value " + std::to_string(v) + " out of range", range);
    return v;
  }

  std::string choice(const toml::table* t, const std::string& key, const std::string& path, const std::string& def,
                     const std::vector<std::string>& options) const {
    const toml::node* n = t ? t->get(key) : nullptr;
    std::string list;
    for (const auto& o : options) list += (list.empty() ? "" : ", ") + o;
    if (!n) return def;
    if (!n->is_string()) fail(n, path, "must be a string", list);
    const std::string v = n->value<std::string>().value();
    for (const auto& o : options)
      if (o == v) return v;
    fail(n, path, "unknown value \"" + v + "\"", list);
  }

  std::string string(const toml::table* t, const std::string& key, const std::string& path, const std::string& def) const {
    const toml::node* n = t ? t->get(key) : nullptr;
    if (!n) return def;
    if (!n->is_string()) fail(n, path, "must be a string", "");
    return n->value<std::string>().value();
  }

  bool boolean(const toml::table* t, const std::string& key, const std::string& path, bool def) const {
    const toml::node* n = t ? t->get(key) : nullptr;
    if (!n) return def;
    if (!n->is_boolean()) fail(n, path, "must be true or false", "true, false");
    return n->value<bool>().value();
  }

  std::array<double, 3> vector3(const toml::table* t, const std::string& key, const std::string& path,
                                std::array<double, 3> def, bool required = false) const {
    const toml::node* n = t ? t->get(key) : nullptr;
    if (!n) {
      if (required) fail(t, path, "missing", "[x, y, z], not all zero");
      return def;
    }
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3) fail(n, path, "must be an array of 3 numbers", "[x, y, z], not all zero");
    std::array<double, 3> v{};
    for (int i = 0; i < 3; ++i) {
      if (!(*a)[i].is_number()) fail(n, path, "must be an array of 3 numbers", "[x, y, z], not all zero");
      v[i] = (*a)[i].value<double>().value();
    }
    if (!(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] > 0)) fail(n, path, "must not be zero", "[x, y, z], not all zero");
    return v;
  }

  template <typename Check>
  std::vector<double> list(const toml::table* t, const std::string& key, const std::string& path, const std::string& allowed,
                           bool integers, Check check) const {
    const toml::node* n = t ? t->get(key) : nullptr;
    if (!n) return {};
    const toml::array* a = n->as_array();
    if (!a || a->empty()) fail(n, path, "must be a non-empty array", allowed);
    std::vector<double> out;
    for (const auto& e : *a) {
      if (integers ? !e.is_integer() : !e.is_number()) fail(n, path, integers ? "must hold integers" : "must hold numbers", allowed);
      const double v = e.value<double>().value();
      if (!check(v)) fail(n, path, "element out of range", allowed);
      out.push_back(v);
    }
    return out;
  }

  const std::string& file() const { return file_; }
  const toml::table& root() const { return root_; }

 private:
  std::string file_;
  const toml::table& root_;
};

// Loads are kept with the angle/radius as given; the radius is resolved per run (R, alpha).
struct LoadSpec {
  std::array<double, 3> direction{0, 0, 1};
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

LoadSpec read_load(const Reader& r, const toml::table* t, const std::string& prefix, double radius, bool need_direction) {
  LoadSpec l;
  l.profile = profile_of(r.choice(t, "profile", prefix + "profile", "uniform", {"uniform", "hertz", "point"}));
  if (need_direction) l.direction = r.vector3(t, "direction", prefix + "direction", {0, 0, 1}, true);
  l.force = r.number(t, "force", prefix + "force", 0, 0, inf, true, true, true);
  const bool has_angle = t && t->get("cap_half_angle_deg"), has_radius = t && t->get("contact_radius");
  if (has_angle && has_radius)
    r.fail(t->get("contact_radius"), prefix + "contact_radius", "give either cap_half_angle_deg or contact_radius", "one of them");
  if (has_angle) l.half_angle_deg = r.number(t, "cap_half_angle_deg", prefix + "cap_half_angle_deg", 0, 0, 60, true, false);
  if (has_radius)
    l.contact_radius = r.number(t, "contact_radius", prefix + "contact_radius", 0, 0, radius * std::sqrt(3.0) / 2, true, false);
  if (l.profile != PressureProfile::point && !has_angle && !has_radius)
    r.fail(t, prefix + "cap_half_angle_deg", "missing for profile uniform/hertz", "(0, 60] deg, or contact_radius (0, 0.866 R]");
  return l;
}

Case read_case(const std::string& file) {
  toml::table root;
  try {
    root = toml::parse_file(file);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << file << ":" << e.source().begin.line << ": " << e.description();
    throw CaseError(s.str());
  }
  const Reader r(file, root);
  r.only(root, "", {"name", "grain", "mesh", "load", "solver", "output", "study"});
  Case c;
  c.name = r.string(&root, "name", "name", fs::path(file).stem().string());

  const toml::table* grain = r.table(root, "grain", "grain");
  if (grain) r.only(*grain, "grain.", {"dimension", "diameter", "thickness", "youngs_modulus", "poisson_ratio"});
  GrainProblemParameters& p = c.base;
  p.dim = r.integer(grain, "dimension", "grain.dimension", 3, 2, 3);
  p.diameter = r.number(grain, "diameter", "grain.diameter", 4e-3, 0, inf, true, true);
  p.thickness = r.number(grain, "thickness", "grain.thickness", 1e-3, 0, inf, true, true);
  p.youngs_modulus = r.number(grain, "youngs_modulus", "grain.youngs_modulus", 90e9, 0, inf, true, true);
  p.poisson_ratio = r.number(grain, "poisson_ratio", "grain.poisson_ratio", 0.08, -1, 0.5, true, true);
  const double R = p.diameter / 2;

  const toml::table* mesh = r.table(root, "mesh", "mesh");
  if (mesh)
    r.only(*mesh, "mesh.", {"fe_degree", "mapping_degree", "generator", "global_refinements", "local_refinements",
                            "local_refinement_factor", "gmsh_size_far", "gmsh_size_load", "gmsh_grading_distance", "gmsh_geo",
                            "gmsh_executable"});
  p.fe_degree = r.integer(mesh, "fe_degree", "mesh.fe_degree", 3, 1, 4);
  p.mapping_degree = r.integer(mesh, "mapping_degree", "mesh.mapping_degree", p.fe_degree, 1, 4);
  const bool gmsh = r.choice(mesh, "generator", "mesh.generator", "hyper_ball", {"hyper_ball", "gmsh"}) == "gmsh";
  p.mesh_generator = gmsh ? MeshGenerator::gmsh : MeshGenerator::hyper_ball;
  if (gmsh) {
    const double d = p.diameter;
    p.gmsh_size_far = r.number(mesh, "gmsh_size_far", "mesh.gmsh_size_far", (p.dim == 3 ? 0.35 : 0.125) * d, 0, d, true, false);
    p.gmsh_size_load = r.number(mesh, "gmsh_size_load", "mesh.gmsh_size_load", std::min(p.gmsh_size_far, (p.dim == 3 ? 0.1 : 0.025) * d),
                                0, p.gmsh_size_far, true, false);
    p.gmsh_grading_distance = r.number(mesh, "gmsh_grading_distance", "mesh.gmsh_grading_distance", 0.25 * d, 0, 2 * d, false, false);
    p.gmsh_executable = r.string(mesh, "gmsh_executable", "mesh.gmsh_executable", "gmsh");
    if (p.gmsh_executable.empty()) r.fail(mesh->get("gmsh_executable"), "mesh.gmsh_executable", "must not be empty", "program name or path");
    if (mesh && mesh->get("gmsh_geo")) {
      fs::path geo(r.string(mesh, "gmsh_geo", "mesh.gmsh_geo", ""));
      if (geo.is_relative()) geo = fs::path(file).parent_path() / geo;
      if (!fs::is_regular_file(geo)) r.fail(mesh->get("gmsh_geo"), "mesh.gmsh_geo", "no such file: " + geo.string(), "an existing .geo file");
      p.gmsh_geo_file = fs::absolute(geo).string();
    }
  } else if (mesh) {
    for (const char* k : {"gmsh_size_far", "gmsh_size_load", "gmsh_grading_distance", "gmsh_geo", "gmsh_executable"})
      if (mesh->get(k)) r.fail(mesh->get(k), std::string("mesh.") + k, "only with mesh.generator = \"gmsh\"", "gmsh");
  }
  p.global_refinements = r.integer(mesh, "global_refinements", "mesh.global_refinements", gmsh ? 0 : 1, 0, 6);
  p.local_refinements = r.integer(mesh, "local_refinements", "mesh.local_refinements", 0, 0, 12);
  p.local_refinement_factor = r.number(mesh, "local_refinement_factor", "mesh.local_refinement_factor", 1.0, 0, 10, true, false);

  const toml::table* load = r.table(root, "load", "load");
  if (!load) throw CaseError(file + ":1: load: missing table (allowed: [load] with type = \"diametral\" or \"contacts\")");
  const std::string type = r.choice(load, "type", "load.type", "diametral", {"diametral", "contacts"});
  c.diametral = type == "diametral";
  if (c.diametral) {
    r.only(*load, "load.", {"type", "force", "axis", "profile", "cap_half_angle_deg", "contact_radius"});
    LoadSpec l = read_load(r, load, "load.", R, false);
    l.direction = r.vector3(load, "axis", "load.axis", p.dim == 3 ? std::array<double, 3>{0, 0, 1} : std::array<double, 3>{0, 1, 0});
    if (p.dim == 2 && l.direction[2] != 0) r.fail(load->get("axis"), "load.axis", "must lie in the x-y plane in 2D", "[x, y, 0]");
    c.loads.push_back(l);
    for (auto& x : l.direction) x = -x;
    c.loads.push_back(l);
  } else {
    r.only(*load, "load.", {"type", "contact"});
    const toml::node* arr = load->get("contact");
    if (!arr || !arr->is_array_of_tables() || arr->as_array()->size() < 2)
      r.fail(arr ? arr : load, "load.contact", "needs at least two [[load.contact]] tables", ">= 2 contacts");
    int k = 0;
    for (const auto& e : *arr->as_array()) {
      const std::string prefix = "load.contact[" + std::to_string(k++) + "].";
      r.only(*e.as_table(), prefix, {"direction", "force", "profile", "cap_half_angle_deg", "contact_radius"});
      LoadSpec l = read_load(r, e.as_table(), prefix, R, true);
      if (p.dim == 2 && l.direction[2] != 0) r.fail(e.as_table()->get("direction"), prefix + "direction", "must lie in the x-y plane in 2D", "[x, y, 0]");
      c.loads.push_back(l);
    }
  }

  const toml::table* solver = r.table(root, "solver", "solver");
  if (solver) r.only(*solver, "solver.", {"type", "direct_max_dofs", "tolerance", "max_iterations", "amg_strong_threshold"});
  {
    const std::string t = r.choice(solver, "type", "solver.type", "automatic", {"automatic", "cg_amg", "direct"});
    p.solver_type = t == "cg_amg" ? SolverType::cg_amg : t == "direct" ? SolverType::direct : SolverType::automatic;
    p.direct_solver_max_dofs = r.integer(solver, "direct_max_dofs", "solver.direct_max_dofs", 60000, 0, 10000000);
  }
  p.solver_tolerance = r.number(solver, "tolerance", "solver.tolerance", 1e-10, 0, 1e-3, true, false);
  p.solver_max_iterations = r.integer(solver, "max_iterations", "solver.max_iterations", 10000, 1, 1000000);
  p.amg_strong_threshold = r.number(solver, "amg_strong_threshold", "solver.amg_strong_threshold", 0.6, 0, 1, true, true);

  const toml::table* out = r.table(root, "output", "output");
  if (out) r.only(*out, "output.", {"directory", "vtu", "profile_points", "exclusion_distance", "max_relative_imbalance"});
  c.output_directory = r.string(out, "directory", "output.directory", "results/" + c.name);
  p.write_vtu = r.boolean(out, "vtu", "output.vtu", true);
  p.profile_points = r.integer(out, "profile_points", "output.profile_points", 101, 3, 100001);
  p.exclusion_distance = r.number(out, "exclusion_distance", "output.exclusion_distance", 0.1 * p.diameter, 0, p.diameter, false, true);
  p.max_relative_imbalance = r.number(out, "max_relative_imbalance", "output.max_relative_imbalance", 1e-3, 0, 1, false, false);

  const toml::table* study = r.table(root, "study", "study");
  if (study) {
    r.only(*study, "study.", {"global_refinements", "local_refinements", "fe_degrees", "cap_half_angles_deg", "poisson_ratios"});
    c.study_global = r.list(study, "global_refinements", "study.global_refinements", "[0, 6] each", true, [](double v) { return v >= 0 && v <= 6; });
    c.study_local = r.list(study, "local_refinements", "study.local_refinements", "[0, 12] each", true, [](double v) { return v >= 0 && v <= 12; });
    c.study_degree = r.list(study, "fe_degrees", "study.fe_degrees", "[1, 4] each", true, [](double v) { return v >= 1 && v <= 4; });
    c.study_angles = r.list(study, "cap_half_angles_deg", "study.cap_half_angles_deg", "(0, 60] each", false, [](double v) { return v > 0 && v <= 60; });
    c.study_nu = r.list(study, "poisson_ratios", "study.poisson_ratios", "(-1, 0.5) each", false, [](double v) { return v > -1 && v < 0.5; });
    if (!c.study_angles.empty() && !c.diametral)
      r.fail(study->get("cap_half_angles_deg"), "study.cap_half_angles_deg", "only for load.type = \"diametral\"", "diametral");
    if (!c.study_angles.empty() && c.loads[0].profile == PressureProfile::point)
      r.fail(study->get("cap_half_angles_deg"), "study.cap_half_angles_deg", "needs load.profile uniform or hertz", "uniform, hertz");
  }
  return c;
}

// ---- JSON ---------------------------------------------------------------------------------
class Json {
 public:
  Json& open(const std::string& key, char bracket) { sep(key); s_ << bracket; first_ = true; return *this; }
  Json& close(char bracket) { s_ << bracket; first_ = false; return *this; }
  Json& num(const std::string& key, double v) {
    sep(key);
    if (std::isfinite(v)) s_ << std::setprecision(10) << v; else s_ << "null";
    return *this;
  }
  Json& str(const std::string& key, const std::string& v) {
    sep(key);
    s_ << '"';
    for (char ch : v) { if (ch == '"' || ch == '\\') s_ << '\\'; s_ << ch; }
    s_ << '"';
    return *this;
  }
  Json& arr(const std::string& key, const std::vector<double>& v) {
    open(key, '[');
    for (double x : v) num("", x);
    return close(']');
  }
  std::string text() const { return s_.str() + "\n"; }

 private:
  void sep(const std::string& key) {
    if (!first_) s_ << ", ";
    first_ = false;
    if (!key.empty()) s_ << '"' << key << "\": ";
  }
  std::ostringstream s_;
  bool first_ = true;
};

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
                         ? analytic::SphereSeriesSolution::uniform_caps(R, p.youngs_modulus, p.poisson_ratio, l.force, std::asin(l.contact_radius / R), 2)
                         : analytic::SphereSeriesSolution::hertz_caps(R, p.youngs_modulus, p.poisson_ratio, l.force, l.contact_radius, 2);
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

void write_run(Json& j, const RunSpec& run, const GrainResults& r, const Reference& ref) {
  const GrainProblemParameters& p = run.prm;
  const double J = r.jaeger_stress;
  auto coef = [&](double s) { return J > 0 ? s / J : NAN; };
  j.open("", '{');
  j.num("dimension", p.dim).num("diameter", p.diameter).num("poisson_ratio", p.poisson_ratio).num("youngs_modulus", p.youngs_modulus);
  j.num("fe_degree", p.fe_degree).num("global_refinements", p.global_refinements).num("local_refinements", p.local_refinements);
  if (run.alpha_deg > 0) j.num("cap_half_angle_deg", run.alpha_deg);
  j.open("loads", '[');
  for (const auto& l : p.loads) {
    j.open("", '{');
    j.arr("direction", {l.direction[0], l.direction[1], l.direction[2]}).num("force", l.force).num("contact_radius", l.contact_radius);
    j.str("profile", l.profile == PressureProfile::uniform ? "uniform" : l.profile == PressureProfile::hertz ? "hertz" : "point");
    j.close('}');
  }
  j.close(']');
  j.open("mesh", '{').str("generator", p.mesh_generator == MeshGenerator::gmsh ? "gmsh" : "hyper_ball");
  if (p.mesh_generator == MeshGenerator::gmsh) {
    j.num("gmsh_size_far", p.gmsh_size_far).num("gmsh_size_load", p.gmsh_size_load).num("gmsh_grading_distance", p.gmsh_grading_distance);
    j.str("msh_file", r.mesh_file.empty() ? "" : fs::path(r.mesh_file).filename().string());
  }
  j.num("cells", r.n_cells).num("dofs", r.n_dofs).num("h_min", r.h_min).num("h_max", r.h_max).close('}');
  j.open("solver", '{').str("type", r.direct_solver ? "MUMPS direct" : "CG + BoomerAMG").num("cg_iterations", r.cg_iterations).num("mpi_ranks", r.n_mpi_ranks).num("assemble_seconds", r.assemble_seconds);
  j.num("solve_seconds", r.solve_seconds).num("total_seconds", r.total_seconds).num("peak_rss_mb_per_rank", r.peak_rss_mb).close('}');
  j.open("equilibrium", '{').arr("resultant_force", {r.applied_force[0], r.applied_force[1], r.applied_force[2]});
  j.arr("resultant_moment", {r.applied_moment[0], r.applied_moment[1], r.applied_moment[2]}).num("relative_imbalance", r.relative_imbalance).num("nominal_relative_imbalance", r.nominal_relative_imbalance).close('}');
  j.num("reference_force_F", r.reference_force).num("jaeger_stress", J);
  j.str("jaeger_definition", p.dim == 3 ? "F/d^2" : "F/(d t)");
  j.open("centre", '{').arr("stress_voigt_xx_yy_zz_yz_xz_xy", {r.centre_stress.begin(), r.centre_stress.end()});
  j.num("sigma_transverse", r.centre_transverse).num("sigma_axial", r.centre_axial).num("coefficient", coef(r.centre_transverse));
  j.num("ratio_to_jaeger", coef(r.centre_transverse));
  if (std::isfinite(ref.centre_transverse)) {
    j.num("analytic_sigma_transverse", ref.centre_transverse).num("analytic_sigma_axial", ref.centre_axial);
    j.num("relative_error", r.centre_transverse / ref.centre_transverse - 1).str("analytic_source", ref.source);
  }
  j.close('}');
  j.open("axis", '{').num("max_sigma_transverse", r.axis_max_transverse).num("at_s", r.axis_max_transverse_s);
  j.num("coefficient", coef(r.axis_max_transverse)).num("ratio_to_jaeger", coef(r.axis_max_transverse));
  std::vector<double> s, st, sa, s1;
  for (const auto& pp : r.axis_profile) { s.push_back(pp.s); st.push_back(pp.sigma_transverse); sa.push_back(pp.sigma_axial); s1.push_back(pp.sigma_1); }
  j.arr("s", s).arr("sigma_transverse", st).arr("sigma_axial", sa).arr("sigma_1", s1).close('}');
  j.open("max_principal_away_from_loads", '{').num("value", r.max_principal_away);
  j.arr("location", {r.max_principal_away_location.begin(), r.max_principal_away_location.end()});
  j.num("exclusion_distance", p.exclusion_distance).str("excluded", "points within contact_radius + exclusion_distance of a load point");
  j.num("coefficient", coef(r.max_principal_away)).num("ratio_to_jaeger", coef(r.max_principal_away)).close('}');
  j.open("max_principal_overall", '{').num("value", r.max_principal_overall);
  j.arr("location", {r.max_principal_overall_location.begin(), r.max_principal_overall_location.end()}).close('}');
  j.close('}');
}

void usage(std::ostream& o) {
  o << "usage: crushlab fem <case.toml> [--output DIR] [--overwrite]\n"
       "       crushlab fem --keys      (list every case key)\n";
}

}  // namespace

int run_fem_command(const std::vector<std::string>& args) {
  const bool root = MpiSession::rank() == 0;
  std::string case_file, output;
  bool overwrite = false;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--keys") {
      if (root)
        for (const auto& k : key_docs)
          std::cout << k.key << "  [" << k.type << ", default " << k.def << (k.allowed[0] ? ", allowed " : "") << k.allowed << "]  " << k.meaning << "\n";
      return 0;
    } else if (args[i] == "--overwrite") {
      overwrite = true;
    } else if (args[i] == "--output") {
      if (i + 1 >= args.size()) { if (root) usage(std::cerr); return 1; }
      output = args[++i];
    } else if (args[i] == "-h" || args[i] == "--help") {
      if (root) usage(std::cout);
      return 0;
    } else if (!args[i].empty() && args[i][0] == '-') {
      if (root) { std::cerr << "crushlab fem: unknown option " << args[i] << "\n"; usage(std::cerr); }
      return 1;
    } else if (case_file.empty()) {
      case_file = args[i];
    } else {
      if (root) usage(std::cerr);
      return 1;
    }
  }
  if (case_file.empty()) { if (root) usage(std::cerr); return 1; }

  Case c;
  try {
    if (!fs::exists(case_file)) throw CaseError(case_file + ": no such file");
    c = read_case(case_file);
  } catch (const CaseError& e) {
    if (root) std::cerr << e.what() << "\n";
    return 1;
  }
  if (!output.empty()) c.output_directory = output;
  const fs::path out_dir(c.output_directory);
  if (fs::exists(out_dir) && !fs::is_empty(out_dir) && !overwrite) {
    if (root) std::cerr << "crushlab fem: output directory " << out_dir.string() << " exists and is not empty (use --overwrite)\n";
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
              cl.force = s.force;
              cl.profile = s.profile;
              const double angle = (c.diametral && !c.study_angles.empty()) ? alpha : s.half_angle_deg;
              cl.contact_radius = s.profile == PressureProfile::point ? 0.0
                                  : angle > 0                             ? R * std::sin(angle * pi / 180)
                                                                          : s.contact_radius;
              run.prm.loads.push_back(cl);
            }
            run.alpha_deg = run.prm.loads[0].contact_radius > 0 ? std::asin(run.prm.loads[0].contact_radius / R) * 180 / pi : 0.0;
            runs.push_back(run);
          }

  // Write into a temporary sibling folder, then move it into place.
  const fs::path tmp = out_dir.string() + ".tmp-" + std::to_string(::getpid());
  std::string tmp_name = tmp.string();
  {
    // All ranks must use rank 0's name (pids differ).
    std::vector<char> buf(tmp_name.begin(), tmp_name.end());
    int n = buf.size();
    MPI_Bcast(&n, 1, MPI_INT, 0, MPI_COMM_WORLD);
    buf.resize(n);
    MPI_Bcast(buf.data(), n, MPI_CHAR, 0, MPI_COMM_WORLD);
    tmp_name.assign(buf.begin(), buf.end());
  }
  int ok = 1;
  if (root) {
    std::error_code ec;
    fs::remove_all(tmp_name, ec);
    fs::create_directories(tmp_name, ec);
    if (ec) { std::cerr << "crushlab fem: cannot create " << tmp_name << ": " << ec.message() << "\n"; ok = 0; }
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!ok) return 1;

  Json j;
  j.open("", '{').str("case", fs::absolute(case_file).string()).str("name", c.name).str("tool", "crushlab fem (deal.II + PETSc)");
  j.str("mode", runs.size() > 1 ? "study" : "single").open("runs", '[');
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
        std::cout << "  dofs " << r.n_dofs << ", CG " << r.cg_iterations << " it, " << r.total_seconds << " s; centre "
                  << r.centre_transverse / r.jaeger_stress << " x Jaeger";
        if (std::isfinite(ref.centre_transverse)) std::cout << " (analytic " << ref.centre_transverse / r.jaeger_stress << ")";
        std::cout << ", axis max " << r.axis_max_transverse / r.jaeger_stress << ", away-from-load max "
                  << r.max_principal_away / r.jaeger_stress << std::endl;
      }
      write_run(j, run, r, ref);
    }
  } catch (const std::exception& e) {
    if (root) {
      std::cerr << "crushlab fem: " << case_file << ": " << e.what() << "\n";
      std::error_code ec;
      fs::remove_all(tmp_name, ec);
    }
    return 1;
  }
  j.close(']').close('}');
  if (root) {
    std::ofstream(tmp_name + "/summary.json") << j.text();
    std::error_code ec;
    if (fs::exists(out_dir)) fs::remove_all(out_dir, ec);
    if (out_dir.has_parent_path()) fs::create_directories(out_dir.parent_path(), ec);
    fs::rename(tmp_name, out_dir, ec);
    if (ec) { std::cerr << "crushlab fem: cannot move results to " << out_dir.string() << ": " << ec.message() << "\n"; ok = 0; }
    else std::cout << "results in " << out_dir.string() << "/summary.json" << std::endl;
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
