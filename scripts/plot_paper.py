#!/usr/bin/env python3
"""Table 1, Figs. 2-6 and the summary numbers of the paper reproduction, from scripts/paper.py's runs.

Usage: /usr/bin/python3 scripts/plot_paper.py RUN_DIR RESULTS_DIR [--no-plots]
RUN_DIR is a set of scripts/paper.py: either one seed (the run folders dense_dry_R0, ... directly
under it) or one sub-folder per seed (RUN_DIR/seed1, RUN_DIR/seed2, ..., each holding the run
folders), or such a set packed by scripts/paper_archive.py, in one file or a folder of its parts
(the results need nothing else).

Writes RESULTS_DIR/table1.md (the paper's Table 1 beside ours over the seeds, and every ratio the
README quotes: mean +- standard deviation over the seeds and each seed's value), RESULTS_DIR/summary.json
(the same numbers, per seed under "per_seed" and aggregated under "over_seeds") and, unless
--no-plots, fig2_dense_R0_R1.png ... fig6_capillary_stress.png of the first seed (and rate_check.png
when a seed has the half-rate runs). Stress sign: compression positive (Eq. 3), so the capillary
stresses of Eqs. 4, 5 and 10 are negative (tensile); Fig. 6 plots -p_cap, -q_cap (see runtime/wet_README.md).
"""
import glob
import json
import math
import os
import re
import statistics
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
TOL = dict(porosity=0.005, S_r_pct=0.1)  # the tolerances of the paper comparison (Z: difference stated only)
# the coordination numbers munsat writes, each compared with the paper's Z (which does not name its rule)
Z_RULES = (("coordination", "Z, touching pairs"), ("coordination_mech", "Z, touching, rattlers excluded"),
           ("coordination_near", "Z, pairs closer than 1.01 (R1 + R2)"))
PREP_STAGE = {"dry": 2, "wet": 3}  # the scene's stage (file index) that ends the sample's preparation
PATH_STAGE, TRIAX_STAGE = 4, 5
DENSITY, MEAN_DIAMETER = 2650.0, 25e-6  # examples/paper/*.toml (inertial number)
PACKINGS, PATHS_R = ("dense", "loose"), (0.0, 0.2, 1.0, 5.0)
STRAINS = (0.02, 0.05, 0.10)  # the ||eps|| at which the path ratios are quoted
WET_P_TARGET = 10e3  # the wet samples' total p (Table 1)
START_WINDOW, DROP_FRACTION = 0.01, 0.25  # a "drop at the start": p_cont < p0/4 within ||eps|| <= 1 %
PEAK_DROP, PLATEAU_WINDOW, PLATEAU_CHANGE = 0.03, 0.03, 0.02  # triaxial: true peak, plateau tests
STRAIN_WINDOW = 0.05  # triaxial: q/p and eps_v averaged over consecutive windows of eps1 this wide
SEED_DIR = re.compile(r"seed(\d+)")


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


def at_strain(cols, x, key):
    """The value of key where eps_norm first reaches x on the path stage (linear interpolation; NaN beyond the path)."""
    path = select(cols, PATH_STAGE)
    return interp(path["eps_norm"], path[key], x)


def ratio(a, b):
    return a / b if b and math.isfinite(a) and math.isfinite(b) else float("nan")


def finite(vals):
    return [v for v in vals if v is not None and isinstance(v, (int, float)) and math.isfinite(v)]


def fmt_stat(vals):
    """mean +- standard deviation of the finite values (the value alone for one, n/a for none)."""
    vals = finite(vals)
    if not vals:
        return "n/a"
    if len(vals) == 1:
        return f"{vals[0]:.4g}"
    return f"{statistics.mean(vals):.4g} +- {statistics.stdev(vals):.2g}"


def over(per_seed):
    """{seed: value} -> mean, standard deviation (None for fewer than two), min, max and n of the
    finite values, and every seed's value."""
    v = finite(per_seed.values())
    return dict(mean=statistics.mean(v) if v else None, sd=statistics.stdev(v) if len(v) > 1 else None,
                min=min(v) if v else None, max=max(v) if v else None, n=len(v), per_seed=dict(per_seed))


def seed_dirs(run_dir):
    """[(label, folder)]: the sub-folders seed1, seed2, ... in the order of their number, or
    [(None, run_dir)] when there are none (a single-seed set)."""
    found = sorted((int(m.group(1)), n) for n in os.listdir(run_dir)
                   if (m := SEED_DIR.fullmatch(n)) and os.path.isdir(os.path.join(run_dir, n)))
    return [(n, os.path.join(run_dir, n)) for _, n in found] or [(None, run_dir)]


def command_seed(runs):
    """The packing seed the runs' commands set (stage.0.seed, the last --set wins), 1 (the scenes'
    seed) when none does; None when the runs disagree."""
    seeds = set()
    for r in runs.values():
        if r.get("seed") is not None:  # scripts/paper.py records it (a test branched from a preparation
            seeds.add(int(r["seed"]))  # resumes it: its command does not repeat the seed)
            continue
        sets = [c.split("=", 1)[1] for c in r.get("command", []) if c.startswith("stage.0.seed=")]
        seeds.add(int(sets[-1]) if sets else 1)
    return seeds.pop() if len(seeds) == 1 else None


def packed_parts(path):
    """The files of a set packed by scripts/paper_archive.py: [path] for one file, the folder's
    *.tar.xz for a folder of parts (one holding no run folders of its own), else []."""
    if os.path.isfile(path):
        return [path]
    if os.path.isdir(path) and not glob.glob(os.path.join(path, "*", "done.json")) and \
            seed_dirs(path)[0][0] is None:
        return sorted(glob.glob(os.path.join(path, "*.tar.xz")))
    return []


