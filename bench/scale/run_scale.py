#!/usr/bin/env python3
"""Scaling benchmark: ns per contact-step of munsat-run from 10^3 to 10^6 spheres, dry and wet (u* = 20),
at 1 and 2 threads, with the 2-thread speed-up and the peak memory per sphere.

Scene: the DEM benchmark shear (bench/dem/shear.toml, dry; bench/wet/shear_wet.toml, wet: bridges at every
contact at u* = 20 at the mean radius) on dense packings: the 1,000- and 10,000-sphere packings of
bench/dem/prepare.toml (particles.count = 1000 / 10000), and the 10,000 one tiled k x k x k
(bench/scale/tile_packing.py: 80,000, 270,000, 640,000 and 1,250,000 spheres). Every run's timing is
munsat-run's "steady wall" (the strain_path stage's --steps steps after 20 warm-up steps, the same
count at every size, without the stage-end measurement: wet, that one evaluates Eq. 4 over every
bridge); ns per contact-step = wall / (steps x touching pairs at the end); memory =
peak resident set (/usr/bin/time %M) / spheres. The thread count is fixed (MUNSAT_THREADS_FIXED=1:
no switch to one thread on a busy machine). The runs go in rounds: each round runs every size,
state and thread count once, in turn; the best of the rounds is kept. Paths may be relative to the directory the script is started from.

Usage: python3 bench/scale/run_scale.py --munsat build/runtime/munsat-run --packing10k P10K --packing1k P1K
         --table out/water_glass.h5 [--tiles 1,2,3,4,5] [--rounds 2] [--work DIR]
Results: bench/results/scaling.md, scaling.csv and scaling.png (python3-matplotlib).
"""
import argparse
import csv
import os
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
GAMMA = 0.073


