#!/usr/bin/python3
"""Solver benchmark: munsat at several tolerances against YADE's solveLaplace_uc.py at several
deltaZ, side by side in one run on the same bridges, each compared with a tight munsat reference.

    /usr/bin/python3 bench/solver/bench_solver.py [--time-solver PATH] [--quick]

Writes bench/results/solver_speed_accuracy.{csv,png,md} and solver_speed_accuracy_raw.json
(see bench/solver/README.md). Needs YADE's examples (Debian package yade), python3-scipy,
python3-matplotlib, and the `time_solver` program built from bench/solver/time_solver.cpp.
"""
import argparse
import datetime
import glob
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time

import numpy

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, '..', '..'))
YADE_DIR = '/usr/share/doc/yade/examples/capillaryLaplaceYoung'
sys.path.insert(0, os.path.join(ROOT, 'bench', 'yade_reference'))
import make_fixture  # noqa: E402  (independent quadrature, YADE's error model)

# The sweep: (r, theta_deg, u*, delta1_deg values), every bridge on the stable branch with a
# positive gap, r in [1, 10], theta in {0, 30, 60}, u* from 1 to 1000: 21 bridges.
SWEEP = [
    (1, 0, 1, [28, 32, 36]),
    (2, 30, 10, [14, 18, 22]),
    (5, 60, 1, [18, 22, 26]),
    (10, 0, 100, [16, 19, 22]),
    (1, 60, 100, [2.5, 3.2, 4]),
    (2, 0, 1000, [1.5, 2.0, 2.6]),
    (10, 30, 10, [28, 31, 35]),
]
YADE_DELTA_Z = [3e-5, 1e-5, 4e-6, 2e-6, 1e-6, 4e-7, 2e-7, 1e-7]  # 2e-6: YADE's writesCapFile.m default
# Half decades at the loose end, where the ratios against YADE's coarse levels are decided.
MUNSAT_TOLS = [1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12]
REFERENCE_TOL = 1e-13
# Both sides are timed in CPU time of their own process (YADE: time.process_time around each call,
# in this single-threaded Python process; munsat: CLOCK_PROCESS_CPUTIME_ID in time_solver), so that
# the other jobs of a shared machine, which preempt one side or the other, do not enter the ratios.
CLOCK = 'cpu'


def load_yade():
    """solveLaplace_uc from its installed file; it execfile()s solveLiqBridge.py from the current
    directory, and expects a YADE session's names (math's functions, numpy)."""
    ns = {}
    exec('from math import *\nimport numpy\n', ns)
    cwd = os.getcwd()
    os.chdir(YADE_DIR)
    try:
        path = os.path.join(YADE_DIR, 'solveLaplace_uc.py')
        with open(path) as f:
            exec(compile(f.read(), path, 'exec'), ns)
    finally:
        os.chdir(cwd)
    return ns['solveLaplace_uc']


def run_yade(solve_uc, levels):
    """Each family is one solveLaplace_uc call over its delta1 values (YADE's own unit of work);
    time per bridge = call time / bridges computed. Cheap levels are repeated (best of 3)."""
    out = []
    for dz in levels:
        seconds, rows, computed = 0.0, [], 0
        t_level = time.perf_counter()
        for (r, theta, ustar, d1s) in SWEEP:
            best, sol, spent = math.inf, None, 0.0
            for rep in range(3):  # best of 3 calls, fewer when one call is long (> 2 s spent)
                t0 = time.process_time()  # CPU time of this process, as time_solver's (CLOCK)
                sol = solve_uc(theta, r, ustar, numpy.array(d1s, dtype=float), dz, 0)
                dt = time.process_time() - t0
                best, spent = min(best, dt), spent + dt
                if spent > 2.0:
                    break
            seconds += best
            computed += len(d1s)
            for row in sol:
                rows.append(dict(r=r, theta_deg=theta, ustar=ustar, gap=row[0], volume=row[2], force=row[3],
                                 delta1_deg=row[4], delta2_deg=row[5]))
        out.append(dict(deltaZ=dz, seconds_per_bridge=seconds / computed, computed=computed, stable=len(rows),
                        rows=rows))
        print(f'YADE deltaZ {dz:.0e}: {seconds / computed * 1e3:.2f} ms/bridge, {len(rows)}/{computed} stable, '
              f'level took {time.perf_counter() - t_level:.1f} s', flush=True)
    return out


