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
// The engine of a scene case ready to step, set up as run_scene does it (spatial sort of plain ball
// scenes, the case's clumps, initial forces, the initial-overlap checks, the time-step policy
// applied once) on `threads` OpenMP threads (0: the case's, else every core); `report` prints the
// two set-up lines of `crushlab run`. For crushlab.Simulation.from_case (python/simulation.cpp).
TimeStepEstimate set_up_scene(SceneCase& c, int threads, bool report);

}  // namespace crushlab
