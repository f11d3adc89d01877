// Helpers of the robustness tests (test_robustness.cpp, test_robustness_inputs.cpp): the crushlab
// executable run in a scratch folder with its stdout and stderr apart, leftovers by name, a case
// text with one string replaced.
#pragma once
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cli_test_helpers.hpp"

namespace robustness {

namespace fs = std::filesystem;

inline const std::string kBin = CRUSHLAB_BINARY;
inline const std::string kSrc = CRUSHLAB_SOURCE_DIR;

struct CliRun {
  int rc = -1;
  std::string out, err;
};

using crushlab_test::slurp;

// `prefix crushlab args` through bash in `dir`'s stdout and stderr files.
inline CliRun run(const fs::path& dir, const std::string& args, const std::string& prefix = "") {
  const std::string cmd = prefix + kBin + " " + args + " > " + (dir / "stdout").string() + " 2> " + (dir / "stderr").string();
  const int st = std::system(("bash -c '" + cmd + "'").c_str());
  CliRun r;
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(dir / "stdout");
  r.err = slurp(dir / "stderr");
  return r;
}

inline fs::path scratch(const std::string& name) { return crushlab_test::scratch_dir("robust_" + name); }

// Whether `dir` holds a file or folder whose name starts with `name`.
inline bool any_leftover(const fs::path& dir, const std::string& name) {
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (f.rfind(name, 0) == 0) return true;
  }
  return false;
}

// `t` with its first `from` replaced by `to`; a failure (naming `where` and `from`) when `from` is not in it.
inline std::string replaced(std::string t, const std::string& from, const std::string& to, const std::string& where = "") {
  const auto at = t.find(from);
  EXPECT_NE(at, std::string::npos) << where << from;
  if (at != std::string::npos) t.replace(at, from.size(), to);
  return t;
}

}  // namespace robustness
