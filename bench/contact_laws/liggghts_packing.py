#!/usr/bin/env python3
"""Stress of a dense Hertz-Mindlin packing under the same strain path in munsat and LIGGGHTS 3.8.

1. munsat prepares a packing (1000 spheres, radius 12.5 um +- 5 %, E = 100 MPa, nu = 0.25,
   frictionless isotropic compaction to p = 20 kPa with normal = "hertz", tangential = "mindlin")
   and exports it (--export-packing).
2. The same packing is sheared along the strain path R = 1 (Eq. 6: L = diag(-rate, rate/2, rate/2),
   rate 20 1/s, ||eps|| to 1 %) with friction 30 deg:
   * munsat: normal "hertz", tangential "mindlin", Cundall damping 0.2 (its default);
   * LIGGGHTS: pair gran model hertz tangential history, coefficientRestitution 0.5 (viscous
     damping: LIGGGHTS has no Cundall damping), fix nve/sphere, fix deform ... remap v with the
     velocities started on the affine field L x, so that the contacts see the affine relative
     velocity as munsat's do; stress from compute stress/atom (pair part), sigma = -sum / V.
   Both at the same time step (munsat's automatic one). The quasi-static inertial number is
   rate d sqrt(rho/p) ~ 2e-4, so the damping model should not matter to within a few percent.
3. Writes bench/results/hertz_packing_liggghts.md: p and q (Eqs. 8-9) vs eps1 for both.

usage: python3 bench/contact_laws/liggghts_packing.py [--build build] [--work /tmp/munsat_hertz_packing]
"""
import argparse
import csv
import datetime
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
E, NU, RHO, PHI_DEG, RATE, TARGET = 1e8, 0.25, 2650.0, 30.0, 20.0, 0.01

PREPARE = """[material]
density = 2650.0
young = 1.0e8
normal = "hertz"
tangential = "mindlin"
poisson = 0.25
friction_deg = 30.0
[particles]
count = 1000
radius_min = 11.875e-6
radius_max = 13.125e-6
[output]
csv = "prepare.csv"
checkpoint = ""
progress_interval = 0
[[stage]]
type = "generate"
porosity = 0.75
seed = 1
[[stage]]
type = "compact"
p = 20.0e3
friction_deg = 0.0
"""

SHEAR = """[material]
density = 2650.0
young = 1.0e8
normal = "hertz"
tangential = "mindlin"
poisson = 0.25
friction_deg = 30.0
[particles]
file = "packing.txt"
allow_overlap = true
[output]
csv = "shear.csv"
every = {every}
checkpoint = ""
progress_interval = 0
[[stage]]
type = "strain_path"
R = 1.0
rate = {rate}
target = {target}
"""


def run(cmd, cwd):
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    return r.stdout


