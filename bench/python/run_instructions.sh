#!/usr/bin/env bash
# Instructions (valgrind's callgrind, which a busy machine does not disturb) of one scene run by
# munsat-run and by munsat.run from /usr/bin/python3, 1 thread; the interpreter's start-up, the
# import of munsat and the scene's parse (the same script without the run) are counted apart and
# subtracted. Cases: the default scene at N spheres (one output row every 2,000 steps), and the
# same with a row every 100 steps and an on_output callback in Python (the per-row cost).
#
# usage: bash bench/python/run_instructions.sh [BUILD] [N]     (BUILD: a build folder, default build)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=$(cd "${1:-$ROOT/build}" && pwd); N=${2:-250}
TMP=$(mktemp -d)
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive PYTHONPATH="$BUILD/python"
count() {  # name command... -> "name instructions"
  local name=$1 log=$TMP/$1.log
  shift
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" > /dev/null 2> "$log"
  echo "$name $(grep -o 'Collected : [0-9]*' "$log" | grep -o '[0-9]*$')"
}
py_scene="import munsat
s = munsat.Scene().set('output.dir', '$TMP/OUT').set('particles.count', $N).set('output.every', EVERY)"
py() {  # every run(0|1) callback(0|1) out
  local code=${py_scene//EVERY/$1}
  code=${code//OUT/$4}
  if [ "$2" = 1 ]; then
    if [ "$3" = 1 ]; then code+=$'\nrows = []\nmunsat.run(s, threads=1, progress=False, on_output=lambda step, row: rows.append(row))'
    else code+=$'\nmunsat.run(s, threads=1, progress=False)'; fi
  fi
  printf '%s\n' "$code"
}
cli() {  # every out
  echo "$BUILD/runtime/munsat-run" --quiet --threads 1 --set "output.dir=\"$TMP/$2\"" --set particles.count=$N --set output.every=$1
}
{
  count cli_2000 $(cli 2000 cli_2000) &
  count py_2000 /usr/bin/python3 -c "$(py 2000 1 0 py_2000)" &
  wait
  count py_startup /usr/bin/python3 -c "$(py 2000 0 0 none)" &
  count cli_100 $(cli 100 cli_100) &
  wait
  count py_100_callback /usr/bin/python3 -c "$(py 100 1 1 py_100)"
} | tee "$TMP/counts"
cmp "$TMP/cli_2000/timeseries.csv" "$TMP/py_2000/timeseries.csv" && echo "CSV every 2000: byte-identical"
cmp "$TMP/cli_100/timeseries.csv" "$TMP/py_100/timeseries.csv" && echo "CSV every 100: byte-identical"
awk '{c[$1] = $2} END {
  s = c["py_startup"];
  printf "python start-up + import + scene: %.0f\n", s;
  printf "every 2000: munsat-run %.0f, munsat.run %.0f (minus start-up), ratio %.5f\n", c["cli_2000"], c["py_2000"] - s, (c["py_2000"] - s) / c["cli_2000"];
  printf "every 100 + on_output: munsat-run %.0f, munsat.run %.0f (minus start-up), ratio %.5f\n", c["cli_100"], c["py_100_callback"] - s, (c["py_100_callback"] - s) / c["cli_100"];
}' "$TMP/counts"
rm -rf "$TMP"
