#include "io/results_folder.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "io/case_error.hpp"

namespace crushlab {
namespace fs = std::filesystem;

void check_results_folder(const std::string& dir, bool overwrite) {
  if (fs::exists(dir) && !overwrite)
    throw CaseError(dir + ": results folder exists already; pass --overwrite to replace it, or choose another output folder");
}

void write_results_folder(const std::string& dir, bool overwrite, const std::function<void(const std::string&)>& fill) {
  check_results_folder(dir, overwrite);
  const fs::path target(dir);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  const std::string tmp = dir + ".partial-" + std::to_string(::getpid());
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  try {
    fill(tmp);
    if (fs::exists(target)) fs::remove_all(target);  // only reached with overwrite
    fs::rename(tmp, target);
  } catch (...) {
    fs::remove_all(tmp);
    throw;
  }
}

std::string format_duration(double s) {
  char b[32];
  if (s < 120) std::snprintf(b, sizeof b, "%.0f s", s);
  else if (s < 7200) std::snprintf(b, sizeof b, "%.1f min", s / 60);
  else std::snprintf(b, sizeof b, "%.1f h", s / 3600);
  return b;
}

}  // namespace crushlab