def unpacked_set(path, prefix):
    """A set packed by scripts/paper_archive.py (one file or a folder of parts), unpacked into a
    temporary folder (returned; it lives as long as the object), or None when `path` is not packed."""
    packed = packed_parts(path)
    if not packed:
        return None
    folder = tempfile.TemporaryDirectory(prefix=prefix)
    for part in packed:
        unpack(part, folder.name)
    return folder


def unpack(archive, into):
    """A set packed by scripts/paper_archive.py, unpacked into the folder `into`: regular files only,
    relative paths without '..', at most seedN/run/file deep (anything else refused). Parts of one
    set unpack into one folder; a file two parts hold must be the same bytes in both."""
    try:
        with tarfile.open(archive) as tar:
            for m in tar.getmembers():
                parts = m.name.split("/")
                if not m.isfile() or m.name.startswith("/") or ".." in parts or len(parts) > 3 or \
                        (len(parts) == 3 and not SEED_DIR.fullmatch(parts[0])):
                    sys.exit(f"plot_paper: {archive}: unexpected member {m.name!r} (not a packed paper set)")
                dest = os.path.join(into, *parts)
                os.makedirs(os.path.dirname(dest), exist_ok=True)
                with tar.extractfile(m) as src:
                    data = src.read()
                if os.path.exists(dest):
                    with open(dest, "rb") as f:
                        if f.read() != data:
                            sys.exit(f"plot_paper: {archive}: {m.name} differs from the one another part holds "
                                     "(parts of different sets?)")
                    continue
                with open(dest, "wb") as f:
                    f.write(data)
    except (tarfile.TarError, EOFError, OSError) as e:
        sys.exit(f"plot_paper: {archive}: not a readable packed paper set ({e})")


def load_runs(run_dir):
    runs = {}
    for done in sorted(glob.glob(os.path.join(run_dir, "*", "done.json"))):
        with open(done) as f:
            info = json.load(f)
        info["series"] = read_series(os.path.join(os.path.dirname(done), "timeseries.csv"))
        info["name"] = os.path.basename(os.path.dirname(done))  # the run's folder, within its seed's
        runs[info["name"]] = info
    if not runs:
        sys.exit(f"plot_paper: no finished runs (done.json) under {run_dir}")
    return runs


