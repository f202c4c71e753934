# Two spheres with one capillary bridge in YADE's Law2_ScGeom_CapillaryPhys_Capillarity, reading the
# capillary files written by `munsat-tablegen export-yade`, against `munsat-tablegen solve` (direct
# Laplace-Young solve) at the same (r, theta, u*, d*).
#
#   munsat-tablegen export-yade --theta 0 --out-dir out/yade_theta0          # the ten M(r=X) files
#   CAPDIR=out/yade_theta0 TABLEGEN=build-wet/tablegen/munsat-tablegen \
#     yade -n -x bench/wet/yade_two_spheres.py
#
# Environment: CAPDIR (directory holding M(r=1) ... M(r=10); YADE opens them in its working directory,
# so the script chdirs there), TABLEGEN (munsat-tablegen), THETA (the files' contact angle, default 0),
# USTAR (default "20,g:20,137.3": the paper's u*, the files' grid u* nearest 20, and another u*
# between grid suctions), RATIOS (default
# "1,1.5,2.6": two radius ratios YADE has files for, one it interpolates), OUT (markdown report,
# default bench/results/yade_two_spheres.md), MUNSAT_ROOT (default: the working directory). Each pair sits far from the others; the spheres are
# fixed; bridges are created at a distance (createDistantMeniscii) and the force read from
# phys.fCap after two steps. YADE interpolates linearly in u*, d* and r: agreement is expected at
# the level of that interpolation error, and at round-off where (d*, u*) hits a grid node.
import json, math, os, subprocess, sys, time

ROOT = os.path.abspath(os.environ.get("MUNSAT_ROOT", os.getcwd()))  # yade's execfile has no usable __file__
capdir = os.path.abspath(os.environ.get("CAPDIR", os.path.join(ROOT, "out", "yade_theta0")))
tablegen = os.path.abspath(os.environ.get("TABLEGEN", os.path.join(ROOT, "build-wet", "tablegen", "munsat-tablegen")))
theta = float(os.environ.get("THETA", "0"))
ustar_tokens = os.environ.get("USTAR", "20,g:20,137.3").split(",")  # g:X = the files' grid u* nearest X
ratios = [float(v) for v in os.environ.get("RATIOS", "1,1.5,2.6").split(",")]
out_md = os.path.abspath(os.environ.get("OUT", os.path.join(ROOT, "bench", "results", "yade_two_spheres.md")))  # before the chdir

gamma = 0.073
R2 = 1e-4


def read_grid(path):
    """Block distances and the u* column of the first block of a capillary file."""
    with open(path) as f:
        tok = f.read().split()
    r, nd, k = float(tok[0]), int(tok[1]), 2
    dists, us = [], []
    for b in range(nd):
        n = int(tok[k]); k += 8
        rows = [[float(x) for x in tok[k + 8 * i:k + 8 * i + 8]] for i in range(n)]
        k += 8 * n
        dists.append(rows[-1][0])
        if b == 0:
            us = [row[1] for row in rows]
    return r, dists, us


def solve(r, ustar, gap):
    p = subprocess.run([tablegen, "solve", "--r", repr(r), "--theta", repr(theta), "--ustar", repr(ustar),
                        "--gap", repr(gap)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        return None
    return json.loads(p.stdout)


def rupture(r, ustar):
    p = subprocess.run([tablegen, "rupture", "--r", repr(r), "--theta", repr(theta), "--ustar", repr(ustar)],
                       stdout=subprocess.PIPE, text=True, check=True)
    return json.loads(p.stdout)["gap"]


os.chdir(capdir)  # YADE opens M(r=X) in the working directory when the engine is constructed
_, grid_d, grid_u = read_grid(os.path.join(capdir, "M(r=1)"))
ustars = [min(grid_u, key=lambda g: abs(math.log(max(g, 1e-300) / float(t[2:])))) if t.startswith("g:") else float(t)
          for t in ustar_tokens]
results = []
for ustar in ustars:
    # a fresh scene per suction (capillaryPressure is global)
    O.reset()
    uc = ustar * gamma / R2
    mat = O.materials.append(FrictMat(young=1e8, poisson=0.25, frictionAngle=0.5, density=2650))
    cases = []
    x = 0.0
    for r in ratios:
        R1 = R2 / r
        fname = "M(r=%s)" % ("%g" % r)
        if os.path.exists(os.path.join(capdir, fname)):
            _, dists, _ = read_grid(os.path.join(capdir, fname))
        else:
            dists = None
        drupt = rupture(r, ustar)
        # gaps: contact, block distances (nodes) near fractions of d_rupt, midway between nodes, near rupture
        gaps = [0.0]
        for frac in (0.1, 0.3, 0.5, 0.7, 0.9):
            if dists:
                step = dists[1] - dists[0]
                k = min(int(round(frac * drupt / step)), len(dists) - 2)
                for g in (dists[k], 0.5 * (dists[k] + dists[k + 1])):
                    if 0 < g < drupt:
                        gaps.append(g)
            else:
                gaps.append(frac * drupt)
        gaps.append(0.97 * drupt)
        for g in sorted(set(gaps)):
            D = g * R2
            a = O.bodies.append(sphere((x, 0, 0), R1, material=mat, fixed=True))
            b = O.bodies.append(sphere((x + R1 + R2 + D, 0, 0), R2, material=mat, fixed=True))
            cases.append({"r": r, "gap": g, "ids": (a, b), "on_node": bool(dists) and g in dists, "drupt": drupt})
            x += 10 * R2
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=1.6)]),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=1.6)],
                        [Ip2_FrictMat_FrictMat_CapillaryPhys()],
                        [Law2_ScGeom_FrictPhys_CundallStrack(neverErase=True)]),
        Law2_ScGeom_CapillaryPhys_Capillarity(capillaryPressure=uc, surfaceTension=gamma, createDistantMeniscii=True),
        NewtonIntegrator(damping=0.2),
    ]
    O.dt = 1e-9
    O.run(2, True)
    for c in cases:
        a, b = c["ids"]
        ref = solve(c["r"], ustar, c["gap"])
        row = {"ustar": ustar, "r": c["r"], "gap": c["gap"], "gap_over_drupt": c["gap"] / c["drupt"],
               "on_node": c["on_node"]}
        if O.interactions.has(a, b) and O.interactions[a, b].isReal:
            ph = O.interactions[a, b].phys
            row["F_yade"] = ph.fCap.norm() / (2 * math.pi * gamma * R2)
            row["V_yade"] = ph.vMeniscus / R2 ** 3
            row["d_yade"] = -O.interactions[a, b].geom.penetrationDepth / R2
        else:
            row["F_yade"] = row["V_yade"] = float("nan")
        if ref:
            row["F_ref"], row["V_ref"] = ref["force"], ref["volume"]
            row["F_err"] = (row["F_yade"] - ref["force"]) / ref["force"]
            row["V_err"] = (row["V_yade"] - ref["volume"]) / ref["volume"]
        results.append(row)

