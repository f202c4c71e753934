#!/usr/bin/python3
"""LAMMPS benchmark of pair_style capillary/munsat: the cost of a wet step over the dry step, against
LIGGGHTS's easo/capillary/viscous on the same scene, at 1 and 2 MPI ranks, in one run.

Scene: the bench/dem packing recipe (bench/dem/prepare.toml: radius 12.5 um +- 5 %, dense periodic packing
compacted without friction to 20 kPa) at --count spheres (default 4000), prepared once by munsat-run and
exported; sheared along R = 1 of Eq. 6 at --rate for --steps steps after --warm steps, as bench/dem and
bench/wet do (k_n = E R_mean, E = 1e8 Pa, k_t = k_n/4, friction 30 deg, munsat-run's dt).
  LAMMPS dry      gran/hooke/history (lmp_munsat: Debian's liblammps)
  LAMMPS wet      hybrid/overlay gran/hooke/history + capillary/munsat, u_c = u* gamma / R_mean, u* = 20, theta 0
                  (two passes over the neighbour list)
  LAMMPS wet1     gran/hooke/history/capillary/munsat: the same forces in one pass
  LIGGGHTS dry    bench/dem/run_bench.py's in.shear (hooke/stiffness, tangential history)
  LIGGGHTS wet    the same + cohesion easo/capillary/viscous (bench/wet/run_wet_bench.py's input: the bridge
                  volume of the u* = 20 bridge at contact)
Every configuration runs --repeat times, all of them interleaved in each round; the report gives every round
and the ratios within each round (and of the fastest runs). Wall = LAMMPS's "Loop time" of the timed run.

Usage: /usr/bin/python3 bench/lammps/run_lammps_bench.py [--count 4000] [--steps 1000] [--repeat 3]
         [--ranks 1,2] [--build build] [--table out/water_glass.h5] [--work /tmp/munsat_lammps_bench]
Results: bench/results/lammps_bench.md and lammps_bench.json.
"""
import argparse
import datetime
import json
import math
import os
import re
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "bench", "dem"))
sys.path.insert(0, os.path.join(ROOT, "bench", "wet"))
import run_bench as dem  # noqa: E402  packing reader, LIGGGHTS input, command runner, machine state
import run_wet_bench as wetbench  # noqa: E402  LIGGGHTS wet input

GAMMA = 0.073
MPI_ENV = dict(wetbench.MPI_ENV, OMP_NUM_THREADS="1")


