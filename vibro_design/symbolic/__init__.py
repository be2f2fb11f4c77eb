"""Symbolic derivation of the paper's equations (sympy) and the functions generated from it.

- :mod:`.model`: symbols, the adopted geometry, eqs. (3)-(5) (imports sympy);
- :mod:`.derive`: eqs. (2)-(22) derived; :mod:`.printed`: the paper's forms transcribed;
- :mod:`.errata`: the errata table with computed verdicts; :mod:`.claims`: the numeric claims;
- :mod:`.codegen`: numpy and CasADi functions generated ahead of time into
  :mod:`._generated` (no sympy at run time).

Importing this package does not import sympy.
"""

from __future__ import annotations


def casadi_functions() -> dict:
    """name -> casadi.Function of the generated closed forms (see
    :func:`vibro_design.symbolic.codegen.casadi_functions` for the argument orders)."""
    from .codegen import casadi_functions as _cf

    return _cf()


def numpy_functions() -> dict:
    """name -> vectorised numpy function of the generated closed forms."""
    from .codegen import numpy_functions as _nf

    return _nf()


def omega_tip_closed_form(
    d, mode: str = "translation", direction: float = 0, reverse: bool = False
):
    """Lowest tipping (or lift-off) speed over the cycle from the closed forms [rad/s].

    Per support, N_k(theta) = c0 + (bs + omega^2 as) sin(theta) + omega^2 ac cos(theta)
    (motor moments n_i included), whose minimum c0 - sqrt((bs + omega^2 as)^2 + (omega^2
    ac)^2) reaches zero at the positive root of a quadratic in omega^2.

    Returns
    -------
    omega : float
        The lowest of the three support speeds [rad/s].
    lifting : tuple of str
        The supports that unload at that speed (all three: lift-off).
    """
    import numpy as np

    from ..geometry import CONTACTS, senses
    from . import _generated as G

    s = senses(mode, direction, reverse)
    w = np.array(G.omega_tip_supports(d.r, d.m, d.M, d.l, d.h_o, d.a, d.mu, d.g, *s), float)
    w = np.where(np.isfinite(w), w, np.inf)
    best = float(w.min())
    lifting = tuple(k for k, x in zip(CONTACTS, w) if x <= best * (1 + 1e-9))
    return best, lifting
