#!/usr/bin/env python3
"""Table 1, Figs. 2-6 and the summary numbers of the paper reproduction, from scripts/paper.py's runs.

Usage: /usr/bin/python3 scripts/plot_paper.py RUN_DIR RESULTS_DIR [--no-plots]
RUN_DIR may also be a set packed by scripts/paper_archive.py (the results need nothing else).

Writes RESULTS_DIR/table1.md (the paper's Table 1 beside ours, with the differences and the
tolerances of the comparison), RESULTS_DIR/summary.json (every number quoted in the README) and, unless
--no-plots, fig2_dense_R0_R1.png ... fig6_capillary_stress.png (and rate_check.png when the
half-rate runs exist). Stress sign: compression positive (Eq. 3), so the capillary stresses of
Eqs. 4, 5 and 10 are negative (tensile); Fig. 6 plots -p_cap, -q_cap (see runtime/wet_README.md).
"""
import glob
import json
import math
import os
import sys
import tarfile
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from timeseries import read_series  # noqa: E402

PAPER = {  # Table 1 of the paper
    ("dense", "dry"): dict(p_kPa=20.6, u_c_kPa=None, S_r_pct=None, porosity=0.370, coordination=6.62),
    ("dense", "wet"): dict(p_kPa=10.0, u_c_kPa=125.0, S_r_pct=0.85, porosity=0.373, coordination=6.52),
    ("loose", "dry"): dict(p_kPa=17.3, u_c_kPa=None, S_r_pct=None, porosity=0.436, coordination=5.17),
    ("loose", "wet"): dict(p_kPa=10.0, u_c_kPa=125.0, S_r_pct=0.50, porosity=0.438, coordination=5.12),
}
TOL = dict(porosity=0.005, coordination=0.15, S_r_pct=0.1)  # the tolerances of the paper comparison
PREP_STAGE = {"dry": 2, "wet": 3}  # the scene's stage (file index) that ends the sample's preparation
PATH_STAGE, TRIAX_STAGE = 4, 5
DENSITY, MEAN_DIAMETER = 2650.0, 25e-6  # examples/paper/*.toml (inertial number)


def select(cols, stage):
    idx = [i for i, s in enumerate(cols["stage"]) if int(s) == stage]
    return {k: [v[i] for i in idx] for k, v in cols.items()}


def last_row(cols, stage):
    sel = select(cols, stage)
    if not sel["step"]:
        return None
    return {k: v[-1] for k, v in sel.items()}


def interp(xs, ys, x):
    for k in range(1, len(xs)):
        if xs[k] >= x:
            t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]) if xs[k] > xs[k - 1] else 1.0
            return ys[k - 1] + t * (ys[k] - ys[k - 1])
    return float("nan")


def unpack(archive, into):
    """A set packed by scripts/paper_archive.py, unpacked into the folder `into`: regular files only,
    relative paths without '..' (anything else refused)."""
    try:
        with tarfile.open(archive) as tar:
            for m in tar.getmembers():
                parts = m.name.split("/")
                if not m.isfile() or m.name.startswith("/") or ".." in parts or len(parts) > 2:
                    sys.exit(f"plot_paper: {archive}: unexpected member {m.name!r} (not a packed paper set)")
                dest = os.path.join(into, *parts)
                os.makedirs(os.path.dirname(dest), exist_ok=True)
                with tar.extractfile(m) as src, open(dest, "wb") as f:
                    f.write(src.read())
    except (tarfile.TarError, EOFError, OSError) as e:
        sys.exit(f"plot_paper: {archive}: not a readable packed paper set ({e})")


def load_runs(run_dir):
    runs = {}
    for done in sorted(glob.glob(os.path.join(run_dir, "*", "done.json"))):
        with open(done) as f:
            info = json.load(f)
        info["series"] = read_series(os.path.join(os.path.dirname(done), "timeseries.csv"))
        runs[info["name"]] = info
    if not runs:
        sys.exit(f"plot_paper: no finished runs (done.json) under {run_dir}")
    return runs


