#!/usr/bin/env python3
"""Plot a munsat-run time series (CSV): contact stress path and stresses against ||eps||.

Usage: /usr/bin/python3 scripts/plot_run.py TIMESERIES.csv OUT.png
Wet runs (columns p_cap_Pa, p_cap_eq4_Pa, p_bishop_Pa) get a third panel: capillary stresses
by Eq. 5, Eq. 4 and Bishop's Eq. 10.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from timeseries import read_series  # noqa: E402

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    cols = read_series(path)
    if not cols:
        sys.exit(f"plot_run: {path} has no rows")
    return cols


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    c = read(sys.argv[1])
    last_stage = c["stage"][-1]
    sel = [i for i, s in enumerate(c["stage"]) if s == last_stage]
    if sel[0] > 0:  # the previous stage's end row is this stage's starting state
        sel.insert(0, sel[0] - 1)
    kpa = lambda key: [c[key][i] / 1e3 for i in sel]  # noqa: E731
    eps = [c["eps_norm"][i] * 100 if c["stage"][i] == last_stage else 0.0 for i in sel]
    wet = "p_cap_Pa" in c
    fig, axes = plt.subplots(1, 3 if wet else 2, figsize=(13 if wet else 9, 4))
    ax = axes[0]
    ax.plot(kpa("p_cont_Pa"), kpa("q_cont_Pa"), "C0-")
    ax.set_xlabel("p_cont (kPa)")
    ax.set_ylabel("q_cont (kPa)")
    ax.set_title(f"contact stress path, stage {int(last_stage)} ({c['stage_type'][sel[-1]]})")
    ax = axes[1]
    ax.plot(eps, kpa("p_cont_Pa"), label="p_cont")
    ax.plot(eps, kpa("q_cont_Pa"), label="q_cont")
    ax2 = ax.twinx()
    ax2.plot(eps, [c["porosity"][i] for i in sel], "k:", label="porosity")
    ax2.set_ylabel("porosity (-)")
    ax2.ticklabel_format(useOffset=False)
    lo, hi = min(c["porosity"][i] for i in sel), max(c["porosity"][i] for i in sel)
    ax2.set_ylim(lo - max(0.01, hi - lo), hi + max(0.01, hi - lo))
    ax.set_xlabel("||eps|| (%), Eq. 7")
    ax.set_ylabel("stress (kPa)")
    ax.legend(loc="upper left")
    if wet:
        ax = axes[2]
        ax.plot(eps, kpa("p_cap_Pa"), label="p_cap, Eq. 5")
        ax.plot(eps, kpa("p_cap_eq4_Pa"), "--", label="p_cap, Eq. 4")
        ax.plot(eps, kpa("q_cap_Pa"), label="q_cap, Eq. 5")
        ax.plot(eps, kpa("p_bishop_Pa"), ":", label="p Bishop, Eq. 10")
        ax.set_xlabel("||eps|| (%)")
        ax.set_ylabel("capillary stress (kPa)")
        ax.legend()
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    print(f"plot_run: wrote {sys.argv[2]}")


if __name__ == "__main__":
    main()
