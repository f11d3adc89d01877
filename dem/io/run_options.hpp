// What every protocol run takes from the command line, beside its case file: where the results
// go (results_folder.hpp) and how an existing folder, a checkpoint (run_control.hpp), the progress
// line and the parallelism are handled. Each protocol's options derive from RunOptions and add
// only their own (OedometerOptions: max_load_steps); the CLI fills it once from its arguments.
#pragma once
#include <string>

namespace crushlab {

struct RunOptions {
  std::string output;      // non-empty overrides the case's results folder (generate: its grain file)
  bool overwrite = false;  // replace existing results
  bool resume = false;     // continue an interrupted run from its checkpoint
  bool progress = true;    // progress and ETA on stderr
  int threads = 0;         // > 0 overrides the case / all cores: threads of one run (--threads)
  int workers = 0;         // > 0 overrides the case / all cores: runs of a series at a time (--workers)
};

}  // namespace crushlab
