"""import munsat chooses munsat-run's bounded OpenMP spin when the environment has no wait policy and
libgomp is not loaded yet (runtime/README.md, "Determinism and threads"), and keeps a user's."""
import os
import re
import subprocess
import sys

from conftest import SOURCE

PROBE = "import os, munsat; print(os.environ.get('GOMP_SPINCOUNT'), os.environ.get('OMP_WAIT_POLICY'))"


def probe(**extra):
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")}
    env.update(extra)
    return subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True,
                          check=True).stdout.split()


def munsat_run_spin():
    text = (SOURCE / "runtime" / "omp_wait.hpp").read_text()
    return re.search(r'kSpinCount = "(\d+)"', text).group(1)


def test_default_is_munsat_runs_spin():
    assert probe() == [munsat_run_spin(), "None"]


def test_user_settings_are_kept():
    assert probe(OMP_WAIT_POLICY="passive") == ["None", "passive"]
    assert probe(GOMP_SPINCOUNT="77") == ["77", "None"]
