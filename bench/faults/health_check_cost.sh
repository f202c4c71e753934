#!/usr/bin/env bash
# The health check's cost per step on the bench/dem and bench/wet shears: two builds of the same
# commit, with the check (BUILD_ON) and without it (BUILD_OFF, -DMUNSAT_HEALTH_CHECK=OFF), run in
# alternation, ROUNDS rounds, 1 thread, OMP_WAIT_POLICY=passive; the steady wall of the
# strain_path stage (after 20 warm-up steps) of each run, and the ratio of the medians.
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
declare -A T
echo "load at start: $(uptime)"
for r in $(seq 1 "$ROUNDS"); do
  for b in "$ON" "$OFF"; do
    T[dem_$b]+="$(run "$b" bench/dem/shear.toml --set stage.0.max_steps=$((STEPS + 20))) "
    T[wet_$b]+="$(run "$b" bench/wet/shear_wet.toml --set stage.1.max_steps=$((STEPS + 20))) "
  done
done
echo "load at end: $(uptime)"
median() { printf '%s\n' $1 | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }
for s in dem wet; do
  on=$(median "${T[${s}_$ON]}"); off=$(median "${T[${s}_$OFF]}")
  echo "$s: with check ${T[${s}_$ON]}| median $on s; without ${T[${s}_$OFF]}| median $off s; ratio $(awk "BEGIN {printf \"%.4f\", $on / $off}")"
done
