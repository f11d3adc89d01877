// A single-grain crushing test series (`crushlab crush <case.toml>`; report §3.3-3.4): n
// independent tests of one grain with seeds derived from the series seed, spread over worker
// threads (each test single-threaded; results identical for any number of workers), with
// progress and ETA. Results, written atomically into the output folder:
//   results.h5    per-test time series (/tests/NNNN/...) and the per-test table (/table/...):
//                 crush/crush_results.hpp (its layout, writer and reader)
//   tests.csv     seed, alpha0, beta0, gamma0, alpha, beta, peak force, strain at peak, valid, reason, ...
//   summary.json  Weibull fit of the valid tests (m, F0, sigma0, sigma_mean, s/sqrt(n), R^2),
//                 counts, performance
//   *.svg         force-strain with broken bonds, survival probability, Weibull plot, (alpha, beta) map
// While it runs, every finished test is checkpointed in "<dir>.checkpoint/" (crush/crush_checkpoint.hpp);
// an interrupted series continues with resume = true (`--resume`) and runs only the missing tests.
#pragma once
#include <string>
#include <vector>

#include "crush/single_grain_crush.hpp"
#include "crush/crush_case.hpp"
#include "io/run_options.hpp"

namespace crushlab {

struct CrushOptions : RunOptions {  // workers > 0 overrides the case
  long tests = 0;           // > 0 overrides the case
};

struct CrushSeriesResult {
  std::string directory;
  std::vector<CrushTestResult> tests;
  long valid = 0;
  double wall_seconds = 0, particle_steps = 0;  // of this run (a resumed run: of its part only)
  long tests_loaded = 0;                         // tests loaded from the checkpoint (--resume)
};

CrushSeriesResult run_crush_series(const CrushCase& c, const CrushOptions& o);

}  // namespace crushlab
