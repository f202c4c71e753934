#!/usr/bin/python3
"""Plot F* and V* against the gap for a few suctions from a munsat capillary table.

usage: /usr/bin/python3 scripts/plot_table.py TABLE.h5 OUT.png [--theta DEG] [--r R]

Uses the table's nodes (theta and r nearest to the request, default theta = 0, r = 1) and up to
six u* values spread over the table's u* axis. Needs python3-h5py and python3-matplotlib.
"""
import argparse
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("table")
    ap.add_argument("out")
    ap.add_argument("--theta", type=float, default=0.0)
    ap.add_argument("--r", type=float, default=1.0)
    a = ap.parse_args()
    with h5py.File(a.table, "r") as f:
        if f.attrs.get("format", b"") not in (b"munsat-capillary-table", "munsat-capillary-table"):
            sys.exit(f"{a.table}: not a munsat capillary table")
        ustar, theta, r = f["axes/ustar"][:], f["axes/theta_deg"][:], f["axes/r"][:]
        it = int(np.argmin(abs(theta - a.theta)))
        ir = int(np.argmin(abs(r - a.r)))
        want = np.geomspace(ustar[0], ustar[-1], min(6, len(ustar)))
        iu = np.unique([int(np.argmin(abs(np.log(ustar) - np.log(w)))) for w in want])
        rupture = f["curve/rupture_gap"][:, it, ir]
        gap = f["bridge/gap"][:, it, ir, :]
        force = f["bridge/force"][:, it, ir, :]
        volume = f["bridge/volume"][:, it, ir, :]
        valid = f["bridge/valid"][:, it, ir, :].astype(bool)
        material = f.attrs.get("material", b"")
        material = material.decode() if isinstance(material, bytes) else material

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    colors = plt.cm.viridis(np.linspace(0, 0.9, len(iu)))
    for c, i in zip(colors, iu):
        m = valid[i]
        lab = f"u* = {ustar[i]:.4g}, d_rupt* = {rupture[i]:.3g}"
        x = gap[i][m] / rupture[i]
        ax1.plot(x, force[i][m], "o-", ms=2.5, color=c, label=lab)
        ax2.semilogy(x, volume[i][m], "o-", ms=2.5, color=c, label=lab)
        ax1.plot(x[0], force[i][m][0], "x", color=c, ms=7)  # rupture (s = 0)
    for ax in (ax1, ax2):
        ax.set_xlim(0, 1.02)
        ax.set_xlabel("gap / rupture gap  (d* / d_rupt*, d* = D / R2)")
        ax.grid(True, which="both", alpha=0.3)
    ax1.set_ylabel("F* = F / (2 pi gamma R2)")
    ax2.set_ylabel("V* = V / R2^3")
    ax1.legend(fontsize=8)
    fig.suptitle(f"{material}: stable bridges, theta = {theta[it]:g} deg, r = {r[ir]:g} (x: rupture)")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"plot_table: {a.out} (theta = {theta[it]:g} deg, r = {r[ir]:g}, {len(iu)} suctions)")


if __name__ == "__main__":
    main()
