#!/usr/bin/python3
"""Regenerate tests/fixtures/yade_solveLiqBridge.json from YADE's own Laplace-Young script.

YADE's `solveLiqBridge.py` (installed by the Debian package `yade`, examples folder
capillaryLaplaceYoung) is executed from its installed location; nothing of it is copied here.
For each case (r, theta, u*, delta1) it is run at several finite-difference steps deltaZ, and the
fixture records YADE's outputs at every step, an error estimate of its finest result (error
model below, order verified here), and, for documentation, an independent high-accuracy
quadrature of the same bridge together with YADE's actual error against it.

Usage (from the repository root; ~1 minute; plain Python is enough, YADE's modules are not used):
    /usr/bin/python3 bench/yade_reference/make_fixture.py [--out tests/fixtures/yade_solveLiqBridge.json]

Error model of solveLiqBridge at step h (see README.md in this folder): for every integral
quantity X (gap d*, V*, E*, nn11, nn33, area)
    X(h) = X* + c_X h + S_X (U h + b) + O(h^2),
where c_X h is the smooth first-order error of the scheme (explicit Taylor step: second order for
rho, first order for rho'; right-rectangle sums), U in [0, 1) is where the last step overshoots
the stopping test, b = 1e-5 rho_R / rho'_R is the overshoot built into the stopping test
`rho < 1.00001 rho_R`, and S_X = dX/dL is the sensitivity of X to the end of the meridian
(the integrand at the right contact line). Eliminating c_X with the step 2h gives the bound
    |X(h) - X*| <= |X(h) - X(2h)| + S_X (3 h + b),
which is the `yade_error_estimate` stored per quantity. F* and delta2 are closed forms in YADE
(first integral; brentq, xtol 2e-12 deg), so their estimate is the root-finder/rounding level.
"""
import argparse
import json
import math
import os
import platform
import re
import subprocess
import sys
import time

import numpy
from scipy import integrate, optimize

YADE_DIR = '/usr/share/doc/yade/examples/capillaryLaplaceYoung'
YADE_SCRIPT = os.path.join(YADE_DIR, 'solveLiqBridge.py')

# Cases: (r, theta_deg, u*, delta1_deg), all on the stable (larger-volume) branch, gap > 0,
# delta2 + theta <= ~65 deg so that the stopping test of YADE's loop is well conditioned.
CASES = [
    (1, 0, 1, 32), (1, 0, 10, 15), (1, 0, 100, 4), (1, 30, 10, 12), (1, 60, 1, 11),
    (2, 0, 1, 40), (2, 30, 10, 16), (2, 60, 10, 10),
    (5, 0, 10, 32), (5, 30, 1, 40), (5, 60, 1, 20),
    (10, 0, 100, 20), (10, 30, 10, 30),
]
DELTA_Z = [4e-6, 2e-6, 1e-6, 5e-7]  # finest last
QUANTITIES = ['gap', 'volume', 'force', 'delta2_deg', 'energy', 'nn11', 'nn33', 'area']


def load_yade():
    """solveLiqBridge as YADE defines it, executed from the installed file. The script expects
    the names a YADE session provides (math's functions, numpy); give it exactly those."""
    namespace = {}
    exec('from math import *\nimport numpy\n', namespace)
    with open(YADE_SCRIPT) as f:
        exec(compile(f.read(), YADE_SCRIPT, 'exec'), namespace)
    return namespace['solveLiqBridge']


def yade_run(solve, r, theta, ustar, delta1, dz):
    t0 = time.perf_counter()
    dist, vol, force, d1, d2, estar, nn11, nn33, ok = solve(r, theta, ustar, delta1, dz, 0, 0, 0)
    seconds = time.perf_counter() - t0
    return dict(gap=dist, volume=vol, force=force, delta2_deg=d2, energy=estar, nn11=nn11, nn33=nn33,
                area=2 * nn11 + nn33, neck_reached=int(ok), seconds=seconds)


