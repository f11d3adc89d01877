// SceneCase: a generic DEM scene read from a TOML case file (`crushlab run <case.toml>`).
// Every key is documented in docs/case_files.md; reading validates all of them before anything
// is computed or written.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "engine/simulation.hpp"
#include "engine/time_step_policy.hpp"
#include "io/case_override.hpp"
#include "io/key_docs.hpp"

namespace crushlab {

struct OutputSpec {
  std::string directory;          // results folder (created atomically)
  long interval = 100;            // steps between samples of the time series
  bool energy = true, walls = true, equilibrium = true;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;  // ball-ball pairs to record
  long dump_interval = 0;         // steps between particle + contact dumps (0: none)
  long vtp_interval = 0;          // steps between ParaView snapshots (0: only the final one)
  double checkpoint_minutes = 10; // wall-clock minutes between checkpoints (0: none)
};

struct SceneCase {
  std::string file;               // path of the case file
  std::string name;               // case name (file stem unless given)
  std::string text;               // the case file's text, stored with the results
  Simulation sim;                 // materials, particles, walls, settings (time step set later)
  TimeStepPolicy time_step;       // automatic (safety x critical estimate) or fixed
  long time_step_check_interval = 1000;
  double duration = 0.0;          // simulated time [s]
  double stop_at_equilibrium = 0.0;  // > 0: stop when max or mean unbalanced/contact ratio below it
  long seed = 1;
  int threads = 0;                // 0: all cores
  OutputSpec output;
  // member lists of [[grain]] entries with clump = true (made into clumps before the run)
  std::vector<std::vector<std::uint32_t>> clumps_to_make;
};

// Reads and validates a case file; throws CaseError naming file, key and allowed range.
SceneCase read_scene_case(const std::string& path, const CaseOverrides& overrides = {});  // overrides: io/case_override.hpp
// The key table the reader reads from (docs/case_files.md shows it).
const KeySchema& scene_case_keys();

}  // namespace crushlab
