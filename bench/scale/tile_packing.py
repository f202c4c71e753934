#!/usr/bin/env python3
"""Tiles a packing file of munsat-run (--export-packing: a comment, the cell matrix H row-major, then
x y z r per sphere, m) k x k x k times: the same packing with k^3 times the spheres in a cell k times
larger (orthogonal cells only). Usage: tile_packing.py IN OUT K"""
import sys


def main():
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    src, out, k = sys.argv[1], sys.argv[2], int(sys.argv[3])
    if k < 1:
        raise SystemExit("K must be >= 1")
    cell, spheres = None, []
    with open(src) as f:
        for line in f:
            t = line.split()
            if not t or t[0].startswith("#"):
                continue
            if cell is None:
                cell = [float(v) for v in t]
                if len(cell) != 9 or any(cell[i] != 0.0 for i in (1, 2, 3, 5, 6, 7)):
                    raise SystemExit(f"{src}: the cell matrix must be diagonal (9 numbers), got {line.strip()}")
                continue
            spheres.append(t)
    L = (cell[0], cell[4], cell[8])
    with open(out, "w") as f:
        f.write(f"# {src} tiled {k} x {k} x {k} by bench/scale/tile_packing.py; then x y z r (m)\n")
        f.write(f"{k * L[0]!r} 0 0 0 {k * L[1]!r} 0 0 0 {k * L[2]!r}\n")
        for a in range(k):
            for b in range(k):
                for c in range(k):
                    for x, y, z, r in spheres:
                        f.write(f"{float(x) + a * L[0]!r} {float(y) + b * L[1]!r} {float(z) + c * L[2]!r} {r}\n")


if __name__ == "__main__":
    main()
