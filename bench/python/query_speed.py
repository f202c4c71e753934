"""Lookups per second of munsat.Table.query (vectorised), at 1 and 2 threads, interleaved rounds.

    PYTHONPATH=build/python /usr/bin/python3 bench/python/query_speed.py [--table out/water_glass.h5]
        [--n 10000000] [--n-full 2000000] [--rounds 5] [--out bench/results/python_query_speed.md]

A lookup is one element of the broadcast result: one bridge (r, theta, u*, gap) looked up as
`munsat-tablegen query` does. Cases:
  full record, one pair class    : every key of `munsat-tablegen query` (the default, quantities=None)
  full record, 1000 pair classes : the same with r and u* drawn from 1000 classes
  force+volume, one pair class   : quantities=("force", "volume") (the DEM hot loop's path)
  force+volume, 1000 pair classes
  full record, 1000 pair classes, fresh memory: each call a new size, so that its output columns
                                 are fresh pages (not blocks a dropped result left for reuse)
Gaps: uniform in [-0.05, 0.95] d_rupt of the element's class (5 % overlaps, evaluated at contact;
none ruptured), so every full record is interpolated. Times: the whole Python call (broadcasting,
output arrays); each case is called once before the rounds (its curves built and cached).
Every round of every case is reported; rounds alternate the cases and thread counts.
"""
import argparse
import datetime
import os
import pathlib
import statistics
import subprocess
import time

import numpy as np

import munsat

root = pathlib.Path(__file__).resolve().parents[2]
ap = argparse.ArgumentParser()
ap.add_argument("--table", default=str(root / "out" / "water_glass.h5"))
ap.add_argument("--n", type=int, default=10_000_000, help="lookups per call, force+volume")
ap.add_argument("--n-full", type=int, default=2_000_000, help="lookups per call, full record (17 arrays)")
ap.add_argument("--rounds", type=int, default=5)
ap.add_argument("--out", default=None, help="write the results as markdown here")
a = ap.parse_args()

t = munsat.Table(a.table)
rng = np.random.default_rng(1)
theta = 20.0
classes = 1000
r_cls = rng.uniform(1.0, 1.3, classes)
u_cls = rng.uniform(5.0, 50.0, classes)
rupt_cls = t.query(r_cls, theta, u_cls, 0.0, quantities="rupture_gap")["rupture_gap"]
rupt_one = t.query(1.1, theta, 20.0, 0.0, quantities="rupture_gap")["rupture_gap"]


def inputs(n):
    x = rng.uniform(-0.05, 0.95, n)
    cls = rng.integers(0, classes, n)
    return x * rupt_one, r_cls[cls], u_cls[cls], x * rupt_cls[cls]


g1, r_many, u_many, g_many = inputs(a.n)
fg1, fr_many, fu_many, fg_many = inputs(a.n_full)
fv = ("force", "volume")
# A call's output columns of 4 MiB or more reuse the blocks of a dropped result of the same size
# (python/src/array_pool.hpp); the "fresh memory" case gives every call a size of its own (2 MB
# more per column each time), so that its columns are new pages the kernel maps and zeroes.
fresh_step = 262_144  # elements: 2 MB of float64
fresh_calls = iter(range(1, 10 * a.rounds + 10))
fx_r, fx_u, fx_g = (np.resize(v, a.n_full + fresh_step * (10 * a.rounds + 10)) for v in (fr_many, fu_many, fg_many))


def fresh_call(th):
    m = a.n_full + fresh_step * next(fresh_calls)
    t0 = time.perf_counter()
    t.query(fx_r[:m], theta, fx_u[:m], fx_g[:m], threads=th)
    return m, time.perf_counter() - t0


cases = {
    "full record, one pair class": (a.n_full, lambda th: t.query(1.1, theta, 20.0, fg1, threads=th)),
    "full record, 1000 pair classes": (a.n_full, lambda th: t.query(fr_many, theta, fu_many, fg_many, threads=th)),
    "force+volume, one pair class": (a.n, lambda th: t.query(1.1, theta, 20.0, g1, quantities=fv, threads=th)),
    "force+volume, 1000 pair classes": (a.n, lambda th: t.query(r_many, theta, u_many, g_many, quantities=fv, threads=th)),
}
threads = (1, 2)
for _, f in cases.values():  # warm-up: builds and caches the curves
    assert not f(2)["ruptured"].any()
rates = {(c, th): [] for c in cases for th in threads}
load_before = os.getloadavg()
t_start = datetime.datetime.now(datetime.timezone.utc)
fresh = "full record, 1000 pair classes, fresh memory"
rates.update({(fresh, th): [] for th in threads})
for k in range(a.rounds):
    for c, (n, f) in cases.items():
        for th in (threads if k % 2 == 0 else threads[::-1]):
            t0 = time.perf_counter()
            f(th)
            rates[(c, th)].append(n / (time.perf_counter() - t0))
    for th in (threads if k % 2 == 0 else threads[::-1]):
        m, dt = fresh_call(th)
        rates[(fresh, th)].append(m / dt)
cases[fresh] = (f"{a.n_full + fresh_step:,} and more", None)
load_after = os.getloadavg()

commit = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
cmd = (f"PYTHONPATH=build/python /usr/bin/python3 bench/python/query_speed.py --n {a.n} --n-full {a.n_full} "
       f"--rounds {a.rounds}")
lines = [
    "# munsat.Table.query: lookups per second",
    "",
    f"Date: {t_start:%Y-%m-%d %H:%M} UTC; commit {commit}; table {pathlib.Path(a.table).name}; "
    f"{a.rounds} interleaved rounds, all reported.",
    f"Command: `{cmd}`",
    f"Load average (1, 5, 15 min) before: {load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}; "
    f"after: {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f} (2-core machine, shared).",
    "",
    "A lookup: one bridge's record at (r, theta, u*, gap), as `munsat-tablegen query` gives it "
    "(full record: all 17 keys and `ruptured`).",
    "",
    "| case | threads | lookups per call | lookups/s, each round | median | best |",
    "|---|---|---|---|---|---|",
]
for c, (n, _) in cases.items():
    for th in threads:
        r = rates[(c, th)]
        each = ", ".join(f"{x:.3g}" for x in r)
        lines.append(f"| {c} | {th} | {n if isinstance(n, str) else f'{n:,}'} | {each} | {statistics.median(r):.3e} | {max(r):.3e} |")
text = "\n".join(lines) + "\n"
print(text)
if a.out:
    pathlib.Path(a.out).write_text(text)
