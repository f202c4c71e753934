#!/usr/bin/env python3
"""Reproduce the paper's section 4 (Table 1, Figs. 2-6) with munsat-run: every run, then the plots.

    /usr/bin/python3 scripts/paper.py            # full set: 4000 spheres per sample, 32 paths + 2 triaxials
    /usr/bin/python3 scripts/paper.py --quick    # 1000 spheres, the 16 paths of the figures + 2 triaxials
    /usr/bin/python3 scripts/paper.py --smoke    # 300 spheres, short paths (CI)

Runs (scenes examples/paper/dense.toml and loose.toml; parameters and reasons in
examples/paper/README.md): 2 packings (dense, loose) x 2 states (dry, wet twin of the same
packing) x 4 strain paths of Eq. 6 (R = 0, 0.2, 1, 5) at the base strain rate; the full set
repeats the 16 paths at half the rate (the inertial-number check: 32 runs), and runs a
conventional triaxial test on each dry packing (the Mohr-Coulomb lines).

Every run is a directory under --out with munsat-run's timeseries.csv, its log and a
done.json once it has finished; an interrupted set continues where it stopped (finished runs
are skipped, a run with a checkpoint resumes from it). Runs go --jobs at a time, one thread
each. At the end scripts/plot_paper.py writes table1.md, summary.json and the figures.
"""
import argparse
import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor, as_completed

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# size of each set: spheres per sample, ||eps|| target of the paths, strain rates (1/s),
# triaxial eps1 target, lateral stress factors (x the dry packing's p)
SETS = {
    "full": dict(count=4000, target=0.10, rates=(5.0, 2.5), triaxial_eps1=0.15),
    "quick": dict(count=1000, target=0.10, rates=(5.0,), triaxial_eps1=0.15),
    "smoke": dict(count=300, target=0.01, rates=(5.0,), triaxial_eps1=0.03),
}
PACKINGS = {"dense": 20.6e3, "loose": 17.3e3}  # Table 1: dry p (Pa)
PATHS_R = (0.0, 0.2, 1.0, 5.0)
# The dilatant R = 0.2 path unloads the packings to p_cont ~ 1 kPa: it runs at 0.3 x the base rate
# so that the inertial number stays below 1e-4 there too (plot_paper.py reports the largest one).
RATE_FACTOR = {0.2: 0.3}


def run_list(kind, packings=tuple(PACKINGS)):
    cfg = SETS[kind]
    runs = []
    for packing in packings:
        scene = os.path.join(ROOT, "examples", "paper", packing + ".toml")
        for k, rate in enumerate(cfg["rates"]):
            for state in ("dry", "wet"):
                for R in PATHS_R:
                    rate_R = rate * RATE_FACTOR.get(R, 1.0)
                    name = f"{packing}_{state}_R{R:g}" + ("" if k == 0 else "_half_rate")
                    sets = [f"stage.4.R={R!r}", f"stage.4.rate={rate_R!r}", f"stage.4.target={cfg['target']!r}"]
                    if state == "dry":
                        sets.append("stage.3.skip=true")
                    runs.append(dict(name=name, scene=scene, sets=sets, packing=packing, state=state, R=R,
                                     rate=rate_R, kind="path"))
        sets = ["stage.3.skip=true", "stage.4.skip=true", "stage.5.skip=false",
                f"stage.5.lateral_stress={PACKINGS[packing]!r}", f"stage.5.target_eps1={cfg['triaxial_eps1']!r}"]
        runs.append(dict(name=f"{packing}_dry_triaxial", scene=scene, sets=sets, packing=packing, state="dry",
                         R=None, rate=5.0, kind="triaxial"))
    return runs


def ensure_table(args):
    if os.path.exists(args.table):
        return
    print(f"paper: generating the capillary table {args.table} (tables/water_glass.toml)", flush=True)
    os.makedirs(os.path.dirname(os.path.abspath(args.table)), exist_ok=True)
    subprocess.run([args.tablegen, "generate", "--spec", os.path.join(ROOT, "tables", "water_glass.toml"),
                    "--out", args.table], check=True)


