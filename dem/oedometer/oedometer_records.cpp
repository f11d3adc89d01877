#include "oedometer/oedometer_records.hpp"

#include <cmath>
#include <cstdio>

#include "io/case_error.hpp"
#include "io/hdf5_file.hpp"

namespace crushlab {

const OedometerColumnDoc kOedometerColumns[oedometer_column::kColumns] = {
    {"time", "s", true, true},
    {"step", "-", false, true},
    {"load_step", "-", true, true},
    {"height", "m", true, true},
    {"sigma_top", "Pa", true, true},
    {"sigma_bottom", "Pa", true, true},
    {"sigma_z", "Pa", true, true},
    {"delta_sigma_z", "Pa", true, true},
    {"sigma_x", "Pa", true, true},
    {"sigma_y", "Pa", true, true},
    {"void_ratio", "-", true, true},
    {"core_void_ratio", "-", true, true},
    {"broken_ratio_tension", "-", true, true},
    {"broken_ratio_shear", "-", true, true},
    {"top_platen_contacts", "-", true, true},
    {"energy/work_top_platen", "J", true, true},
    {"energy/kinetic", "J", true, true},
    {"energy/strain_contacts", "J", true, true},
    {"energy/strain_bonds", "J", true, true},
    {"energy/released_bonds", "J", true, true},
    {"energy/dissipated_local", "J", true, true},
    {"energy/dissipated_viscous", "J", true, true},
    {"energy/dissipated_slip", "J", true, true},
    {"energy/residual", "J", true, false},
    {"equilibrium/max_ratio", "-", false, true},
    {"equilibrium/mean_ratio", "-", false, true},
    {"inertia_factor/min", "-", false, true},
    {"inertia_factor/median", "-", false, true},
    {"inertia_factor/max", "-", false, true},
    {"inertial_number", "-", false, false},
    {"kinetic_over_strain", "-", false, false}};

std::string oedometer_step_name(long k) {
  char b[32];
  std::snprintf(b, sizeof b, "step_%04ld", k);
  return b;
}

void write_records_h5(Hdf5File& h5, const OedometerRecords& r) {
  for (int k = 0; k < oedometer_column::kColumns; ++k)
    h5.write(std::string("/records/") + kOedometerColumns[k].name, r.col[k], 1, kOedometerColumns[k].unit);
}

void write_load_steps_h5(Hdf5File& h5, const OedometerLoadSteps& s) {
  OedometerLoadSteps::each(s, [&](const char* name, const char* unit, const std::vector<double>& v) {
    h5.write(std::string("/load_steps/") + name, v, 1, unit);
  });
}

std::string records_csv(const OedometerRecords& r) {
  std::string csv;
  for (int k = 0; k < oedometer_column::kColumns; ++k)
    csv += std::string(k ? "," : "") + kOedometerColumns[k].name + " [" + kOedometerColumns[k].unit + "]";
  csv += "\n";
  char b[40];
  for (std::size_t i = 0; i < r.size(); ++i) {
    for (int k = 0; k < oedometer_column::kColumns; ++k) {
      std::snprintf(b, sizeof b, "%s%.17g", k ? "," : "", r.col[k][i]);
      csv += b;
    }
    csv += "\n";
  }
  return csv;
}

OedometerRecords read_records(const Hdf5Reader& in, const std::string& file) {
  OedometerRecords r;
  std::size_t n = 0;  // the length of the first column
  bool first = true;
  for (int k = 0; k < oedometer_column::kColumns; ++k) {
    const OedometerColumnDoc& c = kOedometerColumns[k];
    if (!c.analysed) continue;
    const std::string ds = std::string("/records/") + c.name;
    if (!in.has(ds)) throw CaseError(file + ": dataset " + ds + " missing (not written by crushlab oedometer?)");
    r.col[k] = in.doubles(ds);
    if (first) n = r.col[k].size(), first = false;
    if (r.col[k].size() != n)
      throw CaseError(file + ": dataset " + ds + " has " + std::to_string(r.col[k].size()) + " values, the records " +
                      std::to_string(n));
    for (double v : r.col[k])
      if (!std::isfinite(v) && c.finite) throw CaseError(file + ": dataset " + ds + " holds a non-finite value");
  }
  if (n < 2) throw CaseError(file + ": " + std::to_string(n) + " records; the analysis needs at least 2");
  return r;
}

OedometerLoadSteps read_load_steps(const Hdf5Reader& in, const std::string& file) {
  OedometerLoadSteps s;
  OedometerLoadSteps::each(s, [&](const char* name, const char*, std::vector<double>& v) {
    v = in.doubles(std::string("/load_steps/") + name);
  });
  if (s.void_ratio.size() != s.size() || s.core_void_ratio.size() != s.size() || s.broken_ratio.size() != s.size())
    throw CaseError(file + ": the /load_steps datasets differ in length");
  return s;
}

}  // namespace crushlab