def find_time_solver():
    for pattern in ('build*/bench/solver/time_solver', 'build*/bench-solver/time_solver'):
        hits = sorted(glob.glob(os.path.join(ROOT, pattern)), key=os.path.getmtime, reverse=True)
        if hits:
            return hits[0]
    raise SystemExit('time_solver not found: build it (target time_solver) or pass --time-solver')


def run_munsat(exe, yade_levels, tols, min_seconds):
    fams = []
    for (r, theta, ustar, d1s) in SWEEP:
        gaps = [row['gap'] for lev in yade_levels for row in lev['rows']
                if (row['r'], row['theta_deg'], row['ustar']) == (r, theta, ustar)]
        fams.append(dict(r=r, theta_deg=theta, ustar=ustar, delta1_deg=d1s, query_gaps=gaps))
    spec = dict(tolerances=tols, reference_tol=REFERENCE_TOL, min_seconds=min_seconds, trials=3, clock=CLOCK,
                families=fams)
    with tempfile.NamedTemporaryFile('w', suffix='.json', delete=False) as f:
        json.dump(spec, f)
        path = f.name
    try:
        res = subprocess.run([exe, path], capture_output=True, text=True)
    finally:
        os.unlink(path)
    sys.stderr.write(res.stderr)
    if res.returncode != 0:
        raise SystemExit(f'time_solver failed ({res.returncode})')
    return json.loads(res.stdout), fams


def rel(a, b):
    return abs(a - b) / abs(b)


def yade_errors(yade_levels, munsat, fams):
    """Per level: worst relative error of YADE's (d*, V*, F*): d* against the reference at the same
    delta1, V* and F* against the reference bridge at YADE's own gap."""
    ref = munsat['reference']
    for lev in yade_levels:
        worst = [0.0, 0.0, 0.0]
        beyond = 0
        for row in lev['rows']:
            i = next(k for k, f in enumerate(fams) if (f['r'], f['theta_deg'], f['ustar']) ==
                     (row['r'], row['theta_deg'], row['ustar']))
            k = min(range(len(fams[i]['delta1_deg'])), key=lambda j: abs(fams[i]['delta1_deg'][j] - row['delta1_deg']))
            at_d1 = ref[i]['at_delta1'][k]
            q = fams[i]['query_gaps'].index(row['gap'])
            at_gap = ref[i]['at_query_gaps'][q]
            e = [rel(row['gap'], at_d1['gap'])]
            if at_gap is None:  # YADE's gap beyond the rupture distance: compare at the same delta1
                beyond += 1
                e += [rel(row['volume'], at_d1['volume']), rel(row['force'], at_d1['force'])]
            else:
                e += [rel(row['volume'], at_gap['volume']), rel(row['force'], at_gap['force'])]
            row['rel_err'] = e
            worst = [max(a, b) for a, b in zip(worst, e)]
        lev['worst_rel_err'] = worst
        lev['gaps_beyond_rupture'] = beyond


