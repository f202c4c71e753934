#!/usr/bin/env python3
"""The paper set's results against the contact stiffness: sets of scripts/paper.py that differ
only in material.young, side by side.

    /usr/bin/python3 bench/paper/stiffness_paths.py --out bench/results/paper_stiffness_paths \
        3.5e6=out/paper_E3.5e6_s1,out/paper_E3.5e6_s2 35e6=out/paper_E35e6_s1,out/paper_E35e6_s2

Each argument is E (Pa) = the run directories (comma-separated, one per seed) of
`scripts/paper.py --quick --set material.young=E [--set stage.0.seed=N]`, or a set folder with one
sub-folder per seed (DIR/seed1, DIR/seed2, ...: each one seed). A set may hold only some runs of
a sample (for instance its triaxial test alone): the quantities compared are those every set has.
Writes OUT.md (tables) and OUT.png (chart). The stiffness level is kappa = k_n / (p d) with
k_n = 2 E R1 R2 / (R1 + R2) = E R for two spheres of the mean radius R and d = 2 R: kappa = E / (2 p),
given at the sample's initial p and at the largest p_cont of its paths. Quantities:
  - porosity and coordination (2 contacts / spheres) of the four samples at the end of their preparation;
  - q_cap / p_cap (Eq. 4) and Bishop / Eq. 4 p_cap along R = 1 and R = 5 at ||eps|| = 2, 5, 10 %;
  - dry/wet differences (wet - dry) of q_cont and p_cont along the contractant R = 0 and R = 5
    paths, over p0 (the dry sample's initial p) and over the dry path's p_cont at the same strain;
  - the largest p_cont of each path, and kappa there.
Each quantity's change between successive stiffness levels is listed beside it.
"""
import argparse
import datetime
import os
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from plot_paper import (PAPER, PATH_STAGE, PREP_STAGE, STRAINS, at_strain, fmt_stat, last_row,  # noqa: E402
                        load_runs, seed_dirs, select, triaxial, unpacked_set)


def converged_limit(k):
    """The absolute change that counts as converged for quantity k, or None: a relative 5 %."""
    if k.endswith("porosity"):
        return 0.005
    if "coordination" in k:
        return 0.1
    if "S_r" in k:
        return 0.1
    if "_cont/p" in k:
        return 0.05
    return None


