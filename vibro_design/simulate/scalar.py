"""Brent's two scalar methods in plain Python: the root in a bracket and the minimum in an
interval (R. P. Brent, *Algorithms for Minimization without Derivatives*, 1973, ch. 4
and 5).

The simulator's event searches (re-slip onsets, reactions reaching zero, revolution
instants) call them on scalar functions a few dozen times per revolution; importing
:mod:`scipy.optimize` for them cost about half a second of every simulation command.
Same conventions as :func:`scipy.optimize.brentq` and the bounded
:func:`scipy.optimize.minimize_scalar` (a test holds them to agree).
"""

from __future__ import annotations

import math

_EPS = 2.220446049250313e-16
_GOLD = 0.5 * (3.0 - math.sqrt(5.0))  # golden-section fraction


def brentq(f, a: float, b: float, xtol: float = 2e-12, rtol: float = 4 * _EPS, maxiter=100):
    """A root of f in [a, b], where f(a) and f(b) differ in sign.

    Bisection, secant and inverse quadratic interpolation; stops when the bracket around
    the current iterate x is below xtol + rtol |x| (as scipy's ``brentq``).

    Returns
    -------
    float
    """
    fa, fb = f(a), f(b)
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if (fa > 0.0) == (fb > 0.0):
        raise ValueError("brentq: f(a) and f(b) must have different signs")
    c, fc = a, fa  # b is the iterate, c the other end of the bracket, a the previous b
    d = e = b - a
    for _ in range(maxiter):
        if (fb > 0.0) == (fc > 0.0):
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 0.5 * (xtol + rtol * abs(b))
        m = 0.5 * (c - b)
        if fb == 0.0 or abs(m) <= tol:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:  # secant
                p, q = 2.0 * m * s, 1.0 - s
            else:  # inverse quadratic interpolation
                q, r = fa / fc, fb / fc
                p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0.0:
                q = -q
            else:
                p = -p
            if 2.0 * p < min(3.0 * m * q - abs(tol * q), abs(e * q)):
                e, d = d, p / q
            else:
                d = e = m
        else:
            d = e = m
        a, fa = b, fb
        b += d if abs(d) > tol else (tol if m > 0.0 else -tol)
        fb = f(b)
    raise RuntimeError(f"brentq: no convergence in {maxiter} iterations")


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
