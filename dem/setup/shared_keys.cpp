#include "setup/shared_keys.hpp"

namespace crushlab {

void read_elastic_material(CheckedTable& t, Material& m, std::optional<double> default_friction) {
  m.young_modulus = t.number("young_modulus", positive());
  m.poisson_ratio = t.number("poisson_ratio", open(-1.0, 0.5));
  m.density = t.number("density", positive());
  m.friction = t.number("friction", non_negative(), default_friction);
}

std::vector<KeyDoc> elastic_material_keys(const std::string& prefix, const std::string& friction_default,
                                          const std::string& friction_meaning) {
  return {
      {prefix + "young_modulus", "number", "required", "(0, inf)", "Young's modulus E [Pa] (report Table 3: 90e9)"},
      {prefix + "poisson_ratio", "number", "required", "(-1, 0.5)", "Poisson's ratio ν (report: 0.08)"},
      {prefix + "density", "number", "required", "(0, inf)", "ρ [kg/m³] (report: 2650)"},
      {prefix + "friction", "number", friction_default, "[0, inf)", friction_meaning},
  };
}

BondProperties read_bond_properties(CheckedTable& t) {
  BondProperties b;
  b.radius_multiplier = t.number("radius_multiplier", right_closed(0.0, 1.0), 0.5);
  b.normal_stiffness = t.number("normal_stiffness", positive());
  b.shear_stiffness = t.number("shear_stiffness", positive(), b.normal_stiffness);
  b.tensile_strength = t.number("tensile_strength", positive());
  b.shear_strength = t.number("shear_strength", positive(), b.tensile_strength);
  return b;
}

std::vector<KeyDoc> bond_property_keys(const std::string& prefix) {
  return {
      {prefix + "radius_multiplier", "number", "0.5", "(0, 1]", "α_rad: bond radius = α_rad min(R_A, R_B) (report: 0.5)"},
      {prefix + "normal_stiffness", "number", "required", "(0, inf)", "k̄ⁿ per unit area [Pa/m] (report: 475 GPa/mm = 4.75e14)"},
      {prefix + "shear_stiffness", "number", "= normal_stiffness", "(0, inf)", "k̄ˢ per unit area [Pa/m]"},
      {prefix + "tensile_strength", "number", "required", "(0, inf)", "σ̄_c [Pa] (report: 465e6)"},
      {prefix + "shear_strength", "number", "= tensile_strength", "(0, inf)", "τ̄_c [Pa]"},
  };
}

void read_micrograin_tables(CheckedTable& top, Material& material, BondProperties& bond) {
  auto mt = top.table("material");
  if (!mt) top.fail("", "missing required table [material] (micrograins, report Table 3)");
  material.name = "micrograin";
  read_elastic_material(*mt, material, std::nullopt);
  mt->finish();
  auto bt = top.table("bond");
  if (!bt) top.fail("", "missing required table [bond] (parallel bonds, report Table 3)");
  bond = read_bond_properties(*bt);
  bt->finish();
}

void read_output_table(CheckedTable& top, const std::string& name, std::string& directory, bool& plots) {
  directory = "results/" + name;
  plots = true;
  if (auto ot = top.table("output")) {
    directory = ot->string("directory", directory);
    if (directory.empty()) ot->fail("directory", "must not be empty");
    plots = ot->boolean("plots", true);
    ot->finish();
  }
}

TimeStepPolicy read_time_step_policy(CheckedTable& t) {
  TimeStepPolicy p;
  if (const toml::node* n = t.raw("time_step"); n && !(n->is_string() && *n->value<std::string>() == "auto")) {
    p.automatic = false;
    p.fixed = t.number("time_step", positive());
  }
  p.safety = t.number("time_step_safety", right_closed(0.0, 1.0), 0.8);
  p.force = t.boolean("force_time_step", false);
  p.steps_per_impact = t.number("steps_per_impact", non_negative(), 50.0);
  return p;
}

std::vector<KeyDoc> time_step_keys(const std::string& prefix, const std::string& auto_meaning) {
  return {
      {prefix + "time_step", "number or \"auto\"", "\"auto\"", "(0, inf)", "time step [s]; \"auto\": " + auto_meaning},
      {prefix + "time_step_safety", "number", "0.8", "(0, 1]", "auto mode: dt = min(safety x the block-Gershgorin stability bound 2/omega, min(safety, 0.5) x the Rayleigh step) (docs/physics.md §3)"},
      {prefix + "force_time_step", "bool", "false", "",
       "accept a fixed time_step above the critical estimate (otherwise an error naming the limiting particle)"},
      {prefix + "steps_per_impact", "number", "50", "[0, inf)",
       "\"auto\" also keeps the step below the estimated shortest collision duration (Hertz t_c = 2.868 (m*²/(R* E*² v))^(1/5) at the current largest speed) divided by this: an accuracy bound on top of the stability bound; 0 = stability only"},
  };
}

std::vector<KeyDoc> join(std::initializer_list<std::vector<KeyDoc>> parts) {
  std::vector<KeyDoc> out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

}  // namespace crushlab
