// `crushlab generate <grain.toml>`: one macrograin, written as the grain file FILE with FILE.json
// (its properties) and FILE.vtp (ParaView: balls and bonds). The output location is checked
// before the generation starts; the three files are written as "<name>.partial-<pid>" and renamed
// into place, the grain file last, so that FILE exists only when all three are complete. An
// existing FILE is replaced only with overwrite; a FILE.json / FILE.vtp without FILE (left by an
// interrupted run) is replaced.
#pragma once
#include <string>

#include "generation/generation_case.hpp"
#include "io/run_options.hpp"

namespace crushlab {

struct GenerationRunOptions : RunOptions {};  // output non-empty overrides the case's [output] file

// Returns the grain file written. Throws CaseError / OutputError.
std::string run_generation(GenerationCase c, const GenerationRunOptions& o);

}  // namespace crushlab
