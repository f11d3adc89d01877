// scene_run: runs a generic scene case (`crushlab run <case.toml>`): chooses or checks the time
// step, steps the engine with progress/ETA, samples time series, and writes the results
// atomically: results.h5 (series and final state), summary.json, particles_final.vtp.
#pragma once
#include <string>

#include "io/run_options.hpp"
#include "scene/scene_case.hpp"

namespace crushlab {

// RunOptions (io/run_options.hpp): threads > 0 overrides the case's threads, output its [output]
// directory.

// Returns the results folder. Throws CaseError for problems of the user's making.
std::string run_scene(SceneCase& c, const RunOptions& o);
// crushlab check: the set-up of run_scene without a step (clumps, contacts, the time step against
// its critical estimate); throws CaseError where run would. Writes nothing.
void check_scene(SceneCase& c);

}  // namespace crushlab
