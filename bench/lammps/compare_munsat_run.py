#!/usr/bin/python3
"""The same wet packing, contact law and strain path in munsat-run and in LAMMPS (lmp_munsat): the contact and
capillary stresses of the two codes, output step by output step.

What is the same: the initial packing (munsat-run prepares and exports it; the LAMMPS data file holds the same
numbers), the table and u_c, bridges formed at contact (munsat-run's wet stage with max_steps = 0; LAMMPS's
capillary/munsat at its set-up), the strain path R = 1 of Eq. 6 and dt. The contact law is reduced to what both
codes implement identically: monodisperse spheres (munsat-run's k_n = 2 E R1 R2/(R1 + R2) is then LAMMPS
hooke's single k_n = E R), no tangential spring (k_s = 0: LAMMPS's shear history is rotated and fed with the
non-affine relative velocity, munsat-run's with the affine part L l and a YADE-style rotation), no damping
(munsat-run's Cundall damping has no LAMMPS counterpart). Velocity Verlet (LAMMPS) and leapfrog (munsat-run)
give the same positions once LAMMPS starts from v(0) = dt/2 F(0)/m (leapfrog from rest has v(dt/2) = dt F(0)/m).
What still differs, each O(dt^2) per step: the order of the affine and the fluctuating move (munsat-run
x <- (I + L dt) x + v dt, LAMMPS x <- (I + L dt)(x + v dt)) and LAMMPS's box length L0 exp(rate t) against
munsat-run's product of (1 + L dt); and the summation order of the forces on a sphere, whose rounding the
packing's dynamics amplifies. At step 0 only the summation order differs.

Usage: /usr/bin/python3 bench/lammps/compare_munsat_run.py [--count 500] [--steps 2000] [--every 100]
         [--build build] [--table out/water_glass.h5] [--work /tmp/munsat_lammps_compare]
Results: bench/results/lammps_vs_munsat_run.md (and .csv).
"""
import argparse
import csv
import datetime
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "bench", "dem"))
import run_bench as dem  # noqa: E402

