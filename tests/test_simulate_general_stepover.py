"""The general slip's step-overs (:mod:`vibro_design.simulate.stepover`: the start from rest
and a reversal with the friction direction frozen, CVODES restarted past) against plain
CVODES (``CvodesSlip.step_over = False``) and the cycle model (the kernel's closed forms).

Tolerances:

- one reversal against CVODES over the same interval (~1e-7 s before it, 1e-8 s past it):
  positions to CVODES's rtol (1e-9 relative; observed 2.6e-11); velocities to 2e-11 m/s,
  the regularised crossing's bias ~ mu g V_REG / |a| (5e-12 m/s here; a tight integration
  of the regularised equations, rtol 1e-12 and atol / 1000, differs from the step-over by
  8.2e-12 m/s) plus plain CVODES's error (3.2e-12 m/s observed); the crossing instant to
  ten times CVODES's velocity tolerance (1e-12 m/s) over the deceleration;
- the start from rest against CVODES over its 4e-4 revolution: the regularised start slides
  with less than full friction while its speed is below ~V_REG, the sharp one does not; the
  regularised one is faster by its excess velocity, ~1e-9 m/s here (the estimate of the
  module docstring; observed 9.5e-10), bounded by 2e-9 m/s;
- whole runs: the step-over path within 3e-7 of the cycle model's step (observed 1.2e-7
  translation, 1e-7 rotation), the plain path within its 1e-6 (tests/test_simulate_slipstop),
  so the two within the sum, 1.3e-6 (observed 1.07e-6: the plain path's regularised starts);
- a decline leaves plain CVODES: the phase-offset runs agree to 1e-9 of the step (the same
  integrations, only the windows' ends may differ; observed 0).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vibro_design.cycle import cycle
from vibro_design.design import paper_design
from vibro_design.simulate import segment, simulate, slipode, stepover
from vibro_design.simulate.states import V_REG

RPM = math.pi / 30.0
W = 2300 * RPM


def _run(monkeypatch, segs, step_over: bool):
    """(cycles, the CvodesSlip, the slip phases' (kin, t0, y0, period)); every slip
    integrated (``repeat=False``: none re-used, :mod:`vibro_design.simulate.repeat`)."""
    made, runs = [], []
    init, run = slipode.CvodesSlip.__init__, slipode.CvodesSlip.run

    def init2(self, *a, **k):
        init(self, *a, **k)
        made.append(self)

    def run2(self, kin, t0, t1, y0, period):
        runs.append((kin, t0, np.array(y0, float), period))
        return run(self, kin, t0, t1, y0, period)

    monkeypatch.setattr(slipode.CvodesSlip, "__init__", init2)
    monkeypatch.setattr(slipode.CvodesSlip, "run", run2)
    monkeypatch.setattr(slipode.CvodesSlip, "step_over", step_over)
    res = simulate(paper_design(), segs, record=False, glide=False, repeat=False)
    return res.cycles, made[-1], runs


def _steady(monkeypatch):
    """A plain solver, a steady translation slip's kinematics, start, state, period and its
    stored grid (the third slip)."""
    _, S, runs = _run(monkeypatch, [segment(None, "translation", W, 0.15)], False)
    kin, t0, y0, period = runs[2]
    S.step_over = False
    t_end, _, stopped, sol = S.run(kin, t0, t0 + period, y0, period)
    assert stopped
    return S, kin, t0, y0, period, sol


def _before_reversal(S, sol):
    """The stored point before the first reversal of the twist, and its state."""
    tw = sol.ys[:, 3:] * np.array([1.0, 1.0, S.P.L])
    k = int(np.nonzero(np.einsum("ij,ij->i", tw[:-1], tw[1:]) < 0)[0][0])
    return float(sol.ts[k]), sol.ys[k].copy()


def test_one_reversal_matches_cvodes_across_it(monkeypatch):
    S, kin, t0, y0, period, sol = _steady(monkeypatch)
    t_g, y_g = _before_reversal(S, sol)
    gap = slipode.OVER * period
    # plain CVODES to 10 gaps before the crossing (found by the step-over from the grid point)
    (t_c, _), _ = S._over.reversal(kin, t_g, y_g, gap, period / 64)
    t_a = t_c - 10 * gap
    y_a = S.one(kin, t_g, y_g, t_a)
    out = S._over.reversal(kin, t_a, y_a, gap, 11 * gap + gap)
    assert out is not None
    (t_c2, y_c), (t_b, y_b) = out
    # the same crossing from either start, to CVODES's velocity error at t_a (its atol,
    # 1e-12 m/s, ten times) over the deceleration
    decel = abs(y_b[3] - y_c[3]) / (t_b - t_c2)
    assert abs(t_c2 - t_c) <= 10 * 1e-12 / decel
    ref = S.one(kin, t_a, y_a, t_b)
    # positions to a few of CVODES's absolute tolerance (1e-15 m; the displacement over the
    # interval is only ~3e-14 m; observed 2.2e-15 m; a double integral with the wrong
    # weights gives 3e-14)
    assert np.abs(y_b[:2] - ref[:2]).max() <= 5e-15
    assert np.abs(y_b[3:5] - ref[3:5]).max() <= 2e-11
    # at the crossing CVODES's speed is at the regularisation's scale
    assert abs(S.one(kin, t_a, y_a, t_c)[3]) <= 10 * V_REG
    assert np.linalg.norm(y_c[3:5]) <= 1e-2 * V_REG


def test_the_start_matches_cvodes_to_the_regularisations_bias(monkeypatch):
    S, kin, t0, y0, period, _ = _steady(monkeypatch)
    h = slipode.START * period
    t_b, y_b = S._over.start(kin, t0, y0, h)
    ref = S.one(kin, t0, y0, t_b)
    assert y_b[3] > 1e3 * V_REG
    # the regularised start slides faster (less than full friction below ~V_REG), by its
    # excess velocity ~ (mu g V_REG^2 t*)^(1/3) ~ 1e-9 m/s (module docstring)
    assert 0.0 < ref[3] - y_b[3] <= 2e-9
    assert abs(y_b[0] - ref[0]) <= 2e-9 * h


def test_declines_beside_zero_before_a_stop_and_off_the_slip_twist(monkeypatch):
    S, kin, t0, y0, period, sol = _steady(monkeypatch)
    gap = slipode.OVER * period
    t_g, y_g = _before_reversal(S, sol)
    n0 = S._over.declined
    # passing beside zero: a sideways speed of 1e-9 m/s (100 V_REG) at the crossing
    y = y_g.copy()
    y[4] = 1e-9
    assert S._over.reversal(kin, t_g, y, gap, period / 64) is None
    # a yaw rate: the twist turns (its friction moments are not along the twist)
    y = y_g.copy()
    y[5] = 1e-6
    assert S._over.reversal(kin, t_g, y, gap, period / 64) is None
    # before the stop: the speed falls to zero with the drive below friction (no reversal)
    t_s = float(sol.ts[-1]) - 1e-3 * period
    y_s = S.one(kin, t0, y0, t_s)
    assert S._over.reversal(kin, t_s, y_s, gap, period / 64) is None
    # a start along a twist that is not the slip twist
    y = y0.copy()
    y[5] = 1e-13 / S.P.L
    assert S._over.start(kin, t0, y, slipode.START * period) is None
    assert S._over.declined == n0 + 4


def test_each_check_declines_on_its_own(monkeypatch):
    """Each acceptance check of the step-overs declines a case by itself (the others
    switched off where they would also decline it)."""
    S, kin, t0, y0, period, sol = _steady(monkeypatch)
    gap = slipode.OVER * period
    t_g, y_g = _before_reversal(S, sol)
    assert S._over.reversal(kin, t_g, y_g, gap, period / 64) is not None
    beside = y_g.copy()
    beside[4] = 1e-9  # passes 1e-9 m/s beside zero
    # the crossing's check alone (the frozen direction's bound switched off)
    monkeypatch.setattr(stepover, "E_V", 1.0)
    assert S._over.reversal(kin, t_g, beside, gap, period / 64) is None
    monkeypatch.setattr(stepover, "E_V", 1e-14)
    # the frozen direction's bound alone (the crossing's check switched off)
    monkeypatch.setattr(stepover, "CROSS_FACTOR", 1e9)
    assert S._over.reversal(kin, t_g, beside, gap, period / 64) is None
    monkeypatch.setattr(stepover, "CROSS_FACTOR", 1e-2)
    # the restart speed: a step past the crossing capped at gap / 100 cannot bring every
    # contact to SPEED_MIN_FACTOR V_REG
    assert S._over.reversal(kin, t_g, y_g, gap, period / 64, gap / 100) is None
    # a start found 1e-6 s early: the speed along the twist dips below rest (by ~3e-10 m/s)
    # within the span, though the far end leaves faster than 1e-8 m/s
    h = slipode.START * period
    assert S._over.start(kin, t0, y0, h) is not None
    assert S._over.start(kin, t0 - 1e-6, y0, h) is None


def test_dense_output_follows_the_step_overs(monkeypatch):
    """Inside a stepped-over span the phase's dense output is the step-over's polynomial
    (it meets the stored states at the span's ends to 1e-15 m/s); a trace's integration
    past a span starts from the span's end, not through it: just past each span it equals
    the integration from that stored state to CVODES's velocity tolerance (1e-12 m/s, ten
    times; through the span instead it would carry the regularised start's ~1e-9 m/s)."""
    S, kin, t0, y0, period, _ = _steady(monkeypatch)
    S.step_over = True
    for _ in range(2):  # the second run knows the reversal: every step-over taken
        _, _, stopped, sol = S.run(kin, t0, t0 + period, y0, period)
    assert stopped and len(sol.spans) == 3
    for span in sol.spans:
        t_lo, t_hi = span[4], span[5]
        k = int(np.searchsorted(sol.ts, t_hi))
        assert sol.ts[k] == t_hi
        end = stepover.span_state(span, t_hi)
        # to the interpolant's error (~1e-16 m/s) and a rounding of t (1e-18 s at 0.01 s,
        # times ~10 m/s^2)
        assert np.abs(end[3:5] - sol.ys[k][3:5]).max() <= 1e-15
        # the stored states are in the phase's own frame; the dense output is moved to
        # the pose (sol.motion)
        mid = sol(0.5 * (t_lo + t_hi))
        poly = stepover.span_state(span, 0.5 * (t_lo + t_hi))
        assert np.array_equal(mid, sol.motion.rows(poly, velocities=True))
        tt = t_hi + np.linspace(1e-9, 1e-7, 12)
        trace = sol(tt).T  # more than MANY times: the trace path
        one = np.array([S.one(kin, t_hi, sol.ys[k], float(x)) for x in tt])
        one = sol.motion.rows(one.T, velocities=True).T
        assert np.abs(trace[:, 3:5] - one[:, 3:5]).max() <= 1e-11


@pytest.mark.parametrize("mode, rpm", [("translation", 2300), ("rotation", 2196)])
def test_runs_match_plain_cvodes_and_the_cycle_model(monkeypatch, mode, rpm):
    """The translation and the pure yaw (rotation) through the general slip."""
    w = rpm * RPM
    segs = [segment(None, mode, w, 0.3)]
    over, S, _ = _run(monkeypatch, segs, True)
    plain, _, _ = _run(monkeypatch, segs, False)
    n = len(over)
    assert S._over.taken >= 2 * (n - 2) and S._over.declined <= 1
    key = "dx" if mode == "translation" else "dpsi"
    ref = float(cycle(paper_design(), w, mode).step[0])
    a, b = over[key].to_numpy()[1:], plain[key].to_numpy()[1:]
    assert abs(a.mean() / ref - 1.0) <= 3e-7
    assert np.abs(a - b).max() <= 1.3e-6 * abs(ref)


def test_phase_offset_declines_and_stays_plain(monkeypatch):
    """A 10 degree phase offset: the twist turns through every slip, nothing is stepped over,
    the run is the plain CVODES one."""
    segs = [segment(None, "translation", 2250 * RPM, 0.3, phase=(0.0, 0.0, math.radians(10)))]
    over, S, _ = _run(monkeypatch, segs, True)
    plain, _, _ = _run(monkeypatch, segs, False)
    assert S._over.taken == 0 and S._over.declined > 0
    scale = float(np.abs(plain[["dx", "dy"]].to_numpy()).max())
    for key in ("dx", "dy"):
        assert np.abs(over[key].to_numpy() - plain[key].to_numpy()).max() <= 1e-9 * scale
