#!/usr/bin/env bash
# The README's main command: install what is missing, build, then
#  1. munsat-tablegen: generate the default capillary table (water on glass, tables/water_glass.toml),
#     print its summary and plot F*, V* against the gap for a few suctions;
#  2. munsat-run: the embedded default scene (1000 spheres compacted dry to 20 kPa, wetted at
#     u_c = 20 kPa with its capillary table made on demand, sheared along R = 1 of Eq. 6), its
#     summary (contact stress, capillary stress by Eq. 5 and Eq. 4, Bishop, S_r, porosity,
#     coordination) and a plot of the stress path and the stress split.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh" munsat-tablegen munsat-run munsat_python  # the programs it runs (the test command builds the rest)
bash "$root/scripts/install_python.sh"
build=${MUNSAT_BUILD_DIR:-$root/build}
out=${MUNSAT_OUT_DIR:-$root/out}
mkdir -p "$out/default_scene"

echo "== munsat-tablegen: default table"
"$build/tablegen/munsat-tablegen" generate --spec "$root/tables/water_glass.toml" --out "$out/water_glass.h5" --no-certificate
/usr/bin/python3 "$root/scripts/plot_table.py" "$out/water_glass.h5" "$out/bridges.png"

echo "== munsat-run: embedded default scene"
export MUNSAT_TABLE_CACHE=${MUNSAT_TABLE_CACHE:-$out/table_cache}  # the scene's own table (made once, then reused)
"$build/runtime/munsat-run" --set "output.dir=\"$out/default_scene\"" --set output.every=250 \
  --set output.progress_interval=2.0
/usr/bin/python3 "$root/scripts/plot_run.py" "$out/default_scene/timeseries.csv" "$out/default_scene.png"

echo "== main: done"
echo "   table:       $out/water_glass.h5   (plot $out/bridges.png)"
echo "   DEM run:     $out/default_scene/timeseries.csv   (plot $out/default_scene.png; its table in $MUNSAT_TABLE_CACHE)"
