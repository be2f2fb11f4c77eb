"""Brent's minimum of a scalar function in an interval, in plain Python (R. P. Brent,
*Algorithms for Minimization without Derivatives*, 1973, ch. 5), the companion of
:func:`vibro_design.roots.brent` (his root).

The simulator's event searches (reactions dipping towards zero, the stick test's peaks)
call it a few times per revolution; importing :mod:`scipy.optimize` for it cost about half
a second of every simulation command. Same conventions as the bounded
:func:`scipy.optimize.minimize_scalar` (a test holds them to agree).
"""

from __future__ import annotations

import math

_EPS = 2.220446049250313e-16
_GOLD = 0.5 * (3.0 - math.sqrt(5.0))  # golden-section fraction


def fminbound(f, a: float, b: float, xatol: float = 1e-5, maxiter: int = 500):
    """The minimum of f on [a, b]: golden-section search with parabolic steps.

    Stops when the interval around the best point x is below 2 (sqrt(eps) |x| + xatol / 3)
    (as scipy's bounded ``minimize_scalar``).

    Returns
    -------
    (x, f(x))
    """
    sqrt_eps = math.sqrt(_EPS)
    x = w = v = a + _GOLD * (b - a)
    fx = fw = fv = f(x)
    d = e = 0.0
    for _ in range(maxiter):
        xm = 0.5 * (a + b)
        tol1 = sqrt_eps * abs(x) + xatol / 3.0
        tol2 = 2.0 * tol1
        if abs(x - xm) <= tol2 - 0.5 * (b - a):
            break
        golden = True
        if abs(e) > tol1:  # try a parabola through x, w, v
            r = (x - w) * (fx - fv)
            q = (x - v) * (fx - fw)
            p = (x - v) * q - (x - w) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            if abs(p) < abs(0.5 * q * e) and q * (a - x) < p < q * (b - x):
                e, d = d, p / q
                u = x + d
                if u - a < tol2 or b - u < tol2:
                    d = tol1 if xm >= x else -tol1
                golden = False
        if golden:
            e = (a - x) if x >= xm else (b - x)
            d = _GOLD * e
        u = x + (d if abs(d) >= tol1 else (tol1 if d >= 0.0 else -tol1))
        fu = f(u)
        if fu <= fx:
            if u >= x:
                a = x
            else:
                b = x
            v, fv, w, fw, x, fx = w, fw, x, fx, u, fu
        else:
            if u < x:
                a = u
            else:
                b = u
            if fu <= fw or w == x:
                v, fv, w, fw = w, fw, u, fu
            elif fu <= fv or v == x or v == w:
                v, fv = u, fu
    return x, fx
