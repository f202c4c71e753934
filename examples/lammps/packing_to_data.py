#!/usr/bin/python3
"""Converts a munsat-run packing (--export-packing: the cell matrix H on one line, row-major, then
x y z r per sphere, m) into a
LAMMPS data file (atom_style sphere: id type diameter density x y z).

    packing_to_data.py PACKING.txt OUT.data [--density 2650]
"""
import argparse
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("packing")
    ap.add_argument("out")
    ap.add_argument("--density", type=float, default=2650.0, help="kg/m3 (> 0)")
    a = ap.parse_args()
    if not a.density > 0:
        sys.exit(f"invalid --density = {a.density}: > 0 (kg/m3)")
    rows = []
    h = None
    with open(a.packing) as f:
        for n, line in enumerate(f, start=1):
            t = line.split()
            if not t or t[0].startswith("#"):
                continue
            v = [float(x) for x in t]
            if h is None:
                if len(v) != 9:
                    sys.exit(f"{a.packing}:{n}: expected the cell matrix (9 numbers) first (munsat-run --export-packing)")
                h = v
            elif len(v) != 4 or not v[3] > 0:
                sys.exit(f"{a.packing}:{n}: expected x y z r (m, r > 0)")
            else:
                rows.append(v)
    if h is None or not rows:
        sys.exit(f"{a.packing}: no cell or no spheres (munsat-run --export-packing)")
    cell = [h[0:3], h[3:6], h[6:9]]
    off = [cell[i][j] for i in range(3) for j in range(3) if i != j]
    if any(abs(x) > 1e-12 * abs(cell[0][0]) for x in off):
        sys.exit(f"{a.packing}: the cell is not orthogonal (sheared); export a packing before any shear")
    L = [cell[0][0], cell[1][1], cell[2][2]]
    with open(a.out, "w") as o:
        o.write(f"munsat-run packing {a.packing}\n\n{len(rows)} atoms\n1 atom types\n\n")
        for k, ax in enumerate("xyz"):
            o.write(f"0 {L[k]:.17g} {ax}lo {ax}hi\n")
        o.write("\nAtoms # sphere\n\n")
        for i, (x, y, z, r) in enumerate(rows, start=1):
            # wrapped into [0, L): LAMMPS reads atoms inside the box only
            p = [c % L[k] for k, c in enumerate((x, y, z))]
            o.write(f"{i} 1 {2 * r:.17g} {a.density:.17g} {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}\n")
    print(f"{a.out}: {len(rows)} spheres, box {L[0]:.6g} x {L[1]:.6g} x {L[2]:.6g} m")


if __name__ == "__main__":
    main()
