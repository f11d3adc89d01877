#include "crush/size_effect_report.hpp"
#include "setup/provenance.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "analysis/weibull.hpp"
#include "io/case_error.hpp"
#include "io/record_reader.hpp"
#include "crush/crush_plots.hpp"
#include "io/json_writer.hpp"
#include "io/results_folder.hpp"

namespace crushlab {
namespace fs = std::filesystem;
namespace {

// Splits one CSV line (fields may be double-quoted with "" for a quote); `closed` is false when a
// quoted field does not end on the line (a file cut inside it).
std::vector<std::string> split_csv(const std::string& line, bool& closed) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted) {
      if (c == '"' && k + 1 < line.size() && line[k + 1] == '"') out.back() += '"', ++k;
      else if (c == '"') quoted = false;
      else out.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  closed = !quoted;
  return out;
}

}  // namespace

SeriesTable read_series_table(const std::string& directory) {
  SeriesTable t;
  t.directory = directory;
  const std::string path = directory + "/tests.csv";
  refuse_non_regular_input(path, "a crushing series table (tests.csv of crushlab crush)");  // a FIFO would block
  note_input_file(path);
  std::ifstream f(path);
  if (!f) throw CaseError(path + ": cannot open (not a crushing series folder from `crushlab crush`?)");
  std::string line;
  std::getline(f, line);
  bool closed = true;
  const std::vector<std::string> head = split_csv(line, closed);
  std::map<std::string, std::size_t> col;
  for (std::size_t k = 0; k < head.size(); ++k) col[head[k]] = k;
  for (const char* need : {"peak_force_N", "strength_Pa", "valid"})
    if (!col.count(need)) throw CaseError(path + ": line 1: column '" + need + "' missing");
  long lineno = 1;
  std::vector<double> diameters;
  while (std::getline(f, line)) {
    ++lineno;
    if (line.empty()) continue;
    const std::vector<std::string> v = split_csv(line, closed);
    if (!closed)  // strict: a row cut inside a quoted field is not a complete row
      throw CaseError(path + ": line " + std::to_string(lineno) + ": a quoted field does not end on its line (the file is cut?)");
    if (v.size() != head.size())
      throw CaseError(path + ": line " + std::to_string(lineno) + ": " + std::to_string(v.size()) + " fields, header has " +
                      std::to_string(head.size()));
    ++t.tests;
    double F = 0, s = 0;  // whole fields, finite, in a physical range (no "37.8abc", inf, nan, 1e308)
    if (!RecordReader::parse_number(v[col["peak_force_N"]], F) || !RecordReader::parse_number(v[col["strength_Pa"]], s) ||
        F < 0 || s < 0 || F > 1e9 || s > 1e15)
      throw CaseError(path + ": line " + std::to_string(lineno) + ": peak_force_N '" + v[col["peak_force_N"]].substr(0, 40) +
                      "' or strength_Pa '" + v[col["strength_Pa"]].substr(0, 40) +
                      "' is not a finite decimal number in range (allowed: [0, 1e9] N and [0, 1e15] Pa)");
    if (v[col["valid"]] != "0" && v[col["valid"]] != "1")
      throw CaseError(path + ": line " + std::to_string(lineno) + ": valid = '" + v[col["valid"]].substr(0, 40) + "' (allowed: 0, 1)");
    if (F > 0 && s > 0) diameters.push_back(std::sqrt(F / s));  // strength = F / D^2
    if (v[col["valid"]] == "1") t.valid_forces.push_back(F);
  }
  if (diameters.empty()) throw CaseError(path + ": no test with a positive peak force");
  std::sort(diameters.begin(), diameters.end());
  t.diameter = diameters[diameters.size() / 2];
  return t;
}

