#!/usr/bin/env bash
# Instructions per lookup of munsat.Table.query (callgrind; independent of the machine's load):
# the instructions inside the query's OpenMP region (GOMP_parallel: the lookups and the column
# stores, not the output allocation nor NumPy) of a call with 100,010 lookups minus those of a
# call with 10, over 100,000. Every case: full record and force+volume, 1 and 1000 pair classes.
#   PYTHONPATH=build/python bash bench/python/query_instructions.sh [out/water_glass.h5]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
table=${1:-$here/../../out/water_glass.h5}
count() {  # mode classes n
  local f
  f=$(mktemp)
  OMP_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$f" --toggle-collect=GOMP_parallel \
    /usr/bin/python3 "$here/query_instructions.py" "$table" "$3" "$1" "$2" >/dev/null 2>&1
  awk '/^summary:/ {print $2}' "$f"
  rm -f "$f"
}
for mode in all fv; do
  for classes in 1 1000; do
    a=$(count $mode $classes 10)
    b=$(count $mode $classes 100010)
    echo "$mode, $classes pair classes: $(( (b - a) / 100000 )) instructions per lookup"
  done
done
