// Case of a virtual material test on the bonded micrograin material (`crushlab calibrate`;
// issue 15 step 1): what the specimen is, the micrograin and bond properties, the test. Keys:
// calibration_case_keys() (docs/calibration.md).
#pragma once
#include <array>
#include <string>

#include "bonds/bond_store.hpp"
#include "core/material.hpp"
#include "engine/time_step_policy.hpp"
#include "io/grain_file.hpp"
#include "io/case_override.hpp"
#include "io/key_docs.hpp"
#include "contact/contact_model.hpp"

namespace crushlab {

enum class CalibrationTest { kUniaxial, kBrazilian, kTension };
const char* calibration_test_name(CalibrationTest t);  // "uniaxial", "brazilian", "tension"

struct CalibrationCase {
  std::string file, text, name;
  // the specimen: a cylinder from `crushlab generate` (grain.shape = "cylinder"), or a simple
  // cubic lattice of equal spheres (the verification specimen with E by hand)
  bool lattice = false;
  std::string specimen_file;
  GrainGeometry specimen;                   // the cylinder (axis z), when !lattice
  std::array<long, 3> lattice_count{};      // balls along x, y, z
  double lattice_radius = 0, lattice_gap = 1e-3;  // ball radius [m]; spacing = 2 R (1 + gap)
  Material material;
  BondProperties bond;
  CalibrationTest test = CalibrationTest::kUniaxial;
  double platen_velocity = 0;               // [m/s]
  double max_strain = 0.02;                 // platen displacement / initial height at the end
  double stop_below_peak = 0.5;             // stop when the load fell below this x peak after it ...
  double stop_min_broken = 0.01;            // ... with at least this share of the bonds broken
  std::array<double, 2> modulus_window{0.1, 0.5};  // E, nu from the pre-peak records in this band of the peak
  double local_damping = 0.7;
  double platen_friction = 0;
  WallLaw platen_contact = WallLaw::kRigidHertz;
  TimeStepPolicy time_step;
  long record_interval = 200;               // steps between records
  double settle_ratio = 1e-4;               // release: equilibrium ratio before the platens come
  double settle_max_time = 0.05;            // [s]
  long profile_points = 7;                  // Brazilian: measurement spheres along the loaded diameter
  double grip_length = 0;                   // tension: micrograins whose centre lies this close to an end grip it [m]; 0: 2 r_max
  std::string output_directory;
  bool plots = true;
};

const KeySchema& calibration_case_keys();
// Throws CaseError naming the file, key and allowed range.
CalibrationCase read_calibration_case(const std::string& path, const CaseOverrides& overrides = {});  // overrides: io/case_override.hpp

}  // namespace crushlab
