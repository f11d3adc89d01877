// The key groups that several case kinds share (io/key_table.hpp declarations), so that a key
// means the same thing, is checked the same way and is documented once in a scene case
// (scene/scene_case.cpp), a crushing case (crush/crush_case.cpp) and the other protocols. Each
// group is declared under a prefix ("material.", "material[].", "grain[].bond.") and placed in its
// case with nest(); its reader reads the group from one table.
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bonds/bond_store.hpp"
#include "core/material.hpp"
#include "engine/time_step_policy.hpp"
#include "io/checked_table.hpp"
#include "io/key_docs.hpp"
#include "io/key_table.hpp"

namespace crushlab {

// The ranges of a material's values, declared once: elastic_material_keys and the scene case's
// damping_ratio read against them, and Python's Simulation.add_material checks its arguments
// with material_range_error.
struct MaterialRanges {
  Range young_modulus = positive(), poisson_ratio = open(-1.0, 0.5), density = positive(), friction = non_negative(),
        damping_ratio = closed(0.0, 1.0);
};
inline const MaterialRanges kMaterialRanges{};
// The first value of `m` outside its range, as "poisson_ratio = 0.5 is not in (-1, 0.5)" (key names
// of the case files); empty when every value is in range.
std::string material_range_error(const Material& m);

// young_modulus (0, inf) Pa, poisson_ratio (-1, 0.5), density (0, inf) kg/m^3 and friction
// [0, inf) (kMaterialRanges); `friction_default` is "required" or the default ("0").
Keys<Material> elastic_material_keys(const std::string& prefix, const std::string& friction_default,
                                     const std::string& friction_meaning);
// Reads them from `t` (friction required when `friction_default` is "required").
void read_elastic_material(CheckedTable& t, Material& m, const std::string& friction_default);

// Parallel-bond properties (report Table 3): radius_multiplier (0, 1] default 0.5,
// normal_stiffness (0, inf) Pa/m, shear_stiffness default normal, tensile_strength (0, inf) Pa,
// shear_strength default tensile.
Keys<BondProperties> bond_property_keys(const std::string& prefix);
BondProperties read_bond_properties(CheckedTable& t);

// time_step: "auto" (default) or a number (0, inf) s; time_step_safety (0, 1], default 0.8;
// force_time_step (bool, default false); steps_per_impact [0, inf), default 50.
Keys<TimeStepPolicy> time_step_keys(const std::string& prefix, const std::string& auto_meaning);

// The required [material] (micrograins, named "micrograin"; friction required) and [bond]
// tables of a bonded-micrograin case (report Table 3): crushing, oedometer, calibration.
void read_micrograin_tables(CheckedTable& top, Material& material, BondProperties& bond);

// The optional [output] table of directory (default results/<name>, not empty), plots (bool,
// default true) and, when `checkpoint_minutes` is given, checkpoint_minutes (>= 0, default 10).
void read_output_table(CheckedTable& top, const std::string& name, std::string& directory, bool& plots,
                       double* checkpoint_minutes = nullptr);

// `name`: the case's name, by default the case file's stem.
template <class T>
Key<T> name_key(std::string T::*name, std::string meaning) {
  return documented<T>({"name", "string", "file stem", kFolderNameRule, std::move(meaning)}, [name](CheckedTable& t, const std::string& k, T& x) {
    x.*name = t.string(k, std::filesystem::path(t.file()).stem().string());
    check_folder_name(t, k, x.*name);
  });
}
// `output.directory`: the results folder, by default results/<name> (read after the name), not empty.
template <class T>
Key<T> output_directory_key(std::string T::*dir, std::string T::*name, std::string def_doc, std::string meaning) {
  return documented<T>({"output.directory", "string", std::move(def_doc), "not empty", std::move(meaning)},
                       [dir, name](CheckedTable& t, const std::string& k, T& x) {
                         x.*dir = t.string(k, "results/" + x.*name);
                         if ((x.*dir).empty()) t.fail(k, "must not be empty");
                       });
}
// A key given as the string "auto" (n: the key's node, null when absent).
inline bool is_auto(const toml::node* n) { return n && n->is_string() && *n->value<std::string>() == "auto"; }

// Concatenates key lists (for building a schema from shared groups).
std::vector<KeyDoc> join(std::initializer_list<std::vector<KeyDoc>> parts);

}  // namespace crushlab