def sample_state(runs, packing, state):
    """The prepared sample (end of its preparation stage), and a check that every run of it saw the same one."""
    rows = []
    for r in runs.values():
        if r["packing"] == packing and r["state"] == state and r["kind"] == "path":
            row = last_row(r["series"], PREP_STAGE[state])
            if row:
                rows.append(row)
    if not rows:
        return None, 0, float("nan")
    keys = ("porosity", "coordination", "p_cont_Pa")
    spread = max(abs(a[k] - rows[0][k]) / max(abs(rows[0][k]), 1e-300) for a in rows for k in keys)
    return rows[0], len(rows), spread


def table1(runs):
    out, lines = {}, []
    lines.append("| quantity | dense dry paper | dense dry munsat | dense wet paper | dense wet munsat | "
                 "loose dry paper | loose dry munsat | loose wet paper | loose wet munsat |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    ours = {}
    for key in PAPER:
        row, n, spread = sample_state(runs, *key)
        if row is None:
            continue
        wet = key[1] == "wet"
        ours[key] = dict(
            p_kPa=(row["p_total_Pa"] if wet else row["p_cont_Pa"]) / 1e3,
            p_cont_kPa=row["p_cont_Pa"] / 1e3,
            u_c_kPa=row["u_c_Pa"] / 1e3 if wet else None,
            S_r_pct=100.0 * row["S_r"] if wet else None,
            porosity=row["porosity"], coordination=row["coordination"],
            coordination_mech=row["coordination_mech"], runs_sharing_this_sample=n, twin_spread=spread)
    names = [("p_kPa", "Initial p (kPa)", "{:.2f}"), ("u_c_kPa", "Imposed u_c (kPa)", "{:.0f}"),
             ("S_r_pct", "Initial S_r (%)", "{:.3f}"), ("porosity", "Initial porosity (-)", "{:.4f}"),
             ("coordination", "Initial coordination number (-)", "{:.3f}")]
    for k, label, fmtk in names:
        cells = [label]
        for key in PAPER:
            pv = PAPER[key][k]
            ov = ours.get(key, {}).get(k)
            cells.append("" if pv is None else fmtk.format(pv))
            cells.append("" if ov is None else fmtk.format(ov))
        lines.append("| " + " | ".join(cells) + " |")
    diffs, ok = [], True
    for key in PAPER:
        if key not in ours:
            ok = False
            continue
        for k, tol in TOL.items():
            pv, ov = PAPER[key][k], ours[key][k]
            if pv is None:
                continue
            d = ov - pv
            passed = abs(d) <= tol
            ok &= passed
            diffs.append(dict(sample=f"{key[0]} {key[1]}", quantity=k, paper=pv, munsat=ov, diff=d, tol=tol,
                              within=passed))
    out["ours"] = {f"{a}_{b}": v for (a, b), v in ours.items()}
    out["differences"] = diffs
    out["all_within_tolerance"] = ok
    lines.append("")
    lines.append("| sample | quantity | paper | munsat | munsat - paper | issue tolerance | within |")
    lines.append("|---|---|---|---|---|---|---|")
    for d in diffs:
        lines.append(f"| {d['sample']} | {d['quantity']} | {d['paper']:g} | {d['munsat']:.4g} | {d['diff']:+.4f} | "
                     f"{d['tol']:g} | {'yes' if d['within'] else 'NO'} |")
    return out, lines


def mohr_coulomb(runs):
    mc = {}
    for packing in ("dense", "loose"):
        r = runs.get(f"{packing}_dry_triaxial")
        if not r:
            continue
        s = select(r["series"], TRIAX_STAGE)
        ratios = [q / p for p, q in zip(s["p_cont_Pa"], s["q_cont_Pa"]) if p > 0]
        if not ratios:
            continue
        M = max(ratios)
        k = ratios.index(M)
        phi = math.degrees(math.asin(3 * M / (6 + M)))
        sphi = math.sin(math.radians(phi))
        mc[packing] = dict(M_compression=M, M_extension=6 * sphi / (3 + sphi), phi_deg=phi,
                           eps1_at_peak=s["eps1"][k], lateral_stress_kPa=s["s22_Pa"][0] / 1e3)
    return mc


def mc_bound(runs, mc):
    """Largest q_cont/p_cont of every path (where p_cont >= a tenth of its start) over the packing's
    compression line M (1 = on the line)."""
    res = {}
    for r in runs.values():
        if r["kind"] != "path" or r["packing"] not in mc:
            continue
        s = select(r["series"], PATH_STAGE)
        M = mc[r["packing"]]["M_compression"]
        p0 = s["p_cont_Pa"][0] if s["p_cont_Pa"] else 0.0
        # a dilatant path can unload a packing to p_cont ~ 0, where q/p means nothing: p_cont >= p0/10
        ratios = [q / p for p, q in zip(s["p_cont_Pa"], s["q_cont_Pa"]) if p >= 0.1 * p0 > 0]
        if ratios:
            res[r["name"]] = max(ratios) / M
    return res


def path_series(runs, packing, state, R, half=False):
    name = f"{packing}_{state}_R{R:g}" + ("_half_rate" if half else "")
    r = runs.get(name)
    return select(r["series"], PATH_STAGE) if r else None


def agreement(runs):
    """Dry vs wet contact stress q_cont, p_cont at a few ||eps||, over the dry sample's initial p_cont (p0)."""
    res = {}
    for packing in ("dense", "loose"):
        for R in (0.0, 0.2, 1.0, 5.0):
            d, w = path_series(runs, packing, "dry", R), path_series(runs, packing, "wet", R)
            if not d or not w:
                continue
            row, p0 = {}, d["p_cont_Pa"][0]
            for e in (0.01, 0.02, 0.05, 0.10):
                qd, qw = interp(d["eps_norm"], d["q_cont_Pa"], e), interp(w["eps_norm"], w["q_cont_Pa"], e)
                pd, pw = interp(d["eps_norm"], d["p_cont_Pa"], e), interp(w["eps_norm"], w["p_cont_Pa"], e)
                if math.isfinite(qd) and math.isfinite(qw):
                    row[f"{e:g}"] = dict(q_dry_kPa=qd / 1e3, q_wet_kPa=qw / 1e3, p_dry_kPa=pd / 1e3,
                                         p_wet_kPa=pw / 1e3, dq_over_p0=(qw - qd) / p0, dp_over_p0=(pw - pd) / p0)
            res[f"{packing}_R{R:g}"] = row
    return res


def capillary(runs):
    """q_cap/p_cap and Bishop/Eq. 4 along the dense wet paths (Fig. 6), all paths reported."""
    res = {}
    for packing in ("dense", "loose"):
        for R in (0.0, 0.2, 1.0, 5.0):
            w = path_series(runs, packing, "wet", R)
            if not w or not w["step"]:
                continue
            pc, qc, pb = w["p_cap_eq4_Pa"], w["q_cap_eq4_Pa"], w["p_bishop_Pa"]
            ratio = [q / p for p, q in zip(pc, qc) if p != 0]
            bish = [b / p for p, b in zip(pc, pb) if p != 0]
            late = [r for e, r in zip(w["eps_norm"], ratio) if e >= 0.01]
            res[f"{packing}_R{R:g}"] = dict(
                q_over_p_cap_end=ratio[-1], q_over_p_cap_max_abs=max(abs(x) for x in ratio),
                q_over_p_cap_min_abs_after_1pct=min(abs(x) for x in late) if late else float("nan"),
                bishop_over_eq4_start=bish[0], bishop_over_eq4_end=bish[-1],
                p_cap_eq4_start_kPa=pc[0] / 1e3, p_cap_eq4_end_kPa=pc[-1] / 1e3, p_bishop_start_kPa=pb[0] / 1e3,
                S_r_start=w["S_r"][0], S_r_end=w["S_r"][-1], bridges_start=w["n_bridges"][0],
                bridges_end=w["n_bridges"][-1], worst_rel_eq4_eq5=max(w["rel_eq4_eq5"]))
    return res


def rate_check(runs):
    """Base rate vs half rate: max |difference| of q_cont and p_cont along the path over max |q_cont|."""
    res = {}
    for packing in ("dense", "loose"):
        for state in ("dry", "wet"):
            for R in (0.0, 0.2, 1.0, 5.0):
                a, b = path_series(runs, packing, state, R), path_series(runs, packing, state, R, half=True)
                if not a or not b:
                    continue
                scale = max(abs(x) for x in a["q_cont_Pa"] + a["p_cont_Pa"])
                dq = dp = 0.0
                for e, q, p in zip(a["eps_norm"], a["q_cont_Pa"], a["p_cont_Pa"]):
                    qb, pb = interp(b["eps_norm"], b["q_cont_Pa"], e), interp(b["eps_norm"], b["p_cont_Pa"], e)
                    if math.isfinite(qb):
                        dq, dp = max(dq, abs(q - qb)), max(dp, abs(p - pb))
                res[f"{packing}_{state}_R{R:g}"] = dict(max_dq_over_scale=dq / scale, max_dp_over_scale=dp / scale)
    return res


def inertial(runs):
    """Inertial number I = rate d sqrt(rho / p_cont) at the lowest p_cont of every path, and the largest.

    A path that unloads its packing (the loose packings liquefy on the isochoric path, the dilatant
    R = 0.2 path empties them) drives I up without bound as p_cont -> 0, whatever the rate: I is
    taken where p_cont >= p0/4 (I at most twice its initial value) and a path that goes below is
    listed as unloaded, with its lowest p_cont. The rate check (half rate) covers the whole path."""
    per_run, worst, unloaded = {}, dict(I=0.0, run=""), {}
    for r in runs.values():
        if r["kind"] != "path":
            continue
        s = select(r["series"], PATH_STAGE)
        if not s["p_cont_Pa"]:
            continue
        p0 = s["p_cont_Pa"][0]
        pall = min(s["p_cont_Pa"])
        if pall < 0.25 * p0:
            unloaded[r["name"]] = dict(p_cont_min_kPa=pall / 1e3, p0_kPa=p0 / 1e3)
        pmin = min(p for p in s["p_cont_Pa"] if p >= 0.25 * p0)
        I = r["rate"] * MEAN_DIAMETER * math.sqrt(DENSITY / pmin)
        per_run[r["name"]] = dict(I=I, rate=r["rate"], p_cont_min_kPa=pmin / 1e3)
        if I > worst["I"]:
            worst = dict(I=I, run=r["name"], p_cont_min_kPa=pmin / 1e3)
    worst["per_run"] = per_run
    worst["unloaded_below_p0_over_4"] = unloaded
    return worst


def plot_paths(runs, mc, packing, Rs, fname, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.4))
    colors = {Rs[0]: "tab:blue", Rs[1]: "tab:red"}
    pmax = 0.0
    for R in Rs:
        for state, ls in (("dry", "-"), ("wet", "--")):
            s = path_series(runs, packing, state, R)
            if not s:
                continue
            p = [x / 1e3 for x in s["p_cont_Pa"]]
            q = [x / 1e3 for x in s["q_cont_Pa"]]
            e = [100 * x for x in s["eps_norm"]]
            lab = f"R = {R:g}, {state}"
            a1.plot(p, q, ls, color=colors[R], label=lab)
            a2.plot(e, q, ls, color=colors[R], label=lab)
            pmax = max(pmax, max(p))
    if packing in mc:
        m = mc[packing]
        xs = [0, 1.05 * pmax]
        a1.plot(xs, [m["M_compression"] * x for x in xs], ":", color="k",
                label=f"Mohr-Coulomb, phi = {m['phi_deg']:.1f} deg (dry triaxial)")
        a1.plot(xs, [-m["M_extension"] * x for x in xs], ":", color="k")
    a1.set_xlabel("p_cont (kPa)")
    a1.set_ylabel("q_cont (kPa)")
    a1.set_xlim(left=0)
    a2.set_xlabel("||eps|| (%)")
    a2.set_ylabel("q_cont (kPa)")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(fname, dpi=110)
    plt.close(fig)