def lammps_timing(out):
    """(wall of the last run, its steps, the Pair and Comm times of its breakdown, the last contact count,
    the CPU share LAMMPS reports for it, %)."""
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps", out)
    if len(loops) < 2:
        raise SystemExit("LAMMPS output without two 'Loop time' lines:\n" + out[-2000:])
    tail = out[out.rfind("Loop time"):]
    sec = {m.group(1): float(m.group(2)) for m in re.finditer(r"^(\w+)\s+\|\s+[0-9.eE+-]+\s+\|\s+([0-9.eE+-]+)", tail, re.M)}
    block = out[:out.rfind("Loop time")]
    rows = re.findall(r"^\s*(\d+)\s+(\d+)\s+([0-9.eE+-]+)\s+([0-9.eE+-]+)\s*$", block, re.M)
    nc = float(rows[-1][3]) / 2 if rows else float("nan")
    cpu = re.findall(r"([0-9.]+)% CPU use", out)
    return float(loops[-1][0]), int(loops[-1][2]), sec.get("Pair"), sec.get("Comm"), nc, float(cpu[-1]) if cpu else None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--count", type=int, default=4000)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--warm", type=int, default=20)
    ap.add_argument("--rate", type=float, default=20.0)
    ap.add_argument("--ustar", type=float, default=20.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--table", default=os.path.join(ROOT, "out", "water_glass.h5"))
    ap.add_argument("--work", default="/tmp/munsat_lammps_bench")
    ap.add_argument("--young", type=float, default=1e8, help="E of k_n = E R_mean (Pa); the packing's own")
    ap.add_argument("--packing", default="", help="a munsat-run --export-packing file to use instead of preparing one "
                    "(e.g. examples/lammps/run.sh's dense wet packing, with --young 3.5e6)")
    ap.add_argument("--skip", default="", help="comma list of liggghts, wet, wet1")
    ap.add_argument("--results", default=os.path.join(ROOT, "bench", "results"))
    ap.add_argument("--report-only", action="store_true", help="rewrite lammps_bench.md from lammps_bench.json")
    a = ap.parse_args()
    if a.report_only:
        with open(os.path.join(a.results, "lammps_bench.json")) as f:
            report(json.load(f), a.results)
        return
    if a.count < 100 or a.steps < 1 or a.repeat < 1:
        raise SystemExit("invalid --count/--steps/--repeat: >= 100, >= 1, >= 1")
    os.makedirs(a.work, exist_ok=True)
    cpu, load0 = dem.machine_state()
    started = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    munsat_run = os.path.join(a.build, "runtime", "munsat-run")
    lmp = os.path.join(a.build, "lammps", "lmp_munsat")
    tablegen = os.path.join(a.build, "tablegen", "munsat-tablegen")
    packing = os.path.abspath(a.packing) if a.packing else os.path.join(a.work, f"packing_{a.count}.txt")
    if not os.path.exists(packing):
        dem.run([munsat_run, os.path.join(ROOT, "bench", "dem", "prepare.toml"), "--set", f"particles.count={a.count}",
                 "--export-packing", packing, "--quiet"], a.work, log=os.path.join(a.work, "prepare.log"))
    H, rows = dem.read_packing(packing)
    n = len(rows)
    r_mean = sum(r[3] for r in rows) / n
    r_min, r_max = min(r[3] for r in rows), max(r[3] for r in rows)
    u_c = a.ustar * GAMMA / r_mean
    rho = 2650.0
    m_min = rho * 4.0 / 3.0 * math.pi * r_min ** 3
    dt = 0.5 * math.sqrt(m_min / (a.young * r_max))  # munsat-run's automatic dt (k_n,max = E r_max; k_s = k_n/4)
    kn = a.young * r_mean
    data = os.path.join(a.work, f"packing_{n}.data")
    dem.run(["/usr/bin/python3", os.path.join(ROOT, "examples", "lammps", "packing_to_data.py"), packing, data], a.work)
    # LIGGGHTS: bench/dem's input and bench/wet's wet variant, on the same packing
    dry_lig, _ = dem.write_liggghts(a.work, H, rows, dt, a.steps, a.warm, a.rate, young=a.young)
    bridge = json.loads(subprocess.run([tablegen, "solve", "--r", "1", "--theta", "0", "--ustar", repr(a.ustar), "--gap",
                                        "0"], stdout=subprocess.PIPE, text=True, check=True).stdout)
    liquid = bridge["volume"] / (2 * 0.5 * 4.0 / 3.0 * math.pi * (1 - math.sqrt(0.75)))
    wet_lig = wetbench.liggghts_wet_input(a.work, dry_lig, liquid)
    ranks = [int(t) for t in a.ranks.split(",")]
    skip = set(s for s in a.skip.split(",") if s)
    # skin: bench/dem's 0.2 R_mean, or the largest rupture distance if larger (capillary/munsat requires it)
    skin_dry = 0.2 * r_mean

    def lammps_cmd(wet, skin, np_):  # wet: 0 dry, 1 hybrid/overlay, 2 one pass
        c = [lmp, "-in", os.path.join(HERE, "in.bench"), "-log", "none", "-echo", "none"]
        for k, v in (("data", data), ("table", a.table), ("wet", int(wet)), ("uc", repr(u_c)), ("kn", repr(kn)),
                     ("kt", repr(0.25 * kn)), ("mu", repr(math.tan(math.radians(30)))), ("dt", repr(dt)),
                     ("rate", repr(a.rate)), ("warm", a.warm), ("steps", a.steps), ("skin", repr(skin))):
            c += ["-var", k, str(v)]
        return (["mpirun", "--oversubscribe", "-np", str(np_)] if np_ > 1 else []) + c

    # the wet skin: find the largest rupture distance from capillary/munsat's own check (a run with a tiny skin)
    probe = subprocess.run(lammps_cmd(1, 1e-12, 1), cwd=a.work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True, env=dict(os.environ, **MPI_ENV))
    m = re.search(r"use a skin >= ([0-9.eE+-]+)", probe.stdout)
    if not m:
        raise SystemExit("could not read the largest rupture distance from lmp_munsat:\n" + probe.stdout[-2000:])
    d_rupt = float(m.group(1))
    skin_wet = max(skin_dry, 1.0001 * d_rupt)
    configs = []
    lammps_models = {"dry": 0, "wet": 1, "wet1": 2}
    for np_ in ranks:
        configs += [("LAMMPS", m, np_) for m in lammps_models if m not in skip]
        if "liggghts" not in skip:
            configs += [("LIGGGHTS", "dry", np_), ("LIGGGHTS", "wet", np_)]
    runs = {c: [] for c in configs}
    loads = []
    for k in range(a.repeat):
        for (code, model, np_) in configs:
            tag = f"{code}_{model}_{np_}_{k}"
            wet = model != "dry"
            if code == "LAMMPS":
                out, _ = dem.run(lammps_cmd(lammps_models[model], skin_wet if wet else skin_dry, np_), a.work, env=MPI_ENV,
                                 log=os.path.join(a.work, tag + ".out"))
                wall, steps, pair, comm, nc, cpu_pct = lammps_timing(out)
            else:
                inp = wet_lig if wet else dry_lig
                cmd = ["liggghts", "-in", os.path.basename(inp), "-log", f"log.{tag}", "-echo", "none"]
                if np_ > 1:
                    cmd = ["mpirun", "--oversubscribe", "-np", str(np_)] + cmd
                out, _ = dem.run(cmd, a.work, env=MPI_ENV, log=os.path.join(a.work, tag + ".out"))
                wall, _, steps, nc, _ = dem.parse_liggghts(out)
                pair = comm = cpu_pct = None
            runs[(code, model, np_)].append({"wall_s": wall, "steps": steps, "pair_s": pair, "comm_s": comm,
                                           "contacts": nc, "round": k, "cpu_pct": cpu_pct})
        loads.append(dem.machine_state()[1])
    cmdline = "/usr/bin/python3 bench/lammps/run_lammps_bench.py " + " ".join(sys.argv[1:])
    res = {"started": started, "command": cmdline, "cpu": cpu, "load_before": load0, "load_after_rounds": loads,
           "spheres": n, "u_c_Pa": u_c, "dt_s": dt, "young_Pa": a.young, "kn_N_per_m": kn, "skin_dry_m": skin_dry,
           "skin_wet_m": skin_wet, "largest_rupture_distance_m": d_rupt, "steps": a.steps, "warm": a.warm,
           "rate": a.rate, "ustar": a.ustar, "repeat": a.repeat, "ranks": ranks, "packing": os.path.basename(packing),
           "runs": [dict(code=c[0], model=c[1], ranks=c[2], **r) for c, rs in runs.items() for r in rs]}
    os.makedirs(a.results, exist_ok=True)
    with open(os.path.join(a.results, "lammps_bench.json"), "w") as f:
        json.dump(res, f, indent=1)
    report(res, a.results)


MODEL_NAMES = {"dry": "dry", "wet": "wet (hybrid/overlay, two passes)", "wet1": "wet (one pass)"}


def model_name(code, model):
    return MODEL_NAMES[model] if code == "LAMMPS" else model


def report(res, results_dir):
    """bench/results/lammps_bench.md from the run's JSON (also --report-only)."""
    ranks = res["ranks"]
    configs = []
    for r in res["runs"]:
        c = (r["code"], r["model"], r["ranks"])
        if c not in configs:
            configs.append(c)
    of = {c: sorted((r for r in res["runs"] if (r["code"], r["model"], r["ranks"]) == c), key=lambda x: x["round"])
          for c in configs}
    best = {c: min(of[c], key=lambda x: x["wall_s"]) for c in configs}
    n = res["spheres"]
    loads = "; ".join(str(x) for x in res["load_after_rounds"])
    lines = [f"# LAMMPS capillary/munsat benchmark ({res['started']})", "",
             f"Command: `{res['command']}` (from a clean worktree of the committed code). CPU: {res['cpu']}; load "
             f"average before: {res['load_before']}; after each round: {loads} (a shared machine: ratios are within "
             "one run).", "",
             f"Scene: {n} spheres ({res['packing']}), R = 1 of Eq. 6 at {res['rate']:g} 1/s, {res['steps']} timed steps "
             f"after {res['warm']}, dt = {res['dt_s']:.4g} s, E = {res['young_Pa']:g} Pa, k_n = {res['kn_N_per_m']:.4g} "
             f"N/m; wet: u_c = {res['u_c_Pa']:.6g} Pa (u* = {res['ustar']:g} at R_mean), theta = 0, largest rupture "
             f"distance {res['largest_rupture_distance_m']:.4g} m, so the wet LAMMPS runs need skin "
             f"{res['skin_wet_m']:.4g} m (dry {res['skin_dry_m']:.4g} m). {res['repeat']} interleaved rounds. LAMMPS "
             "wet: gran/hooke/history and capillary/munsat under pair_style hybrid/overlay (two passes over the "
             "neighbour list); wet (one pass): gran/hooke/history/capillary/munsat, the same forces.", "",
             "| code | model | ranks | wall per round (s; LAMMPS: its CPU share) | best wall (s) | us per sphere-step (best) | Pair (s, best) | "
             "Comm (s, best) | contacts |",
             "|---|---|---|---|---|---|---|---|---|"]
    f = (lambda v: f"{v:.3f}" if v is not None else "-")
    for c in configs:
        b = best[c]
        us = 1e6 * b["wall_s"] / (b["steps"] * n)
        walls = ", ".join(f"{r['wall_s']:.3f}" + (f" ({r['cpu_pct']:.0f} %)" if r.get("cpu_pct") else "") for r in of[c])
        lines.append(f"| {c[0]} | {model_name(c[0], c[1])} | {c[2]} | {walls} | {b['wall_s']:.3f} | {us:.3f} | "
                     f"{f(b['pair_s'])} | {f(b['comm_s'])} | {b['contacts']:.0f} |")
    lines += ["", "Ratios of walls within each round (median), and of the best walls:", ""]

    def ratio(num, den):
        per = [x["wall_s"] / y["wall_s"] for x, y in zip(of[num], of[den])]
        return (", ".join(f"{q:.3f}" for q in per) + f" (median {statistics.median(per):.3f})",
                best[num]["wall_s"] / best[den]["wall_s"])

    for np_ in ranks:
        for code, model in (("LAMMPS", "wet"), ("LAMMPS", "wet1"), ("LIGGGHTS", "wet")):
            if (code, model, np_) in best and (code, "dry", np_) in best:
                per, b = ratio((code, model, np_), (code, "dry", np_))
                lines.append(f"* {code} {model_name(code, model)} / dry at {np_} rank(s): per round {per}; best {b:.3f}")
        if ("LAMMPS", "wet1", np_) in best and ("LAMMPS", "wet", np_) in best:
            per, b = ratio(("LAMMPS", "wet1", np_), ("LAMMPS", "wet", np_))
            lines.append(f"* LAMMPS one pass / two passes at {np_} rank(s): per round {per}; best {b:.3f}")
        for model in ("wet", "wet1"):
            if ("LAMMPS", model, np_) in best and ("LIGGGHTS", "wet", np_) in best:
                per, b = ratio(("LAMMPS", model, np_), ("LIGGGHTS", "wet", np_))
                lines.append(f"* LAMMPS {MODEL_NAMES[model]} / LIGGGHTS wet at {np_} rank(s): per round {per}; best {b:.3f}")
    if len(ranks) > 1:
        for model in ("dry", "wet", "wet1"):
            if ("LAMMPS", model, ranks[0]) in best and ("LAMMPS", model, ranks[-1]) in best:
                s = best[("LAMMPS", model, ranks[0])]["wall_s"] / best[("LAMMPS", model, ranks[-1])]["wall_s"]
                lines.append(f"* LAMMPS {MODEL_NAMES[model]}: {ranks[-1]} ranks are {s:.2f}x as fast as {ranks[0]}")
    with open(os.path.join(results_dir, "lammps_bench.md"), "w") as out:
        out.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