def p_q(s11, s22, s33):
    s3 = 0.5 * (s22 + s33)
    return (s11 + 2 * s3) / 3, s11 - s3


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--work", default="/tmp/munsat_hertz_packing")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "hertz_packing_liggghts.md"))
    a = ap.parse_args()
    exe = os.path.abspath(os.path.join(a.build, "runtime", "munsat-run"))
    os.makedirs(a.work, exist_ok=True)
    with open(os.path.join(a.work, "prepare.toml"), "w") as f:
        f.write(PREPARE)
    run([exe, "prepare.toml", "--export-packing", "packing.txt", "--quiet"], a.work)
    with open(os.path.join(a.work, "packing.txt")) as f:
        f.readline()
        H = [float(v) for v in f.readline().split()]
        rows = [[float(v) for v in l.split()] for l in f if l.strip()]
    with open(os.path.join(a.work, "shear.toml"), "w") as f:
        f.write(SHEAR.format(every=100, rate=RATE, target=TARGET))
    run([exe, "shear.toml", "--threads", "1"], a.work)
    mun = list(csv.DictReader(open(os.path.join(a.work, "shear.csv"))))
    dt = float(mun[0]["dt_s"])
    steps = int(mun[-1]["step"])
    # LIGGGHTS: same packing, same step, the affine velocity field to start
    L = [-RATE, RATE / 2, RATE / 2]
    with open(os.path.join(a.work, "liggghts.data"), "w") as f:
        f.write("munsat Hertz packing\n\n")
        f.write(f"{len(rows)} atoms\n1 atom types\n\n")
        f.write(f"0 {H[0]:.17g} xlo xhi\n0 {H[4]:.17g} ylo yhi\n0 {H[8]:.17g} zlo zhi\n\nAtoms\n\n")
        for k, (x, y, z, r) in enumerate(rows):
            f.write(f"{k + 1} 1 {2 * r:.17g} {RHO:g} {x:.17g} {y:.17g} {z:.17g}\n")
    rmean = sum(r[3] for r in rows) / len(rows)
    mu = __import__("math").tan(PHI_DEG * 3.141592653589793 / 180)
    every = 100
    inp = f"""atom_style granular
atom_modify map array
boundary p p p
newton off
communicate single vel yes
units si
read_data liggghts.data
neighbor {0.2 * rmean:.6g} bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype {E:g}
fix m2 all property/global poissonsRatio peratomtype {NU}
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 {mu:.12g}
pair_style gran model hertz tangential history
pair_coeff * *
timestep {dt:.12g}
velocity all ramp vx {-L[0] * 0.5 * H[0]:.12g} {L[0] * 0.5 * H[0]:.12g} x 0 {H[0]:.12g} sum yes units box
velocity all ramp vy {-L[1] * 0.5 * H[4]:.12g} {L[1] * 0.5 * H[4]:.12g} y 0 {H[4]:.12g} sum yes units box
velocity all ramp vz {-L[2] * 0.5 * H[8]:.12g} {L[2] * 0.5 * H[8]:.12g} z 0 {H[8]:.12g} sum yes units box
fix integr all nve/sphere
fix shear all deform 1 x erate {L[0]:g} y erate {L[1]:g} z erate {L[2]:g} remap v
compute st all stress/atom pair
compute sum all reduce sum c_st[1] c_st[2] c_st[3]
variable s11 equal -c_sum[1]/vol
variable s22 equal -c_sum[2]/vol
variable s33 equal -c_sum[3]/vol
thermo_style custom step v_s11 v_s22 v_s33 vol
thermo_modify norm no format float %.10g
thermo {every}
run {steps}
"""
    with open(os.path.join(a.work, "in.hertz"), "w") as f:
        f.write(inp)
    lout = run(["liggghts", "-in", "in.hertz", "-echo", "none", "-log", "none"], a.work)
    lig = {}
    for m in re.finditer(r"^\s*(\d+)\s+([-0-9.eE+]+)\s+([-0-9.eE+]+)\s+([-0-9.eE+]+)\s+([-0-9.eE+]+)\s*$", lout, re.M):
        lig[int(m.group(1))] = [float(m.group(k)) for k in (2, 3, 4)]
    table = []
    for row in mun:
        st = int(row["step"])
        if st not in lig or st == 0:
            continue
        pm, qm = p_q(float(row["s11_Pa"]), float(row["s22_Pa"]), float(row["s33_Pa"]))
        pl, ql = p_q(*lig[st])
        table.append((st, float(row["eps1"]), pm, pl, qm, ql))
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    with open(a.out, "w") as f:
        f.write("# Dense Hertz-Mindlin packing: munsat vs LIGGGHTS 3.8 on the same strain path\n\n")
        f.write(f"{stamp}, `python3 bench/contact_laws/liggghts_packing.py --build {a.build}` "
                "(the script's docstring describes both runs).\n\n")
        f.write(f"{len(rows)} spheres, E = {E:g} Pa, nu = {NU}, friction {PHI_DEG} deg, strain path R = 1 at "
                f"{RATE} 1/s, dt = {dt:.4g} s, {steps} steps. munsat: Cundall damping 0.2; LIGGGHTS: "
                "coefficientRestitution 0.5.\n\n")
        f.write("| step | eps1 | p munsat kPa | p LIGGGHTS kPa | rel diff | q munsat kPa | q LIGGGHTS kPa | rel diff (of p) |\n")
        f.write("|---|---|---|---|---|---|---|---|\n")
        for st, e1, pm, pl, qm, ql in table:
            f.write(f"| {st} | {e1:.5f} | {pm / 1e3:.3f} | {pl / 1e3:.3f} | {(pl - pm) / pm:+.3f} | {qm / 1e3:.3f} | "
                    f"{ql / 1e3:.3f} | {(ql - qm) / pm:+.3f} |\n")
    print(open(a.out).read())
    return 0


if __name__ == "__main__":
    sys.exit(main())
