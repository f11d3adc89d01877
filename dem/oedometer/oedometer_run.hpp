// The high-pressure oedometer test (`crushlab oedometer <case.toml>`; report §4), as its steps:
//
//   place_grains_in_cell_grid   cubes of side = the largest grain extent, as many per row as fit
//                               into the base, layers upward until every grain has a cell; grains
//                               assigned to cells at random, each with a uniform random rotation
//                               and its own bond variation (seeded), no contacts
//   sediment                    grains as rigid clumps under gravity, local damping 0.7, viscous
//                               contact damping 0.9, until the max or mean unbalanced / contact
//                               force ratio is below 1e-4 and stays below for confirm_steps more
//   top_up                      optional: N more grains at the lowest free places, settled again
//   place_top_platen            on the uppermost micrograin, stress-free: h0, e0, e_core0
//   release_grains              clumps released into bonded micrograins; compression damping
//   compress                    load steps: platen at v for loading_time, then rest_time at rest,
//                               until h = final_height_ratio h0; inertia scaling at the fixed
//                               time step; records every record_interval steps; after every load
//                               step a snapshot and a checkpoint
//   write_results               records.h5, snapshots/step_NNNN.h5, summary.json, compression
//                               curves (SVG), ParaView files (VTP + PVD)
//
// Bond variations are applied when the grains are set up: while the grains are rigid clumps their
// bonds carry no force, so this equals the report's "modify, then release" order.
// Records (one value per record; SI units): the columns in oedometer_records.hpp, their meaning in
// docs/oedometer.md; the specimen's measures in oedometer_measures.hpp. A killed run continues with
// --resume from its last checkpoint, bit-identically: after every load step, and every
// output.checkpoint_minutes during the sedimentation and the top-up settling.
#pragma once
#include <string>

#include "io/run_options.hpp"
#include "oedometer/oedometer_case.hpp"

namespace crushlab {

struct OedometerOptions : RunOptions {  // threads > 0 overrides all cores
  long max_load_steps = 0;  // > 0: stop after this many load steps (for tests and trials)
};

// Returns the results folder. Throws CaseError / OutputError / RunFailed.
std::string run_oedometer(const OedometerCase& c, const OedometerOptions& o);
// The keys that may change when a test is resumed (limits, not physics: a long sedimentation that
// reached its max_time continues).
const std::vector<std::string>& oedometer_resume_limits();

}  // namespace crushlab
