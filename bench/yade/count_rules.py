#!/usr/bin/env python3
"""Coordination numbers of one periodic packing under several counting rules.

    /usr/bin/python3 bench/yade/count_rules.py PACKING [PACKING ...] [--json]

PACKING is a file in munsat-run's --export-packing format (line 1 a comment, line 2 the cell
matrix H row-major with the edge vectors as columns, then one `x y z r` line per sphere, SI);
bench/yade/coordination.py writes the same format from YADE. Pairs are found by brute force with
the minimum image (fine up to a few thousand spheres), from the positions alone: no code's
interaction list is involved, so the same rule gives the same number on both codes' packings.

Rules, each as Z = 2 C / N unless named otherwise:
  touching          C = pairs with overlap R1 + R2 - |x1 - x2| > 0, N = all spheres
  thornton          YADE's avgNumInteractions(skipFree=True): (2 C - N1) / (N - N0 - N1), one pass,
                    N0 / N1 = spheres with 0 / 1 touching neighbours
  iterative_ge2     munsat-run's coordination_mech: spheres with < 2 contacts removed until none
                    is left, 2 C' / N' over what remains
  iterative_ge4     the same with < 4 (the rattler rule of frictionless jamming)
  within_F          C = pairs with |x1 - x2| < F (R1 + R2): what YADE's countReal() holds when
                    every such pair became and stays an interaction (interactionDetectionFactor F,
                    Law2_ScGeom_FrictPhys_CundallStrack(neverErase=True))
"""
import argparse
import json
import sys

import numpy as np

FACTORS = (1.0001, 1.001, 1.002, 1.005, 1.01, 1.02, 1.05, 1.1, 1.2)


def read_packing(path):
    with open(path) as f:
        f.readline()
        H = np.array([float(v) for v in f.readline().split()]).reshape(3, 3)
        rows = np.array([[float(v) for v in line.split()] for line in f if line.strip()])
    return H, rows[:, :3], rows[:, 3]


def pair_table(H, x, r, fmax):
    """(i, j, distance, R1 + R2) for every pair with distance < fmax (R1 + R2), minimum image."""
    Hinv = np.linalg.inv(H)
    s = x @ Hinv.T
    s -= np.floor(s)
    n = len(r)
    out_i, out_j, out_d, out_sum = [], [], [], []
    cut = fmax * 2 * r.max()
    if cut > 0.5 * min(np.linalg.norm(H[:, k]) for k in range(3)):
        sys.exit("count_rules: the cell is too small for the minimum image at this cut-off")
    for i in range(n - 1):
        ds = s[i + 1:] - s[i]
        ds -= np.round(ds)
        dx = ds @ H.T
        d = np.sqrt((dx * dx).sum(axis=1))
        rs = r[i] + r[i + 1:]
        k = np.nonzero(d < fmax * rs)[0]
        out_i.append(np.full(len(k), i))
        out_j.append(i + 1 + k)
        out_d.append(d[k])
        out_sum.append(rs[k])
    return (np.concatenate(out_i), np.concatenate(out_j), np.concatenate(out_d), np.concatenate(out_sum))


def iterative(n, i, j, kmin):
    alive = np.ones(n, bool)
    edges = np.ones(len(i), bool)
    while True:
        cnt = np.bincount(i[edges], minlength=n) + np.bincount(j[edges], minlength=n)
        drop = alive & (cnt < kmin)
        if not drop.any():
            break
        alive &= ~drop
        edges &= alive[i] & alive[j]
    nm = int(alive.sum())
    return (2.0 * edges.sum() / nm if nm else 0.0), n - nm


def rules(path):
    H, x, r = read_packing(path)
    n = len(r)
    vol = abs(np.linalg.det(H))
    porosity = 1.0 - (4.0 / 3.0 * np.pi * r ** 3).sum() / vol
    i, j, d, rs = pair_table(H, x, r, max(FACTORS))
    touch = d < rs
    ti, tj = i[touch], j[touch]
    cnt = np.bincount(ti, minlength=n) + np.bincount(tj, minlength=n)
    c = int(touch.sum())
    n0, n1 = int((cnt == 0).sum()), int((cnt == 1).sum())
    z2, r2 = iterative(n, ti, tj, 2)
    z4, r4 = iterative(n, ti, tj, 4)
    overlap = (rs - d)[touch] / rs[touch]  # overlap / (R1 + R2) ~ overlap / d
    res = dict(file=path, spheres=n, porosity=porosity, contacts=c, touching=2.0 * c / n,
               thornton=(2.0 * c - n1) / (n - n0 - n1), n0=n0, n1=n1,
               iterative_ge2=z2, rattlers_ge2=r2, iterative_ge4=z4, rattlers_ge4=r4,
               overlap_mean=float(overlap.mean()) if c else 0.0,
               overlap_max=float(overlap.max()) if c else 0.0)
    for F in FACTORS:
        res[f"within_{F:g}"] = 2.0 * int((d < F * rs).sum()) / n
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("packings", nargs="+")
    ap.add_argument("--json", action="store_true", help="one JSON object per line instead of the table")
    a = ap.parse_args()
    for path in a.packings:
        res = rules(path)
        if a.json:
            print(json.dumps(res))
            continue
        print(f"{path}: {res['spheres']} spheres, porosity {res['porosity']:.4f}, {res['contacts']} touching pairs, "
              f"overlap/(R1+R2) mean {res['overlap_mean']:.2e} max {res['overlap_max']:.2e}")
        print(f"  touching 2C/N {res['touching']:.3f} | thornton (skipFree) {res['thornton']:.3f} "
              f"(N0 {res['n0']}, N1 {res['n1']}) | iterative >=2 {res['iterative_ge2']:.3f} "
              f"({res['rattlers_ge2']} out) | iterative >=4 {res['iterative_ge4']:.3f} ({res['rattlers_ge4']} out)")
        print("  within F (R1+R2): " + ", ".join(f"F={F:g} {res[f'within_{F:g}']:.3f}" for F in FACTORS))


if __name__ == "__main__":
    main()
