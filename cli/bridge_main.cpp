// crushlab-bridge: the crushlab command line with the bridge's run linked (bridge/bridge_run.hpp
// and through it the FEM verifier: deal.II, PETSc, MPI). `crushlab bridge ...` starts it with its
// own command line (cli/sibling.hpp); run directly, `crushlab-bridge bridge <case.toml> ...` is the
// same command. The other commands work here too, but start slower than in crushlab.
#include "bridge_run.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  crushlab::link_bridge_runner(&crushlab::run_bridge);
  return crushlab::cli_main(argc, argv);
}
