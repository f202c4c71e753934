"""Lookups per second of munsat.Table.query (vectorised), as the DEM's hot loop uses the table.

    PYTHONPATH=build/python /usr/bin/python3 bench/python/query_speed.py [--table out/water_glass.h5]
        [--n 10000000] [--rounds 3] [--out bench/results/python_query_speed.md]

Cases (each at 1 and 2 threads, interleaved in rounds, best of the rounds reported):
  force+volume, one pair class  : quantities=("force", "volume"), one (r, theta, u*), n random gaps
  force+volume, 1000 pair classes: the same with r and u* drawn from 1000 classes (curves cached)
  all quantities, one pair class : every key of `munsat-tablegen query` (n / 100 lookups)
A lookup is one element of the broadcast result. Times include the Python call, the
broadcasting and the output arrays (the first call of each case builds and caches its curves,
excluded by a warm-up call).
"""
import argparse
import datetime
import os
import pathlib
import subprocess
import sys
import time

import numpy as np

import munsat

root = pathlib.Path(__file__).resolve().parents[2]
ap = argparse.ArgumentParser()
ap.add_argument("--table", default=str(root / "out" / "water_glass.h5"))
ap.add_argument("--n", type=int, default=10_000_000)
ap.add_argument("--rounds", type=int, default=3)
ap.add_argument("--out", default=None, help="write the results as markdown here")
a = ap.parse_args()

t = munsat.Table(a.table)
rng = np.random.default_rng(1)
n = a.n
theta = 20.0
gap_one = rng.uniform(-0.005, 0.08, n)
classes = 1000
cls = rng.integers(0, classes, n)
r_cls = rng.uniform(1.0, 1.3, classes)
u_cls = rng.uniform(5.0, 50.0, classes)
r_many, u_many = r_cls[cls], u_cls[cls]
m = max(n // 100, 1000)

cases = {
    "force+volume, one pair class": lambda th: t.query(1.1, theta, 20.0, gap_one, quantities=("force", "volume"), threads=th),
    "force+volume, 1000 pair classes": lambda th: t.query(r_many, theta, u_many, gap_one, quantities=("force", "volume"), threads=th),
    "all quantities, one pair class": lambda th: t.query(1.1, theta, 20.0, gap_one[:m], threads=th),
}
sizes = {"force+volume, one pair class": n, "force+volume, 1000 pair classes": n, "all quantities, one pair class": m}
threads = (1, 2)
for f in cases.values():  # warm-up: builds and caches the curves
    f(2)
best = {(c, th): float("inf") for c in cases for th in threads}
load_before = os.getloadavg()
for _ in range(a.rounds):
    for c, f in cases.items():
        for th in threads:
            t0 = time.perf_counter()
            f(th)
            best[(c, th)] = min(best[(c, th)], time.perf_counter() - t0)
load_after = os.getloadavg()

commit = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
lines = [
    "# munsat.Table.query: lookups per second",
    "",
    f"Date: {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC; commit {commit}; "
    f"table {pathlib.Path(a.table).name}; {a.rounds} interleaved rounds, best of them.",
    f"Command: `PYTHONPATH=build/python /usr/bin/python3 bench/python/query_speed.py --n {n} --rounds {a.rounds}`",
    f"Load average (1, 5, 15 min) before: {load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}; "
    f"after: {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f} (2-core machine, shared).",
    "",
    "| case | lookups per call | 1 thread (lookups/s) | 2 threads (lookups/s) | 2 / 1 |",
    "|---|---|---|---|---|",
]
for c in cases:
    r1, r2 = sizes[c] / best[(c, 1)], sizes[c] / best[(c, 2)]
    lines.append(f"| {c} | {sizes[c]:,} | {r1:.3e} | {r2:.3e} | {r2 / r1:.2f} |")
text = "\n".join(lines) + "\n"
print(text)
if a.out:
    pathlib.Path(a.out).write_text(text)
