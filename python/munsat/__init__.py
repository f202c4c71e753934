"""munsat from Python: Laplace-Young liquid bridges, capillary tables and the wet DEM.

Bridges (dimensionless, YADE scaling: R2 the larger radius, r = R2/R1 >= 1, u* = u_c R2/gamma,
lengths / R2, F* = F / (2 pi gamma R2), V* = V / R2^3, areas / R2^2, angles in degrees):

    munsat.solve(r, theta_deg, ustar, gap)      the stable bridge at a gap (or delta1_deg=...)
    munsat.rupture(r, theta_deg, ustar)         the bridge at the rupture distance

return the keys and values of ``munsat-tablegen solve|rupture``'s JSON: a dict of floats (tensors
as [axial, transverse]) for scalar arguments, a dict of NumPy arrays (tensors with a last axis
of 2) for arrays, which broadcast (NumPy rules) and are computed in parallel without the GIL.

Tables: ``munsat.Table(path)`` (metadata, axes, ``.query`` as ``munsat-tablegen query``) and
``munsat.generate(spec_path, out_path)``. DEM: ``munsat.Scene``, ``munsat.run`` and ``munsat.resume``
(``munsat.output_columns()`` lists the time-series columns with units and meaning).

Bad input raises ``munsat.InputError`` (a ValueError) with ``.key``, ``.value``, ``.allowed``.
"""
import os


def _bounded_omp_spin():
    """munsat-run's OpenMP default in this process: GOMP_SPINCOUNT (a bounded spin before sleeping,
    runtime/README.md "Determinism and threads") when neither OMP_WAIT_POLICY nor GOMP_SPINCOUNT is
    set. libgomp reads its environment once, when it is loaded, so this acts only if no module
    imported before munsat has loaded libgomp; otherwise the process keeps the wait policy it has."""
    if "OMP_WAIT_POLICY" in os.environ or "GOMP_SPINCOUNT" in os.environ:
        return
    try:
        with open("/proc/self/maps") as f:
            if "libgomp" in f.read():
                return
    except OSError:
        return
    os.environ["GOMP_SPINCOUNT"] = "1000"  # runtime/omp_wait.hpp, kSpinCount


_bounded_omp_spin()

import numpy as np  # noqa: E402

from ._errors import FileFormatError, InputError, RunFailure  # noqa: E402
from . import _core  # noqa: E402
from ._arrays import broadcast, check_choice, is_scalar, reshape_columns, threads_arg
from ._run import RunInterrupted, RunResult, Scene, resume, run

__version__ = _core.__version__
__all__ = ["solve", "rupture", "Table", "generate", "Scene", "run", "resume", "RunResult", "RunInterrupted",
           "InputError", "FileFormatError", "RunFailure", "DEFAULT_REL_TOL", "output_columns"]

DEFAULT_REL_TOL = _core.DEFAULT_REL_TOL  # CVODES relative tolerance of munsat-tablegen solve/rupture
_ERRORS = ("raise", "nan")


def _nan_like(d):
    return {k: ([float("nan")] * len(v) if isinstance(v, list) else float("nan")) for k, v in d.items()}


def solve(r, theta_deg, ustar, gap=None, *, delta1_deg=None, rel_tol=DEFAULT_REL_TOL, errors="raise",
          threads=None):
    """The stable bridge at gap D/R2 (or, with delta1_deg, the bridge at that filling angle).

    Scalars: a dict with exactly the keys and values of ``munsat-tablegen solve``'s JSON.
    Arrays (any argument): the arguments broadcast; a dict of arrays of the broadcast shape
    (tensors: shape + (2,)). errors="raise" raises the InputError of the first bad element
    (lowest flat index); errors="nan" fills its row with NaN. threads: OpenMP threads (None: all).
    """
    check_choice("errors", errors, _ERRORS)
    nthreads = threads_arg(threads)
    _core.check_gap_or_delta1(gap is not None, delta1_deg is not None)
    x = gap if gap is not None else delta1_deg
    if all(is_scalar(v) for v in (r, theta_deg, ustar, x)):
        try:
            return _core.solve_one(float(r), float(theta_deg), float(ustar),
                                   None if gap is None else float(gap),
                                   None if delta1_deg is None else float(delta1_deg), float(rel_tol))
        except InputError:
            if errors == "raise":
                raise
            return _nan_like(_core.solve_one(1.0, 0.0, 1.0, 0.0, None, DEFAULT_REL_TOL))
    shape, f = broadcast(r=r, theta_deg=theta_deg, ustar=ustar, x=x)
    cols = _core.solve_many(f["r"], f["theta_deg"], f["ustar"], f["x"], delta1_deg is not None, float(rel_tol),
                            errors == "nan", nthreads)
    return reshape_columns(cols, shape)