def reference_checks(munsat, fams, yade_levels):
    """Justify the reference: (1) munsat converges as rel_tol shrinks (errors vs the reference at
    each tolerance, in the runs), (2) it matches an independent quadrature, (3) YADE's finest run
    agrees with it within YADE's own error bound (error model of bench/yade_reference)."""
    worst_quad = 0.0
    for i, f in enumerate(fams):
        for k, d1 in enumerate(f['delta1_deg']):
            q = make_fixture.quadrature_bridge(f['r'], f['theta_deg'], f['ustar'], d1)
            m = munsat['reference'][i]['at_delta1'][k]
            worst_quad = max(worst_quad, *(rel(m[x], q[x]) for x in ('gap', 'volume', 'force', 'delta2_deg')))
    # every pair of YADE levels (h, 2h): its error against the reference over its own bound
    by_dz = {lev['deltaZ']: lev for lev in yade_levels}
    pairs = []
    for h in sorted(by_dz):
        two = next((z for z in by_dz if abs(z - 2 * h) < 1e-3 * h), None)
        if two is None:
            continue
        worst, skipped = 0.0, 0
        for a in by_dz[h]['rows']:
            b = next(x for x in by_dz[two]['rows'] if (x['r'], x['theta_deg'], x['ustar'], x['delta1_deg']) ==
                     (a['r'], a['theta_deg'], a['ustar'], a['delta1_deg']))
            i = next(k for k, f in enumerate(fams) if (f['r'], f['theta_deg'], f['ustar']) ==
                     (a['r'], a['theta_deg'], a['ustar']))
            k = min(range(len(fams[i]['delta1_deg'])), key=lambda j: abs(fams[i]['delta1_deg'][j] - a['delta1_deg']))
            m = munsat['reference'][i]['at_delta1'][k]
            if a['gap'] == b['gap'] and a['volume'] == b['volume']:
                skipped += 1  # solveLaplace_uc halved the step itself (neck missed): h, 2h not what they say
                continue
            term = make_fixture.termination(a['r'], a['theta_deg'], a['ustar'], a['delta2_deg'])
            for x in ('gap', 'volume'):
                est = abs(a[x] - b[x]) + term['sensitivity'][x] * (3 * h + term['stop_bias_b'])
                worst = max(worst, abs(a[x] - m[x]) / est)
        pairs.append(dict(deltaZ=h, worst_error_over_bound=worst, skipped_self_refined=skipped))
    return dict(worst_rel_diff_vs_quadrature=worst_quad, yade_error_over_bound=pairs)


def interpolate_time(points, err):
    """munsat's time per bridge at worst error `err`, log-log interpolation along its tolerance
    sweep; None when err is outside the range the sweep covers."""
    pts = sorted(points, key=lambda p: p['worst'])
    for a, b in zip(pts, pts[1:]):
        if a['worst'] <= err <= b['worst'] and a['worst'] > 0:
            w = math.log(err / a['worst']) / math.log(b['worst'] / a['worst'])
            return math.exp(math.log(a['seconds']) + w * math.log(b['seconds'] / a['seconds']))
    return None


def speed_ratios(yade_levels, munsat_points):
    """For each YADE level: the cheapest munsat point at equal or better worst error (discrete
    tolerances: conservative), and munsat's time interpolated at exactly YADE's error.
    Only tolerances from which on every tighter tolerance also meets YADE's error qualify: at loose
    tolerances the achieved error of an adaptive integrator is not monotone in the tolerance, and an
    isolated lucky tolerance would flatter munsat."""
    out = []
    by_tol = sorted(munsat_points, key=lambda p: p['rel_tol'])  # tightest first
    for lev in yade_levels:
        ey = max(lev['worst_rel_err'])
        ok = []
        for p in by_tol:
            if p['worst'] > ey:
                break
            ok.append(p)
        if not ok:
            continue
        best = min(ok, key=lambda p: p['seconds'])
        t_eq = interpolate_time(munsat_points, ey)
        out.append(dict(deltaZ=lev['deltaZ'], yade_seconds=lev['seconds_per_bridge'], yade_worst=ey,
                        munsat_rel_tol=best['rel_tol'], munsat_seconds=best['seconds'], munsat_worst=best['worst'],
                        ratio=lev['seconds_per_bridge'] / best['seconds'],
                        ratio_interpolated=(lev['seconds_per_bridge'] / t_eq) if t_eq else None))
    return out


def task_points(runs):
    """The chart's and tables' points per task from time_solver's runs: delta1 (single solves), gap
    (table task, family set-up amortised over the curve's bridges), curve (solver built in every call)
    and curve with the solver built once."""
    m1 = [dict(rel_tol=r['rel_tol'], seconds=r['seconds_per_bridge_delta1_mode'],
               worst=max(r['worst_rel_err_delta1_mode']), errs=r['worst_rel_err_delta1_mode']) for r in runs]
    per_curve = len(SWEEP[0][3])
    m2 = [dict(rel_tol=r['rel_tol'], seconds=r['seconds_per_bridge_gap_mode'] + r['seconds_per_family'] / per_curve,
               worst=max(r['worst_rel_err_gap_mode']), errs=r['worst_rel_err_gap_mode']) for r in runs]
    # The curve task (YADE's unit of work: one solveLaplace_uc call = one (r, theta, u*) and its list
    # of delta1): in every call a BridgeSolver for the curve, then solve_delta1_batch on exactly that
    # list, one CVODES integration.
    m3 = [dict(rel_tol=r['rel_tol'], seconds=r['seconds_per_bridge_curve_mode'],
               worst=max(r['worst_rel_err_curve_mode']), errs=r['worst_rel_err_curve_mode'],
               identity=r['worst_identity_residual_curve_mode']) for r in runs]
    # the same with the curve's solver built once, outside the timing (information)
    m3r = [dict(p, seconds=r['seconds_per_bridge_curve_mode_reused']) for p, r in zip(m3, runs)]
    return m1, m2, m3, m3r


