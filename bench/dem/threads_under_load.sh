#!/bin/sh
# 1 and 2 threads of munsat-run under each OpenMP wait policy, on a quiet machine and with two
# competing CPU-bound processes (yes > /dev/null, twice), in interleaved rounds: the strain_path
# stage's steady wall time (s) of STEPS steps of bench/dem/shear.toml on a packing
# (bench/dem/prepare.toml).
# Usage: [STEPS=1000] [SETTINGS=...] bench/dem/threads_under_load.sh MUNSAT_RUN PACKING [ROUNDS]
# Settings: "munsat" = munsat-run's defaults (neither OMP_WAIT_POLICY nor GOMP_SPINCOUNT set: it
# re-executes itself with a bounded spin, and goes on with one thread while that is faster);
# "fixed" = the same spin, always 2 threads (MUNSAT_THREADS_FIXED=1); the others also with a fixed
# thread count: "libgomp" = libgomp's own default (the guard MUNSAT_RUN_OMP_SPIN=1 stops the
# re-execution), "passive", "spinN" = GOMP_SPINCOUNT=N.
# SETTINGS (environment) lists the 2-thread settings of a round, default "munsat fixed libgomp passive".
set -eu
BIN=$(realpath "$1"); PACK=$(realpath "$2"); ROUNDS=${3:-3}
SETTINGS=${SETTINGS:-munsat fixed libgomp passive}
STEPS=${STEPS:-1000}
SCENE=$(realpath "$(dirname "$0")/shear.toml")
WORK=$(mktemp -d)
cd "$WORK"
run() {  # threads setting
  case $2 in
    munsat) e="";;
    libgomp) e="MUNSAT_RUN_OMP_SPIN=1 MUNSAT_THREADS_FIXED=1";;
    passive) e="OMP_WAIT_POLICY=passive MUNSAT_THREADS_FIXED=1";;
    fixed) e="MUNSAT_THREADS_FIXED=1";;
    spin*) e="GOMP_SPINCOUNT=${2#spin} MUNSAT_THREADS_FIXED=1";;
  esac
  t=$(env -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT -u MUNSAT_RUN_OMP_SPIN -u MUNSAT_THREADS_FIXED $e "$BIN" "$SCENE" --threads "$1" \
      --set particles.file=\""$PACK"\" --set stage.0.max_steps=$((STEPS + 20)) | sed -n 's/.*steady wall \([0-9.]*\) s.*/\1/p')
  printf ' %s' "$t"
}
rounds() {
  for r in $(seq "$ROUNDS"); do
    printf '%s | %s |' "$1" "$r"
    run 1 munsat
    for s in $SETTINGS; do run 2 "$s"; done
    printf '  (load %s)\n' "$(cut -d' ' -f1-3 /proc/loadavg)"
  done
}
echo "machine | round | 1 thread munsat | 2 threads: $SETTINGS"
rounds quiet
yes > /dev/null & Y1=$!
yes > /dev/null & Y2=$!
trap 'kill $Y1 $Y2 2>/dev/null' EXIT
rounds "2 competitors"
kill $Y1 $Y2
rm -rf "$WORK"
