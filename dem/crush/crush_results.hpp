// results.h5 of a crushing series (`crushlab crush`): its layout in one place, with the writer
// (run_crush_series) and the reader (the DEM <-> FEM bridge; anyone reading a series' tests back).
//   /            attributes crushlab_case, case_file, grain_file and the build (setup/provenance.hpp)
//   /tests/test_NNNN/   strain, displacement, time, force_top, force_bottom, force_difference,
//                broken_ratio{,_tension,_shear}, energy/*, fragment_sizes; attribute reason
//   /tests/test_NNNN/bonds/   break_strain (the sample's strain at which each bond of the grain file
//                was first seen broken; -1 broken by the release, NaN intact), platen_distance
//                (its midpoint's distance from the nearer platen at the start of the compression / D)
//   /tests/test_NNNN/platen_contacts/{peak,half_peak}/   wall, centre, point, force, radius;
//                attributes force_top_N and strain (numbers; strings with 6 decimals before 2026-12-25)
//   /table/      seed, index, peak_force, strain_at_peak, alpha0, beta0, gamma0, alpha, beta, gamma, valid,
//                fragments, largest_fragment_fraction (one row per test)
// The series' name and grain diameter are read from its summary.json.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "crush/crush_case.hpp"
#include "crush/single_grain_crush.hpp"
#include "io/hdf5_file.hpp"

namespace crushlab {

std::string crush_test_name(long index);  // "test_0007": a test's group in results.h5 (and its checkpoint file)

void write_crush_results(const std::string& path, const CrushCase& c, const std::vector<CrushTestResult>& tests);

// The per-test table of a series (one row per test, in the file's order).
struct CrushTableRow {
  long index = 0;        // the test's number (the row number in files without /table/index)
  bool valid = false;
  double peak_force = 0;  // [N]
};

class CrushResultsReader {
 public:
  // `dir`: a results folder of crushlab crush (results.h5, summary.json). Errors: CaseError naming the file.
  explicit CrushResultsReader(const std::string& dir);
  const std::string& name() const { return name_; }   // summary.json "name" (else the folder's name)
  double grain_diameter() const { return diameter_; }  // summary.json "grain_diameter_m" [m], checked positive
  std::vector<CrushTableRow> table() const;
  // The platen contacts of test `index` at "peak" or "half_peak" (force_top, strain and the contacts).
  PlatenContacts platen_contacts(long index, const std::string& at) const;

 private:
  CrushResultsReader(const std::string& dir, const std::pair<std::string, double>& summary);
  std::string dir_, name_;
  double diameter_ = 0;
  Hdf5Reader h5_;
};

}  // namespace crushlab
