#!/usr/bin/python3
"""Lookup speed-accuracy chart: worst and RMS relative error of F* and V* against the direct
Laplace-Young solve, versus nanoseconds per evaluation, for several table resolutions and both
interpolation schemes, with the closed forms users pick instead and the direct solve itself.

Reproduce (from the repository root, after building into build-table or $MUNSAT_BUILD_DIR):
    /usr/bin/python3 bench/lookup/chart.py [--build DIR] [--families 300] [--gaps 8]
It writes tables to out/lookup_chart/ (generated once, reused), one JSON per resolution to
bench/results/lookup_accuracy_<name>.json, the chart bench/results/lookup_accuracy_speed.png and
a summary bench/results/lookup_accuracy_speed.md.
"""
import argparse
import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# Resolutions: (name, theta nodes, u* count, r count, n_gap). "default" is tables/water_glass.toml.

RESOLUTIONS = [
    ("coarse", "{ min = 0.0, max = 66.0, count = 12 }", 16, 6, 13),
    ("medium", "{ min = 0.0, max = 64.0, count = 17 }", 24, 8, 17),
    ("default", None, None, None, None),
    ("fine", "{ min = 0.0, max = 64.0, count = 33 }", 40, 12, 33),
]

SPEC = """[material]
name = "water on glass ({name})"
surface_tension = 0.073
theta_deg = {theta}
[grid]
ustar = {{ min = 1.0, max = 5000.0, count = {nu} }}
r = {{ min = 1.0, max = 10.0, count = {nr} }}
n_gap = {ng}
[solver]
rel_tol = 1e-10
"""


