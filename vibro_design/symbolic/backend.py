"""The numpy namespace the generated code calls (``_f`` of its functions; the CasADi module
is the other): what :mod:`vibro_design.symbolic._generated` needs at run time, without the
generator."""

from __future__ import annotations


class _Numpy:
    """numpy namespace with the names the generated code calls."""

    def __init__(self):
        import numpy as np

        self.sin, self.cos, self.tan = np.sin, np.cos, np.tan
        self.asin, self.acos, self.atan = np.arcsin, np.arccos, np.arctan
        self.atan2, self.sqrt, self.fabs = np.arctan2, np.sqrt, np.abs
        self.exp, self.log = np.exp, np.log


_BACKEND: list[_Numpy] = []


def numpy_backend() -> _Numpy:
    """The numpy namespace of the generated code (built once)."""
    if not _BACKEND:
        _BACKEND.append(_Numpy())
    return _BACKEND[0]
