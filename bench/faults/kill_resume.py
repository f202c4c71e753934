#!/usr/bin/env python3
"""kill -9 at random moments of a wet munsat-run, then --resume, until the run completes; every
output file compared byte for byte with an uninterrupted run.

usage: /usr/bin/python3 bench/faults/kill_resume.py --build build --kills 24 --seed 1 \\
           --out bench/results/faults_kill_resume.md

The scene (bench/faults/wet_run.toml, a 300-sphere wet run with CSV, HDF5, VTU/PVD output and a
checkpoint every 30 steps, so that a good share of the kill moments fall into checkpoint writes)
runs once uninterrupted (the reference). Then, repeatedly, a run is started (from the scene when no
checkpoint exists yet, else --resume from another working directory), killed with SIGKILL after a
random delay in [0, 1.2 x the reference wall time], and restarted, until one exits by itself; the
output directory is then compared with the reference, file by file. A cycle of kills ends when the
run completes; cycles repeat until --kills kills were made.
"""
import argparse
import datetime
import filecmp
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--kills", type=int, default=24)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    run_exe = os.path.join(ROOT, a.build, "runtime", "munsat-run")
    gen_exe = os.path.join(ROOT, a.build, "tablegen", "munsat-tablegen")
    work = tempfile.mkdtemp(prefix="munsat_kill_resume_")
    elsewhere = os.path.join(work, "elsewhere")
    os.makedirs(elsewhere)
    subprocess.run([gen_exe, "generate", "--quiet", "--spec", os.path.join(ROOT, "bench/faults/wet_table.toml"),
                    "--out", os.path.join(work, "table.h5")], check=True)
    shutil.copy(os.path.join(ROOT, "bench/faults/wet_run.toml"), os.path.join(work, "scene.toml"))
    t0 = time.time()
    subprocess.run([run_exe, "scene.toml", "--quiet"], cwd=work, check=True)
    wall = time.time() - t0
    shutil.move(os.path.join(work, "out"), os.path.join(work, "ref"))
    ref_files = sorted(os.listdir(os.path.join(work, "ref")))
    rng = random.Random(a.seed)
    kills, cycles, mismatches, statuses = 0, 0, [], []
    checkpoint = os.path.join(work, "out", "ck.bin")
    while kills < a.kills:
        cycles += 1
        shutil.rmtree(os.path.join(work, "out"), ignore_errors=True)
        while True:
            if os.path.exists(checkpoint):
                cmd, cwd = [run_exe, "--resume", checkpoint, "--quiet"], elsewhere
            else:
                cmd, cwd = [run_exe, "scene.toml", "--quiet"], work
            p = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            delay = rng.uniform(0.0, 1.2 * wall)
            try:
                p.wait(timeout=delay)
            except subprocess.TimeoutExpired:
                p.send_signal(signal.SIGKILL)
                p.wait()
                kills += 1
                continue
            err = p.stderr.read().decode(errors="replace")
            statuses.append(p.returncode)
            if p.returncode != 0:
                sys.exit(f"a run exited with status {p.returncode}: {err}")
            break
        got = sorted(os.listdir(os.path.join(work, "out")))
        if got != ref_files:
            mismatches.append(f"cycle {cycles}: files {sorted(set(got) ^ set(ref_files))} differ in presence")
        for f in ref_files:
            if f in got and not filecmp.cmp(os.path.join(work, "ref", f), os.path.join(work, "out", f), shallow=False):
                mismatches.append(f"cycle {cycles}: {f} differs")
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        "# kill -9 at random moments of a wet run, then --resume: every output byte for byte",
        "",
        f"Command: `/usr/bin/python3 bench/faults/kill_resume.py --build {a.build} --kills {a.kills} --seed {a.seed} "
        f"--out {a.out}`, {date}; load at the end: {os.getloadavg()[0]:.1f}.",
        "",
        f"Scene `bench/faults/wet_run.toml` (table `bench/faults/wet_table.toml`); the uninterrupted run took "
        f"{wall:.2f} s and wrote {len(ref_files)} files ({', '.join(f for f in ref_files if not f[-10:-4].isdigit())}"
        f" and the numbered frames).",
        "",
        f"- kills: {kills} in {cycles} cycles (each cycle: killed and resumed until the run completed; resumes from "
        f"another working directory)",
        f"- files compared per cycle: {len(ref_files)}; mismatches: {len(mismatches)}",
    ]
    lines += [f"  - {m}" for m in mismatches]
    if not mismatches:
        lines.append("- every output file of every cycle is byte-identical to the uninterrupted run's")
    with open(a.out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    shutil.rmtree(work)
    sys.exit(1 if mismatches else 0)


if __name__ == "__main__":
    main()