def execute(run, args, count):
    d = os.path.join(args.out, run["name"])
    done = os.path.join(d, "done.json")
    if os.path.exists(done):
        return run, "skipped (done)", 0.0
    os.makedirs(d, exist_ok=True)
    ckpt = os.path.join(d, "checkpoint.bin")
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    if os.path.exists(ckpt):
        cmd = [args.munsat_run, "--resume", ckpt, "--threads", "1"]
        how = "resumed"
    else:
        cmd = [args.munsat_run, run["scene"], "--threads", "1",
               "--set", f'output.dir="{d}"', "--set", f'material.table="{os.path.abspath(args.table)}"',
               "--set", f"particles.count={count}", "--set", "output.progress_interval=30.0"]
        for s in run["sets"] + args.set:
            cmd += ["--set", s]
        how = "ran"
    t0 = time.time()
    with open(os.path.join(d, "log.txt"), "a") as log:
        log.write("$ " + " ".join(cmd) + "\n")
        log.flush()
        rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, env=env).returncode
    wall = time.time() - t0
    if rc != 0:
        raise RuntimeError(f"{run['name']}: munsat-run exited with {rc}; see {os.path.join(d, 'log.txt')}")
    info = {k: run[k] for k in ("name", "packing", "state", "R", "rate", "kind")}
    info.update(wall_s=wall, command=cmd, particles=count)
    tmp = done + ".tmp"
    with open(tmp, "w") as f:
        json.dump(info, f, indent=1)
    os.replace(tmp, done)
    return run, how, wall


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--quick", action="store_true", help="1000 spheres, the figures' 16 paths (a few minutes)")
    g.add_argument("--smoke", action="store_true", help="300 spheres, short paths (CI)")
    ap.add_argument("--out", help="run directory (default out/paper, out/paper_quick, out/paper_smoke)")
    ap.add_argument("--results", help="where table1.md, summary.json and the figures go (default OUT/results)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="runs at a time (one thread each)")
    ap.add_argument("--build", default=os.environ.get("MUNSAT_BUILD_DIR", os.path.join(ROOT, "build")))
    ap.add_argument("--table", default=os.path.join(ROOT, "out", "water_glass.h5"))
    ap.add_argument("--no-plots", action="store_true", help="table1.md and summary.json only")
    ap.add_argument("--packings", default=",".join(PACKINGS),
                    help="comma-separated: the samples to run (default: dense,loose)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a scene setting for every run, after the run's own (munsat-run --set; repeatable), "
                         "e.g. material.young=35e6 or stage.0.seed=2")
    args = ap.parse_args()
    kind = "quick" if args.quick else "smoke" if args.smoke else "full"
    args.out = os.path.abspath(args.out or os.path.join(ROOT, "out", "paper" if kind == "full" else f"paper_{kind}"))
    args.results = os.path.abspath(args.results or os.path.join(args.out, "results"))
    args.munsat_run = os.path.join(args.build, "runtime", "munsat-run")
    args.tablegen = os.path.join(args.build, "tablegen", "munsat-tablegen")
    for exe in (args.munsat_run, args.tablegen):
        if not os.access(exe, os.X_OK):
            sys.exit(f"paper: {exe} not found: build first (bash scripts/build.sh) or pass --build DIR")
    if args.jobs < 1:
        sys.exit(f"paper: --jobs {args.jobs}: must be >= 1")
    packings = tuple(x for x in args.packings.split(",") if x)
    if not packings:
        sys.exit(f"paper: --packings {args.packings!r}: name at least one of {', '.join(PACKINGS)}")
    for x in packings:
        if x not in PACKINGS:
            sys.exit(f"paper: --packings {args.packings}: {x!r} is not one of {', '.join(PACKINGS)}")
    ensure_table(args)
    runs = run_list(kind, packings)
    count = SETS[kind]["count"]
    os.makedirs(args.out, exist_ok=True)
    print(f"paper: {kind} set, {len(runs)} runs of {count} spheres, {args.jobs} at a time, in {args.out}", flush=True)
    t0 = time.time()
    finished, cpu = 0, 0.0
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futs = [pool.submit(execute, r, args, count) for r in runs]
        for fut in as_completed(futs):
            run, how, wall = fut.result()
            finished += 1
            cpu += wall
            el = time.time() - t0
            left = len(runs) - finished
            eta = el / finished * left if how != "skipped (done)" else 0.0
            print(f"[{finished:2d}/{len(runs)}] {run['name']:<24s} {how:<15s} {wall:7.1f} s   elapsed {el:6.0f} s"
                  + (f"   ETA {eta:5.0f} s" if left else ""), flush=True)
    wall = time.time() - t0
    with open(os.path.join(args.out, "set.json"), "w") as f:
        json.dump(dict(kind=kind, runs=len(runs), particles=count, jobs=args.jobs, sets=args.set, wall_s=wall,
                       run_wall_sum_s=cpu,
                       started=time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime(t0)) + " UTC"), f, indent=1)
    print(f"paper: all {len(runs)} runs done, wall {wall:.0f} s (sum over runs {cpu:.0f} s)", flush=True)
    cmd = [sys.executable, os.path.join(ROOT, "scripts", "plot_paper.py"), args.out, args.results]
    if args.no_plots:
        cmd.append("--no-plots")
    subprocess.run(cmd, check=True)


if __name__ == "__main__":
    main()