lines = ["# YADE's capillary law on munsat's exported files vs munsat-tablegen solve (two spheres)", "",
         f"Generated {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} by "
         "`" + " ".join(f"{k}={os.environ[k]}" for k in ("CAPDIR", "TABLEGEN", "THETA", "USTAR", "RATIOS", "OUT")
                  if k in os.environ) + " yade -n -x bench/wet/yade_two_spheres.py` "
         f"with files from `munsat-tablegen export-yade --theta {theta:g} --out-dir {os.path.relpath(capdir, ROOT)} ...` "
         f"(read from M(r=1): {len(grid_d)} distance blocks up to d* = {grid_d[-1]:.6g}, u* = 0 then {len(grid_u) - 1} "
         f"geometric values {grid_u[1]:g} ... {grid_u[-1]:g}).", "",
         "F* = |fCap| / (2 pi gamma R2), V* = vMeniscus / R2^3 read from YADE's CapillaryPhys; reference: "
         "`munsat-tablegen solve --gap` at the same r, theta, u*, d*. r = 2.6 has no file: YADE interpolates "
         "between M(r=2) and M(r=3). 'node' = d* on a block distance (u* never is: YADE interpolates in u*).", "",
         "| u* | r | d* | d*/d_rupt | node | F* YADE | F* solve | rel. err F | V* YADE | V* solve | rel. err V |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
for w in results:
    lines.append(f"| {w['ustar']:g} | {w['r']:g} | {w['gap']:.5f} | {w['gap_over_drupt']:.3f} | {'yes' if w['on_node'] else ''} | "
                 f"{w['F_yade']:.6f} | {w.get('F_ref', float('nan')):.6f} | {w.get('F_err', float('nan')):+.2e} | "
                 f"{w['V_yade']:.6g} | {w.get('V_ref', float('nan')):.6g} | {w.get('V_err', float('nan')):+.2e} |")
FILE_R = (1.0, 1.1, 1.25, 1.5, 1.75, 2.0, 3.0, 4.0, 5.0, 10.0)
grid_set = set(grid_u)
lines.append("")
lines.append("Summary (max |relative error| over d* < 0.9 d_rupt; near rupture YADE's d* interpolation ramps the force "
             "to 0 over the last block interval, see the table):")
for key, label in (("F_err", "F*"), ("V_err", "V*")):
    for which, sel in (("grid u*, d* on a block, r of a file (format check: round-off expected)",
                        lambda w: w["ustar"] in grid_set and w["on_node"] and w["r"] in FILE_R),
                       ("u* between grid values, d* on a block, r of a file",
                        lambda w: w["ustar"] not in grid_set and w["on_node"] and w["r"] in FILE_R),
                       ("any u*, d* between blocks, r of a file", lambda w: not w["on_node"] and w["r"] in FILE_R),
                       ("interpolated r", lambda w: w["r"] not in FILE_R)):
        errs = [abs(w[key]) for w in results if key in w and sel(w) and w["gap_over_drupt"] < 0.9 and not math.isnan(w[key])]
        if errs:
            lines.append(f"- {label}, {which}: {max(errs):.2e}")
text = "\n".join(lines) + "\n"
print(text)
os.makedirs(os.path.dirname(out_md), exist_ok=True)
with open(out_md, "w") as f:
    f.write(text)
sys.exit(0)