def plot_capillary(runs, fname):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), sharey=True)
    for ax, R in zip(axes, (1.0, 5.0)):
        s = path_series(runs, "dense", "wet", R)
        if not s:
            continue
        e = [100 * x for x in s["eps_norm"]]
        ax.plot(e, [-x / 1e3 for x in s["p_cap_eq4_Pa"]], "-", color="tab:blue", label="-p_cap, muUNSAT (Eq. 4)")
        ax.plot(e, [-x / 1e3 for x in s["p_cap_Pa"]], ":", color="tab:cyan", label="-p_cap, forces (Eq. 5)")
        ax.plot(e, [-x / 1e3 for x in s["q_cap_eq4_Pa"]], "-", color="tab:red", label="-q_cap, muUNSAT (Eq. 4)")
        ax.plot(e, [-x / 1e3 for x in s["p_bishop_Pa"]], "--", color="tab:green", label="-p_cap, Bishop (Eq. 10)")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_title(f"dense wet, R = {R:g}")
        ax.set_xlabel("||eps|| (%)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("capillary stress, tension positive (kPa)")
    fig.suptitle("Fig. 6: capillary stresses, muUNSAT vs Bishop (u_c = 125 kPa)")
    fig.tight_layout()
    fig.savefig(fname, dpi=110)
    plt.close(fig)


def plot_rate_check(runs, fname):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    for ax, packing in zip(axes, ("dense", "loose")):
        for R, c in zip((0.0, 0.2, 1.0, 5.0), ("tab:blue", "tab:orange", "tab:red", "tab:green")):
            for half, ls in ((False, "-"), (True, ":")):
                s = path_series(runs, packing, "wet", R, half)
                if s:
                    ax.plot([100 * x for x in s["eps_norm"]], [x / 1e3 for x in s["q_cont_Pa"]], ls, color=c,
                            label=f"R = {R:g}" + (", half rate" if half else ""))
        ax.set_title(f"{packing} wet: base strain rate (solid) and half of it (dotted)")
        ax.set_xlabel("||eps|| (%)")
        ax.set_ylabel("q_cont (kPa)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(fname, dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    run_dir, res_dir = sys.argv[1], sys.argv[2]
    if os.path.isfile(run_dir):  # a packed set (scripts/paper_archive.py)
        unpacked = tempfile.TemporaryDirectory(prefix="munsat_paper_")
        unpack(run_dir, unpacked.name)
        run_dir = unpacked.name
    plots = "--no-plots" not in sys.argv[3:]
    os.makedirs(res_dir, exist_ok=True)
    runs = load_runs(run_dir)
    t1, lines = table1(runs)
    mc = mohr_coulomb(runs)
    summary = dict(table1=t1, mohr_coulomb=mc, mc_bound=mc_bound(runs, mc), dry_wet_agreement=agreement(runs),
                   capillary=capillary(runs),
                   rate_check=rate_check(runs), inertial_number_max=inertial(runs))
    set_json = os.path.join(run_dir, "set.json")
    if os.path.exists(set_json):
        with open(set_json) as f:
            summary["set"] = json.load(f)
    summary["run_walls_s"] = {n: r["wall_s"] for n, r in runs.items()}
    with open(os.path.join(res_dir, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1, allow_nan=True)
    st = summary.get("set", {})
    head = [f"# Table 1 of the paper beside munsat's ({st.get('kind', '?')} set, {st.get('particles', '?')} spheres per sample)",
            "", "Generated by `scripts/plot_paper.py` from the runs of `scripts/paper.py`"
            + (f" ({st['runs']} runs, wall {st['wall_s']:.0f} s with {st['jobs']} jobs, started {st['started']})"
               if st else "") + ".",
            "Dry p is the contact stress; wet p is the total stress Sigma (Eq. 2) at u_c = 125 kPa. Each sample's",
            "values are taken at the end of its preparation; every strain path of a sample starts from it (the",
            "dry and wet twins share the packing up to the wet stage).", ""]
    cap = summary["capillary"]
    tail = ["", "## Numbers quoted in the README", ""]
    for k in ("dense_R1", "dense_R5"):
        if k in cap:
            c = cap[k]
            tail.append(f"- {k.replace('_', ', ')} wet: q_cap/p_cap = {c['q_over_p_cap_end']:.3f} at the end "
                        f"(|q_cap/p_cap| up to {c['q_over_p_cap_max_abs']:.3f}); Bishop / Eq. 4 p_cap = "
                        f"{c['bishop_over_eq4_start']:.3f} at the start, {c['bishop_over_eq4_end']:.3f} at the end; "
                        f"worst |Eq. 4 - Eq. 5| relative {c['worst_rel_eq4_eq5']:.2e}")
    for p, m in mc.items():
        tail.append(f"- {p} dry triaxial (lateral {m['lateral_stress_kPa']:.1f} kPa): peak q/p = {m['M_compression']:.3f}, "
                    f"phi = {m['phi_deg']:.1f} deg at eps1 = {100 * m['eps1_at_peak']:.1f} %")
    mb = summary["mc_bound"]
    if mb:
        w = max(mb.items(), key=lambda kv: kv[1])
        tail.append(f"- Mohr-Coulomb bound: the largest q_cont/p_cont of any path is {w[1]:.3f} x the packing's "
                    f"line ({w[0]}); paths above it: {sum(1 for v in mb.values() if v > 1.0)} of {len(mb)}")
    ag = summary["dry_wet_agreement"]
    if ag:
        tail += ["", "Dry vs wet contact stress: (q_cont wet - q_cont dry) / p0 at ||eps|| = 1, 2, 5, 10 %, with p0 the",
                 "dry sample's initial p (20.6 / 17.3 kPa); then the same for p_cont:", "",
                 "| packing, path | dq 1 % | dq 2 % | dq 5 % | dq 10 % | dp 1 % | dp 2 % | dp 5 % | dp 10 % |",
                 "|---|---|---|---|---|---|---|---|---|"]
        for k, row in ag.items():
            es = ("0.01", "0.02", "0.05", "0.1")
            cells = [f"{100 * row[e]['dq_over_p0']:+.1f} %" if e in row else "" for e in es]
            cells += [f"{100 * row[e]['dp_over_p0']:+.1f} %" if e in row else "" for e in es]
            tail.append(f"| {k.replace('_', ', ')} | " + " | ".join(cells) + " |")
    I = summary["inertial_number_max"]
    if I.get("run"):
        tail.append(f"- largest inertial number along the paths (where p_cont >= p0/4): {I['I']:.2e} ({I['run']}, "
                    f"p_cont down to {I['p_cont_min_kPa']:.2f} kPa)")
        ul = I["unloaded_below_p0_over_4"]
        if ul:
            tail.append("- paths that unload their packing below p0/4 (liquefaction, loss of contacts): " +
                        ", ".join(f"{k} (p_cont down to {v['p_cont_min_kPa']:.2f} kPa)" for k, v in sorted(ul.items())))
    rc = summary["rate_check"]
    if rc:
        w = max(rc.items(), key=lambda kv: kv[1]["max_dq_over_scale"])
        tail.append(f"- half strain rate vs base: largest q_cont difference {100 * w[1]['max_dq_over_scale']:.2f} % "
                    f"of the path's stress scale ({w[0]}); all {len(rc)} paths in summary.json")
    with open(os.path.join(res_dir, "table1.md"), "w") as f:
        f.write("\n".join(head + lines + tail) + "\n")
    print("\n".join(lines + tail))
    if plots:
        plot_paths(runs, mc, "dense", (0.0, 1.0), os.path.join(res_dir, "fig2_dense_R0_R1.png"),
                   "Fig. 2: dense packing, R = 0 (contractant) and R = 1 (isochoric)")
        plot_paths(runs, mc, "dense", (5.0, 0.2), os.path.join(res_dir, "fig3_dense_R5_R02.png"),
                   "Fig. 3: dense packing, R = 5 (contractant) and R = 0.2 (dilatant)")
        plot_paths(runs, mc, "loose", (0.0, 1.0), os.path.join(res_dir, "fig4_loose_R0_R1.png"),
                   "Fig. 4: loose packing, R = 0 (contractant) and R = 1 (isochoric)")
        plot_paths(runs, mc, "loose", (5.0, 0.2), os.path.join(res_dir, "fig5_loose_R5_R02.png"),
                   "Fig. 5: loose packing, R = 5 (contractant) and R = 0.2 (dilatant)")
        plot_capillary(runs, os.path.join(res_dir, "fig6_capillary_stress.png"))
        if rc:
            plot_rate_check(runs, os.path.join(res_dir, "rate_check.png"))
        print(f"plot_paper: figures in {res_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
