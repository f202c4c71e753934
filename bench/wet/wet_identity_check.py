#!/usr/bin/env python3
"""Eq. 4 vs Eq. 5 on the wet benchmark scene at every output step.

Runs bench/wet/shear_wet.toml (the DEM benchmark packing, 10,000 spheres, wet at u* = 20 with
bridges at every contact, sheared along R = 1) with a row every --every steps and reports, per
row, the relative difference of the capillary stress by Eq. 4 (tabulated microstructure tensors
rotated to each bridge's axis) and by Eq. 5 (sum of bridge forces times the bridge's length),
with the tabulated mu_Ssw, mu_Gamma and with their closed forms from the interpolated filling
angles; plus S_r, the bridge count, p and q of sigma_cap, Sigma and Bishop's term.

  python3 bench/wet/wet_identity_check.py [--munsat ${MUNSAT_BUILD_DIR:-build}/runtime/munsat-run]
      [--packing /tmp/munsat_wet_bench/packing.txt] [--table out/water_glass.h5] [--steps 1000] [--every 100]
Writes bench/results/wet_identity_check.md.
"""
import argparse
import csv
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
GAMMA = 0.073


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--munsat", default=os.path.join(os.environ.get("MUNSAT_BUILD_DIR", os.path.join(ROOT, "build")),
                                                     "runtime", "munsat-run"))
    ap.add_argument("--packing", default="/tmp/munsat_wet_bench/packing.txt")
    ap.add_argument("--table", default=os.path.join(ROOT, "out", "water_glass.h5"))
    ap.add_argument("--ustar", type=float, default=20.0)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--every", type=int, default=100)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "wet_identity_check.md"))
    a = ap.parse_args()
    radii = []
    with open(a.packing) as f:
        lines = f.read().splitlines()[2:]
        radii = [float(l.split()[3]) for l in lines if l.strip()]
    r_mean = sum(radii) / len(radii)
    u_c = a.ustar * GAMMA / r_mean
    csvp = "/tmp/munsat_wet_identity.csv"
    cmd = [a.munsat, os.path.join(HERE, "shear_wet.toml"), "--threads", str(a.threads), "--quiet",
           "--set", f"particles.file={a.packing!r}".replace("'", '"'), "--set", f'material.table="{os.path.abspath(a.table)}"',
           "--set", f"stage.0.u_c={u_c!r}", "--set", f"stage.1.max_steps={a.steps}", "--set", f"output.every={a.every}",
           "--set", f'output.csv="{csvp}"']
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    subprocess.run(cmd, check=True, env=env)
    rows = list(csv.DictReader(open(csvp)))
    g = lambda r, k: float(r[k])
    worst = max(g(r, "rel_eq4_eq5") for r in rows)
    worst_c = max(g(r, "rel_eq4closed_eq5") for r in rows)
    with open(a.out, "w") as o:
        o.write("# Eq. 4 vs Eq. 5 on the wet benchmark scene\n\n")
        o.write(f"`python3 bench/wet/wet_identity_check.py --steps {a.steps} --every {a.every}`: "
                f"{len(radii)} spheres, u_c = {u_c:.6g} Pa (u* = {a.ustar:g} at the mean radius), theta = 0, "
                f"table {os.path.relpath(a.table, ROOT)}, munsat-run {os.path.relpath(a.munsat, ROOT)}, "
                f"R = 1 shear at 20 1/s, {len(rows)} output rows.\n\n")
        o.write(f"Worst relative difference ||Eq.4 - Eq.5||_F / ||Eq.5||_F over the rows: **{worst:.3g}** with the "
                f"tabulated tensors, **{worst_c:.3g}** with mu_Ssw, mu_Gamma in closed form from the interpolated "
                f"filling angles (mu_Vw = V* and mu_Saw stay interpolated; target 1e-6).\n\n")
        o.write("The identity is exact per bridge (direct solves: ~1e-11), so this is the lookup's interpolation error of "
                "F* against that of the tensors, at contact for nearly every bridge, in u* (19-21) and r = R2/R1 "
                "(1-1.105, the first interval of the r axis, whose stencil is one-sided). Per bridge, quantity by "
                "quantity: `build/bench/lookup/tensor_accuracy --table TABLE --theta-min 0 --theta-max 0 --ustar-min 19 "
                "--ustar-max 21 --r-min 1 --r-max 1.1053 --contact-only 1`; asserted against direct solves by "
                "`LookupAccuracy.Eq4TensorsAndIdentityAtTheWetBenchmarkBox` (tests/test_lookup_accuracy.cpp). "
                "With the 10-node r axis and linear tensor interpolation (before commit 03b1ff0) this scene gave "
                "2.32e-06 (7.56e-07 closed form).\n\n")
        o.write("| step | bridges | contacts | S_r | p_cap (Pa) | q_cap (Pa) | p_cap Eq.4 (Pa) | rel Eq.4/Eq.5 | "
                "rel closed | overlap effect | p_total (Pa) | p_bishop (Pa) | p_Vw | p_Ssw | p_Saw | p_Gamma |\n")
        o.write("|" + "---|" * 16 + "\n")
        for r in rows:
            o.write(f"| {r['step']} | {r['n_bridges']} | {r['n_contacts']} | {g(r, 'S_r'):.5g} | {g(r, 'p_cap_Pa'):.6g} | "
                    f"{g(r, 'q_cap_Pa'):.5g} | {g(r, 'p_cap_eq4_Pa'):.6g} | {g(r, 'rel_eq4_eq5'):.3g} | "
                    f"{g(r, 'rel_eq4closed_eq5'):.3g} | {g(r, 'rel_overlap'):.3g} | {g(r, 'p_total_Pa'):.6g} | "
                    f"{g(r, 'p_bishop_Pa'):.5g} | {g(r, 'p_Vw_Pa'):.4g} | {g(r, 'p_Ssw_Pa'):.4g} | {g(r, 'p_Saw_Pa'):.5g} | "
                    f"{g(r, 'p_Gamma_Pa'):.3g} |\n")
    print(f"worst rel Eq.4/Eq.5: tabulated {worst:.3g}, closed-form Ssw/Gamma {worst_c:.3g}; {a.out}")


if __name__ == "__main__":
    sys.exit(main())
