// Running crushlab-fem and crushlab-bridge (sibling.hpp).
#include "sibling.hpp"

#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "commands.hpp"
#include "io/case_error.hpp"
#include "io/run_control.hpp"

extern char** environ;

namespace crushlab {

std::string sibling_executable(const std::string& name) {
  return (std::filesystem::path(cli_executable()).parent_path() / name).string();
}

namespace {

std::vector<char*> c_args(std::vector<std::string>& argv) {
  std::vector<char*> out;
  for (std::string& s : argv) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

// The child's message: its last line, without the CLI's "error: " / "internal error: " prefix.
std::string last_message(const std::string& err) {
  std::string s = err;
  while (!s.empty() && s.back() == '\n') s.pop_back();
  std::string line = s.substr(s.find_last_of('\n') == std::string::npos ? 0 : s.find_last_of('\n') + 1);
  for (const char* prefix : {"error: ", "internal error: "})
    if (line.rfind(prefix, 0) == 0) return line.substr(std::string(prefix).size());
  return line;
}

}  // namespace

int run_sibling(const std::string& name, const std::vector<std::string>& args) {
  const std::string exe = sibling_executable(name);
  std::vector<std::string> argv{exe};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargv = c_args(argv);
  if (!cli_executable_is_overridden()) {
    ::execv(exe.c_str(), cargv.data());  // returns only on failure
    throw std::runtime_error("cannot start " + exe + " (" + std::strerror(errno) + "; build the " + name + " target)");
  }
  int pipe_fd[2];
  if (::pipe(pipe_fd) != 0) throw std::runtime_error("cannot start " + exe + ": no pipe");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fd[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fd[0]);
  // SIGINT at its default in the child, even when this process inherited it ignored (a background
  // job): the stop below is a SIGINT.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t sigint;
  sigemptyset(&sigint);
  sigaddset(&sigint, SIGINT);
  posix_spawnattr_setsigdefault(&attr, &sigint);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF);
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, exe.c_str(), &actions, &attr, cargv.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fd[1]);
  if (rc != 0) {
    ::close(pipe_fd[0]);
    throw std::runtime_error("cannot start " + exe + " (" + std::strerror(rc) + "; build the " + name + " target)");
  }
  std::string err;  // the child's stderr, passed through as it comes
  bool stopped = false;
  for (;;) {
    if (!stopped && stop_requested()) {
      ::kill(pid, SIGINT);
      stopped = true;
    }
    pollfd p{pipe_fd[0], POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char buf[4096];
    const ssize_t n = ::read(pipe_fd[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // the child closed its stderr: it has ended
    std::fwrite(buf, 1, static_cast<std::size_t>(n), stderr);
    err.append(buf, static_cast<std::size_t>(n));
  }
  ::close(pipe_fd[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (stopped) throw Interrupted{name + " stopped; the same call with resume continues it"};
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return 0;
  const std::string msg = last_message(err);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 1) throw CaseError(msg);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 4) throw RunFailed(msg);
  throw std::runtime_error(name + (WIFSIGNALED(status) ? " was killed by signal " + std::to_string(WTERMSIG(status))
                                                       : " ended with exit code " + std::to_string(WEXITSTATUS(status))) +
                           (msg.empty() ? "" : ": " + msg));
}

}  // namespace crushlab
