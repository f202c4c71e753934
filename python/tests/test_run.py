"""munsat.Scene / munsat.run against munsat-run: the same files byte for byte, the returned arrays
equal to the files, Scene.set's errors equal to --set's, and Ctrl-C leaving a checkpoint that
resumes to the uninterrupted result."""
import filecmp
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import textwrap
import time

import h5py
import numpy as np
import pytest

import munsat
from conftest import BUILD, RUN, cli

HERE = pathlib.Path(__file__).resolve().parent


def wet_scene(table, extra=""):
    """60 spheres: generated, compacted to 20 kPa, wetted at u_c = 116.8 kPa (u* ~ 20), sheared (R = 1)."""
    return textwrap.dedent(f"""\
        [material]
        friction_deg = 30.0
        surface_tension = 0.073
        contact_angle = 10.0
        table = "{table}"
        [particles]
        count = 60
        [output]
        every = 100
        hdf5 = "series.h5"
        vtk_every = 1500
        progress_interval = 0
        [[stage]]
        type = "generate"
        porosity = 0.7
        seed = 3
        [[stage]]
        type = "compact"
        p = 20.0e3
        friction_deg = 0.0
        [[stage]]
        type = "wet"
        u_c = 116800.0
        p = 20.0e3
        form_distant = true
        [[stage]]
        type = "strain_path"
        R = 1.0
        rate = 20.0
        target = 0.004
        """) + extra


@pytest.fixture(scope="module")
def scene_file(small_table, tmp_path_factory):
    p = tmp_path_factory.mktemp("scene") / "wet.toml"
    p.write_text(wet_scene(small_table))
    return p


def tree(d):
    return sorted(str(p.relative_to(d)) for p in pathlib.Path(d).rglob("*") if p.is_file())


def read_csv(path):
    lines = pathlib.Path(path).read_text().splitlines()
    header = lines[0].split(",")
    return header, [line.split(",") for line in lines[1:]]


def test_run_equals_munsat_run(scene_file, tmp_path):
    out = tmp_path / "out"
    cli(RUN, scene_file, "--set", f'output.dir="{out}"', "--threads", "2", "--quiet")
    cli_out = tmp_path / "cli"
    out.rename(cli_out)

    rows = []
    scene = munsat.Scene(scene_file).set("output.dir", str(out))
    res = munsat.run(scene, threads=2, progress=False, on_output=lambda step, row: rows.append((step, row)))
    assert tree(out) == tree(cli_out)
    for f in tree(out):
        if f.endswith(".h5"):
            continue  # HDF5 stores creation times: compared by content below
        assert filecmp.cmp(out / f, cli_out / f, shallow=False), f
    assert res.files["csv"] == str(out / "timeseries.csv") and res.files["checkpoint"] == str(out / "checkpoint.bin")
    assert res.files["hdf5"] == str(out / "series.h5") and len(res.files["vtk"]) == 3

    # the returned series is the files' series: HDF5 exactly, CSV as formatted
    ts = res.timeseries
    header, csv_rows = read_csv(out / "timeseries.csv")
    assert list(ts) == header
    assert len(csv_rows) == len(rows) == len(ts["step"]) > 5
    with h5py.File(out / "series.h5") as f, h5py.File(cli_out / "series.h5") as g:
        names = [c for c in header if c != "stage_type"]
        for name in names:
            np.testing.assert_array_equal(ts[name], f["timeseries"][name][...], err_msg=name)
            np.testing.assert_array_equal(f["timeseries"][name][...], g["timeseries"][name][...], err_msg=name)
    fmts = {c["name"]: c for c in munsat.output_columns()}
    for k, name in enumerate(header):
        col = [r[k] for r in csv_rows]
        if name == "stage_type":
            assert list(ts[name]) == col
        elif np.issubdtype(ts[name].dtype, np.integer):
            assert [str(v) for v in ts[name]] == col, name
        else:
            spec = ".12g" if fmts[name]["wet"] else ".10g"
            assert [format(v, spec) for v in ts[name]] == col, name
    # on_output saw every row, with the row's values
    for (step, row), s in zip(rows, ts["step"]):
        assert step == s == row["step"]
    assert rows[-1][1]["p_cap_Pa"] == ts["p_cap_Pa"][-1]

    # the final state: as many particles as the scene, contacts and bridges consistent with it
    p = res.particles
    assert len(p["id"]) == 60 and np.array_equal(p["id"], np.arange(60))
    assert p["position_m"].shape == (60, 3) and (p["radius_m"] > 0).all()
    c, b = res.contacts, res.bridges
    assert len(c["i"]) > 0 and (c["gap_m"] <= 1e-12).all() and (c["normal_force_N"] > 0).all()
    assert len(b["i"]) == int(ts["n_bridges"][-1]) if "n_bridges" in ts else len(b["i"]) > 0
    assert (b["capillary_force_N"] > 0).all()
    assert (b["gap_m"][~b["at_contact"]] > 0).all()