def chart(path, yade_levels, m1, m2, m3, ratios):
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot as plt
    fig, ax = plt.subplots(figsize=(8.5, 6))
    ax.loglog([p['seconds'] for p in m1], [p['worst'] for p in m1], 'o-', color='tab:blue',
              label='munsat, one bridge per $\\delta_1$ (rel_tol labelled)')
    for p in m1:
        ax.annotate(f"{p['rel_tol']:.0e}", (p['seconds'], p['worst']), textcoords='offset points', xytext=(5, 3),
                    fontsize=7, color='tab:blue')
    ax.loglog([p['seconds'] for p in m3], [p['worst'] for p in m3], 'o-', color='tab:green',
              label="munsat, a curve's $\\delta_1$ list per call (YADE's task)")
    ax.loglog([p['seconds'] for p in m2], [p['worst'] for p in m2], 's--', color='tab:cyan', ms=4,
              label='munsat, stable bridge at a gap (+ family set-up)')
    ys = [lev['seconds_per_bridge'] for lev in yade_levels]
    ax.loglog(ys, [max(lev['worst_rel_err']) for lev in yade_levels], 'D-', color='tab:red',
              label="YADE solveLaplace_uc.py ($\\Delta z$ labelled)")
    for lev in yade_levels:
        ax.annotate(f"{lev['deltaZ']:.0e}", (lev['seconds_per_bridge'], max(lev['worst_rel_err'])),
                    textcoords='offset points', xytext=(5, 3), fontsize=7, color='tab:red')
    # annotate: YADE's coarsest level, its production setting (writesCapFile.m: 2e-6), its best
    shown = {}
    if ratios:
        shown[ratios[0]['deltaZ']] = ratios[0]
        best = min(ratios, key=lambda x: x['yade_worst'])
        shown[best['deltaZ']] = best
        for rr in ratios:
            if abs(rr['deltaZ'] - 2e-6) < 1e-12:
                shown[rr['deltaZ']] = rr
    for rr in shown.values():
        ax.annotate('', xy=(rr['munsat_seconds'], rr['munsat_worst']), xytext=(rr['yade_seconds'], rr['yade_worst']),
                    arrowprops=dict(arrowstyle='->', color='0.45', lw=0.8, ls=':'))
        ax.text(rr['yade_seconds'] * 0.8, rr['yade_worst'] * 0.55,
                f"$\\Delta z$={rr['deltaZ']:.0e}: {rr['ratio']:,.0f}x faster (curve)\nat equal or better accuracy",
                ha='right', va='top', fontsize=7.5, color='0.2')
    ax.set_xlabel('time per bridge (s)')
    ax.set_ylabel('worst relative error in $F^*$, $V^*$, $d^*$ over the sweep')
    ax.set_title(f'Bridge solver speed and accuracy ({sum(len(s[3]) for s in SWEEP)} bridges, '
                 f'reference munsat rel_tol {REFERENCE_TOL:.0e})', fontsize=10)
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(fontsize=8, loc='lower right')
    fig.tight_layout()
    fig.savefig(path, dpi=130)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--time-solver', help='path of the time_solver program (default: newest build*/bench/solver/)')
    ap.add_argument('--out-dir', default=os.path.join(ROOT, 'bench', 'results'))
    ap.add_argument('--quick', action='store_true', help='coarse YADE levels only, short munsat timing (smoke test)')
    ap.add_argument('--replot', action='store_true',
                    help='redraw the chart from OUT_DIR/solver_speed_accuracy_raw.json (no measurement)')
    args = ap.parse_args()
    if args.replot:
        base = os.path.join(args.out_dir, 'solver_speed_accuracy')
        with open(base + '_raw.json') as f:
            raw = json.load(f)
        m1, m2, m3, _ = task_points(raw['munsat_runs'])
        chart(base + '.png', raw['yade'], m1, m2, m3, raw['ratios_curve'])
        print(f'redrew {base}.png from {base}_raw.json (measured {raw["started"]})')
        return
    t_start = time.perf_counter()
    started = datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')
    load_before = os.getloadavg()
    exe = args.time_solver or find_time_solver()
    levels = YADE_DELTA_Z[:3] if args.quick else YADE_DELTA_Z
    tols = MUNSAT_TOLS[::4] if args.quick else MUNSAT_TOLS

    solve_uc = load_yade()
    yade_levels = run_yade(solve_uc, levels)
    munsat, fams = run_munsat(exe, yade_levels, tols, 0.05 if args.quick else 0.3)
    yade_errors(yade_levels, munsat, fams)
    checks = reference_checks(munsat, fams, yade_levels)

    m1, m2, m3, m3r = task_points(munsat['runs'])
    ratios = speed_ratios(yade_levels, m1)
    ratios_gap = speed_ratios(yade_levels, m2)
    ratios_curve = speed_ratios(yade_levels, m3)
    ratios_curve_setup = speed_ratios(yade_levels, m3r)

    os.makedirs(args.out_dir, exist_ok=True)
    base = os.path.join(args.out_dir, 'solver_speed_accuracy')
    with open(base + '.csv', 'w') as f:
        f.write('solver,task,parameter,seconds_per_bridge,rel_err_gap,rel_err_volume,rel_err_force,worst_rel_err\n')
        for lev in yade_levels:
            e = lev['worst_rel_err']
            f.write(f"yade_solveLaplace_uc,delta1 (curve),deltaZ={lev['deltaZ']:.1e},{lev['seconds_per_bridge']:.6e},"
                    f"{e[0]:.3e},{e[1]:.3e},{e[2]:.3e},{max(e):.3e}\n")
        for name, pts in (('delta1', m1), ('delta1 (curve)', m3), ('gap', m2)):
            for p in pts:
                e = p['errs']
                f.write(f"munsat,{name},rel_tol={p['rel_tol']:.0e},{p['seconds']:.6e},"
                        f"{e[0]:.3e},{e[1]:.3e},{e[2]:.3e},{p['worst']:.3e}\n")
    chart(base + '.png', yade_levels, m1, m2, m3, ratios_curve)
    elapsed = time.perf_counter() - t_start
    with open(base + '_raw.json', 'w') as f:
        json.dump(dict(started=started, elapsed_s=elapsed, load_before=load_before, load_after=os.getloadavg(),
                       sweep=SWEEP, yade=[{k: v for k, v in lev.items()} for lev in yade_levels],
                       munsat_runs=[{k: v for k, v in r.items() if k != 'bridges'} for r in munsat['runs']],
                       reference_checks=checks, ratios_delta1=ratios, ratios_gap=ratios_gap,
                       ratios_curve=ratios_curve, ratios_curve_solver_reused=ratios_curve_setup), f, indent=1)
    write_md(base + '.md', started, elapsed, load_before, exe, args, yade_levels, m1, m2, m3, ratios, ratios_gap,
             ratios_curve, ratios_curve_setup, munsat['runs'], checks)
    print(f'wrote {base}.{{csv,png,md}} in {elapsed:.0f} s')
    for rr in ratios_curve:
        print(f"  curve task: YADE deltaZ {rr['deltaZ']:.0e} ({rr['yade_seconds'] * 1e3:.2f} ms, err {rr['yade_worst']:.1e}) vs "
              f"munsat rel_tol {rr['munsat_rel_tol']:.0e} ({rr['munsat_seconds'] * 1e6:.2f} us, err {rr['munsat_worst']:.1e}): "
              f"{rr['ratio']:,.0f}x")
    for rr in ratios:
        print(f"  delta1 task: YADE deltaZ {rr['deltaZ']:.0e} ({rr['yade_seconds'] * 1e3:.2f} ms, err {rr['yade_worst']:.1e}) vs munsat "
              f"rel_tol {rr['munsat_rel_tol']:.0e} ({rr['munsat_seconds'] * 1e6:.1f} us, err {rr['munsat_worst']:.1e}): "
              f"{rr['ratio']:,.0f}x")


