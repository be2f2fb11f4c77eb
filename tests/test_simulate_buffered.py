"""The simulator's CasADi calls through their buffers (:mod:`vibro_design.simulate.buffered`)
against the plain calls: the same function on the same inputs, so the same numbers to the
bit (exact comparisons)."""

from __future__ import annotations

import math

import numpy as np

from vibro_design.design import paper_design
from vibro_design.simulate import motor, slipode
from vibro_design.simulate.dynamics import PlatformModel
from vibro_design.simulate.integrator import Integrator
from vibro_design.simulate.states import V_LOW, V_REG

W = 2300 * math.pi / 30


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


def test_buffered_slip_rates_and_window_equal_the_plain_calls():
    """The general slip's rates and one window's integration through the buffers equal
    CasADi's plain calls of the same functions (no conversion, the same arithmetic)."""
    P = PlatformModel(paper_design())
    integ = Integrator(P)
    S = slipode.CvodesSlip(P, integ.rtol_slip, integ.atol, V_REG, V_LOW)
    kin = motor.IdealKinematics(0.0, 1.0, [0.3, 0.0, 1.1], [-W, 0.0, W])
    rng = np.random.default_rng(1)
    for _ in range(20):
        y = rng.normal(size=6) * np.array([1e-4, 1e-4, 1e-3, 1e-3, 1e-3, 1e-2])
        t = float(rng.uniform(0.0, 0.1))
        plain = np.asarray(S._rates(0.0, y / S.scale, S.params(kin, t, 1.0))).ravel()
        assert np.array_equal(S.rates(kin, t, y), plain * S.scale)
    y0 = np.array([0.0, 0.0, 0.0, 1e-4, 0.0, 0.0])
    _, Y = S.grid(kin, 0.01, y0, 0.005)
    plain = S._grid(x0=y0 / S.scale, p=S.params(kin, 0.01, 0.005))["xf"]
    assert np.array_equal(Y[1:], np.asarray(plain).T * S.scale)
