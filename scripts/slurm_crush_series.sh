#!/bin/bash
# A crushing series over MPI ranks under SLURM: 4 nodes x 1 rank, each rank with 32 worker
# threads (one test per thread). Submit from the repository root: sbatch scripts/slurm_crush_series.sh
# The results and checkpoint folders (results/<case name>[.checkpoint]) must be on a shared file
# system. A job that hits its time limit keeps its finished tests: resubmit with RESUME=--resume.
#SBATCH --job-name=crush-series
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=32
#SBATCH --time=02:00:00
#SBATCH --output=crush-series-%j.log
set -euo pipefail
CASE=${CASE:-cases/crush/crush_4mm_reference.toml}
# srun starts one crushlab per task; the ranks find each other through SLURM's PMI
srun --mpi=pmix build/bin/crushlab crush "$CASE" --workers "${SLURM_CPUS_PER_TASK}" ${RESUME:-}
