// The analysis steps of an oedometer test (report §5), each a function of what the steps before
// it found, on the records and snapshots that `crushlab oedometer` wrote. `crushlab
// oedometer-report` (oedometer_report.hpp) runs them in this order; oedometer_plots.hpp draws
// them; docs/oedometer.md "Analysis" gives the definitions.
//
//   read_results             records.h5 (every analysed record, the load steps, the specimen), the
//                            box side from the case text it carries, the snapshots present
//   find_dilatancy_branch    the core void ratio rising at the start (§5.1, Figs. 43–44): marked,
//                            and left out of every fit
//   fit_lateral_stresses     K0 (Eq. 10): sigma_x and sigma_y against sigma_z, straight line and
//                            bilinear with its kink; sigma_x = sigma_y check; 3 p_s (Eq. 11)
//   fit_compression_law      Bauer (1996) e = e0 exp(-(3p_s / h_s)^n) on e and core e; the clastic
//                            yield stress and the start of the limiting compression curve
//   choose_points            characteristic points 1–6 (Table 15): given load steps, given
//                            sigma_z, or from the fit
//   analyse_point            per point: clusters (intact bonds), their sizes (Eq. 9 and principal
//                            axes), GSD, grading entropy, contacts without a bond split into
//                            inter- and intra-cluster (analyse_snapshot does it on a snapshot read)
//   limiting_gsd             every micrograin on its own (Fig. 53)
//   compare_histograms       force histograms on common bins, their modes; self-similarity: KS
//                            distance of F / mode between the points
//   displacement_field       every grain's centroid per load step (grain_centroids of one snapshot)
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "analysis/clusters.hpp"
#include "analysis/fits.hpp"
#include "core/vec3.hpp"
#include "oedometer/oedometer_case.hpp"
#include "oedometer/oedometer_records.hpp"

