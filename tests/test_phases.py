"""The phase solver over the whole friction range, and the facts its validity rests on.

- The model holds for every mu > 0 (issue: mu = 0.01 crashed every command): a property test
  over mu from 1e-4 to 2, at every speed below tipping and lift-off.
- Along omega the patterns run rest, symmetric, forward-reverse, continuous and never back,
  so :func:`vibro_design.limits.omega_validity` need only look at the top of a range.
- Continuous sliding is checked against an independent time integration of one revolution
  from the solver's reversal point (scipy DOP853 with events).
- Lift-off is beta = alpha; forward-only does not occur below it; the onset gap falls with
  beta (the onset is unique).
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vibro_design import kernel, limits, phases
from vibro_design.design import paper_design
from vibro_design.reduced import reduce

CODES = (phases.REST, phases.SYMMETRIC, phases.FORWARD_REVERSE, phases.CONTINUOUS)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    log_mu=st.floats(math.log(1e-4), math.log(2.0)),
    r=st.floats(1e-3, 5e-3),
    M=st.floats(0.01, 0.08),
    a=st.floats(0.0, 1 / 6),
    h_o=st.floats(4e-3, 9e-3),
    mode=st.sampled_from(["translation", "rotation"]),
)
def test_every_friction_gives_a_valid_cycle_in_pattern_order(log_mu, r, M, a, h_o, mode):
    d = paper_design().replace(mu=math.exp(log_mu), r=r, M=M, a=a, h_o=max(h_o, r))
    red = reduce(d, mode)
    top = min(limits.omega_tip(red).omega, limits.omega_hop(red))
    w = np.linspace(1e-3, 1.0 - 1e-6, 400) * top
    c = phases.solve(red, w)
    assert np.all(c.valid), set(c.pattern[~c.valid])
    assert np.all(np.isfinite(c.step))
    assert set(np.unique(c.code)) <= set(CODES)
    # the order: codes never fall along omega (rest 0, symmetric 1, forward-reverse 2,
    # continuous 4)
    assert np.all(np.diff(c.code) >= 0)
    assert limits.omega_validity(red, mode, top) == math.inf
    # the net step is zero below the onset and positive above it
    w_on = limits.omega_onset(red)
    assert np.all(c.step[w < w_on * (1 - 1e-9)] == 0.0)
    assert np.all(c.step[w > w_on * (1 + 1e-6)] > 0.0)


def _one_revolution(red, w, a):
    """Integrate the reduced model in time from rest at mass angle a for one revolution:
    returns (angle where the forward slip stops, angle where the reverse one stops,
    displacement) [rad, rad, m]."""
    from scipy.integrate import solve_ivp

    A = red.kA * red.mr * w * w
    muB, muW = red.mu * red.nB * red.mr * w * w, red.mu * red.W

    def rhs(s):
        return lambda t, y: [y[1], s * float(kernel.excess(s, w * t, A, muB, muW)) / red.mass]

    t, q, ends = a / w, 0.0, []
    for s in (1.0, -1.0):
        stop = lambda t, y, s=s: s * y[1]  # noqa: E731
        stop.terminal, stop.direction = True, -1
        # start a hair inside the slip so that the event is not the start itself
        t0 = t + 1e-9 / w
        v0 = s * float(kernel.excess(s, w * t, A, muB, muW)) / red.mass * 1e-9 / w
        sol = solve_ivp(rhs(s), (t0, t0 + 4 * math.pi / w), [q, v0], method="DOP853",
                        events=stop, rtol=1e-12, atol=1e-18)  # fmt: skip
        t = float(sol.t_events[0][0])
        q = float(sol.y_events[0][0][0])
        ends.append(w * t)
    return ends[0], ends[1], q


@pytest.mark.parametrize("mu", [1e-3, 0.01, 0.1])
def test_continuous_cycle_against_time_integration(mu):
    d = paper_design().replace(mu=mu)
    red = reduce(d)
    w = 0.9 * min(limits.omega_tip(red).omega, limits.omega_hop(red))
    c = phases.solve(red, w)
    assert c.pattern[0] == "continuous"
    a, b = float(c.theta1[0]), float(c.theta2[0])
    b_t, c_t, q_t = _one_revolution(red, w, a)
    # the fixed point: the forward slip stops at b, the reverse one at a + 2 pi, and the
    # displacement is the step; tolerances from rtol 1e-12 of the integrator over a cycle
    assert b_t == pytest.approx(b, abs=1e-7)
    assert c_t == pytest.approx(a + 2 * math.pi, abs=1e-7)
    assert q_t == pytest.approx(float(c.step[0]), rel=1e-7)


def test_pattern_map_facts():
    rng = np.random.default_rng(5)
    al = rng.uniform(0.005, 1.5, 20000)
    # lift-off at beta = alpha: W = nB m r omega^2 <=> sin(beta) = sin(alpha)
    kA, mu = 1.0, 0.5
    nB = np.tan(al) / mu
    W, mr = 1.0, 1.0
    w_hop = kernel.omega_hop(W, nB, mr)
    sb = kernel.sin_beta(kA, nB, mu, W, mr, w_hop)
    assert np.allclose(np.arcsin(sb), al, rtol=1e-12)
    # below lift-off (beta > alpha) no forward-only pattern
    beta = al + rng.uniform(1e-6, 1.0, al.size) * (math.pi / 2 - al)
    code = phases._steady(al, beta)[0]
    assert not np.any(code == phases.FORWARD_ONLY)
    assert not np.any(code == phases.UNCONVERGED)
    # the onset gap falls strictly with beta on (alpha, pi/2)
    b1 = al + rng.uniform(0, 1, al.size) * (math.pi / 2 - al)
    b2 = b1 + rng.uniform(1e-4, 1, al.size) * (math.pi / 2 - b1)
    assert np.all(kernel.onset_gap(al, b2) < kernel.onset_gap(al, b1))
    assert np.all(kernel.onset_gap_slope(al, b1) < 0)


def test_continuous_sliding_only_at_low_friction():
    """README ("The per-cycle model"): continuous sliding needs translation mu below about
    0.19. The pattern is a function of (alpha, beta) alone and continuous sliding comes last
    along rising speed, so the widest case is beta just above alpha (just below lift-off):
    the largest alpha with a continuous cycle there lies between the frictions 0.18 and 0.19
    (alpha = atan(2 mu / sqrt 3)), and above it no beta in (alpha, pi/2) gives one."""
    al = np.linspace(0.15, 0.25, 10001)
    code = phases._steady(al, al + 1e-7)[0]
    a_star = float(al[code == phases.CONTINUOUS].max())
    mu_star = math.sqrt(3.0) / 2.0 * math.tan(a_star)
    assert 0.18 < mu_star < 0.19
    rng = np.random.default_rng(11)
    A = rng.uniform(a_star + 1e-4, 1.5, 20000)
    B = A + rng.uniform(1e-9, 1.0, A.size) * (math.pi / 2 - A)
    assert not np.any(phases._steady(A, B)[0] == phases.CONTINUOUS)
    below = rng.uniform(0.01, a_star, 2000)
    assert np.all(phases._steady(below, below + 1e-7)[0] == phases.CONTINUOUS)


def test_batch_of_designs_equals_one_at_a_time():
    """A Params batch through the same code gives what each design gives alone."""
    from vibro_design.design import Params
    from vibro_design.metrics import performance

    rng = np.random.default_rng(9)
    ds = [
        paper_design().replace(r=rng.uniform(2e-3, 4e-3), mu=rng.uniform(0.05, 0.8),
                               M=rng.uniform(0.02, 0.06), a=rng.uniform(0.0, 0.16))
        for _ in range(12)
    ]  # fmt: skip
    for mode in ("translation", "rotation"):
        batch = performance(Params.of(ds), mode)
        for j, d in enumerate(ds):
            one = performance(d, mode)
            for k in ("speed", "resolution", "step_max"):
                a, b = float(np.asarray(getattr(batch, k))[j]), getattr(one, k)
                assert (math.isnan(a) and math.isnan(b)) or a == pytest.approx(b, rel=1e-12)
            assert batch.range.limited_by[j] == one.range.limited_by


def test_the_corners_of_the_parameter_domain_evaluate_cleanly():
    """Every corner of design.DOMAIN (r, m, M, l, h_o, mu at their extremes, 64 designs, two
    modes): the model returns numbers or an empty range, with no floating-point warning
    (overflow, invalid value) raised as an error."""
    import itertools
    import warnings

    from vibro_design.design import DOMAIN
    from vibro_design.metrics import performance

    keys = ("r", "m", "M", "l", "h_o", "mu")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for combo in itertools.product(*[DOMAIN[k][:2] for k in keys]):
            d = paper_design().replace(**dict(zip(keys, combo)))
            for mode in ("translation", "rotation"):
                p = performance(d, mode)
                assert p.range.feasible in (True, False)
                assert math.isnan(p.speed) or math.isfinite(p.speed)
