// crushlab's command line, the body of main() for crushlab (main.cpp: its commands and exit codes)
// and crushlab-bridge (bridge_main.cpp).
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <string>
#include <vector>

#include "commands.hpp"
#include "sibling.hpp"
#include "setup/provenance.hpp"
#include "io/case_error.hpp"
#include "io/mpi_ranks.hpp"

namespace crushlab {

int cli_main(int argc, char** argv) {
  // OpenMP threads that wait for work spin by default (libgomp's OMP_WAIT_POLICY=active): on a
  // machine whose other cores are busy, a spinning thread takes the core from the thread that
  // has work, and 2 threads ran slower than 1 (bench bonds, one core loaded: 2.0 against 2.6 M
  // particle-steps/s; passive: 2.5). libgomp reads the policy once, when it is loaded, so the
  // program starts itself again with OMP_WAIT_POLICY=passive unless the user chose a policy.
  if (!std::getenv("OMP_WAIT_POLICY")) {
    ::setenv("OMP_WAIT_POLICY", "passive", 1);
    ::execv("/proc/self/exe", argv);  // only returns on failure: then run as we are
  }
  // A file-size limit (ulimit -f) makes a write fail with EFBIG instead of killing the process,
  // so that it is reported like a full disk.
  std::signal(SIGXFSZ, SIG_IGN);
  // Under mpirun/srun with several tasks: the crushing series spreads its tests over the ranks, a
  // study its variants; the other ranks stay silent (rank 0 prints and writes).
  ranks::start_if_launched(&argc, &argv);
  if (ranks::rank() > 0) std::freopen("/dev/null", "w", stdout);
  if (ranks::size() > 1 && (argc < 2 || (std::string(argv[1]) != "crush" && std::string(argv[1]) != "study"))) {
    if (ranks::rank() == 0)
      std::fprintf(stderr,
                   "error: command line: only 'crush' and 'study' run over MPI ranks (started with %d); run the others without mpirun\n",
                   ranks::size());
    return 1;
  }
  if (argc < 2) {
    std::fputs(usage_text().c_str(), stderr);
    return 1;
  }
  const std::string cmd = argv[1];
  try {
    if (cmd == "help" || cmd == "--help" || cmd == "-h") {  // `crushlab help <command>`: that command's usage
      const Command* of = argc == 3 ? find_command(argv[2]) : nullptr;
      std::string given;
      for (int i = 2; i < argc; ++i) given += (i > 2 ? " " : "") + std::string(argv[i]);
      if (argc > 2 && !of)
        throw CaseError("command line: " + cmd + " takes no argument or one command name, got '" + given +
                        "' (commands: run, check, generate, crush, oedometer, oedometer-report, calibrate, bridge, size-effect, fem, bench, study, keys, version, help)");
      std::fputs(of ? command_help(*of).c_str() : usage_text().c_str(), stdout);
      return 0;
    }
    if (cmd == "--version") {
      if (argc > 2) throw CaseError("command line: --version takes no arguments, got '" + std::string(argv[2]) + "'");
      std::puts(build_description().c_str());
      return 0;
    }
    const Command* c = find_command(cmd);
    if (!c)
      throw CaseError("command line: unknown command '" + cmd + "' (commands: run, check, generate, crush, oedometer, oedometer-report, calibrate, bridge, size-effect, fem, bench, study, keys, help)");
    for (int i = 2; i < argc && cmd != "fem"; ++i)  // `crushlab <command> --help` (crushlab-fem prints its own)
      if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
        std::fputs(command_help(*c).c_str(), stdout);
        return 0;
      }
    if (cmd == "version") {
      if (argc > 2) throw CaseError("command line: version takes no arguments, got '" + std::string(argv[2]) + "'");
      std::puts(build_description().c_str());
      return 0;
    }
    const bool fem_keys = cmd == "keys" && argc == 3 && std::string(argv[2]) == "fem";
    if (cmd == "fem" || fem_keys) {  // crushlab-fem reads and checks its own command line (sibling.hpp)
      const std::vector<std::string> args = fem_keys ? std::vector<std::string>{"--keys"} : std::vector<std::string>(argv + 2, argv + argc);
      return run_sibling("crushlab-fem", args);
    }
    const Args a = parse(argc, argv, 2);
    check_options(*c, a);
    if (!c->run) throw CaseError("command line: " + cmd + " takes no arguments");
    return c->run(a);
  } catch (const QuietExit& q) {
    return q.code;
  } catch (const CaseError& e) {
    if (ranks::rank() == 0) std::fprintf(stderr, "error: %s\n", e.what());  // every MPI rank read the same input
    return 1;
  } catch (const RunFailed& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 4;
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "error: out of memory (the set-up is larger than this machine can hold)\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 3;
  }
}

}  // namespace crushlab
