#!/usr/bin/env bash
# Makes the Python module munsat importable by the system's /usr/bin/python3: writes munsat.pth
# (one line, the build's python/ folder) into its site-packages (/usr/local/lib/python3.X/dist-packages
# on Debian). The module stays in the build folder, so a rebuild updates it; remove the .pth to undo.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${MUNSAT_BUILD_DIR:-$root/build}" && pwd)
python=${MUNSAT_PYTHON:-/usr/bin/python3}
site=$("$python" -c 'import site; print(site.getsitepackages()[0])')
mkdir -p "$site"
echo "$build/python" > "$site/munsat.pth"
"$python" -c "import munsat; print('install_python: munsat', munsat.__version__, 'from', munsat.__path__[0])"