# ---------------------------------------------------------------------------------------------
# Independent reference: the meridian parametrised by its tangent angle psi (docs/bridge-math.md, section 2).
# With the first integral F* = rho cos(psi) + u*/2 rho^2, rho(psi) is explicit and every quantity
# is a one-dimensional quadrature over [psi0, psi1] of a smooth integrand (ds/dpsi =
# 1/(cos psi / rho + u*) > 0). Written for this fixture, shares nothing with YADE's scheme.
# ---------------------------------------------------------------------------------------------
def quadrature_bridge(r, theta_deg, ustar, delta1_deg, eps=1e-13):
    th, d1 = math.radians(theta_deg), math.radians(delta1_deg)
    F = math.sin(d1) * math.sin(d1 + th) / r + 0.5 * ustar * math.sin(d1) ** 2 / r ** 2
    if r == 1:
        d2 = d1
    else:
        g = lambda x: math.sin(x) * math.sin(x + th) + 0.5 * ustar * math.sin(x) ** 2 - F
        d2 = optimize.brentq(g, 0.0, math.pi / 2 - th / 2, xtol=1e-17, rtol=8.9e-16, maxiter=500)
    p0, p1 = d1 + th - math.pi / 2, math.pi / 2 - d2 - th

    def rho(p):
        c = math.cos(p)
        return 2 * F / (c + math.sqrt(c * c + 2 * ustar * F))

    def jac(p):  # ds/dpsi
        return 1.0 / (math.cos(p) / rho(p) + ustar)

    def q(fun):
        return integrate.quad(fun, p0, p1, epsabs=0.0, epsrel=eps, limit=500)[0]

    length = q(lambda p: math.cos(p) * jac(p))
    v_int = q(lambda p: math.pi * rho(p) ** 2 * math.cos(p) * jac(p))
    area = q(lambda p: 2 * math.pi * rho(p) * jac(p))
    nn33 = q(lambda p: 2 * math.pi * rho(p) * math.sin(p) ** 2 * jac(p))
    nn11 = q(lambda p: math.pi * rho(p) * math.cos(p) ** 2 * jac(p))
    cap = lambda R, d: math.pi / 3 * R ** 3 * (1 - math.cos(d)) ** 2 * (2 + math.cos(d))
    vol = v_int - cap(1 / r, d1) - cap(1, d2)
    gap = length - (1 - math.cos(d1)) / r - (1 - math.cos(d2))
    s_sw = 2 * math.pi * ((1 - math.cos(d1)) / r ** 2 + 1 - math.cos(d2))
    energy = area + ustar * vol - math.cos(th) * s_sw
    return dict(gap=gap, volume=vol, force=F, delta2_deg=math.degrees(d2), energy=energy, nn11=nn11,
                nn33=nn33, area=area)


def rupture(r, theta_deg, ustar):
    res = optimize.minimize_scalar(lambda a: -quadrature_bridge(r, theta_deg, ustar, a, 1e-11)['gap'],
                                   bounds=(0.05, 90 - theta_deg - 1e-3), method='bounded',
                                   options={'xatol': 1e-7})
    return res.x, -res.fun


def branch_derivatives(r, theta_deg, ustar, delta1_deg, eps_deg=1e-3):
    """d(X)/d(gap) along the family (central differences in delta1): propagates an error in
    YADE's gap to the quantities of the bridge that munsat finds at YADE's gap."""
    lo = quadrature_bridge(r, theta_deg, ustar, delta1_deg - eps_deg)
    hi = quadrature_bridge(r, theta_deg, ustar, delta1_deg + eps_deg)
    dgap = hi['gap'] - lo['gap']
    out = {'delta1_deg': 2 * eps_deg / dgap}
    for k in ('volume', 'force', 'delta2_deg', 'energy'):
        out[k] = (hi[k] - lo[k]) / dgap
    return out


def termination(r, theta_deg, ustar, delta2_deg):
    """End of YADE's meridian: rho_R, its slope, the stopping-test bias b and S_X = dX/dL."""
    th, d2 = math.radians(theta_deg), math.radians(delta2_deg)
    rho_end = math.sin(d2)
    slope = 1.0 / math.tan(d2 + th)  # rho'(z) at the larger sphere's contact line
    w = math.sqrt(1 + slope ** 2)
    sens = dict(gap=1.0, volume=math.pi * rho_end ** 2,
                energy=2 * math.pi * rho_end * w + ustar * math.pi * rho_end ** 2,
                nn11=math.pi * rho_end / w, nn33=2 * math.pi * rho_end * slope ** 2 / w,
                area=2 * math.pi * rho_end * w)
    return dict(rho_end=rho_end, slope_end=slope, stop_bias_b=1e-5 * rho_end / slope, sensitivity=sens)


def error_estimate(runs, term, delta2_deg, force):
    h = DELTA_Z[-1]
    fine, coarse = runs[-1], runs[-2]
    est = {}
    for k, s in term['sensitivity'].items():
        est[k] = abs(fine[k] - coarse[k]) + s * (3 * h + term['stop_bias_b'])
    est['force'] = 4 * sys.float_info.epsilon * abs(force)
    est['delta2_deg'] = 2e-12 + 4 * 8.9e-16 * abs(delta2_deg)  # scipy brentq defaults
    return est


def observed_order(runs, term):
    """Order of the smooth part from Y = V* - S_V d* (free of the termination noise) over the
    steps 4h, 2h, h: log2((Y(4h) - Y(2h)) / (Y(2h) - Y(h)))."""
    s = term['sensitivity']['volume']
    y = [run['volume'] - s * run['gap'] for run in runs[-3:]]
    num, den = y[0] - y[1], y[1] - y[2]
    return math.log2(abs(num / den)) if den != 0 and num != 0 else float('nan')


