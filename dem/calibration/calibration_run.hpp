// A virtual material test on the bonded micrograin material (`crushlab calibrate <case.toml>`;
// issue 15 step 1), as its steps:
//
//   build_specimen     a cylinder from `crushlab generate` (grain.shape = "cylinder"; for the
//                      Brazilian test turned so that its axis lies along y) or a simple cubic
//                      lattice of equal spheres, bonded with the case's [bond]; no gravity
//   settle_free        the released specimen alone until the mean unbalanced / contact force
//                      ratio is below test.settle_ratio (the generated micrograins overlap a little:
//                      locked-in forces, as in the crushing test)
//   place_platens      base and top platen touching the lowest and the highest micrograin
//   load               the top platen moves down at platen_velocity; a record every
//                      record_interval steps; the test ends at max_strain or when the load has
//                      fallen below stop_below_peak x its peak with stop_min_broken of the bonds
//                      broken
//   analyse            uniaxial: E and ν from the records before the peak with the stress in
//                      modulus_window x peak (strains from the micrograins' displacements, not the
//                      platens: the ball-platen contacts add their own compliance), strength;
//                      Brazilian: peak load P, σ_t = 2P/(π D t), the coarse-grained stress along the
//                      loaded diameter at the record nearest 50 % of the peak against Hondros
//   write_results      records.h5, records.csv, summary.json, SVG plots
//
// Stresses and strains: compression positive for the platen stress and the axial strain; the
// Love–Weber tensors (analysis/stress_average.hpp) tension positive, as mechanics writes them.
#pragma once
#include <string>

#include "calibration/calibration_case.hpp"
#include "io/run_options.hpp"

namespace crushlab {

struct CalibrationOptions : RunOptions {};  // threads > 0 overrides all cores

// Returns the results folder. Throws CaseError / OutputError / RunFailed.
std::string run_calibration(const CalibrationCase& c, const CalibrationOptions& o);

// Issue 30, called by read_calibration_case (so by calibrate and crushlab check alike): the
// specimen built as the run builds it; a fixed test.time_step above its critical estimate, a
// settling (settle_max_time) or a loading (max_strain at platen_velocity) of more than
// kMaxRunSteps steps is a CaseError naming the key and the bound.
void check_calibration_run_length(const CalibrationCase& c);

}  // namespace crushlab