def test_scene_set_errors_equal_the_cli(tmp_path, small_table, scene_file):
    cases = [("stage.3.R", -1.0), ("stage.9.R", 1.0), ("particles.count", 0), ("material.colour", "red"),
             ("stage.1.type", "melt"), ("integrator.damping", True), ("output.every", 1.5)]
    for key, value in cases:
        with pytest.raises(munsat.InputError) as e:
            munsat.Scene(scene_file).set(key, value)
        literal = munsat._run.toml_value(value)
        status, _, err = cli(RUN, scene_file, "--set", f"{key}={literal}", "--quiet", check=False)
        assert status == 2
        assert err.strip() == f"munsat-run: {e.value}", (key, err)
        assert e.value.key and e.value.key in err
    # the default scene and TOML text
    with pytest.raises(munsat.InputError) as e:
        munsat.Scene().set("stage.2.rate", "fast")
    assert e.value.key == "stage.2.rate"
    with pytest.raises(munsat.InputError) as e:
        munsat.Scene.from_toml("[particles]\ncount = -3\n")
    assert e.value.key == "particles.count"
    with pytest.raises(munsat.InputError) as e:
        munsat.Scene(tmp_path / "missing.toml")
    assert e.value.key == "scene"
    with pytest.raises(munsat.InputError) as e:
        munsat.run(munsat.Scene(scene_file), threads=0)
    assert e.value.key == "threads"
    with pytest.raises(munsat.InputError) as e:
        munsat.run("scene.toml")
    assert e.value.key == "scene"
    # a failing callback ends the run with its own exception; the interpreter goes on
    def boom(step, row):
        raise RuntimeError("stop here")
    s = munsat.Scene(scene_file).set("output.dir", str(tmp_path / "boom"))
    with pytest.raises(RuntimeError, match="stop here"):
        munsat.run(s, progress=False, on_output=boom)


INTERRUPTED_RUN = """
import sys, munsat
scene = munsat.Scene(sys.argv[1]).set("output.dir", sys.argv[2]).set("stage.3.target", 0.02)
def on_output(step, row):
    print("row", step, flush=True)
try:
    munsat.run(scene, threads=1, progress=False, on_output=on_output)
except munsat.RunInterrupted as e:
    print("interrupted", e.result.step, e.result.files["checkpoint"], flush=True)
    sys.exit(130)
print("finished", flush=True)
"""


def test_sigint_leaves_a_checkpoint_that_resumes_to_the_same_result(scene_file, tmp_path):
    # both runs write into the same folder (the checkpoint stores the scene text, output.dir included)
    part, full = tmp_path / "run", tmp_path / "full"
    munsat.run(munsat.Scene(scene_file).set("output.dir", str(part)).set("stage.3.target", 0.02), threads=1,
               progress=False)
    part.rename(full)
    p = subprocess.Popen([sys.executable, "-c", INTERRUPTED_RUN, str(scene_file), str(part)], stdout=subprocess.PIPE,
                         text=True)
    seen = 0
    for line in p.stdout:  # interrupt once the run is well under way (some output rows written)
        if line.startswith("row"):
            seen += 1
            if seen == 12:
                p.send_signal(signal.SIGINT)
                break
    rest = p.stdout.read()
    assert p.wait(timeout=300) == 130, rest
    assert "interrupted" in rest
    step = int(rest.split("interrupted")[1].split()[0])
    full_steps = int(read_csv(full / "timeseries.csv")[1][-1][0])
    assert 0 < step < full_steps
    res = munsat.resume(part / "checkpoint.bin", threads=1, progress=False)
    assert not res.stopped
    for f in ("timeseries.csv", "checkpoint.bin"):
        assert filecmp.cmp(part / f, full / f, shallow=False), f
    assert res.timeseries["step"][0] >= step  # the rows after the checkpoint
