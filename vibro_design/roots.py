"""Scalar root finding without scipy (so that the command paths need not import it).

:func:`brent` is Brent's method (R. P. Brent, *Algorithms for Minimization without
Derivatives*, 1973, ch. 4, "zero"): inverse quadratic interpolation and secant steps, with a
bisection whenever they do not shrink the bracket fast enough; it never leaves the bracket.
"""

from __future__ import annotations

import math

from .errors import VibroError


def brent(f, a: float, b: float, xtol: float = 1e-13, rtol: float = 4.4e-16, maxiter: int = 200):
    """A root of f in [a, b], where f(a) and f(b) differ in sign (or one is zero).

    Parameters
    ----------
    f : callable
        A continuous function of one float.
    a, b : float
        The bracket.
    xtol, rtol : float
        The root is located to within xtol + rtol |x|.
    maxiter : int

    Returns
    -------
    float
    """
    fa, fb = float(f(a)), float(f(b))
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if (fa > 0) == (fb > 0):
        raise VibroError(f"brent: f({a:g}) and f({b:g}) have the same sign")
    c, fc = a, fa
    d = e = b - a
    for _ in range(maxiter):
        if (fb > 0) == (fc > 0):
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 2.0 * rtol * abs(b) + 0.5 * xtol
        m = 0.5 * (c - b)
        if abs(m) <= tol or fb == 0.0:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:  # secant
                p, q = 2.0 * m * s, 1.0 - s
            else:  # inverse quadratic interpolation
                q, r = fa / fc, fb / fc
                p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0:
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
        b += d if abs(d) > tol else math.copysign(tol, m)
        fb = float(f(b))
    raise VibroError("brent: no convergence")
