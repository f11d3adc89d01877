#include "io/mpi_ranks.hpp"

#define OMPI_SKIP_MPICXX 1  // the C API only (no C++ bindings to link)
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <cstdlib>
#include <vector>

namespace crushlab::ranks {
namespace {
bool started = false;
int my_rank = 0, n_ranks = 1;

bool launched_with_several_tasks() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_STEP_NUM_TASKS", "MPI_LOCALNRANKS"})
    if (const char* s = std::getenv(v)) return std::atoi(s) > 1;
  return std::getenv("PMIX_RANK") != nullptr;
}

void finish() {
  int done = 0;
  MPI_Finalized(&done);
  if (!done) MPI_Finalize();
}
}  // namespace

void start_if_launched(int* argc, char*** argv) {
  if (started || !launched_with_several_tasks()) return;
  MPI_Init(argc, argv);
  started = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &my_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &n_ranks);
  std::atexit(finish);
}

int rank() { return my_rank; }
int size() { return n_ranks; }

std::string broadcast(const std::string& s) {
  if (!started) return s;
  long n = static_cast<long>(s.size());
  MPI_Bcast(&n, 1, MPI_LONG, 0, MPI_COMM_WORLD);
  std::vector<char> buf(s.begin(), s.end());
  buf.resize(static_cast<std::size_t>(n));
  if (n > 0) MPI_Bcast(buf.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
  return std::string(buf.begin(), buf.end());
}

long max_all(long v) {
  if (!started) return v;
  long r = v;
  MPI_Allreduce(&v, &r, 1, MPI_LONG, MPI_MAX, MPI_COMM_WORLD);
  return r;
}

double sum_all(double v) {
  if (!started) return v;
  double r = v;
  MPI_Allreduce(&v, &r, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return r;
}

}  // namespace crushlab::ranks
