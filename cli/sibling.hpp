// The executables beside crushlab that link what crushlab does not (so that its commands start in
// 0.04 s instead of loading deal.II, PETSc and MPI): crushlab-fem (the FEM verifier, fem_check/)
// and crushlab-bridge (the DEM <-> FEM bridge with the verifier in-process, cli/bridge_main.cpp).
// `crushlab fem` and `crushlab bridge` hand their command line to them.
#pragma once
#include <string>
#include <vector>

namespace crushlab {

// build/bin/<name>: beside the crushlab executable (cli_executable()).
std::string sibling_executable(const std::string& name);

// Runs `<name> args...`. In the crushlab executable the sibling replaces this process (execv): its
// messages, exit code and signals are the command's own. In another process (the Python package,
// which runs the commands in-process) it runs as a child: its stderr is passed through, a stop
// request (KeyboardInterrupt) stops it with SIGINT and throws Interrupted, and a failure is thrown
// as the error the CLI would report — exit 1: CaseError, 4: RunFailed, else std::runtime_error —
// with the child's message. Returns 0 when the child succeeded.
int run_sibling(const std::string& name, const std::vector<std::string>& args);

}  // namespace crushlab
