"""The simulator's scalar Brent methods against scipy's (an independent implementation of
the same algorithms): :func:`vibro_design.roots.brent` at the simulator's tolerances and
:func:`vibro_design.simulate.scalar.fminbound`.

Roots: the same root to the requested tolerance (xtol 1e-15, rtol 1e-15: each stops within
xtol + 2 rtol |x| of a sign change, so they agree to twice that). Minima: the minimiser
within 2 (sqrt(eps) |x| + xatol / 3) of scipy's (each stops inside such an interval around
the true minimiser of a unimodal function), the values equal to 1e-12 of the function's
scale.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq as sp_brentq
from scipy.optimize import minimize_scalar

from vibro_design.errors import VibroError
from vibro_design.roots import brent as brentq
from vibro_design.simulate.scalar import fminbound

ROOTS = [
    (lambda x: x * x - 2.0, 0.0, 2.0),
    (lambda x: math.cos(x) - x, -1.0, 2.0),
    (lambda x: math.tanh(50.0 * (x - 0.3)), -1.0, 1.0),
    (lambda x: (x - 1e-3) * (1.0 + x * x), -2.0, 5.0),
    (lambda x: math.exp(x) - 1e6, 0.0, 30.0),
    (lambda x: 1e-12 * math.sin(240.0 * x + 0.4), 0.0, 0.012),
]


@pytest.mark.parametrize("f, a, b", ROOTS)
def test_brentq_matches_scipy(f, a, b):
    tol = 1e-15
    ours = brentq(f, a, b, xtol=tol, rtol=tol)
    ref = sp_brentq(f, a, b, xtol=tol, rtol=tol)
    assert abs(ours - ref) <= 2 * (tol + 2 * tol * abs(ref)) + 4e-16 * abs(ref)
    assert brentq(f, b, a, xtol=tol, rtol=tol) == pytest.approx(ref, abs=1e-14)


def test_brentq_needs_a_sign_change():
    with pytest.raises(VibroError):
        brentq(lambda x: x * x + 1.0, -1.0, 1.0)
    assert brentq(lambda x: x, 0.0, 1.0) == 0.0  # a root at an end is returned as is


MINIMA = [
    (lambda x: (x - 0.3) ** 2, -1.0, 2.0),
    (lambda x: -math.cos(x - 0.1), -1.0, 1.0),
    (lambda x: 0.05 + math.cos(240.0 * x), 0.010, 0.016),
    (lambda x: abs(x - 0.7) + 0.1 * x, 0.0, 1.0),  # a kink: golden sections only
    (lambda x: x, 0.0, 1.0),  # the minimum at an end of the interval
]


@pytest.mark.parametrize("xatol", [1e-5, 1e-13])
@pytest.mark.parametrize("f, a, b", MINIMA)
def test_fminbound_matches_scipy(f, a, b, xatol):
    x, fx = fminbound(f, a, b, xatol=xatol)
    r = minimize_scalar(f, bounds=(a, b), method="bounded", options={"xatol": xatol})
    tol = 2 * (math.sqrt(np.finfo(float).eps) * abs(r.x) + xatol / 3)
    assert abs(x - r.x) <= 2 * tol
    assert fx == f(x)
    assert fx == pytest.approx(r.fun, abs=1e-12 * (1 + abs(r.fun)) + 2 * tol)
