#include "generation/generation_case.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "generation/macrograin_generation.hpp"
#include "io/checked_table.hpp"

namespace crushlab {

const KeySchema& generation_case_keys() {
  static const KeySchema schema("generation", {
    {"name", "string", "file stem", "", "grain name (written into the grain file's metadata)"},
    {"grain.diameter", "number", "required", "> 2 d_max", "macrograin diameter D [m]"},
    {"grain.d_min", "number", "required", "(0, inf)", "smallest micrograin diameter [m]"},
    {"grain.d_max", "number", "d_min", ">= d_min", "largest micrograin diameter [m]; diameters uniform in [d_min, d_max]"},
    {"grain.void_ratio", "number", "0.54", "(0, 10)", "target void ratio of the box fill (sets the number of balls)"},
    {"grain.isotropic_stress", "number", "1000", "(0, inf)", "servo stress of step 2 [Pa]"},
    {"grain.core_diameter", "number", "D/2", "(0, D]", "measurement sphere for the core void ratio [m]"},
    {"grain.box_margin", "number", "0", "> -(2 d_max + 0.3 D)", "box side = D + 2 d_max + margin [m]; a negative margin makes the box smaller than D: its walls then cut flat faces into the grain or cylinder (a Brazilian disc with loading flats)"},
    {"grain.shape", "string", "\"sphere\"", "\"sphere\", \"cylinder\"", "step 5 trims to a sphere of diameter D (a macrograin), or to a cylinder of diameter D and height `height` along z (a material specimen for `crushlab calibrate`: uniaxial test, Brazilian disc)"},
    {"grain.height", "number or \"box\"", "D", "(2 d_max, D], \"box\"", "cylinder height [m], trimmed like the mantle; \"box\": the whole height of the box of step 1 (D + 2 d_max + margin, at 1 kPa), not trimmed: the ends are the box walls, flat as platens need them (uniaxial specimens)"},
    {"grain.trim", "string", "\"inside\"", "\"inside\", \"centre\"", "step 5: remove balls not entirely inside the sphere (report text), or keep those whose centre is inside"},
    {"grain.seed", "integer", "1", "[0, 2^62]", "every random choice of the procedure"},
    {"grain.isotropic_stress_method", "string", "\"radius_scaling\"", "\"walls\", \"radius_scaling\"", "step 2: servo walls move until the stress is isotropic (report §2 text), or the box of step 1 stays fixed and all radii are scaled by one factor per servo step (Potyondy & Cundall 2004, §3.1)"},
    {"grain.stress_tolerance", "number", "0.01", "(0, 0.5]", "radius scaling: relative tolerance of the mean wall stress"},
    {"material.young_modulus", "number", "10e6", "(0, inf)", "generation contacts, frictionless Hertz (report: contact stiffness modulus 10 MPa) [Pa]"},
    {"material.poisson_ratio", "number", "0.08", "(-1, 0.5)", "Poisson's ratio of the generation contacts"},
    {"material.density", "number", "2650", "(0, inf)", "[kg/m³]"},
    {"output.file", "string", "required", "not empty", "grain file to write (relative to the case file's folder); FILE.json (properties) and FILE.vtp (ParaView: balls as points with `radius`, bonds as lines with `bond_state`) are written beside it; existing files are replaced only with `--overwrite`"},
  });
  return schema;
}

GenerationCase read_generation_case(const std::string& path, const CaseOverrides& overrides) {
  GenerationCase c;
  c.file = path;
  c.overrides = overrides;
  toml::table root = parse_case_file(path, nullptr, overrides);
  CheckedTable top(root, path, "", &generation_case_keys());
  GenerationSpec& g = c.spec;
  g.name = top.string("name", std::filesystem::path(path).stem().string());
  auto gt = top.table("grain");
  if (!gt) top.fail("", "missing required table [grain]");
  g.diameter = gt->number("diameter", positive());
  g.d_min = gt->number("d_min", positive());
  g.d_max = gt->number("d_max", positive(), g.d_min);
  if (g.d_max < g.d_min) gt->fail("d_max", "must be >= d_min");
  if (!(g.diameter > 2 * g.d_max)) gt->fail("diameter", "must exceed 2 d_max (a grain of several micrograins)");
  g.void_ratio = gt->number("void_ratio", open(0.0, 10.0), 0.54);
  g.isotropic_stress = gt->number("isotropic_stress", positive(), 1e3);
  g.core_diameter = gt->has("core_diameter") ? gt->number("core_diameter", positive()) : 0.0;
  if (g.core_diameter > g.diameter) gt->fail("core_diameter", "must not exceed the grain diameter");
  g.box_margin = gt->number("box_margin", open(-(2 * g.d_max + 0.3 * g.diameter), 1e300), 0.0);
  g.seed = static_cast<std::uint64_t>(gt->integer("seed", 0, 1L << 62, 1));
  g.trim_by_centre = gt->string("trim", "inside", {"inside", "centre"}) == "centre";
  g.cylinder = gt->string("shape", "sphere", {"sphere", "cylinder"}) == "cylinder";
  if (gt->has("height") && !g.cylinder) gt->fail("height", "is only for shape = \"cylinder\"");
  if (const toml::node* n = gt->raw("height"); g.cylinder && n && n->is_string()) {
    if (*n->value<std::string>() != "box") gt->fail("height", "must be a number or \"box\"");
    g.height_box = true;
    g.height = g.diameter + 2 * g.d_max + g.box_margin;
  } else {
    g.height = g.cylinder ? gt->number("height", right_closed(2 * g.d_max, g.diameter), g.diameter) : 0.0;
  }
  if (g.cylinder && g.core_diameter > g.height) gt->fail("core_diameter", "must not exceed the cylinder height");
  g.isotropic_method = gt->string("isotropic_stress_method", "radius_scaling", {"walls", "radius_scaling"}) == "walls"
                           ? GenerationSpec::IsotropicMethod::kWalls
                           : GenerationSpec::IsotropicMethod::kRadiusScaling;
  g.stress_tolerance = gt->number("stress_tolerance", right_closed(0.0, 0.5), 0.01);
  gt->finish();
  g.material.name = "generation";
  g.material.young_modulus = 10e6;
  g.material.poisson_ratio = 0.08;
  g.material.density = 2650;
  if (auto mt = top.table("material")) {
    g.material.young_modulus = mt->number("young_modulus", positive(), 10e6);
    g.material.poisson_ratio = mt->number("poisson_ratio", open(-1.0, 0.5), 0.08);
    g.material.density = mt->number("density", positive(), 2650.0);
    mt->finish();
  }
  auto ot = top.table("output");
  if (!ot) top.fail("", "missing required table [output] with file = \"...\"");
  std::filesystem::path f = ot->string("file");
  if (f.empty()) ot->fail("file", "must not be empty");
  if (f.is_relative()) f = std::filesystem::path(path).parent_path() / f;
  c.output = f.string();
  ot->finish();
  top.finish();
  try {
    check_generation_size(g);  // the box of step 1, refused before anything runs (also by crushlab check)
  } catch (const CaseError& e) {
    throw CaseError(path + ": " + e.what());
  }
  return c;
}

}  // namespace crushlab
