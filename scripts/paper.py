#!/usr/bin/env python3
"""Reproduce the paper's section 4 (Table 1, Figs. 2-6) with munsat-run: every run, then the plots.

    /usr/bin/python3 scripts/paper.py            # full set: 4000 spheres per sample, seeds 1-4
    /usr/bin/python3 scripts/paper.py --quick    # 1000 spheres, seed 1
    /usr/bin/python3 scripts/paper.py --smoke    # 300 spheres, short paths (CI)
    /usr/bin/python3 scripts/paper.py --quick --seeds 1,2,3,4 --rate-check --set material.young=41.2e6

Runs (scenes examples/paper/dense.toml and loose.toml; parameters and reasons in
examples/paper/README.md), per seed: 2 packings (dense, loose) x 2 states (dry, wet twin of the
same packing) x 4 strain paths of Eq. 6 (R = 0, 0.2, 1, 5), and a conventional triaxial test on
each dry packing (the Mohr-Coulomb lines). --rate-check repeats the first seed's 16 paths at half
the strain rate.

Each sample is prepared once per state: a preparation run stops (munsat-run --stop-in-stage) in
the scene's stage 2 (dry) or 3 (wet), and every test of that sample resumes a copy of its
checkpoint and time series with its own stage 4 / 5, byte for byte the run it would be alone.
The dry and wet preparations of a packing are the same up to the wet stage.

Every run is a directory OUT/seedS/NAME with munsat-run's timeseries.csv, its log and a
done.json once it has finished; an interrupted set continues where it stopped (finished runs
are skipped, a run with a checkpoint resumes from it). Runs go --jobs at a time, one thread
each. At the end scripts/plot_paper.py writes table1.md, summary.json and the figures.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# size of each set: spheres per sample, seeds (one sample of each packing per seed), ||eps||
# target of the paths, base strain rate (1/s), triaxial eps1 target per packing (the dense test
# past its peak, the loose one far enough to settle at its critical state)
SETS = {
    "full": dict(count=4000, seeds=(1, 2, 3, 4), target=0.10, rate=20.0, triaxial_eps1=dict(dense=0.25, loose=0.40)),
    "quick": dict(count=1000, seeds=(1,), target=0.10, rate=20.0, triaxial_eps1=dict(dense=0.25, loose=0.40)),
    "smoke": dict(count=300, seeds=(1,), target=0.01, rate=20.0, triaxial_eps1=dict(dense=0.03, loose=0.03)),
}
PACKINGS = {"dense": 20.6e3, "loose": 17.3e3}  # Table 1: dry p (Pa)
PATHS_R = (0.0, 0.2, 1.0, 5.0)
# The scene's stage in which a preparation stops and its tests branch off (the [[stage]] index):
# dry in the stabilisation (stage 2), wet in the wet stage (3); the tests differ from stage 4 on.
BRANCH_STAGE = {"dry": 2, "wet": 3}


def run_list(kind, packings=tuple(PACKINGS), seeds=None, rate_check=False):
    """The preparations and the tests branched from them, per seed: each test names its prep."""
    cfg = SETS[kind]
    preps, tests = [], []
    for seed in seeds or cfg["seeds"]:
        sd = f"seed{seed}"
        for packing in packings:
            scene = os.path.join(ROOT, "examples", "paper", packing + ".toml")
            for state in ("dry", "wet"):
                prep = f"{sd}/{packing}_{state}_prep"
                sets = [f"stage.0.seed={seed}"] + (["stage.3.skip=true"] if state == "dry" else [])
                preps.append(dict(name=prep, scene=scene, sets=sets, packing=packing, state=state, R=None,
                                  rate=None, kind="prep", seed=seed, stop_in_stage=BRANCH_STAGE[state]))
                rates = [(cfg["rate"], "")] + ([(cfg["rate"] / 2, "_half_rate")] if rate_check and seed == (seeds or cfg["seeds"])[0] else [])
                for rate, suffix in rates:
                    for R in PATHS_R:
                        sets = [f"stage.4.R={R!r}", f"stage.4.rate={rate!r}", f"stage.4.target={cfg['target']!r}"]
                        tests.append(dict(name=f"{sd}/{packing}_{state}_R{R:g}{suffix}", prep=prep, sets=sets,
                                          packing=packing, state=state, R=R, rate=rate, kind="path", seed=seed))
                if state == "dry":
                    sets = ["stage.4.skip=true", "stage.5.skip=false", f"stage.5.rate={cfg['rate']!r}",
                            f"stage.5.lateral_stress={PACKINGS[packing]!r}", f"stage.5.target_eps1={cfg['triaxial_eps1'][packing]!r}"]
                    tests.append(dict(name=f"{sd}/{packing}_dry_triaxial", prep=prep, sets=sets, packing=packing,
                                      state="dry", R=None, rate=cfg["rate"], kind="triaxial", seed=seed))
    return preps, tests


def ensure_table(args):
    if os.path.exists(args.table):
        return
    print(f"paper: generating the capillary table {args.table} (tables/water_glass.toml)", flush=True)
    os.makedirs(os.path.dirname(os.path.abspath(args.table)), exist_ok=True)
    subprocess.run([args.tablegen, "generate", "--spec", os.path.join(ROOT, "tables", "water_glass.toml"),
                    "--out", args.table], check=True)


def execute(run, args, count):
    """A preparation (stopped with --stop-in-stage, its checkpoint the branch point) or a test: a
    copy of its preparation's checkpoint and time series, resumed with the test's own stages. Every
    run works in its own folder (output.dir = "."), so the copies write there."""
    d = os.path.join(args.out, run["name"])
    done = os.path.join(d, "done.json")
    if os.path.exists(done):
        return run, "skipped (done)", 0.0
    os.makedirs(d, exist_ok=True)
    ckpt = os.path.join(d, "checkpoint.bin")
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    if os.path.exists(ckpt):  # its own checkpoint: the run was interrupted
        cmd = [args.munsat_run, "--resume", "checkpoint.bin", "--threads", "1"]
        if run["kind"] == "prep":
            cmd += ["--stop-in-stage", str(run["stop_in_stage"])]
        how = "resumed"
    elif run["kind"] == "prep":
        cmd = [args.munsat_run, run["scene"], "--threads", "1", "--stop-in-stage", str(run["stop_in_stage"]),
               "--set", 'output.dir="."', "--set", f'material.table="{os.path.abspath(args.table)}"',
               "--set", f"particles.count={count}", "--set", "output.progress_interval=30.0"]
        for s in run["sets"] + args.set:
            cmd += ["--set", s]
        how = "prepared"
    else:
        src = os.path.join(args.out, run["prep"])
        for f in ("timeseries.csv", "checkpoint.bin"):
            shutil.copyfile(os.path.join(src, f), os.path.join(d, f + ".tmp"))
            os.replace(os.path.join(d, f + ".tmp"), os.path.join(d, "branch.bin" if f == "checkpoint.bin" else f))
        cmd = [args.munsat_run, "--resume", "branch.bin", "--threads", "1"]
        for s in run["sets"]:
            cmd += ["--set", s]
        how = "branched"
    t0 = time.time()
    with open(os.path.join(d, "log.txt"), "a") as log:
        log.write("$ " + " ".join(cmd) + "\n")
        log.flush()
        rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, cwd=d).returncode
    wall = time.time() - t0
    if rc != 0:
        raise RuntimeError(f"{run['name']}: munsat-run exited with {rc}; see {os.path.join(d, 'log.txt')}")
    if run["kind"] != "prep" and os.path.exists(os.path.join(d, "branch.bin")):
        os.remove(os.path.join(d, "branch.bin"))
    info = {k: run.get(k) for k in ("packing", "state", "R", "rate", "kind", "seed", "prep")}
    info["name"] = os.path.basename(run["name"])  # within its seed's folder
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
    ap.add_argument("--seeds", help="comma-separated generation seeds, one sample of each packing per seed "
                                    "(default: 1,2,3,4 for the full set, 1 otherwise)")
    ap.add_argument("--rate-check", action="store_true",
                    help="also run the first seed's 16 paths at half the strain rate (rate_check.png)")
    ap.add_argument("--tests", metavar="NAME[,NAME...]",
                    help="only these tests of each seed (e.g. loose_dry_triaxial,loose_wet_R1) and the preparations "
                         "they branch from: a partial set, not plotted (compare it with bench/paper/stiffness_paths.py)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a scene setting for every run, after the run's own (munsat-run --set; repeatable), "
                         "e.g. material.young=35e6 or stage.0.seed=2")
    args = ap.parse_args()
    kind = "quick" if args.quick else "smoke" if args.smoke else "full"
    args.out = os.path.abspath(args.out or os.path.join(ROOT, "out", "paper" if kind == "full" else f"paper_{kind}"))
    args.results = os.path.abspath(args.results or os.path.join(args.out, "results"))
    args.build = os.path.abspath(args.build)  # the runs work in their own folders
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
    seeds = SETS[kind]["seeds"]
    if args.seeds:
        try:
            seeds = tuple(int(x) for x in args.seeds.split(",") if x)
        except ValueError:
            sys.exit(f"paper: --seeds {args.seeds}: comma-separated integers >= 0, e.g. 1,2,3,4")
        if not seeds or min(seeds) < 0 or len(set(seeds)) != len(seeds):
            sys.exit(f"paper: --seeds {args.seeds}: distinct integers >= 0, e.g. 1,2,3,4")
    preps, tests = run_list(kind, packings, seeds, args.rate_check)
    if args.tests is not None:
        wanted = [x for x in args.tests.split(",") if x]
        names = sorted({os.path.basename(t["name"]) for t in tests})
        unknown = [x for x in wanted if x not in names]
        if not wanted or unknown:
            sys.exit(f"paper: --tests {args.tests!r}: " + (f"{', '.join(unknown)}: not a test of this set" if unknown
                                                          else "name at least one test") + f"; allowed: {', '.join(names)}")
        tests = [t for t in tests if os.path.basename(t["name"]) in wanted]
        preps = [p for p in preps if any(t["prep"] == p["name"] for t in tests)]
    ensure_table(args)
    count = SETS[kind]["count"]
    total = len(preps) + len(tests)
    os.makedirs(args.out, exist_ok=True)
    print(f"paper: {kind} set, seeds {','.join(map(str, seeds))}: {len(preps)} preparations and {len(tests)} tests "
          f"branched from them, {count} spheres, {args.jobs} at a time, in {args.out}", flush=True)
    t0 = time.time()
    finished, cpu = 0, 0.0
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        pending = {pool.submit(execute, r, args, count) for r in preps}
        while pending:
            done_now, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done_now:
                run, how, wall = fut.result()
                if run["kind"] == "prep":  # its tests can start
                    pending |= {pool.submit(execute, t, args, count) for t in tests if t["prep"] == run["name"]}
                finished += 1
                cpu += wall
                el = time.time() - t0
                left = total - finished
                print(f"[{finished:2d}/{total}] {run['name']:<28s} {how:<15s} {wall:7.1f} s   elapsed {el:6.0f} s"
                      + (f"   ETA {el / finished * left:5.0f} s" if left and how != "skipped (done)" else ""),
                      flush=True)
    wall = time.time() - t0
    record = dict(kind=kind, runs=len(tests), preparations=len(preps), seeds=list(seeds), particles=count, jobs=args.jobs,
                  sets=args.set, wall_s=wall, run_wall_sum_s=cpu,
                  started=time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime(t0)) + " UTC")
    if args.tests is not None:
        record["tests"] = args.tests
    with open(os.path.join(args.out, "set.json"), "w") as f:
        json.dump(record, f, indent=1)
    print(f"paper: all {total} runs done, wall {wall:.0f} s (sum over runs {cpu:.0f} s)", flush=True)
    if args.tests is not None:
        print("paper: a partial set (--tests): not plotted", flush=True)
        return
    cmd = [sys.executable, os.path.join(ROOT, "scripts", "plot_paper.py"), args.out, args.results]
    if args.no_plots:
        cmd.append("--no-plots")
    subprocess.run(cmd, check=True)


if __name__ == "__main__":
    main()
