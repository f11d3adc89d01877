// OedometerCase: a high-pressure oedometer test of bonded macrograins (report §4) read from a
// TOML case file (`crushlab oedometer <case.toml>`). The reference specimens under
// cases/oedometer/, their variants as studies under cases/studies/ (docs/studies.md). Every key is documented in docs/oedometer.md (from oedometer_case_keys()).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "bonds/bond_store.hpp"
#include "contact/contact_model.hpp"
#include "core/material.hpp"
#include "io/grain_file.hpp"
#include "io/case_override.hpp"
#include "io/key_docs.hpp"
#include "setup/bond_variation.hpp"

namespace crushlab {

// One kind of grain of the specimen: a grain file, how many, and its bond variation (report §5.3:
// "proper strength" depletes 0 / 10 / 20% of the bonds of the 2 / 3 / 4 mm grains).
struct OedometerGrainKind {
  std::string file;
  GrainGeometry grain;
  double diameter = 0;   // D_macro from the grain file [m]
  long count = 0;
  BondVariation variation;
};

struct OedometerCase {
  std::string file, name, text;
  // box (report §4: square base of 16 mm, frictionless walls and platens)
  double side = 16e-3;
  double side_wall_friction = 0.0, base_friction = 0.0, top_friction = 0.0;
  WallLaw wall_contact = WallLaw::kRigidHertz;
  std::vector<OedometerGrainKind> grains;
  Material material;     // micrograins (report Table 3)
  BondProperties bond;   // parallel bonds before the variations
  std::uint64_t seed = 1;
  // sedimentation (§4.1)
  double gravity = 9.81;
  double sedimentation_local_damping = 0.7;
  double sedimentation_damping_ratio = 0.9;   // viscous, normal and shear
  double equilibrium_ratio = 1e-4;            // max or mean unbalanced / contact force below this ...
  long confirm_steps = 2000;                  // ... and still below after this many more steps
  long check_interval = 200;                  // steps between equilibrium checks
  double sedimentation_max_time = 2.0;        // [s] simulated
  double sedimentation_time_step = 0.0;       // 0: the clumps' own stable step
  // optional top-up: grains added at the lowest free places on the surface, then settled again
  std::string top_up_file;
  GrainGeometry top_up_grain;
  double top_up_diameter = 0;
  long top_up_count = 0;
  BondVariation top_up_variation;
  // compression (§4.2, Table 14)
  double platen_velocity = 8e-3;              // [m/s]
  double loading_time = 0.02, rest_time = 0.002;  // [s] per load step
  double final_height_ratio = 0.375;          // stop at h = ratio h0
  double compression_local_damping = 0.7;
  double compression_damping_ratio = 0.0;     // reference 0; 'cd' case 0.5
  double time_step = 1e-6;                    // [s]; 0: automatic (stable, no scaling)
  bool inertia_scaling = true;
  double scaling_safety = 0.5;                // factors make dt <= safety x the scaled critical step
  long scaling_interval = 100;                // steps between updates of the factors
  long max_load_steps = 1000;
  // records and output
  long record_interval = 1000;                // steps between records (report: 1000 cycles)
  double checkpoint_minutes = 10;             // wall-clock minutes between checkpoints while settling (0: none)
  long vtp_every = 10;                        // ParaView snapshot every N load steps (0: only first and last)
  std::string output_directory;
  bool plots = true;
};

// Throws CaseError naming file, key and allowed range.
OedometerCase read_oedometer_case(const std::string& path, const CaseOverrides& overrides = {});  // overrides: io/case_override.hpp
const KeySchema& oedometer_case_keys();

// Every kind of grain of the specimen with its count: the [[grain]] kinds in order, then the
// top-up's grain when it adds any. f(const GrainGeometry&, long count).
template <class F>
void for_each_grain_kind(const OedometerCase& c, F&& f) {
  for (const OedometerGrainKind& k : c.grains) f(k.grain, k.count);
  if (c.top_up_count > 0) f(c.top_up_grain, c.top_up_count);
}
// Micrograins of the whole specimen, the top-up's included.
double specimen_micrograins(const OedometerCase& c);

// What a case implies before anything runs (the checks of its run length, `crushlab check`'s cost):
// the sedimentation step (the fixed one, or half the grains' stable step as rigid clumps), the
// largest compression step (the fixed one, or the automatic step's upper bound from the smallest
// micrograin) and the solid height V_s / A of all the grains.
struct OedometerStepPlan {
  double stable_sedimentation_step = 0, sedimentation_step = 0, largest_compression_step = 0, solid_height = 0;
};
OedometerStepPlan plan_oedometer_steps(const OedometerCase& c);

// The automatic compression step at the start of compression, estimated on one bonded grain of
// each kind at rest by the engine's policy (the bonds set it; the run re-estimates it every 1000
// steps as the contacts stiffen, so the run's own step can be smaller); without any bond, the
// upper bound largest_compression_step.
double estimated_automatic_step(const OedometerCase& c);

}  // namespace crushlab
