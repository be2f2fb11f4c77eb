"""The general slip's right-hand side compiled to C (:mod:`vibro_design.simulate.compiled`)
against CasADi's own evaluation of the same expressions, and the buffered calls against the
plain ones.

Tolerances: the compiled code performs the same IEEE operations in the same order (no
fast-math), so the rates agree to a few ulp (1e-14 relative; observed 0). The integrations
of one window differ by rounding only (the external function's Jacobian is assembled
differently, so the Newton iterates and the step sequence may differ): within a hundred
times CVODES's local tolerance, rtol 1e-9 of the largest position plus the absolute
tolerance (1e-15 m; 1e-12 m/s for the velocities). Observed 1.2e-18 m and 1.3e-17 m/s on
this window (1.7e-12 m on a steady translation's whole slip, within that bound there)."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

from vibro_design.design import paper_design
from vibro_design.simulate import motor, slipode
from vibro_design.simulate.dynamics import PlatformModel
from vibro_design.simulate.integrator import Integrator
from vibro_design.simulate.states import V_LOW, V_REG

W = 2300 * math.pi / 30


def _solver(compile: bool):
    P = PlatformModel(paper_design())
    integ = Integrator(P)
    return slipode.CvodesSlip(P, integ.rtol_slip, integ.atol, V_REG, V_LOW, compile=compile)


@pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None, reason="no cc")
def test_compiled_rates_and_window_equal_casadis(monkeypatch):
    monkeypatch.delenv("VIBRO_DESIGN_NO_CC", raising=False)
    fast, ref = _solver(True), _solver(False)
    assert fast.compiled and not ref.compiled
    kin = motor.IdealKinematics(0.0, 1.0, [0.3, 0.0, 1.1], [-W, 0.0, W])
    rng = np.random.default_rng(1)
    for _ in range(20):
        y = rng.normal(size=6) * np.array([1e-4, 1e-4, 1e-3, 1e-3, 1e-3, 1e-2])
        t = float(rng.uniform(0.0, 0.1))
        a, b = fast.rates(kin, t, y), ref.rates(kin, t, y)
        assert np.allclose(a, b, rtol=1e-14, atol=0.0)
    y0 = np.array([0.0, 0.0, 0.0, 1e-4, 0.0, 0.0])
    _, Ya = fast.grid(kin, 0.01, y0, 0.005)
    _, Yb = ref.grid(kin, 0.01, y0, 0.005)
    tol_x = 100 * (1e-9 * np.abs(Yb[:, :2]).max() + 1e-15)
    assert np.abs(Ya[:, :3] - Yb[:, :3]).max() <= tol_x
    assert np.abs(Ya[:, 3:5] - Yb[:, 3:5]).max() <= 100 * 1e-12


def test_no_compiler_asked_keeps_the_sx_expressions(monkeypatch):
    monkeypatch.setenv("VIBRO_DESIGN_NO_CC", "1")
    assert not _solver(True).compiled


def test_buffered_utilisation_equals_the_plain_call():
    P = PlatformModel(paper_design())
    rng = np.random.default_rng(2)
    F = rng.normal(size=(5, 2))
    Mz = 0.01 * rng.normal(size=5)
    N = np.abs(rng.normal(size=(5, 3))) + 0.5
    lam, xi = P.utilisation(F, Mz, N)
    util = P._util
    U = np.column_stack([F, Mz, N]).T
    out = np.asarray(util.f.map(5)(U))
    assert np.array_equal(lam, out[0]) and np.array_equal(xi, out[1:].T)
