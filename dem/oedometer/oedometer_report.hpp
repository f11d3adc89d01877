// The report of an oedometer test (`crushlab oedometer-report <results dir>`; report §5): the
// analysis steps of oedometer_analysis.hpp, from the records and snapshots that `crushlab
// oedometer` wrote, in their order (read_results, find_dilatancy_branch, fit_lateral_stresses,
// fit_compression_law, choose_points, analyse_point per point, limiting_gsd, compare_histograms,
// displacement_field), then write_report: report/ with the SVG plots of oedometer_plots.hpp,
// report.md, summary.json, report.h5 and displacement.pvd (ParaView).
#pragma once
#include <string>
#include <vector>

namespace crushlab {

struct OedometerReportOptions {
  std::string results_dir;
  std::string output_dir;         // empty: <results_dir>/report
  bool overwrite = false;
  std::vector<long> steps;        // characteristic points by load step ...
  std::vector<double> stresses;   // ... or by sigma_z [Pa] (the load step nearest in lg sigma_z)
  int histogram_bins_per_decade = 10;
};

// Returns the report folder. Throws CaseError (bad folder, missing or malformed file, a point
// outside the load steps) or OutputError.
std::string run_oedometer_report(const OedometerReportOptions& o);

}  // namespace crushlab