def rupture(r, theta_deg, ustar, *, rel_tol=DEFAULT_REL_TOL, errors="raise", threads=None):
    """The bridge at the rupture distance (the fold of the family); as ``munsat-tablegen rupture``.

    Scalars give a dict of floats, arrays a dict of arrays (see solve)."""
    check_choice("errors", errors, _ERRORS)
    nthreads = threads_arg(threads)
    if all(is_scalar(v) for v in (r, theta_deg, ustar)):
        try:
            return _core.rupture_one(float(r), float(theta_deg), float(ustar), float(rel_tol))
        except InputError:
            if errors == "raise":
                raise
            return _nan_like(_core.rupture_one(1.0, 0.0, 1.0, DEFAULT_REL_TOL))
    shape, f = broadcast(r=r, theta_deg=theta_deg, ustar=ustar)
    cols = _core.rupture_many(f["r"], f["theta_deg"], f["ustar"], float(rel_tol), errors == "nan", nthreads)
    return reshape_columns(cols, shape)


class Table:
    """A capillary table written by ``munsat-tablegen generate`` (or ``munsat.generate``).

    Metadata: path, material, surface_tension_N_per_m, rel_tol, spec_toml, generator_version,
    schema_version, worst_identity_residual, derivatives; axes ustar, theta_deg, r and s
    (NumPy arrays; the gap of node s_j is d_rupt - (d_rupt - d_min) s_j^2).
    """

    def __init__(self, path):
        self._table = _core.Table(os.fspath(path))

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        return getattr(self._table, name)

    @property
    def axes(self):
        return {"ustar": self.ustar, "theta_deg": self.theta_deg, "r": self.r, "s": self.s}

    def __repr__(self):
        return (f"munsat.Table({self.path!r}: {self.material}, u* {len(self.ustar)} x theta {len(self.theta_deg)}"
                f" x r {len(self.r)} x s {len(self.s)})")

    def query(self, r, theta_deg, ustar, gap, *, method="cubic", quantities=None, errors="raise", threads=None):
        """The table's bridge at (r, theta_deg, ustar, gap): the "lookup" of ``munsat-tablegen query``.

        Returns the bridge keys (all, or those in ``quantities``) and "ruptured": True where gap
        >= the interpolated rupture distance (the quantities are NaN there). A gap < 0 (overlap)
        is evaluated at contact, below d_min at d_min (common/table_lookup.hpp); a point outside
        the table's axes raises InputError naming the range to add (errors="nan": NaN instead).
        Scalars give floats, arrays (broadcast) give arrays. quantities=("force", "volume") takes
        the fast path of the DEM's hot loop.
        """
        check_choice("errors", errors, _ERRORS)
        check_choice("method", method, ("cubic", "linear"))
        nthreads = threads_arg(threads)
        keys = [] if quantities is None else [str(q) for q in ([quantities] if isinstance(quantities, str) else quantities)]
        scalar = all(is_scalar(v) for v in (r, theta_deg, ustar, gap))
        shape, f = broadcast(r=r, theta_deg=theta_deg, ustar=ustar, gap=gap)
        cols = self._table.query(f["r"], f["theta_deg"], f["ustar"], f["gap"], method, keys, errors == "nan", nthreads)
        if scalar:
            return {k: (v[0].tolist() if v.ndim == 2 else v[0].item()) for k, v in cols.items()}
        return reshape_columns(cols, shape)


def generate(spec_path, out_path, progress=True, threads=None):
    """Generates a table from a TOML spec, as ``munsat-tablegen generate`` (progress on stderr).

    The file is written as OUT.tmp and renamed when complete. Returns the summary as a dict."""
    return _core.generate(os.fspath(spec_path), os.fspath(out_path), bool(progress), threads_arg(threads))


def output_columns():
    """The time-series columns (CSV / HDF5 / RunResult.timeseries): name, unit, meaning, wet."""
    return _core.output_columns()