def yade_version():
    try:
        return subprocess.run(['dpkg-query', '-W', '-f=${Version}', 'yade'], capture_output=True,
                              text=True, check=True).stdout.strip()
    except Exception:
        return 'unknown'


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument('--out', default=os.path.join(here, '..', '..', 'tests', 'fixtures', 'yade_solveLiqBridge.json'))
    args = ap.parse_args()
    solve = load_yade()

    cases = []
    worst_ratio = 0.0
    for (r, theta, ustar, delta1) in CASES:
        rupt_d1, rupt_gap = rupture(r, theta, ustar)
        if not delta1 > rupt_d1:
            raise SystemExit(f'case {(r, theta, ustar, delta1)} is not on the stable branch (rupture at {rupt_d1})')
        runs = [yade_run(solve, r, theta, ustar, delta1, dz) for dz in DELTA_Z]
        if not all(run['neck_reached'] for run in runs):
            raise SystemExit(f'YADE reports an incomplete profile for {(r, theta, ustar, delta1)}')
        finest = runs[-1]
        term = termination(r, theta, ustar, finest['delta2_deg'])
        est = error_estimate(runs, term, finest['delta2_deg'], finest['force'])
        ref = quadrature_bridge(r, theta, ustar, delta1)
        actual = {k: finest[k] - ref[k] for k in QUANTITIES}
        ratio = {k: abs(actual[k]) / est[k] for k in QUANTITIES}
        worst_ratio = max(worst_ratio, max(ratio.values()))
        order = observed_order(runs, term)
        case = dict(
            id=f'r{r}_th{theta}_u{ustar}_d1{delta1}', r=r, theta_deg=theta, ustar=ustar, delta1_deg=delta1,
            branch='stable', rupture_delta1_deg=rupt_d1, rupture_gap=rupt_gap,
            yade={'deltaZ': DELTA_Z, **{k: [run[k] for run in runs] for k in QUANTITIES},
                  'neck_reached': [run['neck_reached'] for run in runs],
                  'seconds': [round(run['seconds'], 4) for run in runs]},
            yade_finest={k: finest[k] for k in QUANTITIES},
            yade_error_estimate=est,
            termination=term,
            observed_order_volume=order,
            reference_quadrature=ref,
            yade_error_vs_quadrature=actual,
            branch_derivatives_per_gap=branch_derivatives(r, theta, ustar, delta1),
        )
        cases.append(case)
        print(f"{case['id']:>22}: gap {finest['gap']:.6f} (est {est['gap'] / finest['gap']:.1e} rel, actual "
              f"{abs(actual['gap']) / ref['gap']:.1e}), V {finest['volume']:.6e} (est {est['volume'] / finest['volume']:.1e}, "
              f"actual {abs(actual['volume']) / ref['volume']:.1e}), order {order:.3f}, "
              f"worst |actual|/est {max(ratio.values()):.2f} ({max(ratio, key=ratio.get)}), "
              f"{sum(run['seconds'] for run in runs):.1f} s", flush=True)

    fixture = dict(
        description=('Liquid bridges computed by YADE\'s solveLiqBridge.py (finite differences along the '
                     'axis, step deltaZ) at several deltaZ, with an error estimate of the finest result. '
                     'Dimensionless, YADE scaling: lengths / R2 (larger sphere), V* = V/R2^3, '
                     'F* = F/(2 pi gamma R2), u* = u_c R2/gamma, E* = E/(gamma R2^2); delta1 on the '
                     'smaller sphere, delta2 on the larger, theta in degrees. nn11 = nn_tr, nn33 = nn_ax '
                     '(integrals of n(x)n over the meniscus); area = 2 nn11 + nn33 (exact identity of '
                     'YADE\'s sums, equal to its liquid-gas area).'),
        generator='bench/yade_reference/make_fixture.py',
        yade_script=YADE_SCRIPT, yade_package_version=yade_version(),
        python=platform.python_version(), numpy=numpy.__version__,
        deltaZ=DELTA_Z,
        error_model=('X(h) = X* + c_X h + S_X (U h + b) + O(h^2), U in [0,1) the last step\'s overshoot, '
                     'b = 1e-5 rho_R/rho\'_R the stopping test\'s built-in overshoot, S_X = dX/dL. '
                     'yade_error_estimate = |X(h) - X(2h)| + S_X (3 h + b) at the finest h bounds '
                     '|X(h) - X*| under that model. force, delta2: closed forms (rounding, brentq xtol). '
                     'First order verified: observed_order_volume (termination-free combination '
                     'V - S_V d over 4h, 2h, h) and yade_error_vs_quadrature (against '
                     'reference_quadrature, an independent psi-parametrised quadrature, epsrel 1e-13).'),
        worst_actual_over_estimate=worst_ratio,
        cases=cases,
    )
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    text = json.dumps(fixture, indent=1)
    # one line per array of numbers: keeps the file small and its diffs readable
    text = re.sub(r'\[\s*([^\[\]{}"]*?)\s*\]', lambda m: '[' + re.sub(r'\s*\n\s*', ' ', m.group(1)) + ']', text)
    with open(args.out, 'w') as f:
        f.write(text + '\n')
    print(f'wrote {args.out} ({len(text) / 1024:.1f} KB); worst |YADE - quadrature| / estimate = {worst_ratio:.3f}')
    if worst_ratio > 1.0:
        print('WARNING: the error model does not bound YADE\'s actual error for some quantity', file=sys.stderr)


if __name__ == '__main__':
    main()
