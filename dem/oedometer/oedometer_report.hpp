// The analysis of an oedometer test (`crushlab oedometer-report <results dir>`; report §5), as
// its steps, from the records and snapshots that `crushlab oedometer` wrote:
//
//   read_results             records.h5 (every record, the load steps, the specimen), the box side
//                            from the case text it carries, the snapshots present
//   find_dilatancy_branch    the core void ratio rising at the start (§5.1, Figs. 43–44): marked,
//                            and left out of every fit
//   fit_lateral_stresses     K0 (Eq. 10): sigma_x and sigma_y against sigma_z, straight line and
//                            bilinear with its kink; sigma_x = sigma_y check; 3 p_s (Eq. 11)
//   fit_compression_law      Bauer (1996) e = e0 exp(-(3p_s / h_s)^n) on e and core e; the clastic
//                            yield stress and the start of the limiting compression curve
//   choose_points            characteristic points 1–6 (Table 15): given load steps, given
//                            sigma_z, or from the fit (see docs/oedometer.md "Analysis")
//   analyse_point            per point: clusters (intact bonds), their sizes (Eq. 9 and principal
//                            axes), GSD, grading entropy, contacts without a bond split into
//                            inter- and intra-cluster, force histograms and their modes
//   compare_histograms       self-similarity: KS distance of F / mode between the points
//   displacement_field       every grain's centroid per load step (ParaView) and a section plot
//   write_report             report/: SVG plots, report.md, summary.json, report.h5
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
