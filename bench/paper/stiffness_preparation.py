#!/usr/bin/env python3
"""The paper's preparations (examples/paper, stages 0-2) at several contact stiffness levels and seeds.

    /usr/bin/python3 bench/paper/stiffness_preparation.py [--build build] [--out out/stiffness_preparation]
        [--count 1000] [--kappa 1e2,1e3,1e4 | --young 412e6,4.12e9] [--seeds 1,2,3,4]
        [--dense-friction 4] [--loose-friction 89]      # compaction friction(s) in degrees, comma separated
        [--set KEY=VALUE ... --variant NAME] [--jobs 1]

Each run is munsat-run on examples/paper/dense.toml or loose.toml with stage.3 (wet) and stage.4
(strain path) skipped, particles.count = --count, stage.0.seed, stage.1.friction_deg and
material.young = E = 2 kappa p (k_n = 2 E R1 R2/(R1 + R2) = E R for equal radii, so
kappa = k_n/(p d) = E/(2 p); p = 20.6 kPa dense, 17.3 kPa loose), or E itself with --young.
Nothing else of the scenes changes (their damping, max_rate, gain, tolerances, the gas at 0.85)
unless --set overrides a key: a numerical check (a halved time step, a slower servo, a stricter
stopping rule) is a --set with its own --variant name, so its runs sit beside the scene's own
("scene") in the tables. The time step follows the stiffness (dt ~ sqrt(m/k_n)), so the steps
grow as sqrt(kappa). One thread per run, --jobs runs at a time, each its own folder; a finished
run (result.json present) is skipped when the set is started again.
Every packing is also counted by bench/yade/count_rules.py (touching, Thornton, within F).
Prints one line per run and writes OUT/results.json (all runs) for --table.

    /usr/bin/python3 bench/paper/stiffness_preparation.py --table OUT/results.json   # markdown tables
"""
import argparse
import concurrent.futures
import csv
import json
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
P = {"dense": 20.6e3, "loose": 17.3e3}
TARGET = {"dense": 0.370, "loose": 0.436}  # Table 1 porosities
sys.path.insert(0, os.path.join(ROOT, "bench", "yade"))
import count_rules  # noqa: E402


def floats(s, option, positive=False):
    """A comma-separated list of numbers, or exit naming the option, the value and what is allowed."""
    try:
        vals = [float(v) for v in s.split(",") if v]
    except ValueError:
        sys.exit(f"{option} {s!r}: a comma-separated list of numbers")
    if not vals or (positive and not all(v > 0 for v in vals)):
        sys.exit(f"{option} {s!r}: one or more numbers" + (" > 0" if positive else ""))
    return vals


def one_run(a, packing, kappa, seed, fric):
    name = f"{packing}_k{kappa:g}_s{seed}_f{fric:g}" + ("" if a.variant == "scene" else f"_{a.variant}")
    d = os.path.join(a.out, name)
    res_path = os.path.join(d, "result.json")
    if os.path.exists(res_path):
        with open(res_path) as f:
            return json.load(f)
    os.makedirs(d, exist_ok=True)
    E = 2.0 * kappa * P[packing]
    pack = os.path.join(d, "packing.txt")
    cmd = [a.munsat_run, os.path.join(ROOT, "examples", "paper", packing + ".toml"), "--threads", "1",
           "--set", f'output.dir="{d}"', "--set", f"particles.count={a.count}",
           "--set", "stage.3.skip=true", "--set", "stage.4.skip=true",
           "--set", f"material.young={E!r}", "--set", f"stage.0.seed={seed}",
           "--set", f"stage.1.friction_deg={fric!r}", "--set", "output.checkpoint_every=0",
           "--set", "output.progress_interval=0", "--export-packing", pack]
    for kv in a.set:
        cmd += ["--set", kv]
    t0 = time.time()
    with open(os.path.join(d, "log.txt"), "w") as log:
        log.write("$ " + " ".join(cmd) + "\n")
        log.flush()
        rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT,
                            env=dict(os.environ, OMP_WAIT_POLICY="passive")).returncode
    wall = time.time() - t0
    if rc != 0:
        sys.exit(f"{name}: munsat-run exited with {rc}; see {d}/log.txt")
    with open(os.path.join(d, "timeseries.csv")) as f:
        rows = list(csv.DictReader(f))
    last = rows[-1]
    stage1_end = [r for r in rows if r["stage"] == "1"][-1]
    rules = count_rules.rules(pack)
    res = dict(name=name, packing=packing, kappa=kappa, E_Pa=E, seed=seed, friction_deg=fric, variant=a.variant,
               settings=list(a.set), wall_s=wall,
               steps=int(last["step"]), dt_s=float(last["dt_s"]), p_cont_Pa=float(last["p_cont_Pa"]),
               porosity=float(last["porosity"]), coordination=float(last["coordination"]),
               coordination_mech=float(last["coordination_mech"]), n_rattlers=int(float(last["n_rattlers"])),
               porosity_after_compaction=float(stage1_end["porosity"]),
               z_thornton=rules["thornton"], z_within_1_01=rules["within_1.01"], z_within_1_001=rules["within_1.001"],
               overlap_mean=rules["overlap_mean"], command=cmd)
    with open(res_path, "w") as f:
        json.dump(res, f, indent=1)
    return res


def ms(vals, fmt):
    if len(vals) == 1:
        return format(vals[0], fmt)
    return f"{format(statistics.mean(vals), fmt)} +- {format(statistics.stdev(vals), fmt)}"