void run_size_effect(const std::vector<std::string>& directories, const std::string& output, bool overwrite) {
  if (directories.size() < 2) throw CaseError("command line: size-effect needs at least two series folders");
  if (output.empty()) throw CaseError("command line: size-effect needs --output DIR");
  check_results_folder(output, overwrite);
  check_output_location(output, "results folder");
  std::vector<SeriesTable> series;
  std::vector<WeibullFit> fits;
  for (const std::string& d : directories) {
    series.push_back(read_series_table(d));
    if (series.back().valid_forces.size() < 2)
      throw CaseError(d + "/tests.csv: fewer than 2 valid tests, no Weibull fit possible");
    try {
      fits.push_back(fit_weibull(series.back().valid_forces, series.back().diameter));
    } catch (const std::invalid_argument& e) {  // e.g. every strength equal: no spread to fit
      throw CaseError(d + "/tests.csv: no Weibull fit possible: " + e.what());
    }
  }
  std::vector<double> D, s0, forces_m;
  std::vector<std::vector<double>> forces;
  std::vector<std::string> names;
  double m_mean = 0;
  std::printf("%-40s %8s %5s %10s %10s %7s %7s %7s\n", "series", "D [mm]", "n", "s_mean MPa", "s0 [MPa]", "m", "R2 Ps", "R2 Wp");
  for (std::size_t k = 0; k < series.size(); ++k) {
    const WeibullFit& w = fits[k];
    std::printf("%-40s %8.3f %5zu %10.3f %10.3f %7.3f %7.3f %7.3f\n", series[k].directory.c_str(), series[k].diameter * 1e3,
                w.n, w.sigma_mean * 1e-6, w.sigma0 * 1e-6, w.m, w.r2_survival, w.r2_weibull_plot);
    D.push_back(series[k].diameter);
    s0.push_back(w.sigma0);
    forces.push_back(series[k].valid_forces);
    char b[32];
    std::snprintf(b, sizeof b, "%.3g mm", series[k].diameter * 1e3);
    names.push_back(b);
    m_mean += w.m / series.size();
  }
  SizeEffectFit se;
  try {
    se = fit_size_effect(D, s0);
  } catch (const std::invalid_argument& e) {  // e.g. every series of one diameter
    throw CaseError(std::string("size-effect: no size-effect fit possible: ") + e.what());
  }
  std::printf("size effect: sigma0 = A D^b with b = %.3f (R^2 %.3f); Weibull predicts b = -3/m = %.3f (mean m %.3f)\n", se.b,
              se.r2, weibull_size_exponent(m_mean), m_mean);

  write_results_folder(output, overwrite, [&](const std::string& tmp) {
    plot_size_effect(D, s0, m_mean, tmp + "/size_effect.svg", "Size effect of the characteristic strength");
    plot_survival_sizes(forces, D, names, tmp + "/survival_sizes.svg", "Survival probability by grain size");
    JsonWriter j;
    j.begin_object().value("crushlab_version", build_info().version);
    write_build(j);
    j.begin_array("series");
    for (std::size_t k = 0; k < series.size(); ++k) {
      const WeibullFit& w = fits[k];
      j.begin_object().value("directory", series[k].directory).value("diameter_m", series[k].diameter);
      j.value("tests", series[k].tests).value("valid", static_cast<long>(w.n)).value("m", w.m).value("sigma0_Pa", w.sigma0);
      j.value("sigma_mean_Pa", w.sigma_mean).value("sigma_sem_Pa", w.sigma_sem);
      j.value("r2_survival", w.r2_survival).value("r2_weibull_plot", w.r2_weibull_plot).end_object();
    }
    j.end_array();
    j.begin_object("size_effect").value("b", se.b).value("prefactor", se.prefactor).value("r2", se.r2);
    j.value("mean_m", m_mean).value("weibull_b", weibull_size_exponent(m_mean)).end_object();
    j.end_object();
    write_text_file(tmp + "/summary.json", j.str());
  });
  std::printf("results: %s/{summary.json, size_effect.svg, survival_sizes.svg}\n", output.c_str());
}

}  // namespace crushlab