def read_json(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def path_runs(runs):
    return [runs[n] for n in sorted(runs) if runs[n]["kind"] == "path"]


def prep_end(runs, r):
    """The row that ends run r's sample preparation: in r's own series, else in its packing's
    preparation run (kind "prep"); None when neither has it."""
    stage = PREP_STAGE[r["state"]]
    row = last_row(r["series"], stage)
    if row is None:
        for p in runs.values():
            if p["kind"] == "prep" and p["packing"] == r["packing"]:
                row = last_row(p["series"], stage)
                if row:
                    break
    return row


def dry_p0(runs, packing):
    """The dry sample's initial p (p_cont at the end of its preparation), the paper's value when it has no runs."""
    for r in path_runs(runs):
        if r["packing"] == packing and r["state"] == "dry":
            row = prep_end(runs, r)
            if row:
                return row["p_cont_Pa"]
    return PAPER[(packing, "dry")]["p_kPa"] * 1e3


def path_series(runs, packing, state, R, half=False):
    name = f"{packing}_{state}_R{R:g}" + ("_half_rate" if half else "")
    r = runs.get(name)
    return select(r["series"], PATH_STAGE) if r else None


def sample_state(runs, packing, state):
    """The prepared sample (end of its preparation stage), and a check that every run of it saw the same one."""
    rows = [row for r in path_runs(runs) if r["packing"] == packing and r["state"] == state
            for row in [prep_end(runs, r)] if row]
    if not rows:
        return None, 0, float("nan")
    keys = ("porosity", "coordination", "p_cont_Pa")
    spread = max(abs(a[k] - rows[0][k]) / max(abs(rows[0][k]), 1e-300) for a in rows for k in keys)
    return rows[0], len(rows), spread


def table1(runs):
    """Our Table 1 quantities of the four samples (one seed)."""
    ours = {}
    for key in PAPER:
        row, n, spread = sample_state(runs, *key)
        if row is None:
            continue
        wet = key[1] == "wet"
        ours[f"{key[0]}_{key[1]}"] = dict(
            p_kPa=(row["p_total_Pa"] if wet else row["p_cont_Pa"]) / 1e3,
            p_cont_kPa=row["p_cont_Pa"] / 1e3,
            u_c_kPa=row["u_c_Pa"] / 1e3 if wet else None,
            S_r_pct=100.0 * row["S_r"] if wet else None,
            porosity=row["porosity"], coordination=row["coordination"],
            coordination_mech=row["coordination_mech"], coordination_near=row.get("coordination_near"),
            runs_sharing_this_sample=n, twin_spread=spread)
    return dict(ours=ours)


def triaxial(runs):
    """The dry triaxial tests: peak q/p and whether it is a true peak (before the end, the end at
    least 3 % below it); q/p over the last 3 % of eps1 and whether it is a plateau (it changes there by
    less than 2 % of its mean: the change of the least-squares line across the window, as q/p of a
    small sample fluctuates by more than that from row to row; its range is reported too). The
    Mohr-Coulomb line: from the peak (dense), from the plateau (loose)."""
    mc = {}
    for packing in PACKINGS:
        r = runs.get(f"{packing}_dry_triaxial")
        if not r:
            continue
        s = select(r["series"], TRIAX_STAGE)
        pts = [(e, q / p) for e, p, q in zip(s["eps1"], s["p_cont_Pa"], s["q_cont_Pa"]) if p > 0]
        vol = [(e, v) for e, p, v in zip(s["eps1"], s["p_cont_Pa"], s["eps_v"]) if p > 0]
        if not pts:
            continue
        ratios = [x for _, x in pts]
        peak = max(ratios)
        k = ratios.index(peak)
        end = ratios[-1]
        win = [(e, x) for e, x in pts if e >= pts[-1][0] - PLATEAU_WINDOW]
        window = [x for _, x in win]
        plateau = statistics.mean(window)
        rng = (max(window) - min(window)) / abs(plateau)
        change = dilatancy = float("nan")
        if len(win) > 1 and win[-1][0] > win[0][0]:
            slope = statistics.linear_regression([e for e, _ in win], window).slope
            change = slope * (win[-1][0] - win[0][0]) / abs(plateau)
            wv = [(e, v) for e, v in vol if e >= pts[-1][0] - PLATEAU_WINDOW]
            dilatancy = statistics.linear_regression([e for e, _ in wv], [v for _, v in wv]).slope
        M = peak if packing == "dense" else plateau
        phi = math.degrees(math.asin(3 * M / (6 + M)))
        sphi = math.sin(math.radians(phi))
        mc[packing] = dict(
            line_from="peak" if packing == "dense" else "plateau", M_compression=M,
            M_extension=6 * sphi / (3 + sphi), phi_deg=phi, peak_q_over_p=peak, eps1_at_peak=pts[k][0],
            end_q_over_p=end, eps1_end=pts[-1][0], true_peak=bool(k < len(ratios) - 1 and end <= (1 - PEAK_DROP) * peak),
            end_below_peak=1 - end / peak, plateau_q_over_p=plateau, plateau_range_rel=rng,
            plateau_change_rel=change, is_plateau=bool(abs(change) < PLATEAU_CHANGE), plateau_deps_v_deps1=dilatancy,
            windows=strain_windows(pts, vol),
            lateral_stress_kPa=s["s22_Pa"][0] / 1e3)
    return mc


def strain_windows(pts, vol):
    """Mean q/p and eps_v over consecutive eps1 windows [k w, (k + 1) w) that the test covers whole."""
    out = []
    k = 0
    while (k + 1) * STRAIN_WINDOW <= pts[-1][0] + 1e-9:
        lo, hi = k * STRAIN_WINDOW, (k + 1) * STRAIN_WINDOW
        q = [x for e, x in pts if lo <= e < hi]
        v = [x for e, x in vol if lo <= e < hi]
        if q and v:
            out.append(dict(eps1_from=round(lo, 6), eps1_to=round(hi, 6), q_over_p=statistics.mean(q), eps_v=statistics.mean(v)))
        k += 1
    return out


def mc_bound(runs, mc):
    """Largest q_cont/p_cont of every path (where p_cont >= a tenth of the sample's initial p_cont)
    over each packing's compression line M (1 = on the line)."""
    res = {}
    for r in path_runs(runs):
        s = select(r["series"], PATH_STAGE)
        if not s["p_cont_Pa"]:
            continue
        end = prep_end(runs, r)
        p0 = end["p_cont_Pa"] if end else s["p_cont_Pa"][0]
        # a dilatant path can unload a packing to p_cont ~ 0, where q/p means nothing: p_cont >= p0/10
        ratios = [q / p for p, q in zip(s["p_cont_Pa"], s["q_cont_Pa"]) if p >= 0.1 * p0 > 0]
        if ratios:
            res[r["name"]] = dict(q_over_p_max=max(ratios),
                                  **{f"over_{k}_line": max(ratios) / m["M_compression"] for k, m in mc.items()})
    return res


def agreement(runs):
    """Dry vs wet contact stress: (wet - dry) of q_cont and p_cont at ||eps|| = 2, 5, 10 %, over the
    dry sample's initial p (p0) and over the dry path's p_cont at the same strain (where that is at
    least p0/10: a dry path that has unloaded its packing gives no ratio)."""
    res = {}
    for packing in PACKINGS:
        p0 = dry_p0(runs, packing)
        for R in PATHS_R:
            d, w = path_series(runs, packing, "dry", R), path_series(runs, packing, "wet", R)
            if not d or not w:
                continue
            row = {}
            for e in STRAINS:
                qd, qw = interp(d["eps_norm"], d["q_cont_Pa"], e), interp(w["eps_norm"], w["q_cont_Pa"], e)
                pd, pw = interp(d["eps_norm"], d["p_cont_Pa"], e), interp(w["eps_norm"], w["p_cont_Pa"], e)
                row[f"{e:g}"] = dict(q_dry_kPa=qd / 1e3, q_wet_kPa=qw / 1e3, p_dry_kPa=pd / 1e3, p_wet_kPa=pw / 1e3,
                                     dq_over_p0=(qw - qd) / p0, dp_over_p0=(pw - pd) / p0,
                                     dq_over_p_dry=ratio(qw - qd, pd) if pd >= 0.1 * p0 else float("nan"),
                                     dp_over_p_dry=ratio(pw - pd, pd) if pd >= 0.1 * p0 else float("nan"))
            res[f"{packing}_R{R:g}"] = dict(p0_kPa=p0 / 1e3, at=row)
    return res


def capillary(runs):
    """q_cap/p_cap and Bishop/Eq. 4 p_cap along every wet path (Fig. 6), at the ends and at ||eps|| = 2, 5, 10 %."""
    res = {}
    for packing in PACKINGS:
        for R in PATHS_R:
            w = path_series(runs, packing, "wet", R)
            if not w or not w["step"]:
                continue
            pc, qc, pb = w["p_cap_eq4_Pa"], w["q_cap_eq4_Pa"], w["p_bishop_Pa"]
            rq = [q / p for p, q in zip(pc, qc) if p != 0]
            bish = [b / p for p, b in zip(pc, pb) if p != 0]
            late = [r for e, r in zip(w["eps_norm"], rq) if e >= 0.01]
            at = {}
            for e in STRAINS:
                p = interp(w["eps_norm"], pc, e)
                at[f"{e:g}"] = dict(q_over_p_cap=ratio(interp(w["eps_norm"], qc, e), p),
                                    bishop_over_eq4=ratio(interp(w["eps_norm"], pb, e), p))
            res[f"{packing}_R{R:g}"] = dict(
                q_over_p_cap_end=rq[-1], q_over_p_cap_max_abs=max(abs(x) for x in rq),
                q_over_p_cap_min_abs_after_1pct=min(abs(x) for x in late) if late else float("nan"),
                bishop_over_eq4_start=bish[0], bishop_over_eq4_end=bish[-1],
                p_cap_eq4_start_kPa=pc[0] / 1e3, p_cap_eq4_end_kPa=pc[-1] / 1e3, p_bishop_start_kPa=pb[0] / 1e3,
                S_r_start=w["S_r"][0], S_r_end=w["S_r"][-1], bridges_start=w["n_bridges"][0],
                bridges_end=w["n_bridges"][-1], worst_rel_eq4_eq5=max(w["rel_eq4_eq5"]), at=at)
    return res


def starts(runs):
    """Every path's start: |p - target| / target at the end of the preparation and at the path's
    first row (p_cont against the dry p of Table 1, the total p against 10 kPa wet), and whether
    p_cont falls below a quarter of the sample's initial p_cont within ||eps|| <= 1 % (and where)."""
    res = {}
    for r in path_runs(runs):
        s = select(r["series"], PATH_STAGE)
        if not s["step"]:
            continue
        wet = r["state"] == "wet"
        key = "p_total_Pa" if wet else "p_cont_Pa"
        target = WET_P_TARGET if wet else PAPER[(r["packing"], "dry")]["p_kPa"] * 1e3
        end = prep_end(runs, r)
        p0 = end["p_cont_Pa"] if end else s["p_cont_Pa"][0]
        drop, low = None, float("inf")
        for e, p in zip(s["eps_norm"], s["p_cont_Pa"]):
            if e > START_WINDOW:
                break
            low = min(low, p)
            if drop is None and p < DROP_FRACTION * p0:
                drop = e
        res[r["name"]] = dict(
            target_kPa=target / 1e3, p_prep_end_kPa=end[key] / 1e3 if end else None,
            p_first_kPa=s[key][0] / 1e3, eps_norm_first=s["eps_norm"][0],
            dev_prep_end=abs(end[key] - target) / target if end else None,
            dev_first=abs(s[key][0] - target) / target, p_cont0_kPa=p0 / 1e3,
            p_cont_min_first_1pct_kPa=low / 1e3, drop_at_start=drop is not None, drop_eps_norm=drop)
    return res


def rate_check(runs):
    """Base rate vs half rate: max |difference| of q_cont and p_cont along the path over max |q_cont|."""
    res = {}
    for packing in PACKINGS:
        for state in ("dry", "wet"):
            for R in PATHS_R:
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
    for r in path_runs(runs):
        s = select(r["series"], PATH_STAGE)
        if not s["p_cont_Pa"]:
            continue
        start = prep_end(runs, r)  # the state the path starts from (its first row is already loaded)
        p0 = start["p_cont_Pa"] if start else s["p_cont_Pa"][0]
        pall = min(s["p_cont_Pa"])
        if pall < 0.25 * p0:
            unloaded[r["name"]] = dict(p_cont_min_kPa=pall / 1e3, p0_kPa=p0 / 1e3)
        above = [p for p in s["p_cont_Pa"] if p >= 0.25 * p0]
        if not above:  # unloaded by its first row: no p_cont to take I at
            continue
        pmin = min(above)
        I = r["rate"] * MEAN_DIAMETER * math.sqrt(DENSITY / pmin)
        per_run[r["name"]] = dict(I=I, rate=r["rate"], p_cont_min_kPa=pmin / 1e3)
        if I > worst["I"]:
            worst = dict(I=I, run=r["name"], p_cont_min_kPa=pmin / 1e3)
    worst["per_run"] = per_run
    worst["unloaded_below_p0_over_4"] = unloaded
    return worst


def analyse(runs):
    """Every number of one seed's set."""
    mc = triaxial(runs)
    return dict(packing_seed=command_seed(runs), table1=table1(runs), mohr_coulomb=mc, mc_bound=mc_bound(runs, mc),
                dry_wet_agreement=agreement(runs), capillary=capillary(runs), starts=starts(runs),
                rate_check=rate_check(runs), inertial_number_max=inertial(runs),
                run_walls_s={n: r["wall_s"] for n, r in sorted(runs.items())})


def get(d, *keys):
    """d[k0][k1]..., None when any is missing."""
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def union(per_seed, *keys):
    """The keys of per_seed[seed][keys...] over all seeds, in the order first seen."""
    out = []
    for s in per_seed.values():
        for k in get(s, *keys) or {}:
            if k not in out:
                out.append(k)
    return out


def aggregate(per_seed):
    """Every per-seed number over the seeds: mean, sd, min, max, n and each seed's value."""
    def col(*keys):
        return over({label: get(s, *keys) for label, s in per_seed.items()})

    t1, ok = {}, True
    for (packing, state), paper in PAPER.items():
        sk = f"{packing}_{state}"
        if all(get(s, "table1", "ours", sk) is None for s in per_seed.values()):
            ok = False
            continue
        rows = {}
        for q in ("p_kPa", "u_c_kPa", "S_r_pct", "porosity") + tuple(k for k, _ in Z_RULES):
            pv = paper["coordination"] if q.startswith("coordination") else paper[q]
            st = col("table1", "ours", sk, q)
            if pv is None and st["n"] == 0:
                continue
            e = dict(paper=pv, **st)
            e["diff_of_mean"] = st["mean"] - pv if pv is not None and st["mean"] is not None else None
            if q in TOL and pv is not None:
                e["tol"] = TOL[q]
                e["within"] = e["diff_of_mean"] is not None and abs(e["diff_of_mean"]) <= TOL[q]
                e["seeds_within"] = sum(abs(v - pv) <= TOL[q] for v in finite(st["per_seed"].values()))
                ok &= e["within"]
            rows[q] = e
        rows["twin_spread_max"] = max(finite(col("table1", "ours", sk, "twin_spread")["per_seed"].values()), default=None)
        t1[sk] = rows

    cap = {}
    worst = dict(value=None, seed=None, path=None)
    for path in union(per_seed, "capillary"):
        cap[path] = {f"{e:g}": dict(q_over_p_cap=col("capillary", path, "at", f"{e:g}", "q_over_p_cap"),
                                    bishop_over_eq4=col("capillary", path, "at", f"{e:g}", "bishop_over_eq4"))
                     for e in STRAINS}
        w = col("capillary", path, "worst_rel_eq4_eq5")
        cap[path]["worst_rel_eq4_eq5"] = w
        for label, v in w["per_seed"].items():
            if v is not None and (worst["value"] is None or v > worst["value"]):
                worst = dict(value=v, seed=label, path=path)

    worst_per_seed = over({label: max(finite(get(s, "capillary", p, "worst_rel_eq4_eq5") for p in cap), default=None)
                           for label, s in per_seed.items()})

    ag = {}
    for path in union(per_seed, "dry_wet_agreement"):
        ag[path] = {f"{e:g}": {q: col("dry_wet_agreement", path, "at", f"{e:g}", q)
                               for q in ("dq_over_p_dry", "dp_over_p_dry", "dq_over_p0", "dp_over_p0")}
                    for e in STRAINS}

    st = {}
    largest = {k: dict(value=None, seed=None, path=None) for k in ("dev_prep_end", "dev_first")}
    drops = []
    for path in union(per_seed, "starts"):
        st[path] = {k: col("starts", path, k) for k in ("dev_prep_end", "dev_first", "eps_norm_first")}
        for label, s in per_seed.items():
            r = get(s, "starts", path)
            if r is None:
                continue
            for k in largest:
                if r[k] is not None and (largest[k]["value"] is None or r[k] > largest[k]["value"]):
                    largest[k] = dict(value=r[k], seed=label, path=path)
            if r["drop_at_start"]:
                drops.append(dict(seed=label, path=path, eps_norm=r["drop_eps_norm"], p_cont0_kPa=r["p_cont0_kPa"],
                                  p_cont_min_first_1pct_kPa=r["p_cont_min_first_1pct_kPa"]))

    tri = {}
    for packing in union(per_seed, "mohr_coulomb"):
        tri[packing] = {k: col("mohr_coulomb", packing, k) for k in
                        ("M_compression", "phi_deg", "peak_q_over_p", "eps1_at_peak", "end_below_peak",
                         "plateau_q_over_p", "plateau_change_rel", "plateau_range_rel", "plateau_deps_v_deps1")}
        for k in ("true_peak", "is_plateau"):
            tri[packing][k] = {label: get(s, "mohr_coulomb", packing, k) for label, s in per_seed.items()}
        tri[packing]["line_from"] = "peak" if packing == "dense" else "plateau"

    mb = {}
    for path in union(per_seed, "mc_bound"):
        mb[path] = {}
        for line in union(per_seed, "mohr_coulomb"):
            c = col("mc_bound", path, f"over_{line}_line")
            c["seeds_above"] = [label for label, v in c["per_seed"].items() if v is not None and v > 1.0]
            mb[path][line] = c

    rc = {}
    for path in union(per_seed, "rate_check"):
        rc[path] = {k: col("rate_check", path, k) for k in ("max_dq_over_scale", "max_dp_over_scale")}

    I = dict(I=0.0, seed=None, run="")
    for label, s in per_seed.items():
        x = s["inertial_number_max"]
        if x.get("run") and x["I"] > I["I"]:
            I = dict(I=x["I"], seed=label, run=x["run"], p_cont_min_kPa=x["p_cont_min_kPa"])

    return dict(seeds=len(per_seed), table1=t1, all_means_within_tolerance=ok, capillary=cap,
                worst_rel_eq4_eq5=dict(worst, over_seeds=worst_per_seed), dry_wet_agreement=ag, starts=dict(per_path=st, largest=largest, drops=drops),
                triaxial=tri, mc_bound=mb, rate_check=rc, inertial_number_max=I)


def num(v, f=".4g"):
    return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, f)


