#include "setup/shared_keys.hpp"

namespace crushlab {

Keys<Material> elastic_material_keys(const std::string& p, const std::string& friction_default,
                                     const std::string& friction_meaning) {
  using M = Material;
  return {
      number(p + "young_modulus", &M::young_modulus, kMaterialRanges.young_modulus, "required", "Young's modulus E [Pa] (report Table 3: 90e9)"),
      number(p + "poisson_ratio", &M::poisson_ratio, kMaterialRanges.poisson_ratio, "required", "Poisson's ratio ν (report: 0.08)"),
      number(p + "density", &M::density, kMaterialRanges.density, "required", "ρ [kg/m³] (report: 2650)"),
      number(p + "friction", &M::friction, kMaterialRanges.friction, friction_default, friction_meaning),
  };
}

std::string material_range_error(const Material& m) {
  const MaterialRanges& r = kMaterialRanges;
  const std::pair<const char*, std::pair<double, const Range*>> values[] = {
      {"young_modulus", {m.young_modulus, &r.young_modulus}}, {"poisson_ratio", {m.poisson_ratio, &r.poisson_ratio}},
      {"density", {m.density, &r.density}},                   {"friction", {m.friction, &r.friction}},
      {"damping_ratio", {m.damping_ratio, &r.damping_ratio}}};
  for (const auto& [key, v] : values)
    if (!v.second->contains(v.first)) return std::string(key) + " = " + exact_number(v.first) + " is not in " + v.second->describe();
  return "";
}

void read_elastic_material(CheckedTable& t, Material& m, const std::string& friction_default) {
  read_keys(t, elastic_material_keys(KeySchema::normalize(t.path()) + ".", friction_default, ""), m);
}

Keys<BondProperties> bond_property_keys(const std::string& p) {
  using B = BondProperties;
  return {
      number(p + "radius_multiplier", &B::radius_multiplier, right_closed(0.0, 1.0), "0.5",
             "α_rad: bond radius = α_rad min(R_A, R_B) (report: 0.5)"),
      number(p + "normal_stiffness", &B::normal_stiffness, positive(), "required",
             "k̄ⁿ per unit area [Pa/m] (report: 475 GPa/mm = 4.75e14)"),
      number_or(p + "shear_stiffness", &B::shear_stiffness, positive(), &B::normal_stiffness, "= normal_stiffness",
                "k̄ˢ per unit area [Pa/m]"),
      number(p + "tensile_strength", &B::tensile_strength, positive(), "required", "σ̄_c [Pa] (report: 465e6)"),
      number_or(p + "shear_strength", &B::shear_strength, positive(), &B::tensile_strength, "= tensile_strength", "τ̄_c [Pa]"),
  };
}

BondProperties read_bond_properties(CheckedTable& t) {
  BondProperties b;
  read_keys(t, bond_property_keys(KeySchema::normalize(t.path()) + "."), b);
  return b;
}

void read_micrograin_tables(CheckedTable& top, Material& material, BondProperties& bond) {
  auto mt = top.table("material");
  if (!mt) top.fail("", "missing required table [material] (micrograins, report Table 3)");
  material.name = "micrograin";
  read_elastic_material(*mt, material, "required");
  mt->finish();
  auto bt = top.table("bond");
  if (!bt) top.fail("", "missing required table [bond] (parallel bonds, report Table 3)");
  bond = read_bond_properties(*bt);
  bt->finish();
}

void read_output_table(CheckedTable& top, const std::string& name, std::string& directory, bool& plots,
                       double* checkpoint_minutes) {
  directory = "results/" + name;
  plots = true;
  if (checkpoint_minutes) *checkpoint_minutes = 10;
  if (auto ot = top.table("output")) {
    directory = ot->string("directory", directory);
    if (directory.empty()) ot->fail("directory", "must not be empty");
    plots = ot->boolean("plots", true);
    if (checkpoint_minutes) *checkpoint_minutes = ot->number("checkpoint_minutes", non_negative(), 10.0);
    ot->finish();
  }
}

Keys<TimeStepPolicy> time_step_keys(const std::string& p, const std::string& auto_meaning) {
  using P = TimeStepPolicy;
  return {
      documented<P>({p + "time_step", "number or \"auto\"", "\"auto\"", "(0, inf)", "time step [s]; \"auto\": " + auto_meaning},
                    [](CheckedTable& t, const std::string& k, P& x) {
                      if (const toml::node* n = t.raw(k); n && !(n->is_string() && *n->value<std::string>() == "auto")) {
                        x.automatic = false;
                        x.fixed = t.number(k, positive());
                      }
                    }),
      number(p + "time_step_safety", &P::safety, right_closed(0.0, 1.0), "0.8",
             "auto mode: dt = min(safety x the block-Gershgorin stability bound 2/omega, min(safety, 0.5) x the Rayleigh step) (docs/physics.md §3)"),
      flag(p + "force_time_step", &P::force, "false",
           "accept a fixed time_step above the critical estimate (otherwise an error naming the limiting particle)"),
      number(p + "steps_per_impact", &P::steps_per_impact, non_negative(), "50",
             "\"auto\" also keeps the step below the estimated shortest collision duration (Hertz t_c = 2.868 (m*²/(R* E*² v))^(1/5) at the current largest speed) divided by this: an accuracy bound on top of the stability bound; 0 = stability only"),
  };
}

std::vector<KeyDoc> join(std::initializer_list<std::vector<KeyDoc>> parts) {
  std::vector<KeyDoc> out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

}  // namespace crushlab
