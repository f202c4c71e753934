"""munsat.Table against `munsat-tablegen query`, against the file itself (h5py), and against itself."""
import math

import h5py
import numpy as np
import pytest

import munsat
from conftest import SMALL_SPEC, cli_json

# (r, theta, u*, gap): on and between nodes, theta between nodes, near rupture, overlap (evaluated
# at contact), beyond rupture
POINTS = [(1.0, 0.0, 2.0, 0.0), (1.2, 13.0, 17.0, 0.02), (2.25, 50.0, 400.0, 0.001), (1.7, 44.4, 100.0, -0.01),
          (1.0, 25.0, 9.0, 0.1), (1.4, 5.0, 250.0, 10.0)]


def cli_query(table, r, theta, ustar, gap, method="cubic"):
    return cli_json("query", "--table", table, "--r", repr(r), "--theta", repr(theta), "--ustar", repr(ustar),
                    "--gap", repr(gap), "--method", method)


@pytest.mark.parametrize("method", ["cubic", "linear"])
def test_query_equals_the_cli(small_table, method):
    t = munsat.Table(small_table)
    for r, theta, ustar, gap in POINTS:
        js = cli_query(small_table, r, theta, ustar, gap, method)
        py = t.query(r, theta, ustar, gap, method=method)
        assert py.pop("ruptured") == js["ruptured"]
        if js["ruptured"]:
            assert js["lookup"] is None
            assert all(np.isnan(v).all() for v in py.values())
        else:
            assert py == js["lookup"], (r, theta, ustar, gap)


def test_vectorised_query_equals_element_wise(small_table):
    t = munsat.Table(small_table)
    rng = np.random.default_rng(3)
    n = 200
    r = rng.uniform(1.0, 2.25, n)
    theta = rng.choice([0.0, 12.5, 33.0], n)
    ustar = rng.choice([3.0, 50.0], n)
    gap = rng.uniform(-0.01, 0.3, n)
    out = t.query(r, theta, ustar, gap, threads=2)
    assert out["ruptured"].any() and not out["ruptured"].all()
    for i in range(0, n, 7):
        one = t.query(float(r[i]), float(theta[i]), float(ustar[i]), float(gap[i]))
        for k, v in one.items():
            np.testing.assert_array_equal(out[k][i], np.asarray(v), err_msg=f"{k} at {i}")
    fast = t.query(r, theta, ustar, gap, quantities=("force", "volume"), threads=1)
    assert set(fast) == {"force", "volume", "ruptured"}
    for k in fast:
        np.testing.assert_array_equal(fast[k], out[k])
    # broadcasting: a force-gap curve per suction
    grid = t.query(1.0, 20.0, np.array([[5.0], [80.0]]), np.linspace(0.0, 0.05, 11))
    assert grid["force"].shape == (2, 11) and grid["mu_Saw"].shape == (2, 11, 2)
    np.testing.assert_array_equal(grid["force"][1], t.query(1.0, 20.0, 80.0, np.linspace(0.0, 0.05, 11))["force"])


def test_many_pair_classes_in_random_order_equal_element_wise(small_table):
    # the vectorised loop works in blocks of elements (curves found, gaps located, records
    # evaluated in turn): many classes in random order, points outside the table (NaN with
    # errors="nan") and ruptured gaps between them, blocks split across threads
    t = munsat.Table(small_table)
    rng = np.random.default_rng(11)
    n = 777
    r_cls = np.append(rng.uniform(1.0, 2.25, 59), 3.0)  # the last class is outside the table
    u_cls = np.append(rng.uniform(2.0, 400.0, 59), 10.0)
    cls = rng.integers(0, 60, n)
    theta = rng.choice([0.0, 17.0, 45.0], n)
    gap = rng.uniform(-0.01, 0.4, n)
    gap[5::50] = np.nan
    for threads in (1, 2):
        out = t.query(r_cls[cls], theta, u_cls[cls], gap, errors="nan", threads=threads)
        assert out["ruptured"].any() and np.isnan(out["force"][cls == 59]).all()
        for i in range(0, n, 5):
            one = t.query(float(r_cls[cls[i]]), float(theta[i]), float(u_cls[cls[i]]), float(gap[i]), errors="nan")
            for k, v in one.items():
                np.testing.assert_array_equal(out[k][i], np.asarray(v), err_msg=f"{k} at {i}")


def test_metadata_and_node_values_match_the_file(small_table):
    t = munsat.Table(small_table)
    assert t.material == "pytest water" and t.surface_tension_N_per_m == 0.073 and t.rel_tol == 1e-9
    assert t.spec_toml == SMALL_SPEC
    with h5py.File(small_table, "r") as f:
        for name in ("ustar", "theta_deg", "r", "s"):
            np.testing.assert_array_equal(getattr(t, name), f["axes"][name][...])
            np.testing.assert_array_equal(t.axes[name], f["axes"][name][...])
        # at a grid node (theta, u*, r on nodes, the gap of node s_j) the lookup returns the stored
        # bridge up to rounding (the stored gap itself is the solved bridge's, within the
        # solver's Newton tolerance of the node's gap)
        iu, it, ir, j = 2, 3, 1, 4
        u, th, r = f["axes/ustar"][iu], f["axes/theta_deg"][it], f["axes/r"][ir]
        rupt, dmin, s = f["curve/rupture_gap"][iu, it, ir], f["curve/min_gap"][iu, it, ir], f["axes/s"][j]
        gap = rupt - (rupt - dmin) * s * s
        q = t.query(float(r), float(th), float(u), float(gap))
        for key in ("force", "volume", "delta1_deg", "area", "energy"):
            assert q[key] == pytest.approx(f["bridge"][key][iu, it, ir, j], rel=1e-13), key
        assert q["rupture_gap"] == pytest.approx(f["curve/rupture_gap"][iu, it, ir], rel=1e-12)