def cells(st, labels, f=".4g", scale=1.0):
    """'mean +- sd' and every seed's value of an over() entry, as table cells."""
    def s(v):
        return None if v is None else v * scale
    m = num(s(st["mean"]), f)
    if st["sd"] is not None:
        m += " +- " + num(s(st["sd"]), f.lstrip("+"))
    return [m] + [num(s(st["per_seed"].get(label)), f) for label in labels]


def section(title, text, header, rule):
    """The lines of a table1.md section: its heading, its explanation, its table's header and rule."""
    return ["", f"## {title}", ""] + text + ["", header, rule]


def markdown(summary):
    labels = summary["seeds"]
    agg = summary["over_seeds"]
    sc = " | ".join(labels)
    sep = "|---" * len(labels)
    st = summary.get("set") or summary.get("first_seed_set") or {}
    info = [f"{st[k]} {w}" for k, w in (("kind", "set"), ("particles", "spheres per sample")) if k in st]
    info.append(f"{len(labels)} seed" + "s" * (len(labels) > 1))
    lines = [f"# Table 1 of the paper beside munsat's ({', '.join(info)})", "",
             "Generated by `scripts/plot_paper.py` from the runs of `scripts/paper.py`"
             + (f" ({st['runs']} runs, wall {st['wall_s']:.0f} s with {st['jobs']} jobs, started {st['started']})"
                if summary.get("set") and all(k in st for k in ("runs", "wall_s", "jobs", "started")) else "") + ".",
             "Every number: the mean +- standard deviation over the seeds (n - 1; the value alone for one seed),",
             "then each seed's value (" + ", ".join(labels) + "); n/a where a seed lacks it. Dry p is the contact",
             "stress; wet p is the total stress Sigma (Eq. 2) at u_c = 125 kPa. Each sample's values are taken at",
             "the end of its preparation; every strain path of a sample starts from it (the dry and wet twins",
             "share the packing up to the wet stage).", "",
             "## Table 1", "",
             "Within: the mean's difference against the tolerance of the comparison (porosity 0.005, S_r 0.1",
             "point), and how many seeds are within it. The paper's Z does not name its counting rule: it is set",
             "beside each of ours with the difference, untested.", "",
             f"| sample | quantity | paper | munsat | {sc} | mean - paper | tolerance | within (mean; seeds) |",
             "|---|---|---|---" + sep + "|---|---|---|"]
    names = dict(p_kPa=("p (kPa)", ".3f"), u_c_kPa=("u_c (kPa)", ".1f"), S_r_pct=("S_r (%)", ".3f"),
                 porosity=("porosity", ".4f"), **{k: (lab, ".3f") for k, lab in Z_RULES})
    for sk, rows in agg["table1"].items():
        for q, (label, f) in names.items():
            if q not in rows:
                continue
            e = rows[q]
            within = "not tested"
            if "tol" in e:
                within = f"{'yes' if e['within'] else 'NO'}; {e['seeds_within']} of {e['n']}"
            lines.append(f"| {sk.replace('_', ' ')} | {label} | {num(e['paper'], f)} | " + " | ".join(cells(e, labels, f))
                         + f" | {num(e['diff_of_mean'], '+' + f)} | {num(e['tol'], 'g') if 'tol' in e else '-'} "
                         f"| {within} |")
    lines += ["", f"All means within the tolerances: {'yes' if agg['all_means_within_tolerance'] else 'NO'}. "
              "Largest spread between the runs of one sample (twins, relative): "
              + num(max(finite(r.get("twin_spread_max") for r in agg["table1"].values()), default=None), ".3g") + "."]

    lines += ["", "## Capillary stress along the wet paths", "",
              "q_cap/p_cap: Eq. 4's deviatoric over its mean capillary stress; Bishop/Eq. 4: Bishop's p_cap",
              "(Eq. 10) over Eq. 4's (below 1: Bishop's estimate is the smaller). At ||eps|| on the path (n/a: the",
              "path ends before).", "",
              f"| wet path | quantity | \\|\\|eps\\|\\| | munsat | {sc} |", "|---|---|---|---" + sep + "|"]
    for path, row in agg["capillary"].items():
        for q, label in (("q_over_p_cap", "q_cap/p_cap"), ("bishop_over_eq4", "Bishop/Eq. 4 p_cap")):
            for e in STRAINS:
                lines.append(f"| {path.replace('_', ' wet ')} | {label} | {e:.0%} | "
                             + " | ".join(cells(row[f"{e:g}"][q], labels, ".3f")) + " |")
    w = agg["worst_rel_eq4_eq5"]
    lines += ["", "Worst relative |Eq. 4 - Eq. 5| along the wet paths: "
              f"{num(w['value'], '.2e')} ({w['seed']}, {w['path']}); each seed's worst: "
              + ", ".join(f"{label} {num(v, '.2e')}" for label, v in w["over_seeds"]["per_seed"].items())
              + "; per path in summary.json."]

    lines += ["", "## Dry vs wet contact stress", "",
              "(wet - dry) of q_cont and p_cont at the same ||eps||, in %: over the dry path's p_cont there",
              "(/p dry) and over p0, the dry sample's initial p (/p0).", "",
              f"| path | quantity | \\|\\|eps\\|\\| | munsat | {sc} |", "|---|---|---|---" + sep + "|"]
    for path, row in agg["dry_wet_agreement"].items():
        for q, label in (("dq_over_p_dry", "dq/p dry"), ("dp_over_p_dry", "dp/p dry"), ("dq_over_p0", "dq/p0"),
                         ("dp_over_p0", "dp/p0")):
            for e in STRAINS:
                lines.append(f"| {path.replace('_', ' ')} | {label} | {e:.0%} | "
                             + " | ".join(cells(row[f"{e:g}"][q], labels, "+.1f", 100.0)) + " |")

    s = agg["starts"]
    lines += section("Starts of the paths", [
        "|p - target| / target in %: dry p_cont against the dry p of Table 1 (20.6 / 17.3 kPa), wet total p",
        "against 10 kPa; at the end of the preparation and at the first row of the path stage (each seed's",
        "value: the first row, recorded at ||eps|| = first). Drop: p_cont below a quarter of the sample's",
        "initial p_cont within ||eps|| <= 1 %, with the ||eps|| (%) where it first is."],
        f"| path | preparation end | \\|\\|eps\\|\\| first (%) | first row | {sc} | drop at the start |",
        "|---|---|---|---" + sep + "|---|")
    drops = {}
    for d in s["drops"]:
        drops.setdefault(d["path"], []).append(f"{d['seed']} {100 * d['eps_norm']:.3f}")
    for path, row in s["per_path"].items():
        lines.append(f"| {path} | {cells(row['dev_prep_end'], [], '.2f', 100.0)[0]} | "
                     f"{cells(row['eps_norm_first'], [], '.2g', 100.0)[0]} | "
                     + " | ".join(cells(row["dev_first"], labels, ".2f", 100.0)) + " | "
                     + (", ".join(drops.get(path, [])) or "none") + " |")
    lg = s["largest"]
    lines += ["", "Largest: " + "; ".join(f"{what} {num(None if lg[k]['value'] is None else 100 * lg[k]['value'], '.2f')} % "
                                          f"({lg[k]['seed']}, {lg[k]['path']})"
                                          for k, what in (("dev_prep_end", "preparation end"), ("dev_first", "first row")))
              + f". Paths with a drop at the start: {len(drops)} of {len(s['per_path'])} ({len(s['drops'])} runs)."]

    per = summary["per_seed"]
    lines += section("Dry triaxial tests and the Mohr-Coulomb lines", [
        "Peak: the largest q/p (a true peak: before the end, and the end at least 3 % below it). Plateau: the",
        "mean q/p over the last 3 % of eps1 (a plateau: it changes there by less than 2 % of it, the change",
        "of its least-squares line across those 3 %; the range, max - min there, shows the row-to-row",
        "fluctuation). d eps_v/d eps1: the slope of the volumetric strain (compression positive) over the",
        "same 3 % (0 at constant volume, as at a critical state). The line's M: the peak (dense), the",
        "plateau (loose); phi = asin(3 M / (6 + M))."],
        "| packing | seed | peak q/p | eps1 at peak (%) | end below peak (%) | true peak | plateau q/p | "
        "change (%) | range (%) | plateau | d eps_v/d eps1 | M | phi (deg) |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for packing, t in agg["triaxial"].items():
        for label in labels:
            m = get(per[label], "mohr_coulomb", packing)
            if m is None:
                continue
            lines.append(f"| {packing} | {label} | {m['peak_q_over_p']:.3f} | {100 * m['eps1_at_peak']:.1f} | "
                         f"{100 * m['end_below_peak']:.1f} | {'yes' if m['true_peak'] else 'no'} | {m['plateau_q_over_p']:.3f} | "
                         f"{num(100 * m['plateau_change_rel'], '+.1f')} | {100 * m['plateau_range_rel']:.1f} | "
                         f"{'yes' if m['is_plateau'] else 'no'} | {num(m.get('plateau_deps_v_deps1', float('nan')), '+.3f')} | "
                         f"{m['M_compression']:.3f} | {m['phi_deg']:.1f} |")
        lines.append(f"| {packing} | mean +- sd | {cells(t['peak_q_over_p'], [], '.3f')[0]} | "
                     f"{cells(t['eps1_at_peak'], [], '.1f', 100.0)[0]} | {cells(t['end_below_peak'], [], '.1f', 100.0)[0]} | "
                     f"{sum(1 for v in t['true_peak'].values() if v)} of {len(labels)} | {cells(t['plateau_q_over_p'], [], '.3f')[0]} | "
                     f"{cells(t['plateau_change_rel'], [], '+.1f', 100.0)[0]} | "
                     f"{cells(t['plateau_range_rel'], [], '.1f', 100.0)[0]} | {sum(1 for v in t['is_plateau'].values() if v)} of "
                     f"{len(labels)} | {cells(t['plateau_deps_v_deps1'], [], '+.3f')[0]} | "
                     f"{cells(t['M_compression'], [], '.3f')[0]} | {cells(t['phi_deg'], [], '.1f')[0]} |")

    for packing in agg["triaxial"]:
        ws = {label: get(per[label], "mohr_coulomb", packing, "windows") or [] for label in labels}
        spans = sorted({(w["eps1_from"], w["eps1_to"]) for v in ws.values() for w in v})
        if not spans:
            continue
        lines += ["", f"{packing.capitalize()} triaxial tests, q/p and eps_v (compression positive) averaged over "
                  f"eps1 windows of {100 * STRAIN_WINDOW:g} % (mean +- sd over the seeds with the whole window):", "",
                  "| eps1 (%) | q/p | eps_v | seeds |", "|---|---|---|---|"]
        for lo, hi in spans:
            got = [w for v in ws.values() for w in v if (w["eps1_from"], w["eps1_to"]) == (lo, hi)]
            q = [w["q_over_p"] for w in got]
            v = [w["eps_v"] for w in got]
            sd = (lambda xs, f: f" +- {format(statistics.stdev(xs), f)}" if len(xs) > 1 else "")
            lines.append(f"| {100 * lo:g}-{100 * hi:g} | {statistics.mean(q):.3f}{sd(q, '.3f')} | "
                         f"{statistics.mean(v):.4f}{sd(v, '.4f')} | {len(got)} |")

    lines += ["", "## Paths against the Mohr-Coulomb lines", "",
              "The largest q_cont/p_cont along the path (where p_cont >= a tenth of the sample's initial p_cont)",
              "over each packing's line M of the same seed: above 1 the path exceeds that line, by (value - 1).", "",
              f"| path | line | munsat | {sc} | seeds above |", "|---|---|---" + sep + "|---|"]
    above = []
    for path, row in agg["mc_bound"].items():
        for line, c in row.items():
            lines.append(f"| {path} | {line} | " + " | ".join(cells(c, labels, ".3f")) + " | "
                         + (", ".join(c["seeds_above"]) or "none") + " |")
            if c["seeds_above"] and path.startswith(line):
                above.append(f"{path} ({len(c['seeds_above'])} of {c['n']}, up to {100 * (c['max'] - 1):+.1f} %)")
    lines += ["", "Paths above their own packing's line: " + ("; ".join(above) if above else "none") + "."]

    lines += ["", "## Rate and inertia", ""]
    rc = agg["rate_check"]
    if rc:
        k, v = max(rc.items(), key=lambda kv: kv[1]["max_dq_over_scale"]["max"])
        lines.append(f"- half strain rate vs base: largest q_cont difference {100 * v['max_dq_over_scale']['max']:.2f} % "
                     f"of the path's stress scale ({k}, seeds with the half-rate runs: "
                     f"{', '.join(x for x, y in v['max_dq_over_scale']['per_seed'].items() if y is not None)}); "
                     f"all {len(rc)} paths in summary.json")
    else:
        lines.append("- no half-rate runs (rate check not run)")
    I = agg["inertial_number_max"]
    if I.get("run"):
        lines.append(f"- largest inertial number along the paths (where p_cont >= p0/4): {I['I']:.2e} ({I['seed']}, "
                     f"{I['run']}, p_cont down to {I['p_cont_min_kPa']:.2f} kPa)")
    for label in labels:
        ul = per[label]["inertial_number_max"]["unloaded_below_p0_over_4"]
        if ul:
            lines.append(f"- {label}: paths that unload their packing below p0/4 (liquefaction, loss of contacts): " +
                         ", ".join(f"{k} (p_cont down to {v['p_cont_min_kPa']:.2f} kPa)" for k, v in sorted(ul.items())))
    return lines


def clean(x):
    """NaN and infinities as null (summary.json is strict JSON)."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [clean(v) for v in x]
    return x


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
                label=f"Mohr-Coulomb, phi = {m['phi_deg']:.1f} deg (dry triaxial, {m['line_from']})")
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


def plot_capillary(runs, fname, title=""):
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
    fig.suptitle(f"Fig. 6: capillary stresses, muUNSAT vs Bishop (u_c = 125 kPa){title}")
    fig.tight_layout()
    fig.savefig(fname, dpi=110)
    plt.close(fig)


def plot_rate_check(runs, fname, title=""):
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
        ax.set_title(f"{packing} wet: base strain rate (solid) and half of it (dotted){title}")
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
    unpacked = unpacked_set(run_dir, "munsat_paper_")  # a packed set: one file or a folder of parts
    if unpacked:
        run_dir = unpacked.name
    plots = "--no-plots" not in sys.argv[3:]
    os.makedirs(res_dir, exist_ok=True)
    dirs = seed_dirs(run_dir)
    multi = dirs[0][0] is not None
    per_seed, seed_runs, notes = {}, {}, []
    for label, d in dirs:
        runs = load_runs(d)
        a = analyse(runs)
        n = a["packing_seed"]
        if label is None:  # a single-seed set: named by the seed its runs' commands set
            label = f"seed{n}" if n is not None else "seed?"
        elif n is None or label != f"seed{n}":
            notes.append(f"{label}: the runs' commands set packing seed {n if n is not None else 'differently per run'}")
        if multi:
            a["set"] = read_json(os.path.join(d, "set.json"))
        per_seed[label], seed_runs[label] = a, runs
    labels = list(per_seed)
    summary = dict(seeds=labels, set=read_json(os.path.join(run_dir, "set.json")), notes=notes,
                   over_seeds=aggregate(per_seed), per_seed=per_seed)
    summary = clean(summary)
    with open(os.path.join(res_dir, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1, allow_nan=False)
    if multi:  # the header's kind and size, from the first seed when the set has no set.json of its own
        summary["first_seed_set"] = per_seed[labels[0]].get("set")
    lines = markdown(summary)
    if notes:
        lines += ["", "Notes: " + "; ".join(notes) + "."]
    with open(os.path.join(res_dir, "table1.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    if plots:
        first = labels[0]
        runs, mc = seed_runs[first], per_seed[first]["mohr_coulomb"]
        t = f" ({first})" if len(labels) > 1 else ""
        plot_paths(runs, mc, "dense", (0.0, 1.0), os.path.join(res_dir, "fig2_dense_R0_R1.png"),
                   "Fig. 2: dense packing, R = 0 (contractant) and R = 1 (isochoric)" + t)
        plot_paths(runs, mc, "dense", (5.0, 0.2), os.path.join(res_dir, "fig3_dense_R5_R02.png"),
                   "Fig. 3: dense packing, R = 5 (contractant) and R = 0.2 (dilatant)" + t)
        plot_paths(runs, mc, "loose", (0.0, 1.0), os.path.join(res_dir, "fig4_loose_R0_R1.png"),
                   "Fig. 4: loose packing, R = 0 (contractant) and R = 1 (isochoric)" + t)
        plot_paths(runs, mc, "loose", (5.0, 0.2), os.path.join(res_dir, "fig5_loose_R5_R02.png"),
                   "Fig. 5: loose packing, R = 5 (contractant) and R = 0.2 (dilatant)" + t)
        plot_capillary(runs, os.path.join(res_dir, "fig6_capillary_stress.png"), t)
        with_half = [x for x in labels if per_seed[x]["rate_check"]]
        if with_half:
            plot_rate_check(seed_runs[with_half[0]], os.path.join(res_dir, "rate_check.png"),
                            f" ({with_half[0]})" if len(labels) > 1 else "")
        print(f"plot_paper: figures in {res_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
