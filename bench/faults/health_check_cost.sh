#!/usr/bin/env bash
# The health check's cost per step on the bench/dem and bench/wet shears: two builds of the same
# commit, with the check (BUILD_ON) and without it (BUILD_OFF, -DMUNSAT_HEALTH_CHECK=OFF), run in
# alternation, ROUNDS rounds, 1 thread, OMP_WAIT_POLICY=passive; the steady wall of the
# strain_path stage (after 20 warm-up steps) of each run, each round's ratio (with / without)
# and the median of the rounds' ratios.
#
# usage: bash bench/faults/health_check_cost.sh BUILD_ON BUILD_OFF [ROUNDS] [STEPS]
#   e.g. cmake -S . -B build-hc-off -DMUNSAT_HEALTH_CHECK=OFF -DMUNSAT_BUILD_TESTS=OFF \
#          -DMUNSAT_BUILD_BENCH=OFF && cmake --build build-hc-off -j2 --target munsat-run
#        bash bench/faults/health_check_cost.sh build build-hc-off 5 1000
# The packing (bench/dem/prepare.toml) and the default table are made once in $WORK.
set -euo pipefail
ON=$1; OFF=$2; ROUNDS=${3:-5}; STEPS=${4:-1000}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
WORK=${WORK:-/tmp/munsat_health_bench}
mkdir -p "$WORK"
if [ ! -f "$WORK/packing.txt" ]; then
  (cd "$WORK" && "$ROOT/$ON/runtime/munsat-run" "$ROOT/bench/dem/prepare.toml" --quiet --export-packing packing.txt)
fi
if [ ! -f "$WORK/water_glass.h5" ]; then
  "$ROOT/$ON/tablegen/munsat-tablegen" generate --spec "$ROOT/tables/water_glass.toml" --out "$WORK/water_glass.h5" --quiet
fi
run() {  # build scene -> steady wall (s)
  (cd "$WORK" && OMP_WAIT_POLICY=passive "$ROOT/$1/runtime/munsat-run" "$ROOT/$2" --threads 1 \
    --set particles.file=\"$WORK/packing.txt\" --set material.table=\"$WORK/water_glass.h5\" "${@:3}" |
    grep -o "strain_path: done.*steady wall [0-9.]* s" | grep -o "steady wall [0-9.]*" | grep -o "[0-9.]*$")
}
declare -A T R
echo "load at start: $(uptime)"
for r in $(seq 1 "$ROUNDS"); do
  # the two builds back to back in each round (their order alternating), so that a round's ratio
  # sees the same machine load; the median of the rounds' ratios is the figure
  if [ $((r % 2)) -eq 1 ]; then order="$ON $OFF"; else order="$OFF $ON"; fi
  for s in dem wet; do
    if [ $s = dem ]; then scene=bench/dem/shear.toml; set_steps="stage.0.max_steps=$((STEPS + 20))"
    else scene=bench/wet/shear_wet.toml; set_steps="stage.1.max_steps=$((STEPS + 20))"; fi
    declare -A W=()
    for b in $order; do W[$b]=$(run "$b" "$scene" --set "$set_steps"); T[${s}_$b]+="${W[$b]} "; done
    R[$s]+="$(awk "BEGIN {printf \"%.4f\", ${W[$ON]} / ${W[$OFF]}}") "
  done
done
echo "load at end: $(uptime)"
median() { printf '%s\n' $1 | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }
for s in dem wet; do
  echo "$s: with check ${T[${s}_$ON]}| without ${T[${s}_$OFF]}"
  echo "$s: ratios per round ${R[$s]}| median ratio $(median "${R[$s]}")"
done
