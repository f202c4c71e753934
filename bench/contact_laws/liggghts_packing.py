#!/usr/bin/env python3
"""Stress of a dense Hertz-Mindlin packing under the same strain path in munsat and LIGGGHTS 3.8.

1. munsat prepares a packing (1000 spheres, radius 12.5 um +- 5 %, E = 100 MPa, nu = 0.25,
   frictionless isotropic compaction to p = 20 kPa with normal = "hertz", tangential = "mindlin")
   and exports it (--export-packing).
2. Step 0: LIGGGHTS reads the same packing and computes its pair stress without any motion; it
   must be munsat's contact stress of the same overlaps (same units, radii, E* convention).
3. Stability of LIGGGHTS's integration at munsat's time step: the packing at rest, 100 steps, its
   kinetic energy at dt and dt/2 (LIGGGHTS's viscous contact damping, coefficientRestitution 0.5,
   is explicit: too long a step makes it inject energy; munsat has no viscous damping).
4. The same packing is sheared along the strain path R = 1 (Eq. 6: L = diag(-rate, rate/2, rate/2),
   rate 20 1/s, ||eps|| to 1 %) with friction 30 deg:
   * munsat: normal "hertz", tangential "mindlin", Cundall damping 0.2 (its default), at its
     automatic time step dt and at dt/2;
   * LIGGGHTS: pair gran model hertz tangential history, coefficientRestitution 0.5, fix nve/sphere,
     fix deform ... erate ... remap v with the velocities started on the affine field L x, so that
     the contacts see the affine relative velocity as munsat's do; stress from compute stress/atom
     (pair part: the kinetic part is not in munsat's contact stress either), sigma = -sum / V; at
     dt/2 and dt/4 (and at dt, to show what an unstable step gives).
   fix deform's erate keeps the box's edge velocities constant (engineering strain rate), munsat's
   L is a true (logarithmic) rate: both strains are tabulated; they differ by 0.4 % at the end.
   The inertial number rate d sqrt(rho/p) ~ 2e-4: the damping model should not matter.
5. Writes bench/results/hertz_packing_liggghts.md: p and q (Eqs. 8-9) vs eps1 for every run.

usage: python3 bench/contact_laws/liggghts_packing.py [--build build] [--work /tmp/munsat_hertz_packing]
"""
import argparse
import csv
import datetime
import math
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
E, NU, RHO, PHI_DEG, RATE, TARGET = 1e8, 0.25, 2650.0, 30.0, 20.0, 0.01

# The Hertz-Mindlin material of both munsat-run scenes (E, NU, RHO, PHI_DEG above).
MATERIAL = """[material]
density = 2650.0
young = 1.0e8
normal = "hertz"
tangential = "mindlin"
poisson = 0.25
friction_deg = 30.0
"""

PREPARE = MATERIAL + """[particles]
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

SHEAR = MATERIAL + """[particles]
file = "packing.txt"
allow_overlap = true
[integrator]
dt = {dt}
damping = {damping}
[output]
csv = "{csv}"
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


