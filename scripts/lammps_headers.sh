#!/usr/bin/env bash
# Extracts the top-level source headers (src/*.h) of the installed liblammps-dev's exact LAMMPS
# version into ${MUNSAT_LAMMPS_HEADERS:-/var/cache/munsat/lammps-headers}: liblammps-dev ships
# only the core headers, and a pair style with neighbour history needs fix_neigh_history.h,
# neigh_request.h and fix_dummy.h (lammpsplugin.h for the plugin's compile check); the headers of
# the fmt library bundled in that LAMMPS (src/fmt, namespace fmt::v7_lmp, which liblammps
# exports) go to fmt/: LAMMPS's utils.h needs them, not the system's newer libfmt.
# The source package comes from `apt-get source --download-only`, with a deb-src list derived
# from this machine's own apt sources and kept, with its package lists, in a private directory:
# the system's apt configuration is not changed. Nothing else is kept (no LAMMPS source).
set -euo pipefail
dest=${MUNSAT_LAMMPS_HEADERS:-/var/cache/munsat/lammps-headers}
version=$(dpkg-query -W -f='${source:Version}' liblammps-dev)
if [ -f "$dest/VERSION" ] && [ "$(cat "$dest/VERSION")" = "$version" ] && [ -f "$dest/fix_neigh_history.h" ] && [ -f "$dest/fmt/format.h" ]; then
  echo "setup: LAMMPS $version source headers present in $dest"
  exit 0
fi
work=$(mktemp -d /tmp/munsat-lammps-src.XXXXXX)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/sources.list.d" "$work/lists/partial" "$work/download"
# every deb entry of the machine's sources as a deb-src entry (deb822 .sources and one-line lists)
shopt -s nullglob
for f in /etc/apt/sources.list.d/*.sources; do
  sed -E 's/^Types:.*/Types: deb-src/' "$f" > "$work/sources.list.d/$(basename "$f")"
done
for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
  [ -f "$f" ] && sed -nE 's/^[[:space:]]*deb[[:space:]]/deb-src /p' "$f" >> "$work/sources.list.d/derived.list"
done
[ -s "$work/sources.list.d/derived.list" ] || rm -f "$work/sources.list.d/derived.list"
if ! ls "$work/sources.list.d/"* >/dev/null 2>&1; then
  echo "setup: no apt sources found in /etc/apt to derive a deb-src entry from" >&2
  exit 1
fi
apt_private=(-o Dir::Etc::SourceList=/dev/null -o Dir::Etc::SourceParts="$work/sources.list.d"
             -o Dir::State::Lists="$work/lists" -o APT::Sandbox::User=root)
echo "setup: fetching the LAMMPS $version source package (headers only are kept)"
apt-get "${apt_private[@]}" update -qq
(cd "$work/download" && apt-get "${apt_private[@]}" source --download-only -qq "lammps=$version")
orig=$(ls "$work/download"/lammps_*.orig.tar.* | head -1)
mkdir -p "$work/x"
tar -xf "$orig" -C "$work/x" --wildcards --no-wildcards-match-slash '*/src/*.h' '*/src/fmt/*.h'
src=$(ls -d "$work/x"/*/src | head -1)
for h in fix_neigh_history.h neigh_request.h fix_dummy.h lammpsplugin.h; do
  [ -f "$src/$h" ] || { echo "setup: $h not in the LAMMPS $version source" >&2; exit 1; }
done
rm -rf "$dest.tmp" && mkdir -p "$dest.tmp"
cp "$src"/*.h "$dest.tmp/"
mkdir -p "$dest.tmp/fmt" && cp "$src"/fmt/*.h "$dest.tmp/fmt/"
echo "$version" > "$dest.tmp/VERSION"
rm -rf "$dest" && mv "$dest.tmp" "$dest"
echo "setup: LAMMPS $version source headers in $dest"
