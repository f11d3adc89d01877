// The ranks of an MPI launch (`mpirun -np N crushlab crush ...`, `srun`), or a single rank.
// MPI is started only when the process was started by a launcher (its environment names a rank),
// so a plain `crushlab ...` never initialises MPI. Used by the crushing series to spread its tests
// over ranks (crush/crush_series.cpp); the other commands run on rank 0's terms.
#pragma once
#include <string>

namespace crushlab::ranks {

// MPI_Init when launched by mpirun/srun (OMPI_COMM_WORLD_SIZE, PMIX_RANK, PMI_SIZE or SLURM_STEP_NUM_TASKS
// set with more than one task: srun's step, not a batch job's shell); MPI_Finalize at exit. Safe to call more than once.
void start_if_launched(int* argc, char*** argv);
int rank();  // 0 without MPI
int size();  // 1 without MPI
// Rank 0's string on every rank.
std::string broadcast(const std::string& s);
long max_all(long v);
double sum_all(double v);

}  // namespace crushlab::ranks
