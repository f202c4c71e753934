"""munsat.solve / munsat.rupture against `munsat-tablegen solve|rupture` and against themselves."""
import numpy as np
import pytest

import munsat
from conftest import cli_json

# (r, theta_deg, ustar): equal spheres, a large radius ratio, near-zero and huge suction, theta near 90
FAMILIES = [(1.0, 0.0, 10.0), (2.5, 30.0, 100.0), (10.0, 60.0, 1.0), (1.3, 85.0, 5000.0), (1.0, 20.0, 0.01)]


def repr_args(*values):
    return [repr(float(v)) for v in values]


@pytest.mark.parametrize("family", FAMILIES)
def test_solve_and_rupture_equal_the_cli_json(family):
    r, theta, ustar = family
    rupt = munsat.rupture(r, theta, ustar)
    cli_rupt = cli_json("rupture", "--r", *repr_args(r), "--theta", *repr_args(theta), "--ustar", *repr_args(ustar))
    assert rupt == cli_rupt  # same keys, same doubles (JSON prints round-trip decimals)
    for fraction in (0.0, 0.37, 0.999):
        gap = fraction * rupt["rupture_gap"]
        py = munsat.solve(r, theta, ustar, gap)
        js = cli_json("solve", "--r", *repr_args(r), "--theta", *repr_args(theta), "--ustar", *repr_args(ustar),
                      "--gap", *repr_args(gap))
        assert py == js
        assert set(py) >= {"force", "volume", "delta1_deg", "delta2_deg", "area", "energy", "neck_radius",
                           "rupture_gap", "mu_Vw", "mu_Ssw", "mu_Saw", "mu_Gamma", "identity_residual"}


def test_solve_at_filling_angle_equals_the_cli_json():
    py = munsat.solve(1.5, 25.0, 40.0, delta1_deg=12.5)
    js = cli_json("solve", "--r", "1.5", "--theta", "25.0", "--ustar", "40.0", "--delta1", "12.5")
    assert py == js


def test_rel_tol_is_passed_through():
    py = munsat.solve(1.0, 10.0, 30.0, 0.01, rel_tol=1e-8)
    js = cli_json("solve", "--r", "1.0", "--theta", "10.0", "--ustar", "30.0", "--gap", "0.01", "--rel-tol", "1e-08")
    assert py == js
    assert py != munsat.solve(1.0, 10.0, 30.0, 0.01)


def assert_columns_equal_elements(out, shape, element):
    for idx in np.ndindex(*shape):
        one = element(idx)
        for k, v in one.items():
            np.testing.assert_array_equal(out[k][idx], np.asarray(v), err_msg=f"{k} at {idx}")


def test_vectorised_solve_equals_element_wise():
    r = np.array([[1.0], [2.0]])                     # (2, 1)
    gaps = np.array([0.0, 0.005, 0.02])              # (3,)
    theta, ustar = 15.0, 50.0
    out = munsat.solve(r, theta, ustar, gaps, threads=2)
    assert out["force"].shape == (2, 3) and out["mu_Ssw"].shape == (2, 3, 2)
    assert_columns_equal_elements(out, (2, 3), lambda i: munsat.solve(float(r[i[0], 0]), theta, ustar, float(gaps[i[1]])))
    one_thread = munsat.solve(r, theta, ustar, gaps, threads=1)
    for k in out:
        np.testing.assert_array_equal(out[k], one_thread[k])


def test_vectorised_solve_with_many_gaps_per_family_equals_element_wise():
    # more elements than one chunk: several families for the same (r, theta, u*) in parallel
    rupt = munsat.rupture(1.2, 5.0, 200.0)["rupture_gap"]
    gaps = np.linspace(0.0, rupt, 150)
    out = munsat.solve(1.2, 5.0, 200.0, gaps, threads=2)
    picks = [0, 1, 37, 74, 111, 148, 149]
    for j in picks:
        one = munsat.solve(1.2, 5.0, 200.0, float(gaps[j]))
        for k, v in one.items():
            np.testing.assert_array_equal(out[k][j], np.asarray(v), err_msg=k)


def test_vectorised_rupture_equals_element_wise():
    theta = np.array([0.0, 30.0, 60.0])
    ustar = np.array([[1.0], [100.0]])
    out = munsat.rupture(1.5, theta, ustar)
    assert out["rupture_gap"].shape == (2, 3)
    assert_columns_equal_elements(out, (2, 3), lambda i: munsat.rupture(1.5, float(theta[i[1]]), float(ustar[i[0], 0])))


def test_errors_nan_fills_only_the_bad_elements():
    rupt = munsat.rupture(1.0, 0.0, 10.0)["rupture_gap"]
    gaps = np.array([0.5 * rupt, 2.0 * rupt, -1.0, 0.1 * rupt])
    out = munsat.solve(1.0, 0.0, 10.0, gaps, errors="nan")
    assert np.isnan(out["force"][[1, 2]]).all() and np.isnan(out["mu_Saw"][[1, 2]]).all()
    for j in (0, 3):
        assert out["force"][j] == munsat.solve(1.0, 0.0, 10.0, float(gaps[j]))["force"]
    with pytest.raises(munsat.InputError) as e:
        munsat.solve(1.0, 0.0, 10.0, gaps)
    assert e.value.key == "gap" and float(e.value.value) == 2.0 * rupt  # the first bad element


def test_force_gap_curve_is_monotone_and_ends_at_the_rupture_force():
    # independent of the CLI: along the stable branch the attractive force falls with the gap
    # (equal spheres, theta = 0) and at d_rupt equals the fold bridge's force
    rupt = munsat.rupture(1.0, 0.0, 50.0)
    gaps = np.linspace(0.0, rupt["rupture_gap"], 40)
    f = munsat.solve(1.0, 0.0, 50.0, gaps)["force"]
    assert np.all(np.diff(f) < 0)
    assert f[-1] == pytest.approx(rupt["force"], rel=1e-9)
