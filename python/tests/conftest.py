"""Shared fixtures: the build's programs and a small capillary table generated once per session.

Run by ctest (python_pytest) with PYTHONPATH=<build>/python and MUNSAT_BUILD_DIR=<build>; by hand:
  PYTHONPATH=build/python MUNSAT_BUILD_DIR=build /usr/bin/python3 -m pytest python/tests
"""
import json
import os
import pathlib
import subprocess

import pytest

import munsat

BUILD = pathlib.Path(os.environ.get("MUNSAT_BUILD_DIR", pathlib.Path(__file__).resolve().parents[2] / "build"))
SOURCE = pathlib.Path(os.environ.get("MUNSAT_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
TABLEGEN = BUILD / "tablegen" / "munsat-tablegen"
RUN = BUILD / "runtime" / "munsat-run"

# A small table: 6 contact angles and 6 suctions (enough for the 6-point cubic stencils), 3 radius
# ratios, 9 gap nodes (~1 s to generate on one core).
SMALL_SPEC = """
[material]
name = "pytest water"
surface_tension = 0.073
theta_deg = [0.0, 10.0, 20.0, 30.0, 40.0, 50.0]
[grid]
ustar = { min = 2.0, max = 400.0, count = 6 }
r = [1.0, 1.5, 2.25]
n_gap = 9
[solver]
rel_tol = 1e-9
"""


def cli(exe, *args, check=True):
    """Runs a program of the build; returns (exit status, stdout, stderr)."""
    p = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"{exe} {' '.join(map(str, args))}: exit {p.returncode}\n{p.stdout}\n{p.stderr}")
    return p.returncode, p.stdout, p.stderr


def cli_json(*args):
    return json.loads(cli(TABLEGEN, *args)[1])


@pytest.fixture(scope="session")
def small_table(tmp_path_factory):
    d = tmp_path_factory.mktemp("table")
    spec = d / "small.toml"
    spec.write_text(SMALL_SPEC)
    out = d / "small.h5"
    summary = munsat.generate(spec, out, progress=False, threads=2)
    assert summary["problem_curves"] == 0, summary["problems"]
    return out