def quantities(run_dir, E):
    runs = load_runs(run_dir)
    series = {name: r["series"] for name, r in runs.items()}
    young = {}
    for name, r in runs.items():  # the run's own E when its command set one (the last --set wins)
        sets = [c.split("=", 1)[1] for c in r["command"] if c.startswith("material.young=")]
        young[name] = float(sets[-1]) if sets else E
    q = {}
    for packing in ("dense", "loose"):
        for state in ("dry", "wet"):
            sample = next((n for n in (f"{packing}_{state}_R1", f"{packing}_{state}_triaxial") if n in series), None)
            if sample is None:  # a set without this sample
                continue
            end = last_row(series[sample], PREP_STAGE[state])
            q[f"{packing} {state}: porosity"] = end["porosity"]
            q[f"{packing} {state}: coordination"] = end["coordination"]
            q[f"{packing} {state}: coordination without rattlers"] = end["coordination_mech"]
            if "coordination_near" in end:
                q[f"{packing} {state}: coordination within 1.01 (R1 + R2)"] = end["coordination_near"]
            if state == "wet":
                q[f"{packing} wet: S_r (%)"] = 100.0 * end["S_r"]
            q[f"{packing} {state}: kappa at p0"] = young[sample] / (2.0 * end["p_cont_Pa"])
        for R in ("1", "5"):
            if f"{packing}_wet_R{R}" not in series:
                continue
            c = series[f"{packing}_wet_R{R}"]
            for x in STRAINS:
                q[f"{packing} R{R}: q_cap/p_cap at {x:.0%}"] = at_strain(c, x, "q_cap_eq4_Pa") / at_strain(c, x, "p_cap_eq4_Pa")
                q[f"{packing} R{R}: Bishop/Eq.4 p_cap at {x:.0%}"] = at_strain(c, x, "p_bishop_Pa") / at_strain(c, x, "p_cap_eq4_Pa")
    for packing in ("dense",):
        p0 = PAPER[(packing, "dry")]["p_kPa"] * 1e3
        for R in ("0", "5"):
            if f"{packing}_dry_R{R}" not in series or f"{packing}_wet_R{R}" not in series:
                continue
            dry, wet = series[f"{packing}_dry_R{R}"], series[f"{packing}_wet_R{R}"]
            for x in STRAINS:
                for k in ("q_cont_Pa", "p_cont_Pa"):
                    d = at_strain(wet, x, k) - at_strain(dry, x, k)
                    q[f"{packing} R{R}: d{k[0]}_cont/p0 at {x:.0%}"] = d / p0
                    q[f"{packing} R{R}: d{k[0]}_cont/p_cont dry at {x:.0%}"] = d / at_strain(dry, x, "p_cont_Pa")
    for packing, m in triaxial(runs).items():
        q[f"{packing} dry triaxial: phi from the {m['line_from']} (deg)"] = m["phi_deg"]
    for name in sorted(series):
        if runs[name]["kind"] != "path":
            continue
        pmax = max(select(series[name], PATH_STAGE)["p_cont_Pa"])
        q[f"{name}: largest p_cont (kPa)"] = pmax / 1e3
        q[f"{name}: kappa at largest p_cont"] = young[name] / (2.0 * pmax)
    return q


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sets", nargs="+", metavar="E=DIR[,DIR...]",
                    help="one directory per seed, or one set folder with a sub-folder per seed, or such a set "
                         "packed by scripts/paper_archive.py")
    ap.add_argument("--out", required=True, help="OUT.md and OUT.png are written")
    a = ap.parse_args()
    levels, unpacked = [], []
    for s in a.sets:
        e, d = s.split("=", 1)
        folders = []
        for x in d.split(","):
            packed = unpacked_set(x, "munsat_stiffness_")  # a set packed by scripts/paper_archive.py
            if packed:
                unpacked.append(packed)
                x = packed.name
            folders += [folder for _, folder in seed_dirs(x)]
        levels.append((float(e), folders))
    levels.sort()
    res = [[quantities(d, E) for d in dirs] for E, dirs in levels]  # [level][seed] -> {key: value}
    # the quantities every set has (all of them for complete sets; a partial set, e.g. a few runs
    # at 4000 spheres, is compared on what it holds)
    keys = [k for k in res[0][0] if all(k in r for level in res for r in level)]

    def values(i, k):
        return [r.get(k, float("nan")) for r in res[i]]

    def mean(i, k):
        v = [x for x in values(i, k) if x == x]
        return statistics.mean(v) if v else float("nan")

    def std_error(i, k):  # of the mean over the seeds
        v = [x for x in values(i, k) if x == x]
        return statistics.stdev(v) / len(v) ** 0.5 if len(v) > 1 else float("nan")

    head = "| quantity | " + " | ".join(f"E = {E:.3g} Pa ({len(d)} seeds)" for E, d in levels) + " | " + \
        " | ".join(f"change {levels[i][0]:.2g} -> {levels[i + 1][0]:.2g}" for i in range(len(levels) - 1)) + \
        " | standard error of the last change | converged (last change) |"
    lines = [
        "# The paper set against the contact stiffness", "",
        f"Written {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC by `bench/paper/stiffness_paths.py`"
        " from the sets: " + "; ".join(f"`{x}` ({len(d)} seeds)" for x, (_, d) in zip(a.sets, levels)) + ".",
        "",
        "Values: mean +- standard deviation over the seeds (every seed's value in the second table). Change:",
        "of the means; relative for stresses and their ratios, absolute for porosity, coordination and",
        "the dry/wet differences. Standard error of the last change: sqrt(se0^2 + se1^2) of the two means'",
        "standard errors over the seeds (the sampling error; in the change's units). A change above the",
        "limit that is within two of its standard errors is marked \"NO (within 2 SE)\": the seeds cannot",
        "tell it from 0 at this sample size, nor show it below the limit.", "",
        head, "|" + "---|" * (2 * len(levels) + 2)]
    verdicts = []
    for k in keys:
        limit = converged_limit(k)
        absolute = limit is not None
        ch = []
        for i in range(len(levels) - 1):
            a0, a1 = mean(i, k), mean(i + 1, k)
            ch.append(f"{a1 - a0:+.4f}" if absolute else (f"{(a1 - a0) / abs(a0):+.1%}" if a0 else "n/a"))
        a0, a1 = mean(len(levels) - 2, k), mean(len(levels) - 1, k)
        se = (std_error(len(levels) - 2, k) ** 2 + std_error(len(levels) - 1, k) ** 2) ** 0.5
        se_text = (f"{se:.4f}" if absolute else (f"{se / abs(a0):.1%}" if a0 else "n/a")) if se == se else "n/a"
        if "kappa" in k or "largest p_cont" in k or "/p0" in k:
            # the stiffness level itself and the stress that grows with it; and wet - dry of MPa
            # stresses over the initial 20 kPa (the agreement is measured over the dry p_cont)
            ok = "-"
        elif not (a0 == a0 and a1 == a1) or (not absolute and not a0):
            ok = "n/a"
        else:
            ok = "yes" if (abs(a1 - a0) < limit if absolute else abs(a1 - a0) < 0.05 * abs(a0)) else "NO"
            if ok == "NO" and abs(a1 - a0) < 2.0 * se:
                ok = "NO (within 2 SE)"
        if ok != "-":
            verdicts.append(ok)
        lines.append(f"| {k} | " + " | ".join(fmt_stat(values(i, k)) for i in range(len(levels))) + " | "
                     + " | ".join(ch) + f" | {se_text} | {ok} |")
    lines += ["", f"Converged between the two stiffest levels (change below 5 % relative; 0.005 in porosity, 0.1 in "
              f"coordination, 0.1 point in S_r, 0.05 in a dry/wet difference over p_cont): {verdicts.count('yes')} "
              f"of {len(verdicts)} quantities yes, {verdicts.count('NO')} NO, {verdicts.count('NO (within 2 SE)')} NO within 2 "
              f"standard errors, {verdicts.count('n/a')} n/a "
              f"(a path that ends before the strain, or a mean of 0)."]
    lines += ["", "## Every seed", "", "| quantity | E (Pa) | seeds, in the order of the directories |", "|---|---|---|"]
    for k in keys:
        for i, (E, d) in enumerate(levels):
            lines.append(f"| {k} | {E:.3g} | " + ", ".join(f"{v:.4g}" for v in values(i, k)) + " |")
    text = "\n".join(lines) + "\n"
    with open(a.out + ".md", "w") as f:
        f.write(text)
    print(text)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    Es = [E for E, _ in levels]
    groups = [("porosity (end of preparation)", [k for k in keys if k.endswith("porosity")]),
              ("coordination (end of preparation), three rules", [k for k in keys if "coordination" in k]),
              ("S_r (%) at the end of the wet stage", [k for k in keys if "S_r" in k]),
              ("dry triaxial: phi (deg)", [k for k in keys if "phi" in k]),
              ("q_cap / p_cap (Eq. 4)", [k for k in keys if "q_cap/p_cap" in k]),
              ("Bishop / Eq. 4 p_cap", [k for k in keys if "Bishop" in k]),
              ("dry/wet difference / dry p_cont, dense contractant", [k for k in keys if "/p_cont dry" in k]),
              ("kappa = E / (2 p) at the largest p_cont", [k for k in keys if k.endswith("kappa at largest p_cont")])]
    groups = [(title, ks) for title, ks in groups if ks]  # a partial set has no panel for what it lacks
    fig, axs = plt.subplots(3, 3, figsize=(15, 12))
    for ax, (title, ks) in zip(axs.flat, groups):
        for k in ks:
            m = [mean(i, k) for i in range(len(levels))]
            sd = [statistics.stdev([x for x in values(i, k) if x == x]) if len(values(i, k)) > 1 else 0.0
                  for i in range(len(levels))]
            ax.errorbar(Es, m, yerr=sd, fmt="o-", label=k, lw=1, capsize=2)
        ax.set_xscale("log")
        if title.startswith("kappa"):
            ax.set_yscale("log")
        ax.set_xlabel("Young's modulus E (Pa)")
        ax.set_title(title, fontsize=10)
        ax.legend(fontsize=5)
    for ax in list(axs.flat)[len(groups):]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(a.out + ".png", dpi=110)


if __name__ == "__main__":
    main()
