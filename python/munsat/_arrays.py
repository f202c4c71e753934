"""Broadcasting of the vectorised calls: NumPy arrays (or scalars) in, flat buffers to the core."""
import numbers

import numpy as np

from ._errors import InputError


def is_scalar(x):
    """A Python or NumPy real number (not an array, not a list)."""
    return isinstance(x, numbers.Real)


def as_float_array(name, x):
    try:
        return np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise InputError(f"invalid {name} = {x!r}: a real number or an array of them ({e})",
                         key=name, value=repr(x), allowed="a real number or an array of them") from None


def broadcast(**inputs):
    """Broadcasts the named inputs (NumPy rules). Returns the common shape and, per input, a
    contiguous 1-D float64 buffer: length 1 when the input is a single value, else one per element."""
    arrays = {k: as_float_array(k, v) for k, v in inputs.items()}
    try:
        shape = np.broadcast_shapes(*(a.shape for a in arrays.values()))
    except ValueError:
        shapes = ", ".join(f"{k} {a.shape}" for k, a in arrays.items())
        raise InputError(f"invalid shapes = {shapes}: shapes that broadcast together (NumPy rules)",
                         key="shape", value=shapes, allowed="shapes that broadcast together (NumPy rules)") from None
    flat = {}
    for k, a in arrays.items():
        if a.size == 1:
            flat[k] = np.ascontiguousarray(a.reshape(1))
        elif a.shape == shape:
            flat[k] = np.ascontiguousarray(a).reshape(-1)
        else:
            flat[k] = np.ascontiguousarray(np.broadcast_to(a, shape)).reshape(-1)
    return shape, flat


def reshape_columns(columns, shape):
    """Columns of length n (scalars) or [n, 2] (axial/transverse tensors) to the broadcast shape."""
    return {k: v.reshape(shape + v.shape[1:]) for k, v in columns.items()}


def check_choice(name, value, allowed):
    if value not in allowed:
        text = " | ".join(map(str, allowed))
        raise InputError(f"invalid {name} = {value!r}: allowed {text}", key=name, value=repr(value), allowed=text)


def threads_arg(threads):
    """None: all cores (OpenMP's default) -> 0 for the core; otherwise an integer >= 1."""
    if threads is None:
        return 0
    if isinstance(threads, bool) or not isinstance(threads, numbers.Integral) or threads < 1:
        raise InputError(f"invalid threads = {threads!r}: an integer >= 1, or None (all cores)",
                         key="threads", value=repr(threads), allowed="an integer >= 1, or None (all cores)")
    return int(threads)