R = 12.5e-6
YOUNG = 1e8
GAMMA = 0.073
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1", "OMP_NUM_THREADS": "1"}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--count", type=int, default=500)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--every", type=int, default=100)
    ap.add_argument("--rates", default="20,1e-6", help="strain rates (1/s) of the runs; a tiny one isolates what the "
                    "affine move's order contributes")
    ap.add_argument("--ustar", type=float, default=20.0)
    ap.add_argument("--dt", type=float, default=4e-8)
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--table", default=os.path.join(ROOT, "out", "water_glass.h5"))
    ap.add_argument("--work", default="/tmp/munsat_lammps_compare")
    ap.add_argument("--results", default=os.path.join(ROOT, "bench", "results"))
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    started = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    u_c = a.ustar * GAMMA / R
    packing = os.path.join(a.work, f"packing_{a.count}.txt")
    if not os.path.exists(packing):
        prep = os.path.join(a.work, "prepare.toml")
        with open(prep, "w") as f:
            f.write(f"""[material]
density = 2650.0
young = {YOUNG}
stiffness_ratio = 0.25
friction_deg = 30.0
[particles]
count = {a.count}
radius_min = {R}
radius_max = {R}
[output]
every = 100000
csv = ""
checkpoint = ""
[[stage]]
type = "generate"
porosity = 0.72
seed = 7
[[stage]]
type = "compact"
p = 20.0e3
friction_deg = 0.0
unbalanced_tol = 0.01
stress_tol = 0.01
""")
        dem.run([os.path.join(a.build, "runtime", "munsat-run"), prep, "--quiet", "--export-packing", packing], a.work)
    kn = 2.0 * YOUNG * R * R / (R + R)  # munsat-run's k_n of a monodisperse pair

    def compare(rate):
        # ||eps|| rate of R = 1: rate sqrt(1 + 2 (1/2)^2)
        target = rate * math.sqrt(1.5) * a.dt * (a.steps - 0.5)
        scene = os.path.join(a.work, f"compare_{rate:g}.toml")
        with open(scene, "w") as f:
            f.write(f"""[material]
    density = 2650.0
    young = {YOUNG}
    stiffness_ratio = 0.0
    friction_deg = 30.0
    surface_tension = {GAMMA}
    contact_angle = 0.0
    table = "{a.table}"
    [particles]
    file = "{packing}"
    radius_min = {R}
    radius_max = {R}
    allow_overlap = true
    [integrator]
    damping = 0.0
    dt = {a.dt!r}
    [output]
    every = {a.every}
    csv = "munsat_{rate:g}.csv"
    checkpoint = ""
    [[stage]]
    type = "wet"
    u_c = {u_c!r}
    max_steps = 0
    [[stage]]
    type = "strain_path"
    R = 1.0
    rate = {rate!r}
    target = {target!r}
    """)
        dem.run([os.path.join(a.build, "runtime", "munsat-run"), scene, "--quiet", "--threads", "1"], a.work,
                log=os.path.join(a.work, f"munsat_{rate:g}.log"))
        data = os.path.join(a.work, f"packing_{a.count}.data")
        dem.run(["/usr/bin/python3", os.path.join(ROOT, "examples", "lammps", "packing_to_data.py"), packing, data], a.work)
        lin = os.path.join(a.work, f"in.compare_{rate:g}")
        with open(lin, "w") as f:
            f.write(f"""units si
    atom_style sphere
    atom_modify map array
    boundary p p p
    newton on
    comm_modify vel yes
    read_data {data}
    pair_style hybrid/overlay gran/hooke/history {kn!r} 0.0 0.0 0.0 0.0 0 capillary/munsat {a.table} {GAMMA} 0.0 {u_c!r}
    pair_coeff * * gran/hooke/history
    pair_coeff * * capillary/munsat
    neighbor {0.2 * R!r} bin
    neigh_modify delay 0 every 1 check yes
    fix integ all nve/sphere
    fix strain all deform 1 x trate {-rate!r} y trate {rate / 2!r} z trate {rate / 2!r} remap x
    timestep {a.dt!r}
    compute cont all pressure NULL pair/hybrid gran/hooke/history
    compute cap all capillary/munsat
    fix out all print {a.every} "$(step) $(c_cont[1]:%.17g) $(c_cont[2]:%.17g) $(c_cont[3]:%.17g) $(c_cap[5]:%.17g) $(c_cap[6]:%.17g) $(c_cap[7]:%.17g) $(c_cap[17]:%.17g) $(c_cap[18]:%.17g) $(c_cap[19]:%.17g) $(c_cap[1]:%.17g)" file lammps_{rate:g}.txt screen no
    thermo {a.every}
    # leapfrog's first half-step velocity: v(dt/2) = v(-dt/2) + dt F(0)/m from rest; velocity Verlet's
    # v(dt/2) = v(0) + dt/2 F(0)/m, so v(0) = dt/2 F(0)/m starts both codes on the same trajectory
    run 0 post no
    variable hvx atom {a.dt / 2!r}*fx/mass
    variable hvy atom {a.dt / 2!r}*fy/mass
    variable hvz atom {a.dt / 2!r}*fz/mass
    velocity all set v_hvx v_hvy v_hvz
    run {a.steps}
    """)
        cmd = [os.path.join(a.build, "lammps", "lmp_munsat"), "-in", lin, "-log", "none", "-echo", "none", "-screen", "none"]
        if a.ranks > 1:
            cmd = ["mpirun", "--oversubscribe", "-np", str(a.ranks)] + cmd
        dem.run(cmd, a.work, env=MPI_ENV)
        mr = {int(r["step"]): r for r in csv.DictReader(open(os.path.join(a.work, f"munsat_{rate:g}.csv")))}
        rows = []
        for line in open(os.path.join(a.work, f"lammps_{rate:g}.txt")):
            if line.startswith("#"):
                continue
            v = [float(x) for x in line.split()]
            step = int(v[0])
            if step not in mr or any(r["step"] == step for r in rows):
                continue
            m = mr[step]
            lam = {"cont": v[1:4], "cap": v[4:7], "eq4": v[7:10], "n": v[10]}
            mun = {"cont": [float(m[f"s{k}{k}_Pa"]) for k in (1, 2, 3)], "cap": [float(m[f"cap{k}{k}_Pa"]) for k in (1, 2, 3)],
                   "eq4": [float(m[f"cap_eq4{k}{k}_Pa"]) for k in (1, 2, 3)], "n": float(m["n_bridges"])}

            def pq(s):
                return (s[0] + s[1] + s[2]) / 3.0, s[0] - 0.5 * (s[1] + s[2])

            row = {"rate": rate, "step": step, "bridges_munsat": mun["n"], "bridges_lammps": lam["n"]}
            for key in ("cont", "cap", "eq4"):
                pm, qm = pq(mun[key])
                pl, ql = pq(lam[key])
                row[f"p_{key}_munsat"], row[f"p_{key}_lammps"] = pm, pl
                row[f"q_{key}_munsat"], row[f"q_{key}_lammps"] = qm, ql
                row[f"rel_{key}"] = max(abs(lam[key][k] - mun[key][k]) for k in range(3)) / abs(pm)
            rows.append(row)
        os.makedirs(a.results, exist_ok=True)
        return rows

    rows = []
    for rate in [float(x) for x in a.rates.split(",")]:
        rows += compare(rate)
    out_csv = os.path.join(a.results, "lammps_vs_munsat_run.csv")
    with open(out_csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    cmdline = "/usr/bin/python3 bench/lammps/compare_munsat_run.py " + " ".join(sys.argv[1:])
    lines = [f"# munsat-run vs LAMMPS (capillary/munsat) on the same wet packing ({started})", "",
             f"Command: `{cmdline}`. {a.count} spheres of R = {R:g} m (monodisperse), E = {YOUNG:g} Pa (k_n = {kn:g} N/m), "
             f"k_s = 0, no damping, u_c = {u_c:.6g} Pa (u* = {a.ustar:g}), theta = 0, table {os.path.relpath(a.table, ROOT)}, "
             f"R = 1 at the rates below, dt = {a.dt:g} s, {a.steps} steps, LAMMPS on {a.ranks} rank(s). "
             "munsat-run's CSV holds 12 significant digits. Relative difference = the largest difference of the "
             "diagonal stress components over |p| of munsat-run.", "",
             "| rate (1/s) | step | bridges munsat-run / LAMMPS | p_cont munsat-run (Pa) | rel. diff. contact | p_cap Eq. 5 (Pa) | "
             "rel. diff. Eq. 5 | rel. diff. Eq. 4 |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['rate']:g} | {r['step']} | {r['bridges_munsat']:.0f} / {r['bridges_lammps']:.0f} | {r['p_cont_munsat']:.6g} | "
                     f"{r['rel_cont']:.2e} | {r['p_cap_munsat']:.6g} | {r['rel_cap']:.2e} | {r['rel_eq4']:.2e} |")
    with open(os.path.join(a.results, "lammps_vs_munsat_run.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
