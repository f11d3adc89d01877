// CrushCase: a single-grain crushing test series read from a TOML case file
// (`crushlab crush <case.toml>`; report §3). The reference series under cases/crush/, the
// report's parameter series as studies of them under cases/studies/ (docs/studies.md). Every key is documented in docs/crush_case.md; reading validates all of them
// before anything is computed or written.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "bonds/bond_store.hpp"
#include "contact/contact_model.hpp"
#include "core/material.hpp"
#include "engine/time_step_policy.hpp"
#include "io/grain_file.hpp"
#include "io/case_override.hpp"
#include "io/key_docs.hpp"
#include "setup/bond_variation.hpp"

namespace crushlab {

// Step 1's random rotation of the grain (report §3.2; docs/crush_case.md "The initial rotation").
//  kZThenRotatedX: R0 = Rz(α0) Rx(β0), α0 about z, then β0 about the rotated (still horizontal) x
//    axis, both uniform in [-π, π] — the report's text, literally. The loading axis (world z) is then
//    (0, sin β0, cos β0) in the grain's frame: α0 only spins the grain about the load, and every
//    test loads the grain along one great circle of directions (the grain file's y-z plane) until
//    the drop rolls it away from it.
//  kUniform: a uniformly distributed rotation (the Haar measure on SO(3); Shoemake 1992, Graphics
//    Gems III): R0 = Rz(α0) Rx(β0) Rz(γ0) with α0, γ0 uniform in [-π, π] and cos β0 uniform in
//    [-1, 1], so every loading direction is equally likely.
enum class InitialRotation : std::uint8_t { kZThenRotatedX, kUniform };

struct CrushTestSpec {
  std::string grain_file;
  GrainGeometry grain;
  double grain_diameter = 0;       // D_macro [m] (from the grain file's metadata)
  Material material;               // micrograins (report Table 3)
  BondProperties bond;             // reference parallel bonds (report Table 3)
  BondVariation variation;
  InitialRotation initial_rotation = InitialRotation::kZThenRotatedX;  // step 1
  // drop (report §3.1 step 2)
  double gravity = 9.81;           // [m/s^2], along -z
  double drop_gap = 1e-6;          // initial gap between the lowest micrograin and the base [m]
  double drop_damping = 0.7;       // local damping of the clump during the drop
  double drop_max_time = 0.5;      // [s]
  double settle_speed = 1e-4;      // rest: |v| + |w| D/2 below this [m/s] ...
  double settle_force_ratio = 1e-3;  // ... and |F|/(M g), |T|/(M g D/2) below this
  // compression (§3.1 step 4)
  double platen_velocity = 0.01;   // [m/s] (report: 10 / 7.5 / 5 mm/s for 4 / 3 / 2 mm)
  double max_strain = 0.05;        // platen displacement / D_macro
  double local_damping = 0.7;      // during compression
  double platen_friction = 0.0;
  WallLaw platen_contact = WallLaw::kRigidHertz;  // ball-platen law (contact/pair_properties.hpp)
  bool lateral_walls = false;      // §3.4.5: four fixed frictionless walls touching the grain
  TimeStepPolicy time_step;        // compression (and the drop's safety factor)
  double sample_strain = 1e-4;     // strain between samples of the series
  double stop_below_peak = 0.0;    // > 0: stop once the force fell below this fraction of the peak
                                   //       after the post-peak drop with at least min_broken of the
                                   //       bonds broken (saves time; 0 = to max_strain)
  // validity (§3.1; analysis/crush_validity.hpp)
  double min_drop = 0.5;           // post-peak force must fall to (1 - min_drop) x peak
  double min_broken = 0.02;        // broken-bond ratio needed at the end of the drop
  double min_break_jump = 0.25;    // share of the broken bonds that break in the main fracture
};

struct CrushCase {
  std::string file, name, text;
  CrushTestSpec test;
  long tests = 10;
  std::uint64_t seed = 1;
  int workers = 0;                 // 0: all cores
  std::string output_directory;
  bool plots = true;
  double checkpoint_minutes = 10;  // wall-clock minutes between checkpoints of a test in progress (0: none)
};

// Throws CaseError naming file, key and allowed range.
CrushCase read_crush_case(const std::string& path, const CaseOverrides& overrides = {});  // overrides: io/case_override.hpp
// The key table the reader reads from (docs/crush_case.md shows it).
const KeySchema& crush_case_keys();
// The keys a resumed series may change (limits, not physics): output.checkpoint_minutes.
const std::vector<std::string>& crush_resume_limits();

}  // namespace crushlab
