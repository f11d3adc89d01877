// Generation study (`crushlab generate <grain.toml> --study DIR --seeds N`; issue "the report's
// grains"): the grain of one generation case made with seeds 1..N by both isotropic-stress
// methods (servo walls, radius scaling) and trimmed by both rules (inside, centre), so that the
// choice of method and rule rests on means and spreads over seeds, not on one realisation.
// Writes DIR/grains.csv (one row per seed, method and trim) and DIR/summary.json (mean and
// standard deviation of micrograins, V_micro, bonds, e_core and the volume-equivalent
// micrograin diameter d_eq = (6 V / (pi N))^(1/3) per method and trim), atomically.
#pragma once
#include <string>
#include <vector>

#include "generation/macrograin_generation.hpp"
#include "io/run_options.hpp"

namespace crushlab {

struct GenerationStudyRow {
  std::uint64_t seed = 0;
  std::string method, trim;
  GenerationReport report;
  double d_eq = 0;  // [m]
};

struct GenerationStudyOptions : RunOptions {  // output: the results folder; workers 0: all cores
  long seeds = 5;       // seeds 1..seeds
};

std::vector<GenerationStudyRow> run_generation_study(const GenerationSpec& spec, const std::string& case_file,
                                                     const GenerationStudyOptions& o);

}  // namespace crushlab
