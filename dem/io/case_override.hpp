// CaseOverride: one `--set key.path=value` of the command line, applied to a case file by its
// checked reader (parse_case_file in io/checked_table.hpp).
#pragma once
#include <string>
#include <vector>

namespace crushlab {

// The value is TOML (2e6, true, "text", [1, 2]); a value that is not TOML is a bare string
// (--set compression.platen_contact=pfc3d_3_1). The key path joins bare keys with '.'; an
// element of an array of tables is name[i] (--set grain[1].count=20).
struct CaseOverride {
  std::string key, value;
  std::string origin() const { return "--set " + key + "=" + value; }  // how messages name it
};
using CaseOverrides = std::vector<CaseOverride>;
// "key.path=value" -> CaseOverride; CaseError when there is no '=' or the key path is malformed.
CaseOverride parse_case_override(const std::string& arg);
// {"key=value", ...}: how results record the overrides of a run.
std::vector<std::string> override_list(const CaseOverrides& overrides);

}  // namespace crushlab
