// Generation case files (`crushlab generate <case.toml>`): one macrograin of report Table 2.
// Keys: docs/case_files.md, section "Macrograin generation".
#pragma once
#include <string>

#include "generation/macrograin_generation.hpp"
#include "io/case_override.hpp"
#include "io/key_docs.hpp"

namespace crushlab {

struct GenerationCase {
  std::string file;
  GenerationSpec spec;
  std::string output;  // grain file to write (relative paths: to the case file's folder)
  CaseOverrides overrides;  // --set, recorded in the grain's properties
};

GenerationCase read_generation_case(const std::string& path, const CaseOverrides& overrides = {});  // overrides: io/case_override.hpp
// The key table the reader reads from (docs/case_files.md shows it).
const KeySchema& generation_case_keys();

}  // namespace crushlab
