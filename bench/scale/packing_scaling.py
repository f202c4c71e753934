#!/usr/bin/env python3
"""Preparation time against the number of spheres: the dense and the loose packing at p = 20 kPa.

Scenes (their material, stages and end tests unchanged; only particles.count and the generate
stage's start are set per run):
  dense  bench/dem/prepare.toml        generate, compact without friction to 20 kPa
  loose  examples/loose_packing.toml   generate, compact with 45 deg friction, stabilize at 30 deg
Starts:
  insert  the scene's own generate stage: random insertion of a gas at porosity 0.72
  quench  generate with method = "quench" at the porosity given (default dense 0.40, loose 0.46):
          uniform centres, overlaps removed geometrically (runtime/README.md, stage table)

Each run is one munsat-run process; the script records its steps, wall time, CPU time (user + sys
of the child, from wait4), peak memory, the load average before and after, and the final state
(p, porosity, coordination, unbalanced force of every stage end). The machine is shared: run the
script under a lock that other measurements take too, e.g.
  python3 bench/scale/packing_scaling.py --munsat build/runtime/munsat-run \
      --run loose:quench:10000:2 --run loose:quench:100000:2
Results are appended to WORK/packing_scaling.jsonl (one JSON object per run) and printed as a
Markdown table.

Usage: packing_scaling.py [--munsat PATH] [--work DIR] [--run SCENE:START:N:THREADS[:POROSITY[:SEED]]] ...

SEED sets stage.0.seed (the random gas or quench start; the scene's own seed when not given, and
POROSITY may then be empty for the default start: dense:quench:10000:2::3).
"""
import argparse
import json
import os
import re
import shlex
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SCENES = {"dense": "bench/dem/prepare.toml", "loose": "examples/loose_packing.toml"}
QUENCH_POROSITY = {"dense": 0.40, "loose": 0.46}
DEFAULT_RUNS = ["dense:insert:1000:2", "dense:quench:1000:2", "dense:insert:10000:2", "dense:quench:10000:2",
                "loose:insert:1000:2", "loose:quench:1000:2", "loose:insert:10000:2", "loose:quench:10000:2",
                "loose:quench:100000:2"]


def parse_run(spec):
    parts = spec.split(":")
    if len(parts) not in (4, 5, 6) or parts[0] not in SCENES or parts[1] not in ("insert", "quench"):
        raise SystemExit(f"--run {spec}: expected SCENE:START:N:THREADS[:POROSITY[:SEED]], SCENE in {sorted(SCENES)}, "
                         "START insert or quench")
    def number(field, text, kind):
        try:
            return kind(text)
        except ValueError:
            raise SystemExit(f"--run {spec}: {field} = {text!r} is not {'an integer' if kind is int else 'a number'}")
    scene, start = parts[0], parts[1]
    n, threads = number("N", parts[2], int), number("THREADS", parts[3], int)
    por = (number("POROSITY", parts[4], float) if len(parts) >= 5 and parts[4]
           else (QUENCH_POROSITY[scene] if start == "quench" else None))
    seed = number("SEED", parts[5], int) if len(parts) == 6 else None
    return scene, start, n, threads, por, seed


