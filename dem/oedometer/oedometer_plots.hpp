// Oedometer plots: the pictures of an oedometer test (report §4–5) as SVG files, written
// atomically to `path` (or into `dir`, each file name then added to `files`). A plot with too
// little to show (fewer than 2 points on a log axis, no forces, no second snapshot) is not written.
//
//   plot_compression_curves  the run's compression.svg: e, core e, broken bonds against sigma_z (Fig. 36)
//   plot_compression         e and core e against sigma_z or 3 p_s with the dilatancy branch, the
//                            Bauer fits, the load steps and the points (Figs. 36, 44, 45, 62)
//   plot_records             delta_sigma_z (Fig. 39), pressures_time (Figs. 41–42), top_contacts_time
//                            and _stress (Figs. 37–38, 43), energies (the ledger against strain)
//   plot_lateral             sigma_x, sigma_y against sigma_z with K0 and the bilinear fit (Figs. 60–61)
//   plot_gsd                 the GSDs of the points, initial and limiting (Figs. 53, 55)
//   plot_entropy             the grading entropy path (A, B)
//   plot_histograms          force_histogram_point_N (Figs. 46–51), force_histograms (Fig. 52),
//                            force_self_similarity (distribution functions of F / mode)
//   plot_section             grain centroids in the middle section, load step 0 and the last point
#pragma once
#include <string>
#include <vector>

#include "oedometer/oedometer_analysis.hpp"

namespace crushlab {

void plot_compression_curves(const OedometerRecords& r, const std::string& name, const std::string& path);

void plot_compression(const OedometerAnalysis& A, const std::string& path, bool three_ps);
void plot_records(const OedometerAnalysis& A, const std::string& dir, std::vector<std::string>& files);
void plot_lateral(const OedometerAnalysis& A, const std::string& path);
void plot_gsd(const OedometerAnalysis& A, const std::string& path, bool principal);
void plot_entropy(const OedometerAnalysis& A, const std::string& path);
void plot_histograms(const OedometerAnalysis& A, const std::string& dir, std::vector<std::string>& files);
void plot_section(const OedometerAnalysis& A, const std::string& path);

}  // namespace crushlab
