"""munsat.run (in-process, from Python) against munsat-run on the same scene, interleaved rounds.

    PYTHONPATH=build/python /usr/bin/python3 bench/python/run_overhead.py [--rounds 5] [--threads 1]
        [--out bench/results/python_run_overhead.md]

Scene: the embedded default (1000 spheres), output in a temporary folder. Per round: munsat-run
(a subprocess, wall time from spawn to exit) then munsat.run in this process (wall time of the
call), in alternating order. Reported: each round's times and ratio, and the median ratio.
"""
import argparse
import datetime
import os
import pathlib
import statistics
import subprocess
import tempfile
import time

import munsat

root = pathlib.Path(__file__).resolve().parents[2]
ap = argparse.ArgumentParser()
ap.add_argument("--rounds", type=int, default=5)
ap.add_argument("--threads", type=int, default=1)
ap.add_argument("--build", default=str(root / "build"))
ap.add_argument("--out", default=None)
a = ap.parse_args()
exe = pathlib.Path(a.build) / "runtime" / "munsat-run"
tmp = pathlib.Path(tempfile.mkdtemp(prefix="munsat_run_overhead_"))


def cli_run():
    d = tmp / "cli"
    t0 = time.perf_counter()
    subprocess.run([str(exe), "--quiet", "--threads", str(a.threads), "--set", f'output.dir="{d}"'], check=True)
    return time.perf_counter() - t0


def py_run():
    scene = munsat.Scene().set("output.dir", str(tmp / "py"))
    t0 = time.perf_counter()
    munsat.run(scene, threads=a.threads, progress=False)
    return time.perf_counter() - t0


rows = []
load0 = os.getloadavg()
for k in range(a.rounds):
    order = (cli_run, py_run) if k % 2 == 0 else (py_run, cli_run)
    t = {f.__name__: f() for f in order}
    rows.append((t["cli_run"], t["py_run"]))
load1 = os.getloadavg()
same = (tmp / "cli" / "timeseries.csv").read_bytes() == (tmp / "py" / "timeseries.csv").read_bytes()
ratios = [p / c for c, p in rows]
commit = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
lines = [
    "# munsat.run from Python against munsat-run",
    "",
    f"Date: {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC; commit {commit}; default scene "
    f"(1000 spheres), {a.threads} thread(s), {a.rounds} interleaved rounds.",
    f"Command: `PYTHONPATH=build/python /usr/bin/python3 bench/python/run_overhead.py --rounds {a.rounds} --threads {a.threads}`",
    f"Load average (1, 5, 15 min) before: {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}; after: "
    f"{load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f} (2-core machine, shared).",
    f"CSV of the two runs byte-identical: {same}.",
    "",
    "| round | munsat-run (s) | munsat.run (s) | Python / CLI |",
    "|---|---|---|---|",
]
for k, ((c, p), r) in enumerate(zip(rows, ratios)):
    lines.append(f"| {k + 1} | {c:.3f} | {p:.3f} | {r:.4f} |")
lines += ["", f"Median ratio {statistics.median(ratios):.4f}; best times: munsat-run {min(c for c, _ in rows):.3f} s, "
          f"munsat.run {min(p for _, p in rows):.3f} s (ratio of the best {min(p for _, p in rows) / min(c for c, _ in rows):.4f})."]
text = "\n".join(lines) + "\n"
print(text)
if a.out:
    pathlib.Path(a.out).write_text(text)
