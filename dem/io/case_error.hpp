// CaseError: a problem with user input (case file, packing file, CLI argument). Its message
// names the file, the key and the allowed range; the CLI prints it and exits with 1.
#pragma once
#include <stdexcept>
#include <string>

namespace crushlab {

struct CaseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A results folder cannot be written (not writable, a file in the way, disk full): exit 1 too,
// with one line naming the path; nothing half-written is left.
struct OutputError : CaseError {
  using CaseError::CaseError;
};

// The computation itself failed (e.g. a non-finite state): the results up to that point were
// written and marked failed; exit code 4.
struct RunFailed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// An MPI rank other than 0 stops because rank 0 found (and reported) an error: exit quietly.
struct QuietExit {
  int code = 1;
};

}  // namespace crushlab
