"""munsat's exceptions (raised by the compiled core as well as by the Python layer)."""


class InputError(ValueError):
    """Bad input: names the key, the value given and what is allowed.

    The same keys and messages as the command-line programs (e.g. ``stage.2.R``, ``gap``,
    ``theta``, ``ustar range``).
    """

    def __init__(self, message, key=None, value=None, allowed=None):
        super().__init__(message)
        self.key = key
        self.value = value
        self.allowed = allowed


class FileFormatError(InputError):
    """A file that exists but is not what it should be (foreign, truncated, wrong schema).

    ``key`` is the place in the file (dataset or field), ``value`` the file, ``allowed`` the problem.
    """

    def __init__(self, message, file=None, where=None, problem=None):
        super().__init__(message, key=where, value=file, allowed=problem)
        self.file = file
        self.where = where
        self.problem = problem


class RunFailure(RuntimeError):
    """The computation failed (the solver, or the DEM's health check): says where and what to change."""


InputError.__module__ = FileFormatError.__module__ = RunFailure.__module__ = "munsat"  # shown as munsat.InputError
