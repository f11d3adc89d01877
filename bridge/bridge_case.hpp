// Case of a DEM <-> FEM comparison (`crushlab bridge <case.toml>`; issue 15 step 2): which
// crushing series, which continuum material, how a platen contact becomes a load on the FEM
// sphere. Keys: bridge_case_keys() (docs/bridge.md).
#pragma once
#include <string>

#include "io/case_override.hpp"
#include "io/key_docs.hpp"

namespace crushlab {

struct BridgeCase {
  std::string file, text, name;
  std::string dem_results;            // a crushing series results folder (crushlab crush)
  std::string calibration;            // optional: a uniaxial calibrate folder (E, nu)
  std::string brazilian;              // optional: a Brazilian calibrate folder (sigma_t)
  std::string tension;                // optional, instead: a direct tension calibrate folder (sigma_t)
  double young_modulus = 0, poisson_ratio = 0;  // when no calibration folder [Pa], [-]
  std::string at = "peak";            // "peak" or "half_peak": which platen contacts
  std::string profile = "uniform";    // cap pressure: "uniform" or "hertz"
  double radius_factor = 1.0;         // cap radius = this x the micrograin radius
  long fe_degree = 3, global_refinements = 1, local_refinements = 0;  // Q3 ball: 0.2 % at the centre (docs/bridge.md)
  double exclusion_distance = 0.1;    // x D: the away-from-load maximum leaves out this much
  long tests = 0;                     // 0: every valid test
  long workers = 1;                   // FEM solves at a time
  std::string crush_case;             // optional: the crushing case of the series (replayed for the stress profile)
  long profile_test = -1;             // -1: the valid test of the median peak force
  long profile_points = 11;           // measurement spheres along the loading axis
  double profile_sphere_radius = 1.0 / 6;  // x D
  std::string output_directory;
};

const KeySchema& bridge_case_keys();
BridgeCase read_bridge_case(const std::string& path, const CaseOverrides& overrides = {});  // overrides: io/case_override.hpp

}  // namespace crushlab