def table(path):
    with open(path) as f:
        runs = json.load(f)["runs"]
    groups = {}
    for r in runs:
        groups.setdefault((r["packing"], r["kappa"], r["friction_deg"], r.get("variant", "scene")), []).append(r)
    variants = {}
    for r in runs:
        variants.setdefault(r.get("variant", "scene"), r.get("settings", []))
    for v, kvs in sorted(variants.items()):
        print(f"- variant `{v}`: " + (", ".join(f"`--set {kv}`" for kv in kvs) if kvs else "the scene as committed"))
    print()
    print("| packing | kappa | E (MPa) | compaction friction | variant | seeds | porosity | coordination | coordination_mech "
          "| Thornton | within 1.01 | overlap/d | dt (ns) | steps | wall (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (packing, kappa, fric, variant), rs in sorted(groups.items()):
        rs.sort(key=lambda r: r["seed"])
        g = lambda k: [r[k] for r in rs]  # noqa: E731
        print(f"| {packing} | {kappa:.4g} | {rs[0]['E_Pa'] / 1e6:.4g} | {fric:g} | {variant} | {','.join(str(s) for s in g('seed'))} "
              f"| {ms(g('porosity'), '.4f')} | {ms(g('coordination'), '.3f')} | {ms(g('coordination_mech'), '.3f')} "
              f"| {ms(g('z_thornton'), '.3f')} | {ms(g('z_within_1_01'), '.3f')} | {statistics.mean(g('overlap_mean')):.2e} "
              f"| {rs[0]['dt_s'] * 1e9:.1f} | {ms(g('steps'), '.0f')} | {ms(g('wall_s'), '.1f')} |")
    print()
    print("| run | porosity | coordination | coordination_mech | within 1.01 | rattlers | steps | wall (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for r in sorted(runs, key=lambda r: (r["packing"], r["kappa"], r["friction_deg"], r.get("variant", "scene"), r["seed"])):
        print(f"| {r['name']} | {r['porosity']:.4f} | {r['coordination']:.3f} | {r['coordination_mech']:.3f} "
              f"| {r['z_within_1_01']:.3f} | {r['n_rattlers']} | {r['steps']} | {r['wall_s']:.1f} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "stiffness_preparation"))
    ap.add_argument("--count", type=int, default=1000)
    ap.add_argument("--kappa", help="k_n/(p d) levels (E = 2 kappa p; default 1e2,1e3,1e4)")
    ap.add_argument("--young", help="E levels in Pa instead of --kappa (kappa = E/(2 p))")
    ap.add_argument("--seeds", default="1,2,3,4")
    ap.add_argument("--dense-friction", default="4")
    ap.add_argument("--loose-friction", default="89")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a scene key in every run (repeatable); needs --variant")
    ap.add_argument("--variant", default="scene", help="name of the --set variant (run names and tables)")
    ap.add_argument("--jobs", type=int, default=1, help="runs at a time (one thread each)")
    ap.add_argument("--packings", default="dense,loose")
    ap.add_argument("--table", help="print the markdown tables of a results.json and exit")
    a = ap.parse_args()
    if a.table:
        table(a.table)
        return
    if a.set and a.variant == "scene":
        sys.exit("--set needs --variant NAME (the name its runs carry in the tables)")
    if not a.variant.replace("_", "").replace("-", "").isalnum():
        sys.exit(f"--variant {a.variant!r}: letters, digits, '_' and '-' only")
    if a.young and a.kappa:
        sys.exit("--young and --kappa: give the stiffness levels one way")
    if a.jobs < 1:
        sys.exit(f"--jobs {a.jobs}: at least 1")
    a.munsat_run = os.path.join(a.build, "runtime", "munsat-run")
    if not os.access(a.munsat_run, os.X_OK):
        sys.exit(f"{a.munsat_run} not found: build the munsat-run target first")
    a.out = os.path.abspath(a.out)
    os.makedirs(a.out, exist_ok=True)
    res_file = os.path.join(a.out, "results.json")
    runs = []
    if os.path.exists(res_file):
        with open(res_file) as f:
            runs = json.load(f)["runs"]
    fr = {"dense": floats(a.dense_friction, "--dense-friction"), "loose": floats(a.loose_friction, "--loose-friction")}
    todo = []
    for packing in a.packings.split(","):
        kappas = ([E / (2.0 * P[packing]) for E in floats(a.young, "--young", positive=True)] if a.young
                  else floats(a.kappa or "1e2,1e3,1e4", "--kappa", positive=True))
        for kappa in kappas:
            for fric in fr[packing]:
                for seed in [int(s) for s in a.seeds.split(",")]:
                    todo.append((packing, kappa, seed, fric))
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        for r in pool.map(lambda t: one_run(a, *t), todo):
            runs = [x for x in runs if x["name"] != r["name"]] + [r]
            print(f"{r['name']:<36s} porosity {r['porosity']:.4f} (target {TARGET[r['packing']]}) "
                  f"Z {r['coordination']:.3f} Z_mech {r['coordination_mech']:.3f} within 1.01 {r['z_within_1_01']:.3f} "
                  f"steps {r['steps']} wall {r['wall_s']:.1f} s", flush=True)
            tmp = res_file + ".tmp"
            with open(tmp, "w") as f:
                json.dump(dict(runs=runs), f, indent=1)
            os.replace(tmp, res_file)


if __name__ == "__main__":
    main()
