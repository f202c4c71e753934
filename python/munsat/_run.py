"""DEM scenes and runs of munsat-run from Python (munsat.Scene, munsat.run, munsat.resume)."""
import math
import numbers
import os
import threading

from . import _core
from ._arrays import threads_arg
from ._errors import InputError


def toml_value(value):
    """A Python value as the TOML literal that ``munsat-run --set KEY=VALUE`` would be given."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        x = float(value)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    if isinstance(value, (str, os.PathLike)):
        text = os.fspath(value)
        escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t")
        return f'"{escaped}"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise InputError(f"invalid value = {value!r}: a number, bool, string, path or list of them",
                     key="value", value=repr(value), allowed="a number, bool, string, path or list of them")


class Scene:
    """A DEM scene of munsat-run: ``Scene()`` the embedded default, ``Scene(path)`` a TOML file,
    ``Scene.from_toml(text)`` TOML text. ``scene.set("stage.3.R", 5.0)`` overrides a key exactly
    as ``--set stage.3.R=5.0`` does (stage index 0-based), with the same errors (InputError naming
    the key), checked at once. ``scene.text`` is the TOML after the overrides (what checkpoints store).
    """

    def __init__(self, path=None):
        if path is None:
            self._kind, self._source = "default", ""
        else:
            self._kind, self._source = "file", os.fspath(path)
        self._overrides = []
        self._check()

    @classmethod
    def from_toml(cls, text):
        scene = cls.__new__(cls)
        scene._kind, scene._source, scene._overrides = "text", str(text), []
        scene._check()
        return scene

    @classmethod
    def default(cls):
        return cls()

    def _check(self):
        self._text = _core.scene_text(self._kind, self._source, self._overrides)

    def set(self, key, value):
        """Overrides one key (dotted, stage index 0-based) as ``--set KEY=VALUE``; returns the scene."""
        override = f"{key}={toml_value(value)}"
        self._overrides.append(override)
        try:
            self._check()
        except Exception:
            self._overrides.pop()
            raise
        return self

    @property
    def text(self):
        return self._text

    @property
    def overrides(self):
        """The --set strings applied so far, in order."""
        return list(self._overrides)

    @property
    def source(self):
        return {"default": "default scene", "file": self._source, "text": "scene text"}[self._kind]

    def copy(self):
        other = Scene.__new__(Scene)
        other._kind, other._source, other._overrides, other._text = self._kind, self._source, list(self._overrides), self._text
        return other

    def __repr__(self):
        sets = "".join(f", set {o}" for o in self._overrides)
        return f"munsat.Scene({self.source}{sets})"


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C (SIGINT) stopped a run: the checkpoint is written; ``.result`` holds what the run made
    (``munsat.resume(e.result.files["checkpoint"])`` continues it bitwise)."""

    def __init__(self, result):
        super().__init__(f"run interrupted at step {result.step}; checkpoint {result.files['checkpoint']}")
        self.result = result


RunInterrupted.__module__ = "munsat"


class RunResult:
    """What a run returns.

    timeseries  dict {CSV column name (units in the name): NumPy array}, one entry per output row
                written by this call (a resumed run: the rows after the checkpoint)
    particles   dict id, position_m [n, 3] (wrapped into the cell), radius_m, velocity_m_per_s [n, 3]
                (affine part included), in output order (by id)
    contacts    dict i, j (particle ids), force_N [m, 3] (normal + tangential, on j), normal_force_N,
                gap_m (negative: overlap)
    bridges     dict i, j, capillary_force_N (magnitude, attractive), gap_m, at_contact (wet scenes;
                empty when dry)
    cell_m      the cell matrix H [3, 3] (columns are the edge vectors)
    files       dict csv, hdf5, checkpoint, vtk (list of .pvd), packing: paths written (None if off)
    stopped     True when stop_after or Ctrl-C ended the run before its last stage
    step, time_s, scene_text
    """

    def __init__(self, d):
        for k, v in d.items():
            setattr(self, k, v)

    def __repr__(self):
        rows = len(next(iter(self.timeseries.values()), []))
        return (f"munsat.RunResult(step {self.step}, {rows} output rows, {len(self.particles['id'])} particles, "
                f"{len(self.contacts['i'])} contacts, {len(self.bridges['i'])} bridges, stopped={self.stopped})")


def _run(kind, source, overrides, resume, threads, progress, on_output, stop_after, export_packing):
    if on_output is not None and not callable(on_output):
        raise InputError(f"invalid on_output = {on_output!r}: a callable on_output(step, row), or None",
                         key="on_output", value=repr(on_output), allowed="a callable on_output(step, row), or None")
    if stop_after is None:
        stop_after = -1
    elif isinstance(stop_after, bool) or not isinstance(stop_after, numbers.Integral) or stop_after < 1:
        raise InputError(f"invalid stop_after = {stop_after!r}: an integer step >= 1, or None",
                         key="stop_after", value=repr(stop_after), allowed="an integer step >= 1, or None")
    main_thread = threading.current_thread() is threading.main_thread()
    d = _core.run(kind, source, list(overrides), resume, threads_arg(threads), bool(progress), on_output,
                  main_thread, int(stop_after), "" if export_packing is None else os.fspath(export_packing))
    interrupted = d.pop("interrupted")
    result = RunResult(d)
    if interrupted:
        raise RunInterrupted(result)
    return result


def run(scene, threads=None, progress=True, on_output=None, *, stop_after=None, export_packing=None):
    """Runs a Scene in this process, as ``munsat-run`` would (same files, bitwise). Returns a RunResult.

    threads: OpenMP threads (None: integrator.threads, then all cores). progress: the progress
    lines and summary on stdout. on_output(step, row): called at each output row with the row as a
    dict {column: value}; an exception it raises ends the run. Ctrl-C stops the run at the next
    step with a checkpoint and raises munsat.RunInterrupted (a KeyboardInterrupt) carrying the
    result. stop_after: stop with a checkpoint at this global step (as --stop-after).
    """
    if not isinstance(scene, Scene):
        raise InputError(f"invalid scene = {scene!r}: a munsat.Scene", key="scene", value=repr(scene),
                         allowed="a munsat.Scene")
    return _run(scene._kind, scene._source, scene._overrides, "", threads, progress, on_output, stop_after,
                export_packing)


def resume(checkpoint, threads=None, progress=True, on_output=None, *, overrides=(), stop_after=None,
           export_packing=None):
    """Continues a run from a checkpoint (``munsat-run --resume``; overrides as --set strings)."""
    return _run("default", "", [str(o) for o in overrides], os.fspath(checkpoint), threads, progress, on_output,
                stop_after, export_packing)
