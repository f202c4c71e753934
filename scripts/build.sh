#!/usr/bin/env bash
# Configures and builds munsat (Release) into ${MUNSAT_BUILD_DIR:-build}: every target, or only the
# targets named as arguments (e.g. `bash scripts/build.sh munsat-run munsat-tablegen`).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${MUNSAT_BUILD_DIR:-$root/build}
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
if (($#)); then
  cmake --build "$build" -j"$(nproc)" --target "$@"
else
  cmake --build "$build" -j"$(nproc)"
fi
