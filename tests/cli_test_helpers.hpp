// Helpers of the tests that run the crushlab executable (CRUSHLAB_BINARY): a file's text, a number
// from a JSON text by key (the first occurrence), and a command's exit code with its output in a log.
#pragma once
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace crushlab_test {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\"");
  if (at == std::string::npos) return NAN;
  return std::stod(json.substr(json.find(':', at) + 1));
}

// `crushlab <args>` with stdout and stderr in `log`; the exit code, -1 when killed.
inline int run_crushlab(const std::string& args, const std::filesystem::path& log) {
  const int st = std::system((std::string(CRUSHLAB_BINARY) + " " + args + " > " + log.string() + " 2>&1").c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace crushlab_test
