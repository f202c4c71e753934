"""Every kind of bad input raises munsat.InputError (a ValueError) naming the key; the interpreter survives."""
import math

import numpy as np
import pytest

import munsat


def raises_key(key, fn, *args, **kwargs):
    with pytest.raises(munsat.InputError) as e:
        fn(*args, **kwargs)
    assert isinstance(e.value, ValueError)
    assert e.value.key == key, (e.value.key, str(e.value))
    assert e.value.value is not None and e.value.allowed
    assert key in str(e.value)
    return e.value


@pytest.mark.parametrize("args,kwargs,key", [
    ((0.5, 0.0, 1.0, 0.0), {}, "r"),
    ((math.inf, 0.0, 1.0, 0.0), {}, "r"),
    ((1.0, 90.0, 1.0, 0.0), {}, "theta"),
    ((1.0, -1.0, 1.0, 0.0), {}, "theta"),
    ((1.0, 0.0, -1.0, 0.0), {}, "ustar"),
    ((1.0, 0.0, math.nan, 0.0), {}, "ustar"),
    ((1.0, 0.0, 1.0, -0.1), {}, "gap"),
    ((1.0, 0.0, 1.0, 5.0), {}, "gap"),          # beyond the rupture distance
    ((1.0, 0.0, 1.0), {}, "gap/delta1"),         # neither
    ((1.0, 0.0, 1.0, 0.1), {"delta1_deg": 10.0}, "gap/delta1"),
    ((1.0, 0.0, 1.0), {"delta1_deg": -5.0}, "delta1"),
    ((1.0, 0.0, 1.0, 0.1), {"rel_tol": 1.0}, "rel-tol"),
    (("one", 0.0, 1.0, 0.1), {}, "r"),
    ((np.ones(3), 0.0, 1.0, np.zeros(2)), {}, "shape"),
    ((1.0, 0.0, 1.0, 0.1), {"errors": "ignore"}, "errors"),
    ((1.0, 0.0, 1.0, 0.1), {"threads": 0}, "threads"),
    ((np.array([1.0, 0.5]), 0.0, 1.0, 0.1), {}, "r"),   # vectorised: the element's key
])
def test_solve_bad_input(args, kwargs, key):
    raises_key(key, munsat.solve, *args, **kwargs)


def test_rupture_bad_input():
    raises_key("theta", munsat.rupture, 1.0, 95.0, 1.0)
    raises_key("r", munsat.rupture, np.array([1.0, 0.9]), 0.0, 1.0)


def test_table_bad_input(small_table, tmp_path):
    missing = raises_key("file", munsat.Table, tmp_path / "missing.h5")
    assert isinstance(missing, munsat.FileFormatError) and missing.file.endswith("missing.h5")
    foreign = tmp_path / "foreign.h5"
    foreign.write_text("not a table")
    raises_key("file", munsat.Table, foreign)
    t = munsat.Table(small_table)
    raises_key("method", t.query, 1.0, 10.0, 10.0, 0.0, method="quintic")
    raises_key("quantities", t.query, 1.0, 10.0, 10.0, 0.0, quantities=["force", "colour"])
    raises_key("theta_deg", t.query, 1.0, np.array([10.0, 70.0]), 10.0, 0.0)
    raises_key("gap", t.query, 1.0, 10.0, 10.0, "wide")


def test_generate_bad_input(tmp_path):
    spec = tmp_path / "bad.toml"
    spec.write_text('[material]\nname = "x"\nsurface_tension = -1.0\ntheta_deg = [0.0]\n'
                    '[grid]\nustar = [1.0, 2.0]\nr = [1.0]\nn_gap = 9\n')
    raises_key("material.surface_tension", munsat.generate, spec, tmp_path / "x.h5", progress=False)
    raises_key("--spec", munsat.generate, tmp_path / "missing.toml", tmp_path / "x.h5", progress=False)
    assert not (tmp_path / "x.h5").exists()
