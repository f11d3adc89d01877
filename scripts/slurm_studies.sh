#!/bin/bash
# The report's parameter studies under SLURM, one study per array task (each on one node, its
# variants as --jobs one-thread runs). Submit from the repository root:
#   sbatch --array=0-$(( $(ls cases/studies/*.toml | wc -l) - 1 )) scripts/slurm_studies.sh
# or one study: STUDY=cases/studies/normal_strength_4mm.toml sbatch scripts/slurm_studies.sh
# or one study's variants spread over tasks on several nodes (variant i on task i mod N; docs/studies.md):
#   srun -n 8 --cpus-per-task=1 build/bin/crushlab study cases/studies/normal_strength_4mm.toml --jobs 1 --resume
# The study folders (results/studies/<name>) must be on a shared file system. A task that hits its
# time limit keeps its finished variants and the checkpoints of the others: resubmit (--resume is
# always given; a study that has not started yet starts afresh).
#SBATCH --job-name=crushlab-study
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=32
#SBATCH --time=24:00:00
#SBATCH --output=crushlab-study-%A_%a.log
set -euo pipefail
if [ -z "${STUDY:-}" ]; then
  mapfile -t studies < <(ls cases/studies/*.toml)
  STUDY=${studies[${SLURM_ARRAY_TASK_ID:-0}]}
fi
build/bin/crushlab check "$STUDY"
build/bin/crushlab study "$STUDY" --jobs "${SLURM_CPUS_PER_TASK:-2}" --resume
