#include "crush/crush_results.hpp"

#include <cstdio>
#include <filesystem>
#include <utility>

#include "io/case_error.hpp"
#include "io/json_reader.hpp"
#include "setup/provenance.hpp"

namespace crushlab {

namespace {
const char* const kMoments[] = {"peak", "half_peak"};  // the groups of platen_contacts/

std::string contacts_group(long index, const std::string& at) { return "/tests/" + crush_test_name(index) + "/platen_contacts/" + at + "/"; }
}  // namespace

std::string crush_test_name(long index) {
  char b[32];
  std::snprintf(b, sizeof b, "test_%04ld", index);
  return b;
}

void write_crush_results(const std::string& path, const CrushCase& c, const std::vector<CrushTestResult>& tests) {
  Hdf5File h5(path);
  write_build(h5);
  h5.attribute("/", "crushlab_case", c.text);
  h5.attribute("/", "case_file", c.file);
  h5.attribute("/", "grain_file", c.test.grain_file);
  std::vector<double> peak, strain_peak, a0, b0, g0, a, b, g, valid, nfrag, largest;
  std::vector<std::int64_t> seed;
  for (const CrushTestResult& r : tests) {
    const std::string p = "/tests/" + crush_test_name(r.index) + "/";
    const CrushRecord& s = r.record;
    h5.write(p + "strain", s.strain, 1, "-");
    h5.write(p + "displacement", s.displacement, 1, "m");
    h5.write(p + "time", s.time, 1, "s");
    h5.write(p + "force_top", s.force_top, 1, "N");
    h5.write(p + "force_bottom", s.force_bottom, 1, "N");
    h5.write(p + "force_difference", s.force_difference, 1, "-");
    h5.write(p + "broken_ratio_tension", s.broken_tension, 1, "-");
    h5.write(p + "broken_ratio_shear", s.broken_shear, 1, "-");
    h5.write(p + "broken_ratio", s.broken, 1, "-");
    h5.write(p + "energy/strain_bonds", s.strain_bonds, 1, "J");
    h5.write(p + "energy/released_bonds", s.released_bonds, 1, "J");
    h5.write(p + "energy/strain_contacts", s.strain_contacts, 1, "J");
    h5.write(p + "energy/kinetic", s.kinetic, 1, "J");
    h5.write(p + "energy/dissipated_local", s.dissipated_local, 1, "J");
    h5.write(p + "energy/dissipated_slip", s.dissipated_slip, 1, "J");
    h5.write(p + "energy/work_top_platen", s.work_top, 1, "J");
    h5.write(p + "energy/residual", s.energy_residual, 1, "J");
    std::vector<std::int64_t> sizes(r.fragment_sizes.begin(), r.fragment_sizes.end());
    h5.write(p + "fragment_sizes", sizes);
    if (!r.bond_break_strain.empty()) {  // per bond (grain-file order)
      h5.write(p + "bonds/break_strain", r.bond_break_strain, 1, "-");
      h5.write(p + "bonds/platen_distance", r.bond_platen_distance, 1, "-");
    }
    h5.attribute(p, "reason", r.error.empty() ? r.judgement.reason : "error: " + r.error);
    for (const PlatenContacts* pc : {&r.contacts_at_peak, &r.contacts_at_half_peak}) {
      if (pc->wall.empty()) continue;
      const std::string q = contacts_group(r.index, kMoments[pc == &r.contacts_at_peak ? 0 : 1]);
      h5.write(q + "wall", pc->wall);
      h5.write(q + "centre", pc->centre, "m");
      h5.write(q + "point", pc->point, "m");
      h5.write(q + "force", pc->force, "N");
      h5.write(q + "radius", pc->radius, 1, "m");
      h5.number_attribute(q, "force_top_N", pc->force_top);
      h5.number_attribute(q, "strain", pc->strain);
    }
    seed.push_back(static_cast<std::int64_t>(r.seed & 0x7fffffffffffffffull));
    peak.push_back(r.peak_force);
    strain_peak.push_back(r.peak_strain);
    a0.push_back(r.alpha0);
    b0.push_back(r.beta0);
    g0.push_back(r.gamma0);
    a.push_back(r.alpha);
    b.push_back(r.beta);
    g.push_back(r.gamma);
    valid.push_back(r.judgement.valid ? 1.0 : 0.0);
    nfrag.push_back(static_cast<double>(r.fragment_sizes.size()));
    largest.push_back(r.fragment_sizes.empty() ? 0.0 : r.fragment_sizes[0] / double(r.micrograins));
  }
  h5.write("/table/seed", seed);
  std::vector<std::int64_t> index;
  for (const CrushTestResult& r : tests) index.push_back(r.index);
  h5.write("/table/index", index);
  h5.write("/table/peak_force", peak, 1, "N");
  h5.write("/table/strain_at_peak", strain_peak, 1, "-");
  h5.write("/table/alpha0", a0, 1, "rad");
  h5.write("/table/beta0", b0, 1, "rad");
  h5.write("/table/gamma0", g0, 1, "rad");
  h5.write("/table/alpha", a, 1, "rad");
  h5.write("/table/beta", b, 1, "rad");
  h5.write("/table/gamma", g, 1, "rad");
  h5.write("/table/valid", valid, 1, "-");
  h5.write("/table/fragments", nfrag, 1, "-");
  h5.write("/table/largest_fragment_fraction", largest, 1, "-");
  h5.close();
}

namespace {
// summary.json: the series' name and grain diameter
std::pair<std::string, double> read_summary(const std::string& dir) {
  const JsonValue sum = read_json_file(dir + "/summary.json");
  const std::string name = sum.has("name") ? sum["name"].str() : std::filesystem::path(dir).filename().string();
  const double D = sum["grain_diameter_m"].num();
  if (!(D > 0)) throw CaseError(dir + "/summary.json: grain_diameter_m is not positive");
  return {name, D};
}
}  // namespace

CrushResultsReader::CrushResultsReader(const std::string& dir) : CrushResultsReader(dir, read_summary(dir)) {}

CrushResultsReader::CrushResultsReader(const std::string& dir, const std::pair<std::string, double>& summary)
    : dir_(dir), name_(summary.first), diameter_(summary.second), h5_(dir + "/results.h5") {}

std::vector<CrushTableRow> CrushResultsReader::table() const {
  const std::vector<double> valid = h5_.doubles("/table/valid"), peak = h5_.doubles("/table/peak_force");
  const std::vector<std::int64_t> index = h5_.has("/table/index") ? h5_.integers("/table/index") : std::vector<std::int64_t>{};
  std::vector<CrushTableRow> rows(valid.size());
  for (std::size_t k = 0; k < rows.size(); ++k)
    rows[k] = {index.empty() ? long(k) : long(index[k]), valid[k] == 1, peak[k]};
  return rows;
}

PlatenContacts CrushResultsReader::platen_contacts(long index, const std::string& at) const {
  const std::string file = dir_ + "/results.h5", q = contacts_group(index, at);
  if (!h5_.has(q + "wall"))
    throw CaseError(file + ": " + q + "wall missing (a series run before the platen contacts were recorded: run it again with this crushlab)");
  PlatenContacts pc;
  pc.wall = h5_.integers(q + "wall");
  pc.centre = h5_.vectors(q + "centre"), pc.point = h5_.vectors(q + "point"), pc.force = h5_.vectors(q + "force");
  pc.radius = h5_.doubles(q + "radius");
  const std::size_t n = pc.wall.size();
  if (pc.centre.size() != n || pc.point.size() != n || pc.force.size() != n || pc.radius.size() != n)
    throw CaseError(file + ": " + q + " datasets differ in length");
  pc.force_top = h5_.number_attribute(q, "force_top_N");
  pc.strain = h5_.number_attribute(q, "strain");
  return pc;
}

}  // namespace crushlab