def test_outside_the_table_raises_or_gives_nan(small_table):
    t = munsat.Table(small_table)
    for args, key in [((1.0, 55.0, 10.0, 0.0), "theta_deg"), ((1.0, 10.0, 1.0, 0.0), "ustar range"),
                      ((3.0, 10.0, 10.0, 0.0), "r range"), ((1.0, 10.0, 10.0, math.nan), "gap")]:
        with pytest.raises(munsat.InputError) as e:
            t.query(*args)
        assert e.value.key == key
        assert isinstance(e.value, ValueError)
    out = t.query(1.0, np.array([10.0, 55.0, 20.0]), 10.0, 0.0, errors="nan")
    assert np.isnan(out["force"][1]) and not np.isnan(out["force"][[0, 2]]).any()
    assert not out["ruptured"].any()


def test_large_outputs_reuse_memory_and_never_share_it(small_table):
    # columns of 4 MiB and more live in blocks that a dropped result hands to the next call of the
    # same size (already mapped): a kept result is never overwritten by a later call, and a
    # reused block holds the new call's values
    t = munsat.Table(small_table)
    n = 600_000  # 4.8 MB per scalar column
    gap_a = np.linspace(-0.01, 0.3, n)
    gap_b = gap_a[::-1].copy()
    a = t.query(1.2, 20.0, 17.0, gap_a, threads=2)
    kept = {k: v.copy() for k, v in a.items()}
    b = t.query(1.2, 20.0, 17.0, gap_b, threads=2)
    for k in a:
        np.testing.assert_array_equal(a[k], kept[k], err_msg=k)
        assert not np.shares_memory(a[k], b[k]), k
        np.testing.assert_array_equal(b[k][::-1], kept[k], err_msg=k)
    free_before = munsat._core._pooled_free_bytes()
    del a
    released = munsat._core._pooled_free_bytes() - free_before
    assert released >= 21 * n * 8  # 13 scalar and 4 tensor columns of float64
    c = t.query(1.2, 20.0, 17.0, gap_a, threads=1)
    assert munsat._core._pooled_free_bytes() == free_before  # the same blocks, taken again
    for k in c:
        np.testing.assert_array_equal(c[k], kept[k], err_msg=k)
    for i in range(0, n, 99_991):  # and element-wise, as everywhere else
        one = t.query(1.2, 20.0, 17.0, float(gap_a[i]))
        for k, v in one.items():
            np.testing.assert_array_equal(c[k][i], np.asarray(v), err_msg=f"{k} at {i}")


CHILD_UNDER_A_MEMORY_LIMIT = r"""
import resource, sys, numpy as np, munsat
t = munsat.Table(sys.argv[1])
fv = ("force", "volume")
g1, g2 = np.full(15_000_000, 0.001), np.full(16_000_000, 0.001)  # columns of 120 and 128 MB
a = t.query(1.0, 0.0, 10.0, g1, quantities=fv, threads=1)
del a  # its blocks go to the free list
held = munsat._core._pooled_free_bytes()
vm = int(open("/proc/self/statm").read().split()[0]) * resource.getpagesize()
resource.setrlimit(resource.RLIMIT_AS, (vm + int(sys.argv[2]) * 2**20, resource.RLIM_INFINITY))
try:
    b = t.query(1.0, 0.0, 10.0, g2, quantities=fv, threads=1)
    print("ok", held, munsat._core._pooled_free_bytes(), bool(np.isfinite(b["force"]).all()))
except MemoryError:
    print("MemoryError", held, munsat._core._pooled_free_bytes())
"""


@pytest.mark.parametrize("headroom_mb", [200, 0])
def test_out_of_memory_returns_free_blocks_first_then_raises(small_table, tmp_path, headroom_mb):
    # under an address-space limit the new call's columns (about 250 MB) fit only once the free
    # list's blocks of other sizes (about 250 MB, not reusable for this size) are returned: with
    # 200 MB of headroom the call succeeds and the list is empty; with none even that is not
    # enough and the call raises MemoryError (the child carries on and reports it)
    import subprocess
    import sys
    script = tmp_path / "child.py"
    script.write_text(CHILD_UNDER_A_MEMORY_LIMIT)
    p = subprocess.run([sys.executable, str(script), str(small_table), str(headroom_mb)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    words = p.stdout.split()
    assert int(words[1]) >= 2 * 15_000_000 * 8  # the first call's two columns were held
    assert words[0] == ("ok" if headroom_mb else "MemoryError"), p.stdout
    if headroom_mb:
        assert int(words[2]) == 0  # returned to the system, and the call went through
        assert words[3] == "True"