def run_one(munsat, work, scene, start, n, threads, por, seed):
    name = f"{scene}_{start}_{n}_t{threads}" + (f"_p{por}" if por is not None else "") + (f"_s{seed}" if seed is not None else "")
    out = os.path.join(work, name)
    os.makedirs(out, exist_ok=True)
    cmd = [munsat, os.path.join(ROOT, SCENES[scene]), "--threads", str(threads),
           "--set", f"particles.count={n}", "--set", f'output.dir="{out}"']
    if start == "quench":
        cmd += ["--set", 'stage.0.method="quench"', "--set", f"stage.0.porosity={por}"]
    if seed is not None:
        cmd += ["--set", f"stage.0.seed={seed}"]
    print("$ " + " ".join(shlex.quote(c) for c in cmd), flush=True)
    load0 = os.getloadavg()
    date = time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())
    t0 = time.time()
    with open(os.path.join(out, "log.txt"), "w") as log:
        p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=out)
        _, status, ru = os.wait4(p.pid, 0)
    wall = time.time() - t0
    load1 = os.getloadavg()
    text = open(os.path.join(out, "log.txt")).read()
    rec = {"name": name, "scene": scene, "start": start, "n": n, "threads": threads, "porosity_start": por, "seed": seed,
           "date": date, "command": " ".join(shlex.quote(c) for c in cmd), "exit": os.waitstatus_to_exitcode(status),
           "wall_s": round(wall, 2), "cpu_s": round(ru.ru_utime + ru.ru_stime, 2), "max_rss_MB": round(ru.ru_maxrss / 1024),
           "load_before": [round(x, 2) for x in load0], "load_after": [round(x, 2) for x in load1]}
    m = re.search(r"finished \d+ stages, (\d+) steps in ([\d.]+) s", text)
    if m:
        rec["steps"] = int(m.group(1))
    # the share of the steps the thread governor (runtime/thread_governor.hpp) kept on one thread
    m = re.search(r"thread\(s\) \(1 thread in (under 1|\d+) % of the steps", text)
    rec["one_thread_share"] = f"{m.group(1)} %" if m else "0 %"
    m = re.search(r"quench: (\d+) iterations, (\d+) list builds, ([\d.]+) s", text)
    if m:
        rec["quench_iterations"], rec["quench_s"] = int(m.group(1)), float(m.group(3))
    rec["stages"] = []
    for m in re.finditer(r"stage (\d+) (\w+): done at step (\d+) .*?: p ([\d.-]+) kPa, q ([\d.-]+) kPa, porosity ([\d.]+), "
                         r"coordination ([\d.]+) \(mechanical ([\d.]+)\), unbalanced ([\d.e+-]+); wall ([\d.]+) s", text):
        rec["stages"].append({"stage": int(m.group(1)), "type": m.group(2), "step": int(m.group(3)),
                              "p_kPa": float(m.group(4)), "porosity": float(m.group(6)), "z": float(m.group(7)),
                              "z_mech": float(m.group(8)), "unbalanced": float(m.group(9)), "wall_s": float(m.group(10))})
    if "max_steps" in text and "reached" in text:
        rec["max_steps_reached"] = True
    with open(os.path.join(work, "packing_scaling.jsonl"), "a") as f:
        f.write(json.dumps(rec) + "\n")
    return rec


def table(recs):
    rows = ["| run | start | seed | N | threads | 1 thread (share of steps) | steps | wall s | CPU s | quench it. / s | porosity | z (mech) | p kPa | unbal. | load before -> after | date |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in recs:
        last = r["stages"][-1] if r["stages"] else {}
        q = f"{r.get('quench_iterations', '')} / {r.get('quench_s', '')}" if "quench_iterations" in r else "-"
        rows.append(f"| {r['scene']} | {r['start']}{' ' + str(r['porosity_start']) if r['porosity_start'] else ''} | {r.get('seed') if r.get('seed') is not None else 'scene'} | {r['n']} | "
                    f"{r['threads']} | {r.get('one_thread_share', '?')} | {r.get('steps', '?')} | {r['wall_s']} | {r['cpu_s']} | {q} | "
                    f"{last.get('porosity', '?')} | {last.get('z', '?')} ({last.get('z_mech', '?')}) | {last.get('p_kPa', '?')} | "
                    f"{last.get('unbalanced', '?')} | {r['load_before'][0]} -> {r['load_after'][0]} | {r['date']} |")
    return "\n".join(rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--munsat", default=os.path.join(ROOT, "build", "runtime", "munsat-run"))
    ap.add_argument("--work", default="packing_scaling_work")
    ap.add_argument("--run", action="append", help="SCENE:START:N:THREADS[:POROSITY[:SEED]] (repeatable)")
    a = ap.parse_args()
    munsat, work = os.path.abspath(a.munsat), os.path.abspath(a.work)  # relative paths: from here
    if not os.access(munsat, os.X_OK):
        raise SystemExit(f"--munsat {a.munsat}: not an executable")
    os.makedirs(work, exist_ok=True)
    recs = [run_one(munsat, work, *parse_run(s)) for s in (a.run or DEFAULT_RUNS)]
    print(table(recs))
    return 0 if all(r["exit"] == 0 for r in recs) else 1


if __name__ == "__main__":
    sys.exit(main())
