// crushlab — command-line interface (build/bin/crushlab).
//
//   crushlab run <case.toml> [--overwrite] [--threads N] [--output DIR] [--quiet]
//   crushlab check <case.toml>             validate a case file, write nothing
//   crushlab generate <grain.toml> [--output FILE] [--overwrite]   macrograin (report §2)
//   crushlab crush <series.toml> [--tests N] [--workers N] [--output DIR] [--overwrite] [--resume] [--quiet]
//   crushlab size-effect <series dir> <series dir>... --output DIR [--overwrite]
//   crushlab fem <case.toml> [--output DIR] [--overwrite]   FEM grain stress verifier (runs crushlab-fem)
//   crushlab bench contacts [--packing FILE] [--steps N] [--warmup N] [--threads N]
//   crushlab study <study.toml> [--jobs N] [--output DIR] [--resume] [--overwrite] [--quiet]
//   crushlab help | --help | version;  crushlab <command> --help
// The commands, their options and usage: the registry in commands.hpp.
//
// Exit codes: 0 success; 1 bad input (case, packing or grain file, CLI arguments) or an output
// that cannot be written; 3 internal error; 4 the run failed (non-finite state; results up to
// then written and marked failed).
#include "commands.hpp"

int main(int argc, char** argv) { return crushlab::cli_main(argc, argv); }
