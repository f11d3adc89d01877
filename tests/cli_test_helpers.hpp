// Helpers of the tests that write files or run the crushlab executable (CRUSHLAB_BINARY): a scratch
// folder, a file's text, a number or an array from a JSON text by key (the first occurrence), and a
// command's exit code with its output in a log (only where CRUSHLAB_BINARY is defined).
#pragma once
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

namespace crushlab_test {

// A fresh, empty folder <temp>/crushlab_<name>_<pid> (emptied if it was there); the caller removes it.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("crushlab_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// scratch_dir(name), removed again at the end of the scope.
struct ScratchDir {
  const std::filesystem::path path;
  explicit ScratchDir(const std::string& name) : path(scratch_dir(name)) {}
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\"");
  if (at == std::string::npos) return NAN;
  return std::stod(json.substr(json.find(':', at) + 1));
}

// The numbers of a JSON array by key (the first occurrence; empty when absent).
inline std::vector<double> json_array(const std::string& json, const std::string& key) {
  std::vector<double> v;
  const auto at = json.find("\"" + key + "\"");
  if (at == std::string::npos) return v;
  std::size_t p = json.find('[', at) + 1;
  const std::size_t end = json.find(']', p);
  while (p < end) {
    std::size_t used = 0;
    v.push_back(std::stod(json.substr(p, end - p), &used));
    p = json.find_first_not_of(" \n,", p + used);
  }
  return v;
}

#ifdef CRUSHLAB_BINARY
// `crushlab <args>` with stdout and stderr in `log`; the exit code, -1 when killed.
inline int run_crushlab(const std::string& args, const std::filesystem::path& log) {
  const int st = std::system((std::string(CRUSHLAB_BINARY) + " " + args + " > " + log.string() + " 2>&1").c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}
inline int run(const std::string& args, const std::filesystem::path& log) { return run_crushlab(args, log); }
#endif

// Starts `binary args...` in the background with its output discarded; returns its pid (to kill
// and wait for).
inline pid_t spawn_silently(const std::string& binary, const std::vector<std::string>& args) {
  std::vector<char*> argv{const_cast<char*>(binary.c_str())};
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    if (!std::freopen("/dev/null", "w", stdout) || !std::freopen("/dev/null", "w", stderr)) _exit(126);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

}  // namespace crushlab_test