namespace crushlab {

struct OedometerReportOptions;

// printf of one number (e.g. "%.4g") as a string: the number format of the report and its notes.
std::string fmt(const char* printf_format, double v);

// --- step 1: the records, the load steps, the snapshots -------------------------------------------
struct OedometerResults {
  std::string dir, h5, name;
  double side = OedometerCase{}.side;
  double density = 0, gravity = OedometerCase{}.gravity;
  double weight_stress = 0;  // the specimen's weight over the base area, rho g h0 / (1 + e0) [Pa]
  OedometerRecords rec;      // the analysed columns
  std::size_t n = 0;         // records
  OedometerLoadSteps steps;  // [k - 1]: end of load step k
  std::vector<long> snapshots;  // load steps with a snapshot
  long load_steps() const { return static_cast<long>(steps.size()); }
  const std::vector<double>& col(oedometer_column::Column c) const { return rec.col[c]; }
  std::string snapshot(long k) const { return dir + "/snapshots/" + oedometer_step_name(k) + ".h5"; }
  bool has_snapshot(long k) const;
};

// CaseError: no such folder, records.h5 missing or malformed, its case text not TOML or without a
// positive box.side / material.density, no snapshot of load step 0.
OedometerResults read_results(const std::string& dir);
// Throws CaseError unless `dir` is a folder (a file or nothing: "<dir>: is a file, not ..." / "no
// such folder (expected the results folder of crushlab oedometer)"); read_results checks it first.
void require_results_folder(const std::string& dir);

// --- step 2: the dilatancy branch ---------------------------------------------------------------------
// §5.1: a grain trapped on top first penetrates the specimen, the core void ratio rises, and the
// compression proper starts from the top of that curve. Here: the largest core void ratio among
// the records before it first falls 1 % below its initial value; a branch when that maximum is
// more than 0.5 % above the initial value. Records [0, end) form the branch.
struct DilatancyBranch {
  bool present = false;
  std::size_t end = 0;
  double rise = 0, sigma_z_end = 0;
};
DilatancyBranch find_dilatancy_branch(const OedometerResults& R);

// --- step 3: lateral stresses (Eq. 10, 11) ------------------------------------------------------------
// Over the records with sigma_z > 0 from the end of the dilatancy branch: sigma_x, sigma_y and
// their mean (slope: K0) on sigma_z, sigma_y on sigma_x, the bilinear fit (7 records at least);
// over those above 1 % of the largest sigma_z: the mean |sigma_x - sigma_y| / mean and the median
// 3 p_s / sigma_z. Not available with fewer than 3 records.
struct LateralStresses {
  bool available = false;
  LinearFit x, y, mean, y_on_x;
  bool bilinear = false;
  BilinearFit kink;
  double k0 = NAN, mean_relative_difference = NAN, ps_ratio_median = NAN;
  double sigma_z_max = NAN;  // the largest sigma_z of the records fitted [Pa]
  // K0 of the records up to the first time sigma_z exceeds sigma_z_max (1, 2, 5 x 10^k Pa up to the
  // largest): the least-squares slope leans on the highest stresses, so it depends on where a run
  // ends (the report's runs end at other stresses than ours).
  struct RangeFit {
    double sigma_z_max = 0;
    LinearFit fit;
  };
  std::vector<RangeFit> by_end_stress;
};
LateralStresses fit_lateral_stresses(const OedometerResults& R, const DilatancyBranch& d);

// --- step 4: Bauer's compression law --------------------------------------------------------------------
// Fitted to every record (taken at equal time, hence equal strain, intervals: the curve is
// weighted along e, oscillations and all, as the report's smoothing suggestion reads), leaving out
// the dilatancy branch and the records below the specimen's own weight stress rho g h0 / (1 + e0)
// (rearrangement under the platen, not compression). Not available (note says why) with fewer than
// 4 such records or less than a decade of 3 p_s; the yield stresses are NaN when the fitted yield
// lies more than a decade outside the data.
struct CompressionLaw {
  bool available = false;
  BauerFit overall, core;
  std::size_t points = 0;
  double yield_sigma_z = NAN, limiting_sigma_z = NAN;  // from the overall-e fit via Eq. 11
  std::string note;
};
CompressionLaw fit_compression_law(const OedometerResults& R, const DilatancyBranch& d, const LateralStresses& L);

// --- step 5: the characteristic points --------------------------------------------------------------------
struct CharacteristicPoints {
  std::vector<long> steps;
  std::string method;
};
// The load step with a snapshot whose sigma_z is nearest to sigma_z in lg (-1: none).
long nearest_step_in_lg(const OedometerResults& R, double sigma_z);
// By o.steps, by o.stresses, along the Bauer fit ((3p_s/h_s)^n = 0.02, 0.1, 0.382, 1, 2.618) or
// evenly in lg sigma_z; the last load step too unless stresses are given. CaseError for a bad point.
CharacteristicPoints choose_points(const OedometerResults& R, const OedometerReportOptions& o, const CompressionLaw& C,
                                   const LateralStresses& L);

// --- step 6: one point --------------------------------------------------------------------------------------
// A snapshot (snapshots/step_NNNN.h5): the micrograins, their bonds, their contacts.
struct OedometerSnapshot {
  std::vector<Vec3> x;
  std::vector<double> r;
  std::vector<std::int64_t> grain;
  std::vector<std::uint32_t> bond_first, bond_second, contact_first, contact_second;
  std::vector<bool> bond_intact, contact_bonded;
  std::vector<Vec3> force;
};
// CaseError: datasets of different lengths, an index that is not a micrograin.
OedometerSnapshot read_snapshot(const std::string& path, bool contacts);

struct PointAnalysis {
  long step = 0;
  double sigma_z = 0, e = 0, e_core = 0, broken = 0;
  std::size_t micrograins = 0, clusters = 0, bonded_contacts = 0;
  ClusterSizes sizes;
  GradingCurve gsd_eq9, gsd_principal;
  GradingEntropy entropy_eq9, entropy_principal;
  // The contacts without a bond: their normal force |F . n| (n along the centre line; the report's
  // and PFC's contact-force histograms) between clusters and inside one, and the magnitude |F|
  // (normal and shear; up to ~12 % more at sliding contacts) of all of them [N]
  std::vector<double> f_inter, f_intra, f_magnitude;
  LogHistogram h_all, h_inter, h_intra, h_magnitude;
};
// Clusters, their sizes, GSDs, entropies and the contact forces of one snapshot (step and state
// values left for the caller).
PointAnalysis analyse_snapshot(const OedometerSnapshot& s);
// analyse_snapshot of load step k's snapshot, with its sigma_z, e, core e and broken ratio (the
// first record for k = 0, the end of load step k otherwise).
PointAnalysis analyse_point(const OedometerResults& R, long k);

// Limiting GSD: every micrograin on its own (the report's red curve, Fig. 53), and its entropy.
GradingCurve limiting_gsd(const OedometerSnapshot& s, GradingEntropy* entropy);
GradingCurve limiting_gsd(const OedometerResults& R, GradingEntropy* entropy);

// --- step 7: self-similarity of the force distributions ----------------------------------------------------
struct ForceHistograms {
  double lo = 0, hi = 0;
  int bins = 0;
  std::vector<std::vector<double>> ks;  // [a][b]: KS distance of F / mode (all contacts without a bond)
  double ks_max = 0, ks_max_inter = 0;
};
// Fills each point's histograms on common bins: whole decades spanning every force of the points
// and of the initial state (shown on the same bins: a force outside them would be counted in an
// end bin and move its mode), per_decade bins each.
ForceHistograms compare_histograms(std::vector<PointAnalysis>& pts, int per_decade, const PointAnalysis& initial);

// --- step 8: displacement field -------------------------------------------------------------------------
struct DisplacementField {
  std::vector<long> steps;
  std::vector<std::vector<Vec3>> centroid;  // [step][grain]
  std::vector<double> grain_radius;         // radius of the sphere of the grain's solid volume
};
// The solid-volume-weighted centroid of each grain of a snapshot and, in *volume, its solid
// volume. CaseError (naming file) for a negative grain index.
std::vector<Vec3> grain_centroids(const OedometerSnapshot& s, const std::string& file, std::vector<double>* volume);
DisplacementField displacement_field(const OedometerResults& R);

// --- everything the report shows ------------------------------------------------------------------------
struct OedometerAnalysis {
  OedometerResults R;
  DilatancyBranch dilatancy;
  LateralStresses lateral;
  CompressionLaw compression;
  CharacteristicPoints points;
  PointAnalysis initial;
  std::vector<PointAnalysis> at;
  GradingCurve limiting;
  GradingEntropy limiting_entropy;
  ForceHistograms histograms;
  DisplacementField displacements;
};

}  // namespace crushlab