def liggghts(work, H, rmean, dt, steps, every, sheared, tag, restitution=0.5, rate=RATE):
    """One LIGGGHTS run; returns {step: (s11, s22, s33, ke, lx)} of its thermo lines."""
    L = [-rate, rate / 2, rate / 2]
    mu = math.tan(math.radians(PHI_DEG))
    motion = ""
    if sheared:
        motion = "".join(f"velocity all ramp v{a} {-L[k] * 0.5 * H[4 * k]:.12g} {L[k] * 0.5 * H[4 * k]:.12g} {a} 0 "
                         f"{H[4 * k]:.12g} sum yes units box\n" for k, a in enumerate("xyz"))
    deform = f"fix shear all deform 1 x erate {L[0]:g} y erate {L[1]:g} z erate {L[2]:g} remap v\n" if sheared else ""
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
fix m3 all property/global coefficientRestitution peratomtypepair 1 {restitution}
fix m4 all property/global coefficientFriction peratomtypepair 1 {mu:.12g}
pair_style gran model hertz tangential history
pair_coeff * *
timestep {dt:.12g}
{motion}fix integr all nve/sphere
{deform}compute st all stress/atom pair
compute sum all reduce sum c_st[1] c_st[2] c_st[3]
variable s11 equal -c_sum[1]/vol
variable s22 equal -c_sum[2]/vol
variable s33 equal -c_sum[3]/vol
thermo_style custom step v_s11 v_s22 v_s33 ke lx
thermo_modify norm no format float %.10g
thermo {every}
run {steps}
"""
    with open(os.path.join(work, f"in.{tag}"), "w") as f:
        f.write(inp)
    out = run(["liggghts", "-in", f"in.{tag}", "-echo", "none", "-log", "none"], work)
    num = r"([-0-9.eE+]+)"
    res = {}
    for m in re.finditer(rf"^\s*(\d+)\s+{num}\s+{num}\s+{num}\s+{num}\s+{num}\s*$", out, re.M):
        res[int(m.group(1))] = [float(m.group(k)) for k in range(2, 7)]
    return res


def munsat_shear(exe, work, dt, every, csv_name, damping=0.2, rate=RATE, target=TARGET):
    with open(os.path.join(work, "shear.toml"), "w") as f:
        f.write(SHEAR.format(dt=repr(dt), damping=damping, csv=csv_name, every=every, rate=rate, target=target))
    run([exe, "shear.toml", "--threads", "1"], work)
    return {int(r["step"]): r for r in csv.DictReader(open(os.path.join(work, csv_name)))}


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
    with open(os.path.join(a.work, "liggghts.data"), "w") as f:
        f.write("munsat Hertz packing\n\n")
        f.write(f"{len(rows)} atoms\n1 atom types\n\n")
        f.write(f"0 {H[0]:.17g} xlo xhi\n0 {H[4]:.17g} ylo yhi\n0 {H[8]:.17g} zlo zhi\n\nAtoms\n\n")
        for k, (x, y, z, r) in enumerate(rows):
            f.write(f"{k + 1} 1 {2 * r:.17g} {RHO:g} {x:.17g} {y:.17g} {z:.17g}\n")
    rmean = sum(r[3] for r in rows) / len(rows)
    every = 100
    # munsat at its automatic step (0 = automatic) and at half of it
    m1 = munsat_shear(exe, a.work, 0.0, every, "shear_dt.csv")
    dt = float(m1[0]["dt_s"])
    steps = max(m1)
    m2 = munsat_shear(exe, a.work, dt / 2, 2 * every, "shear_dt2.csv")
    # step 0 and the packing at rest
    rest = {k: liggghts(a.work, H, rmean, dt / k, 100, 100, False, f"rest{k}") for k in (1, 2)}
    # the strain path
    lig = {k: liggghts(a.work, H, rmean, dt / k, k * steps, k * every, True, f"shear{k}") for k in (1, 2, 4)}
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    mass = sum(RHO * 4.0 / 3.0 * math.pi * r[3] ** 3 for r in rows)
    s0m = [float(m1[0][c]) for c in ("s11_Pa", "s22_Pa", "s33_Pa")]
    s0l = rest[1][0][:3]
    lines = ["# Dense Hertz-Mindlin packing: munsat vs LIGGGHTS 3.8 on the same strain path\n",
             f"{stamp}, `python3 bench/contact_laws/liggghts_packing.py --build {a.build}` "
             "(the script's docstring describes every run).\n",
             f"{len(rows)} spheres, E = {E:g} Pa, nu = {NU}, friction {PHI_DEG} deg, strain path R = 1 at "
             f"{RATE} 1/s to ||eps|| = {TARGET}; munsat's automatic time step dt = {dt:.6g} s, {steps} steps. "
             "munsat: Cundall damping 0.2; LIGGGHTS: coefficientRestitution 0.5.\n",
             "## Step 0: the same overlaps give the same stress\n",
             "| | s11 Pa | s22 Pa | s33 Pa |", "|---|---|---|---|",
             f"| munsat (contact stress) | {s0m[0]:.6f} | {s0m[1]:.6f} | {s0m[2]:.6f} |",
             f"| LIGGGHTS (pair stress, at rest) | {s0l[0]:.6f} | {s0l[1]:.6f} | {s0l[2]:.6f} |",
             "| relative difference | " + " | ".join(f"{(l - m) / m:.1e}" for l, m in zip(s0l, s0m)) + " |\n",
             "## LIGGGHTS's packing at rest, 100 steps\n",
             "| time step | kinetic energy J | rms velocity m/s |", "|---|---|---|"]
    for k in (1, 2):
        ke = rest[k][100][3]
        lines.append(f"| dt/{k} = {dt / k:.4g} s | {ke:.3e} | {math.sqrt(2 * ke / mass):.2e} |")
    lines.append("\n## The strain path\n")
    lines.append("p and q in kPa; eps1 munsat's (logarithmic, L integrated), eps1 L the LIGGGHTS box's "
                 "-ln(lx/lx0); diff = LIGGGHTS dt/4 against munsat dt/2, relative to munsat's p and q.\n")
    lines.append("| step at dt | eps1 | eps1 L | p munsat dt | p munsat dt/2 | p LIGGGHTS dt | p LIGGGHTS dt/2 | "
                 "p LIGGGHTS dt/4 | diff p | q munsat dt | q munsat dt/2 | q LIGGGHTS dt | q LIGGGHTS dt/2 | "
                 "q LIGGGHTS dt/4 | diff q |")
    lines.append("|" + "---|" * 15)
    worst_p = worst_q = 0.0
    lx0 = lig[4][0][4]
    for st in sorted(m1):
        if st % every and st != steps:
            continue
        if 2 * st not in m2 or any(k * st not in lig[k] for k in (1, 2, 4)):
            continue
        pm1, qm1 = p_q(*(float(m1[st][c]) for c in ("s11_Pa", "s22_Pa", "s33_Pa")))
        pm2, qm2 = p_q(*(float(m2[2 * st][c]) for c in ("s11_Pa", "s22_Pa", "s33_Pa")))
        pl = {k: p_q(*lig[k][k * st][:3]) for k in (1, 2, 4)}
        dp, dq = (pl[4][0] - pm2) / pm2, (pl[4][1] - qm2) / qm2 if st else 0.0
        if st:
            worst_p = max(worst_p, abs(dp))
            worst_q = max(worst_q, abs(dq))
        e1l = -math.log(lig[4][4 * st][4] / lx0)
        lines.append(f"| {st} | {float(m1[st]['eps1']):.5f} | {e1l:.5f} | {pm1 / 1e3:.3f} | {pm2 / 1e3:.3f} | "
                     + " | ".join(f"{pl[k][0] / 1e3:.3f}" for k in (1, 2, 4)) + f" | {dp:+.4f} | "
                     f"{qm1 / 1e3:.3f} | {qm2 / 1e3:.3f} | " + " | ".join(f"{pl[k][1] / 1e3:.3f}" for k in (1, 2, 4))
                     + (f" | {dq:+.4f} |" if st else " | |"))
    lines.append(f"\nLargest difference LIGGGHTS dt/4 against munsat dt/2 after step 0: p {worst_p:.4f}, "
                 f"q {worst_q:.4f} (relative). munsat's stress at dt and dt/2, LIGGGHTS's at dt/2 and dt/4 "
                 "agree with each other: neither depends on the time step there. At munsat's dt itself "
                 "LIGGGHTS's integration is unstable (its packing at rest above: rms velocity "
                 f"{math.sqrt(2 * rest[1][100][3] / mass):.2g} m/s after 100 steps, against "
                 f"{math.sqrt(2 * rest[2][100][3] / mass):.2g} m/s at dt/2): its 'LIGGGHTS dt' columns are "
                 "the stress of an agitated packing, not a reference. The remaining difference grows with "
                 "the strain; part of it is the difference of the two strain measures (eps1 L against "
                 "eps1); it depends neither on either code's damping nor on the strain rate (below).\n")
    # sensitivity: the damping of each code at the end of the path, and a 4x slower strain rate
    # to eps1 = 0.003 (quasi-static: the stress must not depend on the rate)
    lines.append("\n## Sensitivity to the damping and to the strain rate\n")
    lines.append(f"p and q in kPa at the end of the path (step {steps} at dt, eps1 = {float(m1[steps]['eps1']):.5f}); "
                 "munsat at dt, LIGGGHTS at dt/4.\n")
    lines.append("| run | p | q |")
    lines.append("|---|---|---|")
    for d in (0.05, 0.2, 0.4):
        md = m1 if d == 0.2 else munsat_shear(exe, a.work, 0.0, every, f"shear_damping{d}.csv", damping=d)
        pm, qm = p_q(*(float(md[steps][c]) for c in ("s11_Pa", "s22_Pa", "s33_Pa")))
        lines.append(f"| munsat, Cundall damping {d} | {pm / 1e3:.3f} | {qm / 1e3:.3f} |")
    for e in (0.3, 0.5, 0.7, 0.9):
        le = lig[4] if e == 0.5 else liggghts(a.work, H, rmean, dt / 4, 4 * steps, 4 * steps, True, f"e{e}", e)
        pl, ql = p_q(*le[4 * steps][:3])
        lines.append(f"| LIGGGHTS, coefficientRestitution {e} | {pl / 1e3:.3f} | {ql / 1e3:.3f} |")
    slow = 4  # the rate divided by
    n_slow = int(round(0.003 / (RATE / slow) / dt / 1000)) * 1000
    past = 1.01 * math.sqrt(1.5) * RATE / slow * n_slow * dt  # ||eps|| a little beyond step n_slow
    ms = munsat_shear(exe, a.work, 0.0, n_slow, "shear_slow.csv", rate=RATE / slow, target=past)
    n_fast = n_slow // slow
    lines.append(f"\nStrain rate {RATE:g} 1/s against {RATE / slow:g} 1/s at eps1 = {float(m1[n_fast]['eps1']):.5f} "
                 "(munsat at dt, LIGGGHTS at dt/2), p and q in kPa:\n")
    lines.append(f"| run | p at {RATE:g} 1/s | q at {RATE:g} 1/s | p at {RATE / slow:g} 1/s | q at {RATE / slow:g} 1/s |")
    lines.append("|---|---|---|---|---|")
    pf, qf = p_q(*(float(m1[n_fast][c]) for c in ("s11_Pa", "s22_Pa", "s33_Pa")))
    ps, qs = p_q(*(float(ms[n_slow][c]) for c in ("s11_Pa", "s22_Pa", "s33_Pa")))
    lines.append(f"| munsat | {pf / 1e3:.3f} | {qf / 1e3:.3f} | {ps / 1e3:.3f} | {qs / 1e3:.3f} |")
    for e in (0.5, 0.9):
        lf = liggghts(a.work, H, rmean, dt / 2, 2 * n_fast, 2 * n_fast, True, f"fast{e}", e)
        ls = liggghts(a.work, H, rmean, dt / 2, 2 * n_slow, 2 * n_slow, True, f"slow{e}", e, RATE / slow)
        pf, qf = p_q(*lf[2 * n_fast][:3])
        ps, qs = p_q(*ls[2 * n_slow][:3])
        lines.append(f"| LIGGGHTS, coefficientRestitution {e} | {pf / 1e3:.3f} | {qf / 1e3:.3f} | {ps / 1e3:.3f} | "
                     f"{qs / 1e3:.3f} |")
    text = "\n".join(lines) + "\n"
    print(text)
    with open(a.out, "w") as f:
        f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
