#!/usr/bin/env python3
"""Packs a set of scripts/paper.py runs into compressed files, from which plot_paper.py
recomputes table1.md, summary.json and the figures alone.

    /usr/bin/python3 scripts/paper_archive.py RUN_DIR ARCHIVE.tar.xz   # one file
    /usr/bin/python3 scripts/paper_archive.py RUN_DIR PARTS_DIR        # one file per seed and packing
    /usr/bin/python3 scripts/plot_paper.py ARCHIVE.tar.xz RESULTS_DIR  # (or PARTS_DIR)

An ARCHIVE ending in .tar.xz is one file. Any other name is a folder that gets one file per seed
and packing, PARTS_DIR/seedN_PACKING.tar.xz (runs dense_* or loose_*), each holding the set's
set.json too: the parts of a set unpacked into one folder are the set. The folder must be new or
empty; its parts are written into PARTS_DIR.tmp, renamed to PARTS_DIR once all are complete.

Kept: RUN_DIR/set.json and, for every finished run (one with done.json), its done.json and
timeseries.csv; not the checkpoints, logs or frames. A set with one sub-folder per seed
(RUN_DIR/seed1, seed2, ...) keeps the same under seedN/ for each seed (its set.json, its finished
runs). The archive is the same bytes for the same runs (sorted members, no times or owners),
written as ARCHIVE.tmp and renamed when complete.
"""
import io
import os
import shutil
import sys
import tarfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_paper import seed_dirs  # noqa: E402


def runs_of(folder, prefix=""):
    names = []
    if os.path.exists(os.path.join(folder, "set.json")):
        names.append(prefix + "set.json")
    for run in sorted(os.listdir(folder)):
        if os.path.exists(os.path.join(folder, run, "done.json")):
            names += [f"{prefix}{run}/done.json", f"{prefix}{run}/timeseries.csv"]
    return names


def members(run_dir):
    seeds = seed_dirs(run_dir)
    if seeds[0][0] is None:
        return runs_of(run_dir)
    names = ["set.json"] if os.path.exists(os.path.join(run_dir, "set.json")) else []
    for label, folder in seeds:
        names += runs_of(folder, label + "/")
    return names


def parts(names):
    """{part name: members}: the runs split by seed and packing (a run's name up to its first "_"),
    as seedN_PACKING (PACKING for a set without seed folders); the set's set.json, and a seed's
    own, go into every part of theirs."""
    runs, shared = {}, {}  # (seed folder or "", packing) -> members; seed folder or "" -> set.json files
    for n in names:
        p = n.split("/")
        seed = p[0] if len(p) == 3 or (len(p) == 2 and p[1] == "set.json") else ""
        if p[-1] == "set.json":
            shared.setdefault(seed, []).append(n)
        else:
            runs.setdefault((seed, p[-2].split("_", 1)[0]), []).append(n)
    return {"_".join(x for x in key if x): shared.get("", []) + (shared.get(key[0], []) if key[0] else []) + m
            for key, m in runs.items()}


def pack(run_dir, names, out):
    tmp = out + ".tmp"
    with tarfile.open(tmp, "w:xz", preset=9, format=tarfile.PAX_FORMAT) as tar:
        for n in names:
            with open(os.path.join(run_dir, n), "rb") as f:
                data = f.read()
            info = tarfile.TarInfo(n)
            info.size, info.mtime, info.mode = len(data), 0, 0o644
            tar.addfile(info, io.BytesIO(data))
    os.replace(tmp, out)
    print(f"paper_archive: {len(names)} files of {sum(n.endswith('done.json') for n in names)} runs -> {out} "
          f"({os.path.getsize(out) / 1e6:.1f} MB)")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    run_dir, out = sys.argv[1], sys.argv[2]
    names = members(run_dir)
    if not any(n.endswith("done.json") for n in names):
        sys.exit(f"paper_archive: no finished runs (done.json) under {run_dir}")
    if out.endswith(".tar.xz"):
        pack(run_dir, names, out)
        return
    if os.path.isdir(out) and os.listdir(out):
        sys.exit(f"paper_archive: {out} is not empty: give a new or an empty folder")
    tmp = out.rstrip("/") + ".tmp"  # the parts are written there and the folder renamed when all are
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)
    for key, part in sorted(parts(names).items()):
        pack(run_dir, part, os.path.join(tmp, key + ".tar.xz"))
    if os.path.isdir(out):
        os.rmdir(out)
    os.replace(tmp, out)


if __name__ == "__main__":
    main()
