// Results folders are written atomically: everything goes into a temporary sibling folder
// "<dir>.partial-<pid>", which is moved into place only when complete (replacing an existing
// folder only when the caller allowed it). On any exception the temporary folder is removed,
// so no half-written results are ever left. Also the progress-line time format.
#pragma once
#include <functional>
#include <string>

namespace crushlab {

// Throws CaseError if `dir` exists and !overwrite (call before any long computation too).
void check_results_folder(const std::string& dir, bool overwrite);
// fill(tmp) writes the files into tmp; then tmp is renamed to dir.
void write_results_folder(const std::string& dir, bool overwrite, const std::function<void(const std::string&)>& fill);

// "42 s", "3.5 min", "1.2 h"
std::string format_duration(double seconds);

}  // namespace crushlab
