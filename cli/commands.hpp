// The command registry of the crushlab executable: one row per command — its name, the case kind
// it reads with that kind's key table and reader (what `crushlab check` and `crushlab keys` use),
// its runner, the headline numbers a study table shows of its results, and its usage text (what
// `crushlab help` and `crushlab <command> --help` print). main() dispatches through it; the study
// runner (study.hpp) takes the headline numbers of its protocols from it.
#pragma once
#include <string>
#include <vector>

#include "io/case_override.hpp"
#include "io/key_docs.hpp"

namespace crushlab {

// The parsed command line of one command.
struct Args {
  std::vector<std::string> positional;
  std::vector<std::string> given;  // the options given, as typed ("--threads")
  bool overwrite = false, quiet = false, resume = false;
  int threads = -1;
  long steps = 2000, warmup = 200;
  long tests = 0;
  int workers = 0;
  std::string output, packing, study;
  long seeds = 5;
  long load_steps = 0;
  std::vector<long> points;
  std::vector<double> points_stress;
  CaseOverrides set;  // --set key.path=value, in the order given
  int jobs = 0;       // study: runs at a time (0: the core count)
  std::vector<std::string> argv;  // the command line from the command's name on, as given
};

struct Command {
  std::string name;
  std::string usage;                 // its lines of `crushlab help`
  std::vector<std::string> options;  // every other option is refused
  int (*run)(const Args&) = nullptr;  // nullptr: main() handles it (fem, help)
  std::string kind;                   // the case kind it reads ("" = none)
  const KeySchema& (*keys)() = nullptr;  // that kind's key table (`crushlab keys <kind>`)
  // Reads and checks a case of that kind (the command's own reader); returns what `crushlab
  // check` prints after "valid <kind> case — ". nullptr: check has its own way (scene, fem, study).
  std::string (*check)(const std::string& file, const CaseOverrides& set) = nullptr;
  std::vector<std::string> headlines;  // study table columns of a finished run (study.hpp)
  std::string one_thread;              // the option that makes a run use one thread ("--workers 1")
  // For the study runner: the file of a finished results folder whose root attribute crushlab_case
  // is the case text it was run with, and the keys a resumed run may change (results_folder.hpp).
  std::string case_record;
  std::vector<std::string> resume_may_change;
};

// The crushlab executable: this process (/proc/self/exe), unless set_cli_executable named it (the
// Python package: its process is python3). The study runs its variants as children of it, and
// bridge and fem find crushlab-fem beside it.
std::string cli_executable();
void set_cli_executable(const std::string& path);
bool cli_executable_is_overridden();  // set_cli_executable was called: this process is not crushlab
// The bridge's run (bridge_run.hpp) links the FEM verifier, so it is not in crushlab: crushlab-bridge
// (cli/bridge_main.cpp) is this same command line with it linked. Without it, `bridge` runs
// crushlab-bridge (sibling.hpp) once its case has been read and checked here.
struct BridgeCase;
struct BridgeOptions;
using BridgeRunner = std::string (*)(const BridgeCase&, const BridgeOptions&);
void link_bridge_runner(BridgeRunner run);
// The crushlab command line (main.cpp; crushlab-bridge's main), exit code as documented there.
int cli_main(int argc, char** argv);

const std::vector<Command>& commands();
const Command* find_command(const std::string& name);  // nullptr when there is none
// `crushlab help`: the usage of every command.
std::string usage_text();
// `crushlab <command> --help`: its usage and options.
std::string command_help(const Command& c);
// `crushlab check <file>` of every kind but fem (crushlab-fem checks those): the line it prints of
// a valid case ("" for a study: check_study prints its estimates); CaseError as the command would.
std::string check_case(const std::string& file, const CaseOverrides& set, int jobs = 0);
// Parses argv[from..]; CaseError for a malformed option.
Args parse(int argc, char** argv, int from);
// Refuses an option the command does not take (and combinations it cannot use).
void check_options(const Command& c, const Args& a);

}  // namespace crushlab
