// The verifier inside another program (grain_problem.hpp: start_fem_runtime, the results file):
// plain C++ and MPI, no deal.II header.
#include "grain_problem.hpp"

#include <mpi.h>

#include <cstdlib>

#include "io/checkpoint_file.hpp"

namespace crushlab::fem {

void start_fem_runtime() {
  int started = 0;
  MPI_Initialized(&started);
  if (started) return;
  // Open MPI's singleton MPI_Init would start an orted daemon (for MPI_Comm_spawn, never used
  // here) as a child of this process; isolated, it starts none. A user's own choice is kept.
  ::setenv("OMPI_MCA_ess_singleton_isolated", "1", 0);
  static int argc = 1;
  static char name[] = "crushlab";
  static char* args[] = {name, nullptr};
  static char** argv = args;
  static MpiSession session(argc, argv);  // PETSc and MPI finalised with the other statics at exit
}

namespace {
const char kMagic[8] = {'F', 'E', 'M', 'R', 'E', 'S', 'U', '1'};

// One visitor for both directions keeps the field list in one place.
template <class IO>
void fields(IO& io, GrainResults& r) {
  io(r.n_cells), io(r.n_dofs), io(r.n_mpi_ranks), io(r.cg_iterations), io(r.direct_solver), io(r.h_min), io(r.h_max);
  io(r.assemble_seconds), io(r.solve_seconds), io(r.total_seconds), io(r.peak_rss_mb);
  io(r.applied_force), io(r.applied_moment), io(r.relative_imbalance), io(r.nominal_relative_imbalance);
  io(r.reference_force), io(r.jaeger_stress), io(r.centre_stress), io(r.centre_transverse), io(r.centre_axial);
  io(r.axis_profile), io(r.axis_max_transverse), io(r.axis_max_transverse_s), io(r.axis_max_cells_below_surface);
  io(r.axis_max_resolved), io(r.max_principal_away), io(r.max_principal_away_location), io(r.max_principal_overall);
  io(r.max_principal_overall_location), io(r.max_uniform_stress_deviation), io(r.max_uniform_stress_deviation_recovered);
  io(r.mesh_file);
}
}  // namespace

void write_grain_results_file(const std::string& path, const GrainResults& r) {
  write_checkpoint_file(path, kMagic, [&](BinaryOut& o) { fields(o, const_cast<GrainResults&>(r)); });  // the writer only reads
}

GrainResults read_grain_results_file(const std::string& path) {
  GrainResults r;
  read_checkpoint_file(path, kMagic, "crushlab FEM result", [&](BinaryIn& i) { fields(i, r); });
  return r;
}

}  // namespace crushlab::fem