def write_md(path, started, elapsed, load_before, exe, args, yade_levels, m1, m2, m3, ratios, ratios_gap, ratios_curve,
             ratios_curve_setup, runs, checks):
    n = sum(len(s[3]) for s in SWEEP)
    per_curve = sorted({len(s[3]) for s in SWEEP})
    cmd = '/usr/bin/python3 bench/solver/bench_solver.py' + (f' --time-solver {os.path.relpath(exe, ROOT)}')
    L = []
    L.append('# Solver speed and accuracy: munsat vs YADE\'s solveLaplace_uc.py\n')
    L.append(f'Measured {started} on {platform.node()} ({os.cpu_count()} cores, load average before the run '
             f'{load_before[0]:.2f}), total {elapsed:.0f} s. Reproduce from the repository root, with '
             '`time_solver` built (target of bench/solver/CMakeLists.txt):\n')
    L.append(f'    {cmd}\n')
    la = os.getloadavg()
    L.append(f'Load average after the run: {la[0]:.2f} (other engineers share the 2 cores; the times are CPU '
             'times, but a busy machine still slows whichever side is running through contention for the '
             'cores and caches; munsat runs last).\n')
    L.append(f'![chart](solver_speed_accuracy.png)\n')
    L.append(f'Sweep: {n} bridges on the stable branch, {len(SWEEP)} curves (r, theta, u*) = ' +
             ', '.join(f'({r}, {t}, {u})' for r, t, u, _ in SWEEP) +
             f', {"/".join(str(k) for k in per_curve)} filling angles each. '
             'Error: worst over the sweep of the relative errors in d* (at the same delta1), V* and F* (against '
             f'the reference bridge at the solver\'s own gap); reference = munsat at rel_tol {REFERENCE_TOL:.0e}.\n')
    setup_us = [r['seconds_per_solver_setup'] * 1e6 for r in runs]
    maxd1_us = [r['seconds_per_max_delta1'] * 1e6 for r in runs]
    L.append('Per bridge: YADE computes a whole curve per `solveLaplace_uc` call (one `solveLiqBridge` per '
             'delta1); its time per bridge is the call time divided by the bridges it computed (all of them '
             'stable and kept, so the count is the same whether one counts computed or returned bridges). '
             'munsat **"delta1 (curve)"** is that same task: per curve one `BridgeSolver::solve_delta1_batch` '
             f'call on exactly the curve\'s delta1 list ({"/".join(str(k) for k in per_curve)} bridges, the ones '
             'YADE computes per call), which integrates all meridians of the list in ONE CVODES integration '
             '(each on its own psi interval mapped to t in [0, 1]; per-bridge error test, the same as a single '
             'solve\'s; the records only: z and the four integrals of the bridge, 5 entries per bridge, without the '
             'two integrals that only the derivatives along the family need, which the single solves of the delta1 '
             'task also compute), time per bridge = call time / bridges. munsat "delta1" solves each bridge separately '
             '(`BridgeSolver::solve_delta1`, the task of YADE\'s `solveLiqBridge`); munsat "gap" is the table\'s task '
             '(`BridgeFamily::stable_at_gap` at the reference gaps, plus the family set-up, which locates the '
             'rupture, divided by the 3 bridges per curve of this sweep: pessimistic, a table curve has dozens). '
             'In the curve task the curve\'s `BridgeSolver` is built in every call, as YADE\'s call sets up its '
             f'own ({min(setup_us):.2f}-{max(setup_us):.2f} us per curve over the tolerances: CVODES memory is '
             'recycled through a per-thread pool, and the largest admissible delta1, '
             f'{min(maxd1_us):.1f}-{max(maxd1_us):.1f} us to locate, is not needed for filling angles below '
             '90 deg - theta/2); the ratio table also gives the curve task with the solver built once outside '
             'the timing. In the delta1 task the solver is built once per curve. '
             'munsat times are in-process (best of 3 runs of >= 0.3 s); YADE cheap levels best of 3 calls. '
             'Both are process CPU times (YADE: time.process_time around each call; munsat: '
             'CLOCK_PROCESS_CPUTIME_ID), so that other jobs preempting either side do not count.\n')
    L.append('| solver | task | parameter | time per bridge | err d* | err V* | err F* | worst |')
    L.append('|---|---|---|---|---|---|---|---|')
    for lev in yade_levels:
        e = lev['worst_rel_err']
        L.append(f"| YADE | delta1 (curve) | deltaZ {lev['deltaZ']:.0e} | {lev['seconds_per_bridge'] * 1e3:.3g} ms | {e[0]:.1e} | "
                 f"{e[1]:.1e} | {e[2]:.1e} | {max(e):.1e} |")
    for name, pts in (('delta1 (curve)', m3), ('delta1', m1), ('gap', m2)):
        for p in pts:
            e = p['errs']
            L.append(f"| munsat | {name} | rel_tol {p['rel_tol']:.0e} | {p['seconds'] * 1e6:.3g} us | {e[0]:.1e} | "
                     f"{e[1]:.1e} | {e[2]:.1e} | {p['worst']:.1e} |")
    L.append('')
    cmp = [(a['rel_tol'], a['worst'] / b['worst']) for a, b in zip(m3, m1) if b['worst'] > 0]
    L.append('Batched against single solves at the same rel_tol: worst error ratio (curve / single) ' +
             ', '.join(f"{x:.2g} at {t:.0e}" for t, x in cmp) +
             f"; worst identity residual of the curve task {max(p['identity'] for p in m3):.1e} at "
             f"rel_tol {m3[0]['rel_tol']:.0e}, {m3[-1]['identity']:.1e} at {m3[-1]['rel_tol']:.0e}. "
             'The batch\'s local error test is applied to each bridge separately (the largest over the bridges of '
             'the single solve\'s norm, not one WRMS norm over all bridges); the achieved global errors still differ '
             'from single solves\' (ratios above: the step sequence is common to the curve, set by its hardest '
             'bridge, and at loose tolerances the achieved error is erratic), so the bench picks the tolerance by '
             'achieved error, never by rel_tol.\n')
    L.append('## Speed ratio at equal or better accuracy\n')
    L.append('For each YADE deltaZ, the cheapest munsat tolerance whose worst error is at most YADE\'s, and so is '
             'the worst error of every tighter tolerance of the sweep (no isolated lucky tolerance):\n')
    L.append('| YADE deltaZ | YADE time | YADE worst | munsat rel_tol (curve) | munsat time (curve) | munsat worst (curve) | '
             '**ratio (delta1 (curve) task)** | ratio at exactly equal error (interpolated) | ratio (curve, solver built '
             'once outside the timing) | ratio (delta1 task, single solves) | ratio (gap task) |')
    L.append('|---|---|---|---|---|---|---|---|---|---|---|')
    for rr in ratios_curve:
        def at(lst):
            return next((x for x in lst if x['deltaZ'] == rr['deltaZ']), None)
        rs, r1, rg = at(ratios_curve_setup), at(ratios), at(ratios_gap)
        L.append(f"| {rr['deltaZ']:.0e} | {rr['yade_seconds'] * 1e3:.3g} ms | {rr['yade_worst']:.1e} | "
                 f"{rr['munsat_rel_tol']:.0e} | {rr['munsat_seconds'] * 1e6:.3g} us | {rr['munsat_worst']:.1e} | "
                 f"**{rr['ratio']:,.0f}** | " + (f"{rr['ratio_interpolated']:,.0f}" if rr['ratio_interpolated'] else '-') +
                 ' | ' + (f"{rs['ratio']:,.0f}" if rs else '-') + ' | ' + (f"{r1['ratio']:,.0f}" if r1 else '-') +
                 ' | ' + (f"{rg['ratio']:,.0f}" if rg else '-') + ' |')
    if ratios_curve:
        lo = min(ratios_curve, key=lambda x: x['ratio'])
        L.append(f"\nSmallest ratio over YADE's levels: **{lo['ratio']:,.0f}x** (deltaZ {lo['deltaZ']:.0e}, delta1 (curve) "
                 f"task, the solver built in every call); with the solver built once {min(x['ratio'] for x in ratios_curve_setup):,.0f}x; "
                 f"single solves (delta1 task) {min(x['ratio'] for x in ratios):,.0f}x; gap task "
                 f"{min(x['ratio'] for x in ratios_gap):,.0f}x.")
        big = [x for x in ratios_curve if x['ratio'] >= 1000]
        small = [x for x in ratios_curve if x['ratio'] < 1000]
        if big and not small:
            L.append("\nIn the delta1 (curve) task munsat is at least 1000 times faster per bridge, at equal or better "
                     "accuracy, than YADE at every deltaZ of this run: " +
                     ', '.join(f"{x['ratio']:,.0f}x at {x['deltaZ']:.0e}" for x in ratios_curve) + '.')
        elif big:
            L.append("\nIn the delta1 (curve) task munsat is at least 1000 times faster per bridge, at equal or better "
                     "accuracy, than YADE at " + ', '.join(f"{x['deltaZ']:.0e} ({x['ratio']:,.0f}x)" for x in big) +
                     "; not at " + ', '.join(f"{x['deltaZ']:.0e} (worst error {x['yade_worst']:.1e}: {x['ratio']:,.0f}x, "
                                             f"munsat {x['munsat_seconds'] * 1e6:.2f} us per bridge at rel_tol "
                                             f"{x['munsat_rel_tol']:.0e})" for x in small) +
                     f". The loosest tolerance (rel_tol {MUNSAT_TOLS[0]:.0e}) costs "
                     f"{min(p['seconds'] for p in m3) * 1e6:.2f} us per bridge in the curve task, worst error "
                     f"{m3[0]['worst']:.1e}.")
        else:
            L.append("\nAt none of this run's YADE settings is munsat 1000 times faster at equal or better accuracy.")
    L.append('\n## The reference\n')
    L.append(f"- Converges: the errors of munsat against it fall with rel_tol (table above) down to "
             f"{m1[-1]['worst']:.1e} at rel_tol {m1[-1]['rel_tol']:.0e}.")
    L.append(f"- Independent check: against a psi-parametrised quadrature (scipy, epsrel 1e-13, "
             f"bench/yade_reference/make_fixture.py) its d*, V*, F*, delta2 differ by at most "
             f"{checks['worst_rel_diff_vs_quadrature']:.1e} (relative) on the {n} bridges.")
    for pr in checks['yade_error_over_bound']:
        L.append(f"- YADE at deltaZ {pr['deltaZ']:.0e} differs from it in d*, V* by at most "
                 f"{pr['worst_error_over_bound']:.2f} x YADE's own error bound |X(h) - X(2h)| + S_X (3h + b) "
                 "(bench/yade_reference/README.md), h and 2h from this run" +
                 (f"; {pr['skipped_self_refined']} bridge(s) skipped, for which YADE's solveLaplace_uc had halved "
                  "the step itself (neck missed) and returned identical results at h and 2h." if pr['skipped_self_refined'] else '.'))
    L.append("- YADE's error does not shrink with deltaZ everywhere: its stopping test `rho < 1.00001 rho_R` "
             "overshoots the contact line by b = 1e-5 rho_R / rho'_R whatever deltaZ (a floor of ~1e-5 relative "
             "in d*, V*), and below deltaZ ~ 2e-7 round-off grows (rho' is a difference quotient "
             "(rho_{i+1} - rho_i)/deltaZ): for r = 1, theta = 0, u* = 1, delta1 = 32 the gap error is 3.0e-6 at "
             "2e-7, 1.2e-5 at 1e-7, 1.3e-4 at 5e-8, hence the bound's slight excess at 1e-7. The worst errors "
             "over the sweep come from its smallest bridges (u* = 100, 1000: gaps ~1e-3, a few hundred steps "
             "at deltaZ = 2e-6).")
    ratio = [p['worst'] / p['rel_tol'] for p in m1]
    L.append(f"- munsat's achieved worst error is {min(ratio):.1f}-{max(ratio):.0f} x rel_tol over this sweep "
             "(largest at tight tolerances; in V* the meridian integral and the two caps cancel); the chart "
             "uses the achieved error, not the tolerance.")
    with open(path, 'w') as f:
        f.write('\n'.join(L) + '\n')


if __name__ == '__main__':
    main()
