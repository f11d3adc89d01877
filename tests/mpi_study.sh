#!/bin/bash
# ctest study.MpiRanksShareTheVariants: a tiny crushing study (3 variants at 1 % strain) over 2 MPI
# ranks writes the same study table as one process; each rank ran its share (variants 0 and 2 on
# rank 0, 1 on rank 1) as plain one-process runs (no variant joined the ranks' MPI job: each
# variant's summary.json counts 1 rank); a variant that fails on rank 1 is tabulated as failed
# by rank 0 and the study exits 1.
#   usage: mpi_study.sh <crushlab binary> <case.toml> <work dir>
set -euo pipefail
bin=$1 case=$2 work=$3
rm -rf "$work"; mkdir -p "$work"
mpi=(mpirun --oversubscribe -np 2)
[ "$(id -u)" = 0 ] && mpi=(mpirun --allow-run-as-root --oversubscribe -np 2)
cat > "$work/tiny.toml" <<TOML
name = "tiny"
base = "$case"
set = { "compression.max_strain" = 0.01, "series.tests" = 1 }
[[variant]]
label = "a"
[[variant]]
label = "b"
set = { bond = { tensile_strength = 930e6 } }
[[variant]]
label = "c"
set = { "series.tests" = 2 }
TOML
"$bin" study "$work/tiny.toml" --output "$work/one" --jobs 1 > "$work/one.log" 2>&1
"${mpi[@]}" "$bin" study "$work/tiny.toml" --output "$work/two" --jobs 1 > "$work/two.log" 2>&1 ||
  { echo "FAIL: the study over 2 ranks failed"; cat "$work/two.log"; exit 1; }
grep -q '(rank 0 of 2): 3 variants of .* (2 to run' "$work/two.log" || { echo "FAIL: rank 0 did not run its share of 2"; cat "$work/two.log"; exit 1; }
diff "$work/one/study.csv" "$work/two/study.csv" || { echo "FAIL: 2 ranks tabulate differently from 1 process"; exit 1; }
for v in a b c; do
  grep -q '"mpi_ranks": 1' "$work/two/variants/$v/summary.json" || { echo "FAIL: variant $v did not run as one process"; exit 1; }
done
# a variant that fails on rank 1 when it runs (b: its checkpoint folder is a file of the user's,
# which the run refuses to resume; the study's checks before the first variant cannot see it):
# the one-process study's folder, b's results removed
cp -r "$work/one" "$work/three"; rm -rf "$work/three/variants/b" "$work/three/study.csv"
echo "not crushlab's" > "$work/three/variants/b.checkpoint"
if "${mpi[@]}" "$bin" study "$work/tiny.toml" --output "$work/three" --jobs 1 --resume > "$work/three.log" 2>&1; then
  echo "FAIL: a study with a failed variant exited 0"; cat "$work/three.log"; exit 1
fi
grep -q '^"b",.*"failed: ' "$work/three/study.csv" || { echo "FAIL: rank 1's failed variant is not tabulated"; cat "$work/three.log"; exit 1; }
grep -q '^"a",.*"done"' "$work/three/study.csv" || { echo "FAIL: rank 0's variant is not tabulated"; exit 1; }
grep -q "not crushlab's" "$work/three/variants/b.checkpoint" || { echo "FAIL: a file crushlab did not write was changed"; exit 1; }
echo "PASS"
