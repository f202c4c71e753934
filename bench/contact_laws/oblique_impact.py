#!/usr/bin/env python3
"""Oblique impacts of two equal spheres, Hertz-Mindlin without damping: munsat (two_sphere_impact,
the runtime's Engine) against LIGGGHTS 3.8 (pair gran model hertz tangential history,
coefficientRestitution 1 = no viscous damping) for the same pair, speeds and time step.

Sphere 1 at x = -(2 r + 0.001 r) moves with (v_n, v_t, 0) towards sphere 2 at rest. After the
contact ends, the tangential velocity of sphere 1 and the spins are compared; the ratio
v_t/(mu v_n) spans stick (Mindlin's tangential compliance dominates) to gross sliding.

usage: python3 bench/contact_laws/oblique_impact.py [--build build] [--out bench/results/hertz_mindlin_oblique.md]
"""
import argparse
import datetime
import os
import subprocess
import sys
import tempfile

R, RHO, E, NU, MU, VN, DT = 1e-3, 2650.0, 1e8, 0.3, 0.5, 0.1, 2e-8
RATIOS = [0.05, 0.2, 0.5, 1.0, 2.0, 3.0, 4.0, 6.0, 10.0]  # v_t / (mu v_n)


def munsat(build, vts):
    exe = os.path.join(build, "bench", "contact_laws", "two_sphere_impact")
    cmd = [exe] + [repr(x) for x in (R, RHO, E, NU, MU, VN, DT)] + [repr(v) for v in vts]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip().splitlines()
    rows = [list(map(float, l.split(","))) for l in out[1:]]
    return cmd, rows


LIGGGHTS_IN = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region box block {lo} {hi} {lo} {hi} {lo} {hi} units box
create_box 1 box
neighbor {skin} bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype {E}
fix m2 all property/global poissonsRatio peratomtype {NU}
fix m3 all property/global coefficientRestitution peratomtypepair 1 1.0
fix m4 all property/global coefficientFriction peratomtypepair 1 {MU}
pair_style gran model hertz tangential history
pair_coeff * *
timestep {DT}
create_atoms 1 single {x1} 0 0 units box
create_atoms 1 single 0 0 0 units box
set atom * diameter {d} density {RHO}
group g1 id 1
velocity g1 set {VN} {vt} 0 units box
fix integr all nve/sphere
dump d all custom {steps} dump.txt id vx vy vz omegax omegay omegaz
dump_modify d format "%d %.12g %.12g %.12g %.12g %.12g %.12g"
run {steps}
"""


def liggghts(vt, steps, work):
    inp = LIGGGHTS_IN.format(lo=-20 * R, hi=20 * R, skin=0.1 * R, E=E, NU=NU, MU=MU, DT=DT, x1=-(2 * R + 1e-3 * R),
                             d=2 * R, RHO=RHO, VN=VN, vt=vt, steps=steps)
    with open(os.path.join(work, "in.impact"), "w") as f:
        f.write(inp)
    if os.path.exists(os.path.join(work, "dump.txt")):
        os.remove(os.path.join(work, "dump.txt"))
    subprocess.run(["liggghts", "-in", "in.impact", "-echo", "none", "-log", "none"], cwd=work, check=True,
                   capture_output=True, text=True)
    lines = open(os.path.join(work, "dump.txt")).read().splitlines()
    last = max(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    atoms = {}
    for l in lines[last + 1:last + 3]:
        v = l.split()
        atoms[int(v[0])] = list(map(float, v[1:]))
    return atoms[1] + atoms[2]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", default="bench/results/hertz_mindlin_oblique.md")
    a = ap.parse_args()
    vts = [q * MU * VN for q in RATIOS]
    cmd, rows = munsat(a.build, vts)
    table = []
    worst = 0.0
    with tempfile.TemporaryDirectory() as work:
        for vt, row in zip(vts, rows):
            steps = int(row[13]) + 200
            lig = liggghts(vt, steps, work)
            m = row[1:13]
            # sphere 1: tangential velocity and spin about z; scale: the incident tangential speed
            # (v_t), and for the spin the largest one Coulomb allows, 5 mu v_n / (2 r) per sphere
            dv = abs(m[1] - lig[1]) / vt
            dw = abs(m[5] - lig[5]) * R / (2.5 * MU * VN)
            worst = max(worst, dv, dw)
            table.append((vt / (MU * VN), m[1] / vt, lig[1] / vt, m[5] * R / VN, lig[5] * R / VN, dv, dw, m[0], lig[0]))
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    with open(a.out, "w") as f:
        f.write("# Hertz-Mindlin oblique impact: munsat vs LIGGGHTS 3.8\n\n")
        f.write(f"{stamp}, `python3 bench/contact_laws/oblique_impact.py --build {a.build}`\n\n")
        f.write(f"Two equal spheres, r = {R} m, density {RHO} kg/m3, E = {E:g} Pa, nu = {NU}, mu = {MU}, no damping "
                f"(LIGGGHTS coefficientRestitution 1), dt = {DT:g} s; sphere 1 hits sphere 2 (at rest) with "
                f"(v_n, v_t) = ({VN} m/s, v_t). munsat: `{' '.join(os.path.relpath(c) if os.path.exists(c) else c for c in cmd[:1])} "
                f"{' '.join(cmd[1:8])} V_T...`; LIGGGHTS: `pair_style gran model hertz tangential history`, "
                "fix nve/sphere, the same positions, speeds and step.\n\n")
        f.write("| v_t/(mu v_n) | v1_t'/v_t munsat | LIGGGHTS | w1 r/v_n munsat | LIGGGHTS | diff v_t (of v_t) | diff w (of 5 mu v_n/2r) | v1_x' munsat | LIGGGHTS |\n")
        f.write("|---|---|---|---|---|---|---|---|---|\n")
        for t in table:
            f.write("| {:.2f} | {:.6f} | {:.6f} | {:.6f} | {:.6f} | {:.2e} | {:.2e} | {:.6f} | {:.6f} |\n".format(*t))
        f.write(f"\nLargest difference: {worst:.2e} (check: below 1e-2).\n")
    print(open(a.out).read())
    return 0 if worst < 1e-2 else 1


if __name__ == "__main__":
    sys.exit(main())
