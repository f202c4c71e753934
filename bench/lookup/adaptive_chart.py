#!/usr/bin/python3
"""Adaptive against uniform tables: curves (nodes), generation time and certified F* error, with
the worst error of 2,000 random direct solves (bench/lookup/certificate_check) and the closed
forms' errors (bench/results/lookup_accuracy_default.json) for reference.

Each run directory entry NAME has NAME.out (munsat-tablegen generate's summary), NAME.err (its
stderr, with /usr/bin/time -v) and NAME.check.json (certificate_check). Reproduce:
    RUNS=out/adaptive_runs; mkdir -p $RUNS
    for each table: /usr/bin/time -v munsat-tablegen generate --spec SPEC [--tolerance T] --out $RUNS/NAME.h5 \
        --threads 2 > $RUNS/NAME.out 2> $RUNS/NAME.err
                    certificate_check --table $RUNS/NAME.h5 --points 2000 --seed 2026 > $RUNS/NAME.check.json
    /usr/bin/python3 bench/lookup/adaptive_chart.py --runs $RUNS NAME:label ...
Writes bench/results/adaptive_tables.png and prints the table of numbers (markdown), which
bench/results/adaptive_tables.md quotes.
"""
import argparse
import json
import os
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def parse(runs, name):
    out = open(os.path.join(runs, name + ".out")).read()
    err = open(os.path.join(runs, name + ".err")).read()
    grid = re.search(r"grid u\* (\d+) x theta (\d+) x r (\d+) x gap (\d+) \((\d+) curves\)", out)
    secs = re.search(r"solves (\d+), ([\d.]+) s on (\d+) threads", out)
    cpu_user = re.search(r"User time \(seconds\): ([\d.]+)", err)
    cpu_sys = re.search(r"System time \(seconds\): ([\d.]+)", err)
    checks = re.search(r"certificate \((\d+) check curves, (\d+) rounds?\)", out)
    cert = {}
    for line in out.splitlines():
        m = re.match(r"\s+(force|volume|rupture_gap|mu_\w+)\s+(.*)\s([\d.e+-]+)$", line)
        if m:
            cert[m.group(1)] = float(m.group(3))
    check = json.load(open(os.path.join(runs, name + ".check.json")))
    return {
        "name": name,
        "n_u": int(grid.group(1)), "n_t": int(grid.group(2)), "n_r": int(grid.group(3)), "n_gap": int(grid.group(4)),
        "curves": int(grid.group(5)), "wall_s": float(secs.group(2)), "solves": int(secs.group(1)),
        "cpu_s": float(cpu_user.group(1)) + float(cpu_sys.group(1)) if cpu_user else float("nan"),
        "check_curves": int(checks.group(1)), "rounds": int(checks.group(2)),
        "certified": cert, "random": {q: v["worst"] for q, v in check["quantities"].items()},
        "random_ratio": check["worst_over_certified"], "points": check["points"],
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", required=True)
    ap.add_argument("tables", nargs="+", help="NAME:label")
    a = ap.parse_args()
    rows = []
    for t in a.tables:
        name, label = t.split(":", 1)
        r = parse(a.runs, name)
        r["label"] = label
        rows.append(r)
    cf = json.load(open(os.path.join(ROOT, "bench", "results", "lookup_accuracy_default.json")))
    fig, ax = plt.subplots(1, 2, figsize=(11, 5.6))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, r in enumerate(rows):
        adaptive = "adaptive" in r["label"]
        mk, col = ("o" if adaptive else "s"), colours[i % len(colours)]
        for k, (x, xl) in enumerate([(r["curves"], "curves (nodes of theta x u* x r)"), (r["cpu_s"], "generation CPU time (s, incl. certificate)")]):
            ax[k].loglog(x, r["certified"]["force"], mk, ms=9, color=col, label=f"{r['label']}: certified" if k == 0 else None)
            ax[k].loglog(x, r["random"]["force"], mk, ms=9, mfc="none", color=col,
                         label=f"{r['label']}: worst of {r['points']} random" if k == 0 else None)
            ax[k].set_xlabel(xl)
    for name, style in [("willett_regression", ":"), ("willett_simple", "--"), ("rabinovich", "-.")]:
        v = cf[name]["within_validity"]["worst_force"]
        for k in range(2):
            ax[k].axhline(v, ls=style, color="grey", label=f"closed form {name} (worst within validity)" if k == 0 else None)
    ax[0].set_ylabel("worst relative error of F*")
    fig.legend(fontsize=7, loc="lower center", ncol=2)
    fig.suptitle("Certified tables: adaptive vs uniform grids (F*, cubic lookup; filled: certified, open: random worst)")
    fig.tight_layout(rect=(0, 0.26, 1, 1))
    res = os.path.join(ROOT, "bench", "results")
    fig.savefig(os.path.join(res, "adaptive_tables.png"), dpi=120)
    lines = ["| table | grid u* x theta x r x gap | curves | check curves | rounds | wall s | CPU s | "
             "certified F* | V* | d_rupt | worst tensor | random worst F* | random / certified (worst quantity) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        c = r["certified"]
        tens = max(v for k, v in c.items() if k.startswith("mu_"))
        lines.append(f"| {r['label']} | {r['n_u']} x {r['n_t']} x {r['n_r']} x {r['n_gap']} | {r['curves']} | "
                     f"{r['check_curves']} | {r['rounds']} | {r['wall_s']:.0f} | {r['cpu_s']:.0f} | {c['force']:.2e} | "
                     f"{c['volume']:.2e} | {c['rupture_gap']:.2e} | {tens:.2e} | {r['random']['force']:.2e} | "
                     f"{r['random_ratio']:.2f} |")
    print("\n".join(lines))

if __name__ == "__main__":
    main()
