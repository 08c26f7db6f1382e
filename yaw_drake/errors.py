"""Errors the command line turns into exit codes (docs/interfaces.md).

``InputError`` (exit 2): bad input, with the file and field named, one line.
``RunError`` (exit 1): a run that failed, e.g. an integrator that gave up,
with the simulated time and the state named.
"""


class InputError(ValueError):
    """Bad input. ``where`` names the file and/or field, ``what`` says what is wrong."""

    def __init__(self, where: str, what: str):
        self.where = where
        self.what = what
        super().__init__(f"{where}: {what}")


class RunError(RuntimeError):
    """A run that failed (integrator gave up, NaN state...)."""


def require(cond: bool, where: str, what: str):
    if not cond:
        raise InputError(where, what)


def require_positive(obj, path: str, *names: str, allow_zero: bool = False):
    """Check that each named float field of a dataclass is > 0 (or >= 0)."""
    for n in names:
        v = getattr(obj, n)
        ok = v >= 0 if allow_zero else v > 0
        if not ok:
            bound = ">= 0" if allow_zero else "> 0"
            raise InputError(f"{path}.{n}", f"must be {bound}, got {v!r}")
