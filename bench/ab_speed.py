#!/usr/bin/env python3
"""Side-by-side speed of two munsat-run builds (A, B) on the benchmark shear scenes, interleaved in
rounds (A B A B ...) on the same packing: the steady wall of the strain-path stage (the last
steps after the warm-up, printed by munsat-run) and the process's user CPU time. Ratios B/A are
reported per round and as the median over the rounds, with the machine's load average.

usage: python3 bench/ab_speed.py --a OLD/munsat-run --b NEW/munsat-run --packing PACKING.txt
         [--table TABLE.h5] [--rounds 5] [--threads 1] [--steps 1000] [--out bench/results/X.md]
The packing: `munsat-run bench/dem/prepare.toml --export-packing PACKING.txt` (10,000 spheres);
the table (wet scene): `munsat-tablegen generate --spec tables/water_glass.toml --out TABLE.h5`.
"""
import argparse
import datetime
import os
import re
import resource
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(binary, scene, args, threads, env):
    cmd = [binary, scene, "--threads", str(threads)] + args
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env).stdout
    cpu = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - before
    m = re.findall(r"steady wall ([0-9.]+) s", out)  # the last stage's (the strain path)
    if not m:
        raise SystemExit("no 'steady wall' in the output of " + " ".join(cmd) + "\n" + out[-1000:])
    return float(m[-1]), cpu, cmd


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--a", required=True)
    ap.add_argument("--b", required=True)
    ap.add_argument("--packing", required=True)
    ap.add_argument("--table", default="")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--out", default="")
    a = ap.parse_args()
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    scenes = [("dem", os.path.join(ROOT, "bench", "dem", "shear.toml"), [], 0)]
    if a.table:
        scenes.append(("wet", os.path.join(ROOT, "bench", "wet", "shear_wet.toml"),
                       ["--set", f'material.table="{a.table}"'], 1))
    lines = []
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines.append(f"{stamp}, `python3 bench/ab_speed.py {' '.join(sys.argv[1:])}`\n")
    lines.append(f"load average at start: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}\n")
    for name, scene, extra, stage in scenes:
        common = ["--set", f'particles.file="{a.packing}"', "--set", f"stage.{stage}.max_steps={a.steps}",
                  "--set", 'output.csv=""', "--set", "output.progress_interval=0"] + extra
        rows = []
        for r in range(a.rounds):
            order = [("A", a.a), ("B", a.b)] if r % 2 == 0 else [("B", a.b), ("A", a.a)]
            res = {}
            for label, binary in order:
                wall, cpu, cmd = run(binary, scene, common, a.threads, env)
                res[label] = (wall, cpu)
            rows.append((res["A"][0], res["B"][0], res["A"][1], res["B"][1], os.getloadavg()[0]))
            print(name, "round", r, rows[-1], flush=True)
        lines.append(f"\n## {name} ({os.path.relpath(scene, ROOT)}, {a.threads} thread(s), {a.steps} steps, "
                     "OMP_WAIT_POLICY=passive)\n")
        lines.append("| round | A steady wall s | B steady wall s | B/A wall | A cpu s | B cpu s | B/A cpu | load |")
        lines.append("|---|---|---|---|---|---|---|---|")
        for k, (wa, wb, ca, cb, ld) in enumerate(rows):
            lines.append(f"| {k} | {wa:.4f} | {wb:.4f} | {wb / wa:.4f} | {ca:.3f} | {cb:.3f} | {cb / ca:.4f} | {ld:.1f} |")
        mw = statistics.median(r[1] / r[0] for r in rows)
        mc = statistics.median(r[3] / r[2] for r in rows)
        lines.append(f"\nmedian B/A: steady wall {mw:.4f}, cpu {mc:.4f}\n")
    text = "\n".join(lines) + "\n"
    print(text)
    if a.out:
        with open(a.out, "a") as f:
            f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
