#!/usr/bin/env bash
# The paper's dense wet packing along the strain path R = 1 of Eq. 6 in LAMMPS:
#  1. munsat-run prepares the packing of examples/paper/dense.toml at the soft contacts of
#     in.wet_strain_path (E = 3.5 MPa; random gas, compaction with low friction, friction
#     restored at 20.6 kPa, wet twin at u_c = 125 kPa held at a total 10 kPa, bridges at the
#     contacts only) and exports it;
#  2. packing_to_data.py writes it as a LAMMPS data file;
#  3. lmp_munsat runs in.wet_strain_path on it (`--replicate 3`: the packing tiled 3 x 3 x 3,
#     27 times the spheres), writing the stress split every output step to stress_split.csv.
# Usage: examples/lammps/run.sh [--count 4000] [--replicate 1] [--ranks 2] [--out out/lammps] [--target 0.05]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${MUNSAT_BUILD_DIR:-$root/build}
count=4000 replicate=1 ranks=2 out=$root/out/lammps target=0.05
while (($#)); do
  case $1 in
    --count) count=$2; shift 2 ;;
    --replicate) replicate=$2; shift 2 ;;
    --ranks) ranks=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --target) target=$2; shift 2 ;;
    *) echo "run.sh: unknown argument $1 (allowed: --count N, --replicate K, --ranks N, --out DIR, --target EPS)" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
for exe in tablegen/munsat-tablegen runtime/munsat-run lammps/lmp_munsat; do
  [ -x "$build/$exe" ] || { bash "$root/scripts/build.sh" munsat-tablegen munsat-run lmp_munsat; break; }
done
table=$root/out/water_glass.h5
[ -f "$table" ] || "$build/tablegen/munsat-tablegen" generate --spec "$root/tables/water_glass.toml" --out "$table" --quiet
packing=$out/dense_${count}.txt
if [ ! -s "$packing" ]; then
  echo "== munsat-run: dense wet packing of $count spheres (examples/paper/dense.toml, stages 0-3)"
  # at the stiffness of in.wet_strain_path (its variable young, 3.5 MPa, with its time step)
  "$build/runtime/munsat-run" "$root/examples/paper/dense.toml" --quiet --set particles.count="$count" --set material.young=3.5e6 \
    --set "material.table=\"$table\"" --set stage.4.skip=true --set stage.3.form_distant=false --set "output.dir=\"$out/prep_$count\"" \
    --export-packing "$packing.tmp"
  mv "$packing.tmp" "$packing"
fi
/usr/bin/python3 "$root/examples/lammps/packing_to_data.py" "$packing" "$out/dense_${count}.data"
n=$((count * replicate * replicate * replicate))
echo "== lmp_munsat on $ranks ranks: $n spheres, strain path R = 1 to ||eps|| = $target"
mpirun --allow-run-as-root --oversubscribe -np "$ranks" "$build/lammps/lmp_munsat" -in "$root/examples/lammps/in.wet_strain_path" \
  -var data "$out/dense_${count}.data" -var table "$table" -var replicate "$replicate" -var target "$target" \
  -var out "$out/stress_split_${n}.csv" -log "$out/log_${n}.lammps" -screen none
tail -n 3 "$out/stress_split_${n}.csv"
echo "== stress split every output step: $out/stress_split_${n}.csv (log $out/log_${n}.lammps)"
