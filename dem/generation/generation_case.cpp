#include "generation/generation_case.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "generation/macrograin_generation.hpp"
#include "contact/law_keywords.hpp"
#include "io/checked_table.hpp"
#include "io/key_table.hpp"
#include "setup/shared_keys.hpp"

namespace crushlab {

namespace {
using C = GenerationCase;
using G = GenerationSpec;

const Keywords<bool>& trim_keywords() {  // true: by centre
  static const Keywords<bool> k = {{"inside", false}, {"centre", true}};
  return k;
}
const Keywords<bool>& shape_keywords() {  // true: cylinder
  static const Keywords<bool> k = {{"sphere", false}, {"cylinder", true}};
  return k;
}
const Keywords<G::IsotropicMethod>& isotropic_method_keywords() {
  static const Keywords<G::IsotropicMethod> k = {{"walls", G::IsotropicMethod::kWalls}, {"radius_scaling", G::IsotropicMethod::kRadiusScaling}};
  return k;
}

// Every key of a grain generation case, once: the reader below walks it and generation_case_keys() documents it.
const Keys<C>& generation_keys() {
  static const Keys<C> keys = concat<C>({
      nest(&C::spec, concat<G>({{
          name_key<G>(&G::name, "grain name (written into the grain file's metadata)"),
          number("grain.diameter", &G::diameter, positive(), "required", "macrograin diameter D [m]", "> 2 d_max"),
          number("grain.d_min", &G::d_min, positive(), "required", "smallest micrograin diameter [m]"),
          documented<G>({"grain.d_max", "number", "d_min", ">= d_min", "largest micrograin diameter [m]; diameters uniform in [d_min, d_max]"},
                        [](CheckedTable& t, const std::string& k, G& g) {
                          g.d_max = t.number(k, positive(), g.d_min);
                          if (g.d_max < g.d_min) t.fail(k, "must be >= d_min");
                          if (!(g.diameter > 2 * g.d_max)) t.fail("diameter", "must exceed 2 d_max (a grain of several micrograins)");
                        }),
          number("grain.void_ratio", &G::void_ratio, open(0.0, 10.0), "0.54", "target void ratio of the box fill (sets the number of balls)"),
          number("grain.isotropic_stress", &G::isotropic_stress, positive(), "1000", "servo stress of step 2 [Pa]"),
          documented<G>({"grain.core_diameter", "number", "D/2", "(0, D]", "measurement sphere for the core void ratio [m]"},
                        [](CheckedTable& t, const std::string& k, G& g) {
                          g.core_diameter = t.has(k) ? t.number(k, positive()) : 0.0;
                          if (g.core_diameter > g.diameter) t.fail(k, "must not exceed the grain diameter");
                        }),
          documented<G>({"grain.box_margin", "number", "0", "> -(2 d_max + 0.3 D)", "box side = D + 2 d_max + margin [m]; a negative margin makes the box smaller than D: its walls then cut flat faces into the grain or cylinder (a Brazilian disc with loading flats)"},
                        [](CheckedTable& t, const std::string& k, G& g) {
                          g.box_margin = t.number(k, open(-(2 * g.d_max + 0.3 * g.diameter), 1e300), 0.0);
                        }),
          choice("grain.shape", &G::cylinder, shape_keywords(), "sphere", "step 5 trims to a sphere of diameter D (a macrograin), or to a cylinder of diameter D and height `height` along z (a material specimen for `crushlab calibrate`: uniaxial test, Brazilian disc)"),
          documented<G>({"grain.height", "number or \"box\"", "D", "(2 d_max, D], \"box\"", "cylinder height [m], trimmed like the mantle; \"box\": the whole height of the box of step 1 (D + 2 d_max + margin, at 1 kPa), not trimmed: the ends are the box walls, flat as platens need them (uniaxial specimens)"},
                        [](CheckedTable& t, const std::string& k, G& g) {
                          if (t.has(k) && !g.cylinder) t.fail(k, "is only for shape = \"cylinder\"");
                          if (const toml::node* n = t.raw(k); g.cylinder && n && n->is_string()) {
                            if (*n->value<std::string>() != "box") t.fail(k, "must be a number or \"box\"");
                            g.height_box = true;
                            g.height = g.diameter + 2 * g.d_max + g.box_margin;
                          } else {
                            g.height = g.cylinder ? t.number(k, right_closed(2 * g.d_max, g.diameter), g.diameter) : 0.0;
                          }
                          if (g.cylinder && g.core_diameter > g.height) t.fail("core_diameter", "must not exceed the cylinder height");
                        }),
          choice("grain.trim", &G::trim_by_centre, trim_keywords(), "inside", "step 5: remove balls not entirely inside the sphere (report text), or keep those whose centre is inside"),
          integer("grain.seed", &G::seed, 0, 1L << 62, "1", "every random choice of the procedure"),
          choice("grain.isotropic_stress_method", &G::isotropic_method, isotropic_method_keywords(), "radius_scaling", "step 2: servo walls move until the stress is isotropic (report §2 text), or the box of step 1 stays fixed and all radii are scaled by one factor per servo step (Potyondy & Cundall 2004, §3.1)"),
          number("grain.stress_tolerance", &G::stress_tolerance, right_closed(0.0, 0.5), "0.01", "radius scaling: relative tolerance of the mean wall stress"),
      }, nest(&G::material, Keys<Material>{
          number("material.young_modulus", &Material::young_modulus, positive(), "10e6", "generation contacts, frictionless (report: contact stiffness modulus 10 MPa): the Hertz modulus, or E_c of the linear law (contact_law) [Pa]"),
          number("material.poisson_ratio", &Material::poisson_ratio, open(-1.0, 0.5), "0.08", "Poisson's ratio of the generation contacts"),
          number("material.density", &Material::density, positive(), "2650", "[kg/m³]"),
      }), {choice("material.contact_law", &G::contact_law, normal_law_keywords(), "hertz",
                  "law of the generation contacts: \"hertz\" (the committed grains: young_modulus is the balls' Hertz modulus) or \"linear\" (the report's PFC3D 3.1 reading: young_modulus is PFC's contact modulus E_c, each ball's springs k_n = k_s = 4 R̄ E_c with R̄ = (d_min + d_max)/4, in series; Potyondy & Cundall 2004)")}})),
      {documented<C>({"output.file", "string", "required", "not empty", "grain file to write (relative to the case file's folder); FILE.json (properties) and FILE.vtp (ParaView: balls as points with `radius`, bonds as lines with `bond_state`) are written beside it; existing files are replaced only with `--overwrite`"},
                     [](CheckedTable& t, const std::string& k, C& c) {
                       std::filesystem::path f = t.string(k);
                       if (f.empty()) t.fail(k, "must not be empty");
                       if (f.is_relative()) f = std::filesystem::path(t.file()).parent_path() / f;
                       c.output = f.string();
                     })},
  });
  return keys;
}
}  // namespace

const KeySchema& generation_case_keys() { return case_schema("generation", generation_keys()); }

GenerationCase read_generation_case(const std::string& path, const CaseOverrides& overrides) {
  GenerationCase c;
  c.file = path;
  c.overrides = overrides;
  toml::table root = parse_case_file(path, nullptr, overrides);
  CheckedTable top(root, path, "", &generation_case_keys());
  GenerationSpec& g = c.spec;
  read_keys(top, generation_keys(), c);
  read_table(top, "grain", generation_keys(), c, "missing required table [grain]");
  g.material.name = "generation";
  read_table(top, "material", generation_keys(), c);
  read_table(top, "output", generation_keys(), c, "missing required table [output] with file = \"...\"");
  top.finish();
  try {
    check_generation_size(g);  // the box of step 1, refused before anything runs (also by crushlab check)
  } catch (const CaseError& e) {
    throw CaseError(path + ": " + e.what());
  }
  return c;
}

}  // namespace crushlab
