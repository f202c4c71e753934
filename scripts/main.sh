#!/usr/bin/env bash
# The README's main command: install what is missing, build, generate the default capillary
# table (water on glass), print its summary and plot F*, V* against the gap for a few suctions.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh"
build=${MUNSAT_BUILD_DIR:-$root/build}
out=${MUNSAT_OUT_DIR:-$root/out}
mkdir -p "$out"
"$build/tablegen/munsat-tablegen" generate --spec "$root/tables/water_glass.toml" --out "$out/water_glass.h5"
/usr/bin/python3 "$root/scripts/plot_table.py" "$out/water_glass.h5" "$out/bridges.png"
echo "main: table $out/water_glass.h5, plot $out/bridges.png"
