// Readers of the key groups that several case kinds share, with their key documentation, so that
// a key means the same thing, is checked the same way and is documented once in a scene case
// (scene/scene_case.cpp), a crushing case (crush/crush_case.cpp) and later protocols.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "bonds/bond_store.hpp"
#include "core/material.hpp"
#include "engine/time_step_policy.hpp"
#include "io/checked_table.hpp"
#include "io/key_docs.hpp"

namespace crushlab {

// young_modulus (0, inf) Pa, poisson_ratio (-1, 0.5), density (0, inf) kg/m^3 and friction
// [0, inf) (required when `default_friction` is empty).
void read_elastic_material(CheckedTable& t, Material& m, std::optional<double> default_friction);
// Their key documentation under `prefix` (e.g. "material.", "material[]."); `friction_default`
// is the documented default ("required" when the reader has none).
std::vector<KeyDoc> elastic_material_keys(const std::string& prefix, const std::string& friction_default,
                                          const std::string& friction_meaning);

// Parallel-bond properties (report Table 3): radius_multiplier (0, 1] default 0.5,
// normal_stiffness (0, inf) Pa/m, shear_stiffness default normal, tensile_strength (0, inf) Pa,
// shear_strength default tensile.
BondProperties read_bond_properties(CheckedTable& t);
std::vector<KeyDoc> bond_property_keys(const std::string& prefix);

// time_step: "auto" (default) or a number (0, inf) s; time_step_safety (0, 1], default 0.5;
// force_time_step (bool, default false).
TimeStepPolicy read_time_step_policy(CheckedTable& t);
std::vector<KeyDoc> time_step_keys(const std::string& prefix, const std::string& auto_meaning);

// The required [material] (micrograins, named "micrograin"; friction required) and [bond]
// tables of a bonded-micrograin case (report Table 3): crushing, oedometer, calibration.
void read_micrograin_tables(CheckedTable& top, Material& material, BondProperties& bond);

// The optional [output] table of directory (default results/<name>, not empty) and plots (bool,
// default true).
void read_output_table(CheckedTable& top, const std::string& name, std::string& directory, bool& plots);

// Concatenates key lists (for building a schema from shared groups).
std::vector<KeyDoc> join(std::initializer_list<std::vector<KeyDoc>> parts);

}  // namespace crushlab
