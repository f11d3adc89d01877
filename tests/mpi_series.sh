#!/bin/bash
# ctest series.MpiRanksGiveTheSameSeries: a crushing series over 2 MPI ranks writes the same
# tests.csv (all columns but the wall time) as one process, its progress counts all 3 tests on
# every rank, and a run killed after its first finished test resumes over the ranks to the same
# table.
#   usage: mpi_series.sh <crushlab binary> <case.toml> <work dir>
set -euo pipefail
bin=$1 case=$2 work=$3
rm -rf "$work"; mkdir -p "$work"
mpi=(mpirun --oversubscribe -np 2)
[ "$(id -u)" = 0 ] && mpi=(mpirun --allow-run-as-root --oversubscribe -np 2)
strip() { sed 's/,[^,]*$//' "$1"; }   # the last column is the test's wall time
"$bin" crush "$case" --tests 3 --workers 1 --output "$work/one" --quiet > "$work/one.log" 2>&1
"${mpi[@]}" "$bin" crush "$case" --tests 3 --workers 1 --output "$work/two" > "$work/two.log" 2>&1
# the progress of every rank counts the series' tests, not its share (issue 30: "[2/2]" of 4)
grep -q '/3\] test' "$work/two.log" || { echo "FAIL: no progress line counting the 3 tests"; cat "$work/two.log"; exit 1; }
if grep -Eq '/[12]\] test' "$work/two.log"; then echo "FAIL: a progress line counts one rank's share"; cat "$work/two.log"; exit 1; fi
diff <(strip "$work/one/tests.csv") <(strip "$work/two/tests.csv") || { echo "FAIL: 2 ranks differ from 1 process"; exit 1; }
grep -q '"workers": 2' "$work/two/summary.json" || { echo "FAIL: summary.json does not count the workers of both ranks"; exit 1; }
# killed after the first finished test, resumed over the ranks
"${mpi[@]}" "$bin" crush "$case" --tests 3 --workers 1 --output "$work/killed" --quiet > "$work/killed.log" 2>&1 &
launcher=$!
for _ in $(seq 600); do
  ls "$work/killed.checkpoint"/test_*.bin > /dev/null 2>&1 && break
  sleep 0.2
done
kill -9 $launcher 2> /dev/null || true
pkill -9 -f -- "--output $work/killed" 2> /dev/null || true
wait $launcher 2> /dev/null || true
[ -d "$work/killed" ] && { echo "FAIL: a killed run left a results folder"; exit 1; }
ls "$work/killed.checkpoint"/test_*.bin > /dev/null || { echo "FAIL: no finished test in the checkpoint"; exit 1; }
"${mpi[@]}" "$bin" crush "$case" --tests 3 --workers 1 --output "$work/killed" --resume --quiet > "$work/resume.log" 2>&1
diff <(strip "$work/one/tests.csv") <(strip "$work/killed/tests.csv") || { echo "FAIL: the resumed series differs"; exit 1; }
[ -e "$work/killed.checkpoint" ] && { echo "FAIL: checkpoint left after the resumed series completed"; exit 1; }
# other commands refuse to run over several ranks
if "${mpi[@]}" "$bin" bench contacts --steps 1 > "$work/bench.log" 2>&1; then echo "FAIL: bench ran over 2 ranks"; exit 1; fi
grep -q "only 'crush' and 'study' run over MPI ranks" "$work/bench.log" || { echo "FAIL: no clear refusal"; cat "$work/bench.log"; exit 1; }
echo "PASS: 1 process, 2 ranks and 2 ranks killed + resumed give the same tests.csv"