def run(cmd, cwd, env):
    full = dict(os.environ)
    for k in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT", "MUNSAT_RUN_OMP_SPIN"):
        full.pop(k, None)  # munsat-run's default wait (what a user gets)
    full.update(env)
    print("$ (cd %s && %s %s)" % (cwd, " ".join(f"{k}={v}" for k, v in env.items()), " ".join(cmd)), flush=True)
    p = subprocess.run(["/usr/bin/time", "-f", "maxrss_kb %M"] + cmd, cwd=cwd, env=full, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        print(p.stdout[-3000:])
        raise SystemExit(f"command failed with status {p.returncode}")
    return p.stdout


def parse(out):
    m = re.search(r"strain_path: done at step \d+.*?(\d+) contacts; steady wall ([0-9.eE+-]+) s for the last (\d+) steps",
                  out)
    rss = re.search(r"maxrss_kb (\d+)", out)
    if not m or not rss:
        raise SystemExit("cannot parse munsat-run's output:\n" + out[-2000:])
    return {"contacts": int(m.group(1)), "wall_s": float(m.group(2)), "steps": int(m.group(3)),
            "rss_kb": int(rss.group(1))}


def read_packing(path):
    n, rsum = 0, 0.0
    with open(path) as f:
        head = 0
        for line in f:
            if not line.strip() or line.startswith("#"):
                continue
            if head == 0:
                head = 1
                continue
            rsum += float(line.split()[3])
            n += 1
    return n, rsum / n


def draw_chart(rows, states, threads, chart, title):
    """ns per contact-step and the 2-thread speed-up against the sphere count; None without matplotlib."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("no matplotlib: no chart (use /usr/bin/python3 with python3-matplotlib)")
        return None
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for state in states:
        for t in threads:
            pts = [(r["spheres"], r["ns_per_contact_step"]) for r in rows if r["state"] == state and r["threads"] == t]
            ax[0].plot(*zip(*pts), marker="o", label=f"{state}, {t} thread(s)")
        pts = [(r["spheres"], r["speedup"]) for r in rows if r["state"] == state and "speedup" in r]
        if pts:
            ax[1].plot(*zip(*pts), marker="o", label=state)
    ax[0].set_xscale("log"); ax[0].set_xlabel("spheres"); ax[0].set_ylabel("ns per contact-step (best round)")
    ax[0].set_ylim(bottom=0); ax[0].legend(); ax[0].grid(alpha=0.3)
    ax[1].set_xscale("log"); ax[1].set_xlabel("spheres"); ax[1].set_ylabel("speed-up 2 / 1 threads")
    ax[1].axhline(1.75, color="grey", ls="--", lw=0.8); ax[1].set_ylim(bottom=0); ax[1].legend(); ax[1].grid(alpha=0.3)
    fig.suptitle(f"munsat-run, dense packings sheared (R = 1), {title}")
    fig.tight_layout()
    fig.savefig(chart, dpi=110)
    return chart


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--munsat")
    ap.add_argument("--packing10k", help="bench/dem/prepare.toml's packing (--export-packing)")
    ap.add_argument("--packing1k", default="", help="the same with particles.count = 1000 (optional)")
    ap.add_argument("--table", help="capillary table (munsat-tablegen generate, tables/water_glass.toml)")
    ap.add_argument("--tiles", default="1,2,3,4,5")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--states", default="dry,wet")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--steps", type=int, default=200, help="timed steps of every run (the same for every size: the "
                    "packings relax, so the contact count depends on the step)")
    ap.add_argument("--ustar", type=float, default=20.0)
    ap.add_argument("--work", default="/tmp/munsat_scale")
    ap.add_argument("--results", default=os.path.join(ROOT, "bench", "results"))
    ap.add_argument("--chart-only", action="store_true",
                    help="draw RESULTS/scaling.png from RESULTS/scaling.csv of an earlier run (no runs)")
    ap.add_argument("--chart-title", default="from scaling.csv", help="with --chart-only: the chart's title")
    a = ap.parse_args()
    if a.chart_only:
        with open(os.path.join(a.results, "scaling.csv")) as f:
            rows = []
            for r in csv.DictReader(f):
                row = {"spheres": int(r["spheres"]), "state": r["state"], "threads": int(r["threads"]),
                       "ns_per_contact_step": float(r["ns_per_contact_step"])}
                if r["speedup"]:
                    row["speedup"] = float(r["speedup"])
                rows.append(row)
        states = sorted({r["state"] for r in rows}, key=["dry", "wet"].index)
        threads = sorted({r["threads"] for r in rows})
        draw_chart(rows, states, threads, os.path.join(a.results, "scaling.png"), a.chart_title)
        return
    missing = [f"--{k}" for k in ("munsat", "packing10k", "table") if not getattr(a, k)]
    if missing:
        ap.error("the following arguments are required: " + ", ".join(missing))
    for key in ("munsat", "packing10k", "table", "work", "results"):
        setattr(a, key, os.path.abspath(getattr(a, key)))
    if a.packing1k:
        a.packing1k = os.path.abspath(a.packing1k)
    os.makedirs(a.work, exist_ok=True)
    command = "python3 bench/scale/run_scale.py " + " ".join(sys.argv[1:])
    load0 = open("/proc/loadavg").read().split()[:3]
    start = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    commit = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=ROOT, stdout=subprocess.PIPE,
                            text=True).stdout.strip()

    packings = []  # (label, path)
    if a.packing1k:
        packings.append(("1k", a.packing1k))
    for k in [int(t) for t in a.tiles.split(",")]:
        path = a.packing10k
        if k > 1:
            path = os.path.join(a.work, f"tile{k}.txt")
            if not os.path.exists(path):
                subprocess.run([sys.executable, os.path.join(HERE, "tile_packing.py"), a.packing10k, path, str(k)],
                               check=True)
        packings.append((f"10k x {k}^3", path))
    info = {path: read_packing(path) for _, path in packings}
    threads = [int(t) for t in a.threads.split(",")]
    states = a.states.split(",")
    results = {}  # (path, state, threads) -> list of runs
    for rnd in range(a.rounds):
        for label, path in packings:
            n, r_mean = info[path]
            steps = a.steps
            for state in states:
                for t in threads:
                    if state == "dry":
                        cmd = [a.munsat, os.path.join(ROOT, "bench", "dem", "shear.toml"), "--threads", str(t),
                               "--set", f'particles.file="{path}"', "--set", f"stage.0.max_steps={steps + 20}"]
                    else:
                        u_c = a.ustar * GAMMA / r_mean
                        cmd = [a.munsat, os.path.join(ROOT, "bench", "wet", "shear_wet.toml"), "--threads", str(t),
                               "--set", f'particles.file="{path}"', "--set", f'material.table="{a.table}"',
                               "--set", f"stage.0.u_c={u_c!r}", "--set", f"stage.1.max_steps={steps + 20}"]
                    r = parse(run(cmd, a.work, {"MUNSAT_THREADS_FIXED": "1"}))
                    r["load"] = open("/proc/loadavg").read().split()[0]
                    results.setdefault((path, state, t), []).append(r)
                    print(f"  round {rnd + 1} {label} {state} {t} thread(s): "
                          f"{1e9 * r['wall_s'] / (r['steps'] * r['contacts']):.2f} ns/contact-step (load {r['load']})",
                          flush=True)
    load1 = open("/proc/loadavg").read().split()[:3]

    rows = []
    for label, path in packings:
        n, _ = info[path]
        for state in states:
            best = {}
            for t in threads:
                runs = results[(path, state, t)]
                b = min(runs, key=lambda r: r["wall_s"] / r["steps"])
                best[t] = b
                rows.append({"spheres": n, "packing": label, "state": state, "threads": t, "steps": b["steps"],
                             "contacts": b["contacts"], "wall_s": b["wall_s"],
                             "ns_per_contact_step": 1e9 * b["wall_s"] / (b["steps"] * b["contacts"]),
                             "all_rounds_ns": " ".join(f"{1e9 * r['wall_s'] / (r['steps'] * r['contacts']):.2f}"
                                                       for r in runs),
                             "bytes_per_sphere": 1024.0 * b["rss_kb"] / n})
            if 1 in best and 2 in best:
                rows[-1]["speedup"] = (best[1]["wall_s"] / best[1]["steps"]) / (best[2]["wall_s"] / best[2]["steps"])
    os.makedirs(a.results, exist_ok=True)
    with open(os.path.join(a.results, "scaling.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["spheres", "packing", "state", "threads", "steps", "contacts", "wall_s",
                                          "ns_per_contact_step", "all_rounds_ns", "bytes_per_sphere", "speedup"])
        w.writeheader()
        for r in rows:
            w.writerow(r)
    chart = draw_chart(rows, states, threads, os.path.join(a.results, "scaling.png"), f"{start}, commit {commit}")
    with open(os.path.join(a.results, "scaling.md"), "w") as f:
        f.write("# Scaling: ns per contact-step from 10^3 to 10^6 spheres, dry and wet\n\n")
        f.write(f"Generated by `{command}` from {start} to {time.strftime('%H:%M UTC', time.gmtime())}, munsat-run "
                f"built from commit {commit}, {os.cpu_count()} cores; load average at the start "
                f"{' '.join(load0)}, at the end {' '.join(load1)} (the machine is shared).\n\n")
        f.write(__doc__.split("Usage:")[0].split("\n", 2)[2].strip() + "\n\n")
        f.write("| spheres | packing | state | threads | steps | contacts | ns per contact-step (best) | all rounds | "
                "speed-up 2/1 | peak memory per sphere (B) |\n|---|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            sp = f"{r['speedup']:.2f}" if "speedup" in r else ""
            f.write(f"| {r['spheres']} | {r['packing']} | {r['state']} | {r['threads']} | {r['steps']} | {r['contacts']} | "
                    f"{r['ns_per_contact_step']:.2f} | {r['all_rounds_ns']} | {sp} | {r['bytes_per_sphere']:.0f} |\n")
        if chart:
            f.write(f"\n![scaling](scaling.png)\n")
    print("wrote", os.path.join(a.results, "scaling.md"))


if __name__ == "__main__":
    main()
