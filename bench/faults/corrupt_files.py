#!/usr/bin/env python3
"""Random single-byte corruptions of a munsat file, each handed to the program that reads it.

usage: /usr/bin/python3 bench/faults/corrupt_files.py --file GOOD --count 1000 --seed 1 \\
           --out bench/results/NAME.md -- COMMAND ARGS... {}

{} in the command is replaced by the corrupted copy, written beside GOOD (a checkpoint resolves its
run's relative paths from its own directory). For each case one byte at a uniformly random
offset is XORed with a random non-zero value. A case is
  refused   exit status 2 and a message on stderr that names the file,
  harmless  exit status 0 and stdout identical to the uncorrupted file's (the corruption did not
            reach anything the program uses; with a checksum over the whole content this never
            happens),
  CRASH     exit status >= 128 or < 0 (a signal), or any other outcome (listed).
The report gives the counts, the slowest case and every case that is not refused, with its offset.
"""
import argparse
import datetime
import os
import random
import subprocess
import sys
import time


def run(cmd, path, timeout):
    t0 = time.time()
    p = subprocess.run([c.replace("{}", path) for c in cmd], capture_output=True, timeout=timeout)
    return p.returncode, p.stdout, p.stderr.decode(errors="replace"), time.time() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--file", required=True)
    ap.add_argument("--count", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--out", required=True)
    ap.add_argument("cmd", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    cmd = a.cmd[1:] if a.cmd and a.cmd[0] == "--" else a.cmd
    good = open(a.file, "rb").read()
    rng = random.Random(a.seed)
    bad = os.path.join(os.path.dirname(os.path.abspath(a.file)), "corrupt" + os.path.splitext(a.file)[1])
    with open(bad, "wb") as f:
        f.write(good)
    rc0, out0, err0, _ = run(cmd, bad, a.timeout)
    if rc0 != 0:
        sys.exit(f"the uncorrupted file fails (exit {rc0}): {err0}")
    counts = {"refused": 0, "harmless": 0, "CRASH": 0, "other": 0}
    odd = []
    slowest = (0.0, None)
    for k in range(a.count):
        b = bytearray(good)
        at = rng.randrange(len(b))
        b[at] ^= rng.randrange(1, 256)
        with open(bad, "wb") as f:
            f.write(b)
        rc, out, err, dt = run(cmd, bad, a.timeout)
        if dt > slowest[0]:
            slowest = (dt, at)
        if rc == 2 and os.path.basename(bad) in err:
            kind = "refused"
        elif rc == 0 and out == out0:
            kind = "harmless"
        elif rc >= 128 or rc < 0:
            kind = "CRASH"
        else:
            kind = "other"
        counts[kind] += 1
        if kind != "refused":
            odd.append((k, at, rc, kind, err.strip().splitlines()[-1] if err.strip() else ""))
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        f"# Single-byte corruptions of {os.path.basename(a.file)} ({len(good)} bytes)",
        "",
        f"Command: `/usr/bin/python3 bench/faults/corrupt_files.py --file {a.file} --count {a.count} "
        f"--seed {a.seed} --out {a.out} -- {' '.join(cmd)}`, {date}.",
        "",
        "| outcome | cases |",
        "|---|---|",
    ]
    lines += [f"| {k} | {v} |" for k, v in counts.items()]
    lines += ["", f"Slowest case: {slowest[0]:.2f} s (offset {slowest[1]}).", ""]
    if odd:
        lines += ["Cases not refused (case, offset, exit status, kind, last stderr line):", ""]
        lines += [f"- {k}, {at}, {rc}, {kind}: {msg[:200]}" for k, at, rc, kind, msg in odd]
    else:
        lines += ["Every case was refused with exit status 2 and a message naming the file."]
    with open(a.out, "w") as f:
        f.write("\n".join(lines) + "\n")
    os.remove(bad)
    print("\n".join(lines))
    sys.exit(1 if counts["CRASH"] or counts["other"] else 0)


if __name__ == "__main__":
    main()
