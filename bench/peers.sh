#!/bin/bash
# Side-by-side speed sitting on the 25k fixture: LAMMPS, LIGGGHTS and crushlab, one after the
# other, on 1 and 2 cores, REPS repetitions each; prints the median particle-steps/s of each.
# Needs the Debian packages lammps and liggghts (apt-get install -y lammps liggghts) and a
# built crushlab. Run it on an otherwise idle machine:  bash bench/peers.sh [REPS] [STEPS]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=${CRUSHLAB:-$here/../build/bin/crushlab}
reps=${1:-3}
steps=${2:-2000}
n=25000
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : 0.5*(a[NR/2]+a[NR/2+1]))}'; }
loop_rate() {  # particle-steps/s from the last "Loop time of T ... for S steps" line
  awk -v n=$n '/Loop time of/ {t=$4; s=$9} END {printf "%.4g\n", n*s/t}'
}
lammps() { (cd "$here/lammps" && mpirun --allow-run-as-root --oversubscribe -np "$1" lmp -in in.bench -var nsteps "$steps" -log none -echo none) | loop_rate; }
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
# LIGGGHTS reads the LAMMPS data file with a second atom type (the walls' properties)
awk '/atom types/ {print "2 atom types"; next} {print}' "$here/lammps/packing_25k.lammps.data" > "$work/data.liggghts"
cp "$here/liggghts/in.bench" "$here/lammps/box.lmp" "$work/"
liggghts() { (cd "$work" && mpirun --allow-run-as-root --oversubscribe -np "$1" liggghts -in in.bench -var nsteps "$steps" -log none -echo none) | loop_rate; }
ours() { "$bin" bench "$1" --threads "$2" --steps "$steps" | awk '/particle-steps\/s/ {print $2}'; }
printf "| %-28s | %14s | %14s |\n" "code (25k fixture, $steps steps)" "1 core" "2 cores"
printf "|%s|%s|%s|\n" "------------------------------" "----------------" "----------------"
for code in lammps liggghts "ours contacts" "ours bonds"; do
  row=()
  for np in 1 2; do
    vals=()
    for ((r = 0; r < reps; ++r)); do
      case $code in
        lammps) vals+=("$(lammps $np)") ;;
        liggghts) vals+=("$(liggghts $np)") ;;
        "ours contacts") vals+=("$(ours contacts $np)") ;;
        "ours bonds") vals+=("$(ours bonds $np)") ;;
      esac
    done
    row+=("$(printf '%s\n' "${vals[@]}" | median) (${vals[*]})")
  done
  name=$code; [[ $code == ours* ]] && name="crushlab bench ${code#ours }"
  printf "| %-28s | %s | %s |\n" "$name" "${row[0]}" "${row[1]}"
done