def run(cmd):
    print("+", " ".join(cmd), file=sys.stderr)
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.environ.get("MUNSAT_BUILD_DIR", os.path.join(ROOT, "build-table")))
    ap.add_argument("--families", type=int, default=300)
    ap.add_argument("--gaps", type=int, default=8)
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--only-plot", action="store_true", help="re-plot from the JSON files")
    a = ap.parse_args()
    gen = os.path.join(a.build, "tablegen", "munsat-tablegen")
    acc = os.path.join(a.build, "bench", "lookup", "lookup_accuracy")
    outdir = os.path.join(ROOT, "out", "lookup_chart")
    resdir = os.path.join(ROOT, "bench", "results")
    os.makedirs(outdir, exist_ok=True)
    results = {}
    for name, theta, nu, nr, ng in RESOLUTIONS:
        jpath = os.path.join(resdir, f"lookup_accuracy_{name}.json")
        if not a.only_plot:
            table = os.path.join(outdir, f"{name}.h5")
            if name == "default":
                spec = os.path.join(ROOT, "tables", "water_glass.toml")
            else:
                spec = os.path.join(outdir, f"{name}.toml")
                text = SPEC.format(name=name, theta=theta, nu=nu, nr=nr, ng=ng)
                if not os.path.exists(spec) or open(spec).read() != text:  # keep the mtime otherwise
                    with open(spec, "w") as f:
                        f.write(text)
            if not os.path.exists(table) or os.path.getmtime(table) < os.path.getmtime(spec):
                print(run([gen, "generate", "--spec", spec, "--out", table, "--threads", "2", "--quiet"]), file=sys.stderr)
            # The default domain: theta in [0, 60] deg (the tables extend beyond 60 so
            # that 60 gets a centred stencil), u* in [1, 5000], r in [1, 10].
            out = run([acc, "--table", table, "--families", str(a.families), "--gaps", str(a.gaps), "--seed", str(a.seed),
                       "--theta-min", "0", "--theta-max", "60", "--ustar-min", "1", "--ustar-max", "5000",
                       "--r-min", "1", "--r-max", "10"])
            with open(jpath, "w") as f:
                f.write(out)
        with open(jpath) as f:
            results[name] = json.load(f)

    fig, axes = plt.subplots(1, 2, figsize=(13, 5.5))
    marker = {"linear": "s", "cubic": "o"}
    colors = {"coarse": "#9ecae1", "medium": "#4292c6", "default": "#08519c", "fine": "#08306b"}
    cf_style = {"willett_regression": ("Willett 2000 regression (YADE)", "#d62728"),
                "willett_simple": ("Willett 2000 simple form", "#ff7f0e"),
                "rabinovich": ("Rabinovich 2005 (equal spheres)", "#2ca02c")}
    rows = []
    for ax, q in zip(axes, ["force", "volume"]):
        for name, d in results.items():
            g = d["grid"]
            label_grid = f"{name} ({g['n_theta']}x{g['n_ustar']}x{g['n_r']}x{g['n_gap']})"
            for m in ["linear", "cubic"]:
                x = d[m]["ns_per_eval"]
                ax.plot(x, d[m][f"worst_{q}"], marker[m], color=colors[name], ms=8,
                        label=f"table {m}, {label_grid}" if q == "force" else None)
                ax.plot(x, d[m][f"rms_{q}"], marker[m], color=colors[name], ms=8, mfc="none")
                if q == "force":
                    rows.append((f"table {m}", label_grid, x, d[m]["worst_force"], d[m]["rms_force"],
                                 d[m]["worst_volume"], d[m]["rms_volume"], d[m]["rupture_mismatch"]))
        d = results.get("default", next(iter(results.values())))
        for key, lab in [("direct_table_tol", "direct solve (rel_tol 1e-10)"), ("direct_rel_tol_1e-8", "direct solve (rel_tol 1e-8)")]:
            if key in d:
                e = d[key]
                ax.plot(e["ns_per_eval"], max(e[f"worst_{q}"], 1e-12), "*", color="k" if "1e-10" in lab else "gray",
                        ms=12, label=lab if q == "force" else None)
                ax.plot(e["ns_per_eval"], max(e[f"rms_{q}"], 1e-12), "*", color="k" if "1e-10" in lab else "gray",
                        ms=12, mfc="none")
                if q == "force":
                    rows.append((lab, "-", e["ns_per_eval"], e["worst_force"], e["rms_force"], e["worst_volume"],
                                 e["rms_volume"], 0))
        if q == "force":
            for key, (lab, c) in cf_style.items():
                e = d[key]
                v = e["within_validity"]
                ax.plot(e["ns_per_eval"], e["worst_force"], "X", color=c, ms=10, label=f"{lab}: all points")
                ax.plot(e["ns_per_eval"], e["rms_force"], "X", color=c, ms=10, mfc="none")
                if v["points"]:
                    ax.plot(e["ns_per_eval"] * 1.15, v["worst_force"], "D", color=c, ms=7,
                            label=f"{lab}: within its stated validity ({v['points']} pts)")
                    ax.plot(e["ns_per_eval"] * 1.15, v["rms_force"], "D", color=c, ms=7, mfc="none")
                rows.append((lab, "all points", e["ns_per_eval"], e["worst_force"], e["rms_force"], None, None, 0))
                rows.append((lab, f"within validity ({v['points']} pts)", e["ns_per_eval"], v["worst_force"],
                             v["rms_force"], None, None, 0))
        target = 1e-4 if q == "force" else 1e-3
        ax.axhline(target, color="k", ls="--", lw=0.8)
        ax.text(2, target * 1.3, f"target {target:g}", fontsize=8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("time per evaluation (ns)")
        ax.set_ylabel(f"relative error of {'F*' if q == 'force' else 'V*'} vs direct solve (filled: worst, open: RMS)")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_title(f"{'F*' if q == 'force' else 'V* (closed forms take V* as input)'}")
    n = results["default"]["samples"]
    dom = results["default"]["domain"]
    fig.suptitle(f"Capillary-table lookup vs closed forms: {n} random points, theta {dom['theta'][0]:g}-{dom['theta'][1]:g} deg, "
                 f"u* {dom['ustar'][0]:g}-{dom['ustar'][1]:g}, r {dom['r'][0]:g}-{dom['r'][1]:g}, gaps incl. last 1 % / 0.1 % before rupture",
                 fontsize=10)
    fig.legend(loc="lower center", ncol=3, fontsize=7.5)
    fig.tight_layout(rect=(0, 0.22, 1, 0.95))
    png = os.path.join(resdir, "lookup_accuracy_speed.png")
    fig.savefig(png, dpi=120)
    md = os.path.join(resdir, "lookup_accuracy_speed.md")
    with open(md, "w") as f:
        f.write("# Lookup speed and accuracy (bench/lookup/chart.py)\n\n")
        f.write(f"Reproduce: `/usr/bin/python3 bench/lookup/chart.py --families {a.families} --gaps {a.gaps} --seed {a.seed}`\n\n")
        f.write(f"{n} points per resolution (same seed, same points): theta, log u*, log r uniform in the default domain, "
                "10 % of samples at each end of the u* and r ranges; per family the gap at contact, one in the last 1 %, "
                "one in the last 0.1 % before rupture, the rest uniform. Reference: direct solve at rel_tol 1e-11. "
                "ns per evaluation from a loop over the sample pairs in cache (bench_lookup gives the DEM-shaped numbers).\n\n")
        f.write("How to choose: the time per step hardly depends on the resolution (one sqrt and one cubic), so pick "
                "the coarsest grid whose worst error suits the study, and keep the cubic scheme: the linear one misplaces "
                "the rupture distance (rupture mismatches = points the lookup calls ruptured while a bridge exists) and "
                "errs by ~10 % near rupture at any resolution. Errors of the cubic scheme fall roughly as the 5th-6th "
                "power of the node spacing; generation time grows with the number of curves (theta x u* x r) and less "
                "than linearly with n_gap. The closed forms are not faster than a table and, even inside their stated "
                "validity, err by tens of percent.\n\n")
        f.write("| method | grid (theta x u* x r x gap) | ns/eval | worst F* | RMS F* | worst V* | RMS V* | rupture mismatches |\n")
        f.write("| --- | --- | --- | --- | --- | --- | --- | --- |\n")
        for r in rows:
            fmt = lambda v: "-" if v is None else f"{v:.2e}"
            f.write(f"| {r[0]} | {r[1]} | {r[2]:.3g} | {fmt(r[3])} | {fmt(r[4])} | {fmt(r[5])} | {fmt(r[6])} | {r[7]} |\n")
    print(f"chart: {png}\nsummary: {md}\nreproduce: /usr/bin/python3 bench/lookup/chart.py --families {a.families} --gaps {a.gaps} --seed {a.seed}")


if __name__ == "__main__":
    main()
