// CaseError: a problem with user input (case file, packing file, CLI argument). Its message
// names the file, the key and the allowed range; the CLI prints it and exits non-zero.
#pragma once
#include <stdexcept>
#include <string>

namespace crushlab {

struct CaseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace crushlab
