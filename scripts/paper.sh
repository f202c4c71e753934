#!/usr/bin/env bash
# The paper reproduction in one command: install what is missing, build, then run
# scripts/paper.py (every run of Table 1 and Figs. 2-6, resumable) and plot the results.
#   bash scripts/paper.sh            full set: 4000 spheres per sample, 34 runs
#   bash scripts/paper.sh --quick    1000 spheres, the 18 runs of the figures (a few minutes)
#   bash scripts/paper.sh --smoke    300 spheres, short paths (what CI runs)
# Results: out/paper*/results/ (table1.md, summary.json, fig2..fig6 PNG).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh"
exec /usr/bin/python3 "$root/scripts/paper.py" --build "${MUNSAT_BUILD_DIR:-$root/build}" "$@"
