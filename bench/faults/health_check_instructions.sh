#!/usr/bin/env bash
# The health check's cost per step in instructions (valgrind's callgrind, which a busy machine does
# not disturb): the bench/dem and bench/wet shears with the check (BUILD_ON) and without it
# (BUILD_OFF, -DMUNSAT_HEALTH_CHECK=OFF), 1 thread, each run at N0 and N1 steps of its strain_path
# stage; (I(N1) - I(N0)) / (N1 - N0) is the per-step count without the set-up, and the ratio ON/OFF
# the check's cost.
#
# usage: bash bench/faults/health_check_instructions.sh BUILD_ON BUILD_OFF [N0] [N1]
#   the packing and the table in $WORK as made by bench/faults/health_check_cost.sh
set -euo pipefail
ON=$1; OFF=$2; N0=${3:-20}; N1=${4:-220}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
WORK=${WORK:-/tmp/munsat_health_bench}
instructions() {  # build scene stage steps -> instructions collected
  local log
  log=$(mktemp)
  (cd "$WORK" && OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive valgrind --tool=callgrind --callgrind-out-file=/dev/null \
    "$ROOT/$1/runtime/munsat-run" "$ROOT/$2" --threads 1 --quiet --set particles.file=\"$WORK/packing.txt\" \
    --set material.table=\"$WORK/water_glass.h5\" --set "stage.$3.max_steps=$4" > /dev/null 2> "$log")
  grep -o "Collected : [0-9]*" "$log" | grep -o "[0-9]*$"
  rm -f "$log"
}
for s in "dem bench/dem/shear.toml 0" "wet bench/wet/shear_wet.toml 1"; do
  set -- $s
  declare -A per=()
  for b in "$ON" "$OFF"; do
    i0=$(instructions "$b" "$2" "$3" "$N0"); i1=$(instructions "$b" "$2" "$3" "$N1")
    per[$b]=$(( (i1 - i0) / (N1 - N0) ))
    echo "$1 $b: $i0 instructions at $N0 steps, $i1 at $N1: ${per[$b]} per step"
  done
  echo "$1: with / without the check $(awk "BEGIN {printf \"%.5f\", ${per[$ON]} / ${per[$OFF]}}")"
done
