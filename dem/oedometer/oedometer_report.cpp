#include "oedometer/oedometer_report.hpp"
#include "setup/provenance.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "io/case_error.hpp"
#include "io/hdf5_file.hpp"
#include "io/json_writer.hpp"
#include "io/results_folder.hpp"
#include "io/vtk_writer.hpp"
#include "oedometer/oedometer_analysis.hpp"
#include "oedometer/oedometer_plots.hpp"

namespace crushlab {
namespace fs = std::filesystem;
namespace {

std::string markdown(const OedometerAnalysis& A) {
  const OedometerResults& R = A.R;
  std::string m = "# Oedometer analysis: " + R.name + "\n\nResults folder: `" + R.dir + "` (" + std::to_string(R.n) +
                  " records, " + std::to_string(R.load_steps()) + " load steps). Definitions: docs/oedometer.md \"Analysis\".\n\n";
  m += "## Phases\n\n";
  if (A.dilatancy.present)
    m += "- Dilatancy branch (§5.1): the core void ratio rises by " + fmt("%.4f", A.dilatancy.rise) + " up to record " +
         std::to_string(A.dilatancy.end) + " (σ_z = " + fmt("%.4g", A.dilatancy.sigma_z_end * 1e-3) + " kPa); left out of the fits.\n";
  else
    m += "- No dilatancy branch (the core void ratio never rises more than 0.5 % above its initial value before it falls).\n";
  const CompressionLaw& C = A.compression;
  if (C.available) {
    auto row = [&](const char* what, const BauerFit& f) {
      return std::string("| ") + what + " | " + fmt("%.4f", f.e0) + " ± " + fmt("%.4f", f.se_e0) + " | " + fmt("%.4g", f.hs * 1e-3) +
             " ± " + fmt("%.2g", f.se_hs * 1e-3) + " | " + fmt("%.4f", f.n) + " ± " + fmt("%.4f", f.se_n) + " | " +
             fmt("%.5f", f.r2) + " | " + fmt("%.4g", f.yield() * 1e-3) + " | " + fmt("%.4g", f.limiting() * 1e-3) + " |\n";
    };
    m += "- Bauer's law e = e0 exp(−(3p_s/h_s)^n) fitted to " + std::to_string(C.points) +
         " records with σ_z above the weight stress " + fmt("%.3g", R.weight_stress) + " Pa" +
         (C.note.empty() ? "" : " (" + C.note + ")") + ":\n\n| void ratio | e0 | h_s [kPa] | n | R² | yield 3p_s [kPa] | limiting 3p_s [kPa] |\n|---|---|---|---|---|---|---|\n";
    m += row("overall", C.overall) + row("core", C.core) + "\n";
    m += "- Clastic yield stress (largest curvature of e against ln 3p_s, u = (3p_s/h_s)^n = 0.382), overall e: σ_z = " +
         fmt("%.4g", C.yield_sigma_z * 1e-3) + " kPa; start of the limiting compression curve (u = 2.618): σ_z = " +
         fmt("%.4g", C.limiting_sigma_z * 1e-3) + " kPa (3p_s / (1 + 2 K0), Eq. 11).\n";
  } else {
    m += "- Bauer's law: not fitted (" + C.note + ").\n";
  }
  m += "\n## Lateral stresses (§5.5)\n\n";
  const LateralStresses& L = A.lateral;
  if (L.available) {
    m += "| fit | slope | intercept [kPa] | R² |\n|---|---|---|---|\n";
    m += "| σ_x on σ_z | " + fmt("%.4f", L.x.slope) + " | " + fmt("%.4g", L.x.intercept * 1e-3) + " | " + fmt("%.5f", L.x.r2) + " |\n";
    m += "| σ_y on σ_z | " + fmt("%.4f", L.y.slope) + " | " + fmt("%.4g", L.y.intercept * 1e-3) + " | " + fmt("%.5f", L.y.r2) + " |\n";
    m += "| (σ_x + σ_y)/2 on σ_z: **K0** | **" + fmt("%.4f", L.k0) + "** | " + fmt("%.4g", L.mean.intercept * 1e-3) + " | " +
         fmt("%.5f", L.mean.r2) + " |\n";
    m += "| σ_y on σ_x | " + fmt("%.4f", L.y_on_x.slope) + " | " + fmt("%.4g", L.y_on_x.intercept * 1e-3) + " | " + fmt("%.5f", L.y_on_x.r2) + " |\n\n";
    if (L.bilinear)
      m += "Bilinear fit of (σ_x + σ_y)/2: kink at σ_z = " + fmt("%.4g", L.kink.x_kink * 1e-6) + " MPa, slopes " +
           fmt("%.4f", L.kink.slope_below) + " below and " + fmt("%.4f", L.kink.slope_above) + " above (R² " + fmt("%.5f", L.kink.r2) +
           "). Report: K0 = 0.42 dense / 0.46 loose, kink near 70 MPa.\n\n";
    if (!L.by_end_stress.empty()) {
      m += "K0 of the records up to the first time σ_z reaches σ_z,max (a run stopped there; the slope leans on the highest "
           "stresses, so K0 of runs ending at different stresses differ — docs/oedometer.md):\n\n| σ_z,max [MPa] |";
      for (const auto& r : L.by_end_stress) m += " " + fmt("%.4g", r.sigma_z_max * 1e-6) + " |";
      m += " " + fmt("%.4g", L.sigma_z_max * 1e-6) + " (all) |\n|---|";
      for (std::size_t k = 0; k <= L.by_end_stress.size(); ++k) m += "---|";
      m += "\n| K0 |";
      for (const auto& r : L.by_end_stress) m += " " + fmt("%.3f", r.fit.slope) + " |";
      m += " " + fmt("%.3f", L.k0) + " |\n| R² |";
      for (const auto& r : L.by_end_stress) m += " " + fmt("%.4f", r.fit.r2) + " |";
      m += " " + fmt("%.4f", L.mean.r2) + " |\n\n";
    }
    m += "Mean |σ_x − σ_y| / ((σ_x + σ_y)/2) over the records above 1 % of the largest σ_z: " + fmt("%.4f", L.mean_relative_difference) +
         ". Median 3p_s / σ_z = " + fmt("%.4f", L.ps_ratio_median) + " against 1 + 2 K0 = " + fmt("%.4f", 1 + 2 * L.k0) + " (Eq. 11).\n";
  } else {
    m += "Not enough records with σ_z > 0.\n";
  }
  m += "\n## Characteristic points (Tables 15–16)\n\nChosen " + A.points.method + ".\n\n";
  m += "| point | load step | σ_z [kPa] | core e | e | broken bonds [%] | contacts without a bond | between clusters | inside a cluster (cracks) | mode, all [N] | mode, between [N] | grains (clusters) | A | B |\n";
  m += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  auto prow = [&](const std::string& name, const PointAnalysis& q) {
    return "| " + name + " | " + std::to_string(q.step) + " | " + fmt("%.4g", q.sigma_z * 1e-3) + " | " + fmt("%.3f", q.e_core) + " | " +
           fmt("%.3f", q.e) + " | " + fmt("%.3g", 100 * q.broken) + " | " + std::to_string(q.f_inter.size() + q.f_intra.size()) + " | " +
           std::to_string(q.f_inter.size()) + " | " + std::to_string(q.f_intra.size()) + " | " + fmt("%.3g", q.h_all.mode) + " | " +
           fmt("%.3g", q.h_inter.mode) + " | " + std::to_string(q.clusters) + " | " + fmt("%.3f", q.entropy_eq9.A) + " | " +
           fmt("%.3f", q.entropy_eq9.B) + " |\n";
  };
  m += prow("initial", A.initial);
  for (std::size_t i = 0; i < A.at.size(); ++i) m += prow(std::to_string(i + 1), A.at[i]);
  m += "\nLimiting GSD (single micrograins): A = " + fmt("%.3f", A.limiting_entropy.A) + ", B = " + fmt("%.3f", A.limiting_entropy.B) +
       ". Report Table 15 (dense, reference grains): load steps 2/6/15/41/62/69, σ_z 27 / 112 / 1 286 / 3 733 / 10 304 / 40 412 kPa, "
       "core e 2.05 / 2.03 / 1.80 / 1.36 / 0.87 / 0.72, broken 0.014 / 0.077 / 1.35 / 18.5 / 48.4 / 80.3 %, contacts 567 / 720 / 1 811 / "
       "5 582 / 21 057 / 48 630, mode 0.02 / 0.65 / 5 / 3.5 / 4 / 10 N; Table 16 grains 285 / 313 / 775 / 5 007 / 11 610 / 19 179.\n";
  m += "\n## Self-similarity of the force distributions\n\nLargest Kolmogorov–Smirnov distance between the distributions of F / mode "
       "of two points: " + fmt("%.3f", A.histograms.ks_max) + " (all contacts without a bond), " + fmt("%.3f", A.histograms.ks_max_inter) +
       " (between clusters only). 0 = identical shapes; for two samples of n contacts each, distances above about 1.36 sqrt(2/n) "
       "reject equal shapes at 5 %.\n";
  m += "\n## Files\n\nPlots (SVG): compression_sigma_z, compression_3ps, delta_sigma_z, pressures_time, top_contacts_time, "
       "top_contacts_stress, energies, lateral_stresses, gsd_eq9, gsd_principal, grading_entropy, force_histogram_point_N, "
       "force_histograms, force_self_similarity, displacement_section. Numbers: summary.json; arrays: report.h5; "
       "ParaView: displacement.pvd (grain centroids with their displacement per load step).\n";
  return m;
}

void write_fit(JsonWriter& j, const char* key, const BauerFit& f) {
  j.begin_object(key).value("e0", f.e0).value("hs_Pa", f.hs).value("n", f.n).value("se_e0", f.se_e0).value("se_hs_Pa", f.se_hs);
  j.value("se_n", f.se_n).value("r2", f.r2).value("converged", f.converged).value("yield_3ps_Pa", f.yield());
  j.value("limiting_3ps_Pa", f.limiting()).end_object();
}

std::string summary_json(const OedometerAnalysis& A) {
  JsonWriter j;
  j.begin_object().value("crushlab_version", build_info().version).value("results", A.R.dir).value("case", A.R.name);
  write_build(j);
  j.value("records", static_cast<long>(A.R.n)).value("load_steps", A.R.load_steps());
  j.begin_object("dilatancy_branch").value("present", A.dilatancy.present).value("end_record", static_cast<long>(A.dilatancy.end));
  j.value("rise", A.dilatancy.rise).value("sigma_z_end_Pa", A.dilatancy.sigma_z_end).end_object();
  j.begin_object("lateral_stresses").value("available", A.lateral.available);
  if (A.lateral.available) {
    const LateralStresses& L = A.lateral;
    j.value("K0", L.k0).value("K0_r2", L.mean.r2).value("slope_x", L.x.slope).value("slope_y", L.y.slope).value("r2_x", L.x.r2);
    j.value("r2_y", L.y.r2).value("intercept_Pa", L.mean.intercept).value("slope_y_on_x", L.y_on_x.slope);
    j.value("mean_relative_difference_x_y", L.mean_relative_difference).value("median_3ps_over_sigma_z", L.ps_ratio_median);
    j.begin_array("K0_by_end_stress");
    for (const auto& r : L.by_end_stress)
      j.begin_object().value("sigma_z_max_Pa", r.sigma_z_max).value("K0", r.fit.slope).value("r2", r.fit.r2)
          .value("records", static_cast<long>(r.fit.n)).end_object();
    j.end_array();
    if (L.bilinear)
      j.begin_object("bilinear").value("kink_sigma_z_Pa", L.kink.x_kink).value("slope_below", L.kink.slope_below)
          .value("slope_above", L.kink.slope_above).value("r2", L.kink.r2).end_object();
  }
  j.end_object();
  j.begin_object("bauer").value("available", A.compression.available).value("records_fitted", static_cast<long>(A.compression.points));
  j.value("weight_stress_Pa", A.R.weight_stress);
  if (A.compression.available) {
    write_fit(j, "overall", A.compression.overall);
    write_fit(j, "core", A.compression.core);
    j.value("clastic_yield_sigma_z_Pa", A.compression.yield_sigma_z).value("limiting_curve_sigma_z_Pa", A.compression.limiting_sigma_z);
  }
  j.value("note", A.compression.note).end_object();
  j.value("points_method", A.points.method);
  auto point = [&](const std::string& key, const PointAnalysis& q) {
    j.begin_object(key).value("load_step", q.step).value("sigma_z_Pa", q.sigma_z).value("core_void_ratio", q.e_core);
    j.value("void_ratio", q.e).value("broken_ratio", q.broken).value("micrograins", static_cast<long>(q.micrograins));
    j.value("clusters", static_cast<long>(q.clusters)).value("bonded_contacts", static_cast<long>(q.bonded_contacts));
    j.value("contacts_without_bond", static_cast<long>(q.f_inter.size() + q.f_intra.size()));
    j.value("contacts_between_clusters", static_cast<long>(q.f_inter.size())).value("contacts_inside_clusters", static_cast<long>(q.f_intra.size()));
    j.value("mode_all_N", q.h_all.mode).value("mode_between_N", q.h_inter.mode).value("mode_inside_N", q.h_intra.mode);
    j.value("entropy_A_eq9", q.entropy_eq9.A).value("entropy_B_eq9", q.entropy_eq9.B);
    j.value("entropy_A_principal", q.entropy_principal.A).value("entropy_B_principal", q.entropy_principal.B).end_object();
  };
  point("initial", A.initial);
  j.begin_array("points");
  for (const auto& q : A.at) point("", q);
  j.end_array();
  j.begin_object("limiting_gsd").value("entropy_A", A.limiting_entropy.A).value("entropy_B", A.limiting_entropy.B).end_object();
  j.begin_object("self_similarity").value("ks_max_all", A.histograms.ks_max).value("ks_max_between", A.histograms.ks_max_inter);
  j.value("histogram_lo_N", A.histograms.lo).value("histogram_hi_N", A.histograms.hi).value("histogram_bins", A.histograms.bins).end_object();
  j.end_object();
  return j.str();
}

void write_arrays(const OedometerAnalysis& A, const std::string& path) {
  Hdf5File h5(path);
  write_build(h5);
  h5.attribute("/", "results", A.R.dir);
  auto point = [&](const std::string& g, const PointAnalysis& q) {
    h5.write(g + "/gsd_eq9/size", q.gsd_eq9.size, 1, "m");
    h5.write(g + "/gsd_eq9/passing", q.gsd_eq9.passing_percent, 1, "%");
    h5.write(g + "/gsd_principal/size", q.gsd_principal.size, 1, "m");
    h5.write(g + "/gsd_principal/passing", q.gsd_principal.passing_percent, 1, "%");
    h5.write(g + "/clusters/size_eq9", q.sizes.eq9, 1, "m");
    h5.write(g + "/clusters/size_principal", q.sizes.principal, 1, "m");
    h5.write(g + "/clusters/volume", q.sizes.volume, 1, "m^3");
    h5.write(g + "/forces/between_clusters", q.f_inter, 1, "N");
    h5.write(g + "/forces/inside_clusters", q.f_intra, 1, "N");
    h5.write(g + "/forces/magnitude", q.f_magnitude, 1, "N");
    if (!q.h_all.edges.empty()) {
      h5.write(g + "/histogram/edges", q.h_all.edges, 1, "N");
      h5.write(g + "/histogram/all", q.h_all.counts, 1, "-");
      h5.write(g + "/histogram/between_clusters", q.h_inter.counts, 1, "-");
      h5.write(g + "/histogram/inside_clusters", q.h_intra.counts, 1, "-");
      if (!q.h_magnitude.counts.empty()) h5.write(g + "/histogram/all_magnitude", q.h_magnitude.counts, 1, "-");
    }
    h5.number_attribute(g, "load_step", static_cast<double>(q.step));
  };
  point("/initial", A.initial);
  for (std::size_t i = 0; i < A.at.size(); ++i) point("/point_" + std::to_string(i + 1), A.at[i]);
  h5.write("/limiting_gsd/size", A.limiting.size, 1, "m");
  h5.write("/limiting_gsd/passing", A.limiting.passing_percent, 1, "%");
  const DisplacementField& D = A.displacements;
  std::vector<std::int64_t> steps(D.steps.begin(), D.steps.end());
  h5.write("/displacement/load_steps", steps);
  std::vector<Vec3> flat;
  for (const auto& c : D.centroid) flat.insert(flat.end(), c.begin(), c.end());
  h5.write("/displacement/centroid", flat, "m");  // rows: load step major, grain minor
  h5.close();
}

void write_displacement_vtp(const OedometerAnalysis& A, const std::string& dir, std::vector<std::string>& files) {
  const DisplacementField& D = A.displacements;
  if (D.steps.empty()) return;
  fs::create_directories(dir + "/displacement");
  std::string pvd = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (std::size_t s = 0; s < D.steps.size(); ++s) {
    std::vector<Vec3> u;
    for (std::size_t g = 0; g < D.centroid[s].size(); ++g) u.push_back(D.centroid[s][g] - D.centroid[0][g]);
    const std::string name = "displacement/grains_" + oedometer_step_name(D.steps[s]).substr(5) + ".vtp";
    write_points_vtp(dir + "/" + name, D.centroid[s], {{"radius", D.grain_radius, {}}, {"displacement", {}, u}});
    pvd += "<DataSet timestep=\"" + std::to_string(D.steps[s]) + "\" file=\"" + name + "\"/>\n";
  }
  pvd += "</Collection>\n</VTKFile>\n";
  write_text_file(dir + "/displacement.pvd", pvd);
  files.push_back("displacement.pvd");
}

// A whole PNG file: the signature first and the IEND chunk last (a cut or empty file is not).
bool complete_png(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::string head(8, '\0'), tail(12, '\0');
  if (!f.read(&head[0], 8) || head != "\x89PNG\r\n\x1a\n") return false;
  f.seekg(-12, std::ios::end);
  return f.read(&tail[0], 12) && tail.substr(4) == std::string("IEND\xae\x42\x60\x82", 8);
}

// PNG copies when librsvg's converter is installed (Debian: librsvg2-bin). A converter that
// refuses an SVG (no PNG) is a warning; a PNG left empty or cut (a full disk) is an OutputError:
// the report is not written (issue 30: it exited 0 over such files).
void convert_to_png(const std::string& dir, const std::vector<std::string>& files) {
  if (std::system("command -v rsvg-convert > /dev/null 2>&1") != 0) return;
  for (const auto& f : files)
    if (f.size() > 4 && f.substr(f.size() - 4) == ".svg") {
      const std::string svg = dir + "/" + f, png = svg.substr(0, svg.size() - 4) + ".png";
      const std::string cmd = "rsvg-convert -o '" + png + "' '" + svg + "' > /dev/null 2>&1";
      const bool ok = std::system(cmd.c_str()) == 0;
      if (!ok && !fs::exists(png)) {
        std::fprintf(stderr, "warning: rsvg-convert failed on %s (the SVG is kept)\n", svg.c_str());
        continue;
      }
      if (!ok || !complete_png(png))
        throw OutputError(png + ": rsvg-convert left it " + (fs::exists(png) && fs::file_size(png) == 0 ? "empty" : "incomplete") +
                          " (disk full?)");
    }
}

void write_report(const OedometerAnalysis& A, const std::string& out, bool overwrite) {
  write_results_folder(out, overwrite, [&](const std::string& tmp) {
    std::vector<std::string> files;
    plot_compression(A, tmp + "/compression_sigma_z.svg", false);
    plot_compression(A, tmp + "/compression_3ps.svg", true);
    files.push_back("compression_sigma_z.svg"), files.push_back("compression_3ps.svg");
    plot_records(A, tmp, files);
    if (A.lateral.available) plot_lateral(A, tmp + "/lateral_stresses.svg"), files.push_back("lateral_stresses.svg");
    plot_gsd(A, tmp + "/gsd_eq9.svg", false);
    plot_gsd(A, tmp + "/gsd_principal.svg", true);
    plot_entropy(A, tmp + "/grading_entropy.svg");
    files.push_back("gsd_eq9.svg"), files.push_back("gsd_principal.svg"), files.push_back("grading_entropy.svg");
    plot_histograms(A, tmp, files);
    plot_section(A, tmp + "/displacement_section.svg");
    if (fs::exists(tmp + "/displacement_section.svg")) files.push_back("displacement_section.svg");
    write_displacement_vtp(A, tmp, files);
    write_arrays(A, tmp + "/report.h5");
    write_text_file(tmp + "/report.md", markdown(A));
    write_text_file(tmp + "/summary.json", summary_json(A));
    convert_to_png(tmp, files);
  });
}

}  // namespace

std::string run_oedometer_report(const OedometerReportOptions& o) {
  const std::string out = o.output_dir.empty() ? o.results_dir + "/report" : o.output_dir;
  if (!o.steps.empty() && !o.stresses.empty())
    throw CaseError("command line: give the points either by load step (--points) or by stress (--points-stress), not both");
  if (o.histogram_bins_per_decade < 1 || o.histogram_bins_per_decade > 100)
    throw CaseError("command line: histogram bins per decade must be in [1, 100]");
  require_results_folder(o.results_dir);  // (a file would read "<file>/report cannot be created")
  check_results_folder(out, o.overwrite);
  check_output_location(out, "report folder");
  OedometerAnalysis A;
  A.R = read_results(o.results_dir);
  A.dilatancy = find_dilatancy_branch(A.R);
  A.lateral = fit_lateral_stresses(A.R, A.dilatancy);
  A.compression = fit_compression_law(A.R, A.dilatancy, A.lateral);
  A.points = choose_points(A.R, o, A.compression, A.lateral);
  A.initial = analyse_point(A.R, 0);
  for (long k : A.points.steps) A.at.push_back(analyse_point(A.R, k));
  A.limiting = limiting_gsd(A.R, &A.limiting_entropy);
  A.histograms = compare_histograms(A.at, o.histogram_bins_per_decade, A.initial);
  if (A.histograms.bins > 0) {  // the initial state on the same bins
    std::vector<double> all = A.initial.f_inter;
    all.insert(all.end(), A.initial.f_intra.begin(), A.initial.f_intra.end());
    A.initial.h_all = log_histogram(all, A.histograms.lo, A.histograms.hi, A.histograms.bins);
    A.initial.h_inter = log_histogram(A.initial.f_inter, A.histograms.lo, A.histograms.hi, A.histograms.bins);
    A.initial.h_intra = log_histogram(A.initial.f_intra, A.histograms.lo, A.histograms.hi, A.histograms.bins);
  }
  A.displacements = displacement_field(A.R);
  write_report(A, out, o.overwrite);
  std::printf("oedometer report of %s: %zu points (load steps", A.R.dir.c_str(), A.at.size());
  for (long k : A.points.steps) std::printf(" %ld", k);
  std::printf("), K0 = %s, clastic yield sigma_z = %s kPa\n", A.lateral.available ? fmt("%.3f", A.lateral.k0).c_str() : "n/a",
              A.compression.available && std::isfinite(A.compression.yield_sigma_z) ? fmt("%.4g", A.compression.yield_sigma_z * 1e-3).c_str() : "n/a");
  std::printf("report: %s/{report.md, summary.json, report.h5, *.svg, displacement.pvd}\n", out.c_str());
  return out;
}

}  // namespace crushlab
