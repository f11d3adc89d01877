// The records of an oedometer test, declared once: the columns (name in records.h5 /records/ and
// the header of records.csv, unit, whether the report reads it) and the state at the end of each
// load step (/load_steps/). `crushlab oedometer` writes them (write_records_h5, records_csv),
// `crushlab oedometer-report` reads them back (read_records, read_load_steps), both from these
// tables. One value per record; SI units; what each column means: docs/oedometer.md.
#pragma once
#include <string>
#include <vector>

namespace crushlab {

class Hdf5File;
class Hdf5Reader;

namespace oedometer_column {
enum Column : int {
  kTime, kStep, kLoadStep, kHeight, kSigmaTop, kSigmaBottom, kSigmaZ, kDeltaSigmaZ, kSigmaX, kSigmaY, kVoidRatio,
  kCoreVoidRatio, kBrokenTension, kBrokenShear, kTopContacts, kWorkTop, kKinetic, kStrainContacts, kStrainBonds,
  kReleasedBonds, kDissipatedLocal, kDissipatedViscous, kDissipatedSlip, kEnergyResidual, kMaxRatio, kMeanRatio,
  kFactorMin, kFactorMedian, kFactorMax, kInertialNumber, kKineticOverStrain, kColumns
};
}  // namespace oedometer_column

struct OedometerColumnDoc {
  const char* name;   // below /records/ in records.h5; "name [unit]" in records.csv
  const char* unit;
  bool analysed;      // read by the report (which then requires it)
  bool finite;        // the report refuses a non-finite value (the energy residual may be NaN)
};
extern const OedometerColumnDoc kOedometerColumns[oedometer_column::kColumns];

struct OedometerRecords {
  std::vector<double> col[oedometer_column::kColumns];
  std::size_t size() const { return col[oedometer_column::kTime].size(); }
};

// The state at the end of each load step ([k - 1]: load step k).
struct OedometerLoadSteps {
  std::vector<double> sigma_z, void_ratio, core_void_ratio, broken_ratio;
  // f(name below /load_steps/, unit, column) for each column of s, in the order of the file and
  // of the checkpoint
  template <class Steps, class F>
  static void each(Steps& s, F&& f) {
    f("sigma_z", "Pa", s.sigma_z), f("void_ratio", "-", s.void_ratio), f("core_void_ratio", "-", s.core_void_ratio);
    f("broken_ratio", "-", s.broken_ratio);
  }
  std::size_t size() const { return sigma_z.size(); }
};

// "step_NNNN": the name of load step k's snapshot (snapshots/step_NNNN.h5) and VTP file.
std::string oedometer_step_name(long k);

void write_records_h5(Hdf5File& h5, const OedometerRecords& r);
void write_load_steps_h5(Hdf5File& h5, const OedometerLoadSteps& s);
// records.csv: a header "name [unit]" per column, then one line per record, every value with 17 digits.
std::string records_csv(const OedometerRecords& r);

// The analysed columns of `file` (records.h5); the others stay empty. CaseError: a column missing,
// of another length than the first, non-finite where it must be finite, or fewer than 2 records.
OedometerRecords read_records(const Hdf5Reader& in, const std::string& file);
// CaseError: the datasets differ in length.
OedometerLoadSteps read_load_steps(const Hdf5Reader& in, const std::string& file);

}  // namespace crushlab
