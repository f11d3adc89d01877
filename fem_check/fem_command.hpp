// `crushlab fem <case.toml> [--output DIR] [--overwrite] [--keys]`: mesh and solve one grain
// case with the FEM verifier, write summary.json (+ VTU) into the output directory.
// Case keys: docs/fem_check.md. Exit codes: 0 ok, 1 invalid case/arguments or failure.
#pragma once

#include <string>
#include <vector>

// Initialises MPI/PETSc itself (once per process) and runs the command; argv[1] is the case
// file (the caller strips the "fem" sub-command word).
int crushlab_fem_main(int argc, char** argv);

#include "grain_problem.hpp"
#include "io/key_docs.hpp"

namespace crushlab::fem {
// The key table of FEM cases (docs/fem_check.md shows it; `crushlab fem --keys` prints it).
const KeySchema& fem_case_keys();
// Reads and validates a FEM case file; throws CaseError naming file, key and allowed range.
void check_fem_case(const std::string& file);
// The command without MPI initialisation (for callers that hold an MpiSession, e.g. tests).
int run_fem_command(const std::vector<std::string>& args);

// A ball loaded by contact caps (load.type = "contacts"), every key not here at its case default:
// the problem the DEM <-> FEM bridge hands to the verifier (bridge/bridge_run.cpp).
struct ContactsCase {
  std::string name, comment;  // the case's name; a comment line for its case file
  double diameter = 0, young_modulus = 0, poisson_ratio = 0;
  unsigned fe_degree = 3, global_refinements = 1, local_refinements = 0;
  std::vector<ContactLoad> loads;  // force_direction zero: a normal load
  double exclusion_distance = 0;   // [m]
  bool vtu = false;
};
// The problem as crushlab-fem makes it of case_text(c) (the same numbers: no text in between).
GrainProblemParameters grain_problem(const ContactsCase& c);
// The FEM case file of c (numbers with 17 digits: crushlab-fem reads back the same problem): the
// record beside a result, to solve it again with `crushlab fem` or `mpirun -np N crushlab-fem`.
std::string case_text(const ContactsCase& c);
// summary.json of one solved problem, as `crushlab fem <case_file>` writes it.
void write_fem_summary(const std::string& path, const std::string& case_file, const std::string& name,
                       const GrainProblemParameters& p, const GrainResults& r);
}  // namespace crushlab::fem
