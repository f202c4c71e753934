#!/usr/bin/env bash
# Installs the build's munsat library into a private prefix, extracts the README's C example,
# builds it with find_package(munsat) and with pkg-config, runs both on a small table and checks
# the printed force against `munsat-tablegen query` (the same lookup, through the C++ tool).
# Arguments: BUILD_DIR SOURCE_DIR MUNSAT_TABLEGEN
set -euo pipefail
build=$1 src=$2 tablegen=$3
work=$(mktemp -d "$build/capi_consumer.XXXXXX")
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
# the example: the ```c block after the marker line in README.md
awk '/<!-- capi-example -->/{f=1; next} f && /^```c/{g=1; next} g && /^```/{exit} g' "$src/README.md" > "$work/bridge_example.c"
test -s "$work/bridge_example.c" || { echo "no C example after <!-- capi-example --> in README.md"; exit 1; }
cp "$src/capi/consumer/CMakeLists.txt" "$work/"
cmake -S "$work" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/build" >/dev/null
export PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig"
cc -std=c99 -Wall -Werror "$work/bridge_example.c" $(pkg-config --cflags --libs munsat) -o "$work/bridge_example_pc"
# a small table (u* 2.5-160, r 1-1.5, theta 0-20 deg): the example's scene lies inside it
cat > "$work/spec.toml" <<'SPEC'
[material]
name = "consumer test water"
surface_tension = 0.073
theta_deg = [0.0, 10.0, 20.0]
[grid]
ustar = { min = 2.5, max = 160.0, count = 7 }
r = { min = 1.0, max = 1.5, count = 6 }
n_gap = 13
SPEC
"$tablegen" generate --spec "$work/spec.toml" --out "$work/t.h5" --quiet >/dev/null
out_cmake=$(LD_LIBRARY_PATH="$work/prefix/lib" "$work/build/bridge_example" "$work/t.h5")
out_pc=$(LD_LIBRARY_PATH="$work/prefix/lib" "$work/bridge_example_pc" "$work/t.h5")
echo "$out_cmake"
[ "$out_cmake" = "$out_pc" ] || { echo "find_package and pkg-config builds differ: $out_pc"; exit 1; }
# error path: a missing table is a status and a message, not a crash
if LD_LIBRARY_PATH="$work/prefix/lib" "$work/build/bridge_example" "$work/missing.h5" 2>"$work/err"; then
  echo "a missing table was not reported"; exit 1
fi
grep -q "missing.h5" "$work/err" || { echo "error message does not name the file:"; cat "$work/err"; exit 1; }
# the example's pair: R = 12.5 um and 11 um, u_c = 116800 Pa, theta = 10 deg, gap 0.5 um
force=$(echo "$out_cmake" | sed -n 's/^force_N \(.*\)$/\1/p')
fstar=$("$tablegen" query --table "$work/t.h5" --r 1.1363636363636365 --theta 10 --ustar 20 --gap 0.04 |
  python3 -c 'import json,sys; print(json.load(sys.stdin)["lookup"]["force"])')
python3 - "$force" "$fstar" <<'PY'
import math, sys
f, fstar = float(sys.argv[1]), float(sys.argv[2])
ref = 2 * math.pi * 0.073 * 12.5e-6 * fstar
rel = abs(f - ref) / abs(ref)
print(f"C API {f:.17g} N, munsat-tablegen query {ref:.17g} N, relative difference {rel:.2e}")
sys.exit(0 if rel <= 1e-12 else 1)
PY
