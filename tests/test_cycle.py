"""The per-cycle model: the paper's numbers, symmetry facts, and a second method."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from vibro_design.cycle import cycle
from vibro_design.design import paper_design
from vibro_design.integrate import integrate
from vibro_design.limits import operating_range
from vibro_design.reduced import reduce

RPM = 2 * math.pi / 60


def test_paper_translation_at_2250rpm(paper):
    w = 2250 * RPM
    c = cycle(paper, w)
    assert c.pattern[0] == "forward-reverse"
    # Second method: direct time integration (solve_ivp + events), independent of the closed
    # forms. Pinned to 0.5 % as the issue asks (they agree to ~1e-12 in fact).
    ref = integrate(reduce(paper), w).step
    assert c.step[0] == pytest.approx(ref, rel=5e-3)
    assert abs(c.step[0] - ref) < 1e-12 * ref * 1e3
    # the paper: "about 4 um" (it rounds 4.25 to one digit) and 0.15e-3 m/s (= 4 um x 37.5 Hz)
    assert 3.5e-6 < c.step[0] < 4.5e-6
    assert c.velocity[0] == pytest.approx(c.step[0] * 2250 / 60, rel=1e-14)
    assert c.velocity[0] == pytest.approx(0.15e-3, rel=0.07)  # 6 % from the rounding of the step


def test_five_micrometre_step_near_2256rpm(paper):
    w5 = brentq(lambda w: cycle(paper, w).step[0] - 5e-6, 2200 * RPM, 2400 * RPM, xtol=1e-12)
    assert abs(w5 / RPM - 2256) < 2.0
    # the same speed by direct integration
    red = reduce(paper)
    w5i = brentq(lambda w: integrate(red, w).step - 5e-6, w5 * 0.999, w5 * 1.001, xtol=1e-10)
    assert w5i == pytest.approx(w5, rel=1e-8)


def test_rotation_step_of_the_paper_example(paper):
    # a = 0.078 was chosen so that the 0.2 mrad step needs 2196 rpm (the paper's example)
    w = brentq(lambda w: cycle(paper, w, "rotation").step[0] - 2e-4, 2160 * RPM, 2215 * RPM)
    assert abs(w / RPM - 2196) < 1.0
    red = reduce(paper, "rotation")
    assert integrate(red, w).step / red.L == pytest.approx(2e-4, rel=1e-8)


@pytest.mark.parametrize("mode", ["translation", "rotation"])
def test_reversing_the_senses_reverses_the_motion(paper, mode):
    w = np.array([2250, 2300]) * RPM if mode == "translation" else np.array([2200, 2210]) * RPM
    f = cycle(paper, w, mode)
    b = cycle(paper, w, mode, reverse=True)
    np.testing.assert_allclose(b.step, -f.step, rtol=1e-12)
    np.testing.assert_allclose(b.forward, -f.forward, rtol=1e-12)
    np.testing.assert_array_equal(b.pattern, f.pattern)


def test_the_three_directions_give_the_same_step(paper):
    w = np.linspace(2190, 2400, 7) * RPM
    ref = cycle(paper, w, direction=0).step
    for direction in (120, 240):
        np.testing.assert_allclose(cycle(paper, w, direction=direction).step, ref, rtol=1e-12)


def test_vectorised_equals_scalar(paper):
    w = np.linspace(1800, 2420, 25) * RPM
    vec = cycle(paper, w)
    for j, wj in enumerate(w):
        one = cycle(paper, wj)
        assert one.pattern[0] == vec.pattern[j]
        np.testing.assert_allclose(one.step, vec.step[j : j + 1], rtol=1e-13, atol=1e-20)


def test_patterns_over_the_range(paper):
    rng = operating_range(paper)
    w = np.array(
        [
            0.5 * rng.omega_sl_min,
            0.5 * (rng.omega_sl_min + rng.omega_onset),
            0.5 * (rng.omega_onset + rng.omega_tip),
            1.01 * rng.omega_tip,
        ]
    )
    c = cycle(paper, w)
    assert list(c.pattern) == ["rest", "symmetric", "forward-reverse", "tipping"]
    assert c.step[0] == 0.0 and abs(c.step[1]) < 1e-15 and c.step[2] > 0
    assert math.isnan(c.step[3]) and not c.valid[3]


def test_mass_model_scales_displacements_only(paper):
    w = np.array([2250, 2350]) * RPM
    p = cycle(paper, w)
    r = cycle(paper.replace(mass_model="rigid"), w)
    np.testing.assert_allclose(r.theta2, p.theta2, rtol=1e-14)
    np.testing.assert_allclose(r.step, p.step * paper.M / (paper.M + 3 * paper.m), rtol=1e-12)


def test_step_grows_with_omega_above_onset(paper):
    rng = operating_range(paper)
    w = np.linspace(rng.omega_onset * 1.0001, rng.omega_max, 200)
    assert np.all(np.diff(cycle(paper, w).step) > 0)


@pytest.mark.parametrize("mode", ["translation", "rotation"])
def test_velocity_rises_with_omega_from_onset_to_lift_off_at_every_friction(paper, mode):
    """README ("Optimiser"): the velocity rises strictly with omega from the onset of net
    motion to lift-off (past tipping too: the pattern map alone), so the speed optimum lies
    at omega_max: 200 frictions from 0.01 to 2, 400 speeds each."""
    from vibro_design import limits

    checked = 0
    for mu in np.geomspace(0.01, 2.0, 200):
        d = paper.replace(mu=float(mu))
        lo, hi = float(limits.omega_onset(d, mode)), float(limits.omega_hop(d, mode))
        if not lo < hi:
            continue
        w = np.linspace(lo * (1 + 1e-4), hi * (1 - 1e-4), 400)
        v = np.asarray(cycle(d, w, mode, check_limits=False).velocity)
        assert np.all(np.isfinite(v)) and np.all(np.diff(v) > 0), mu
        checked += 1
    assert checked >= 150


designs = st.fixed_dictionaries(
    {
        "r": st.floats(0.001, 0.005),
        "M": st.floats(0.01, 0.08),
        "mu": st.floats(0.15, 1.0),
        "a": st.floats(0.0, 1 / 3),
        "h_o": st.floats(0.003, 0.01),
    }
)


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(p=designs, frac=st.floats(0.0, 1.0), mode=st.sampled_from(["translation", "rotation"]))
def test_cycle_agrees_with_direct_integration(p, frac, mode):
    """Random designs and speeds across [omega_sl_min, omega_tip): closed forms vs solve_ivp."""
    d = paper_design().replace(**p)
    rng = operating_range(d, mode, margin=0.0)
    assume(math.isfinite(rng.omega_sl_min))  # rotation needs a > 0 (a drive torque)
    upper = min(rng.omega_tip, rng.omega_hop)
    assume(rng.omega_sl_min * 1.002 < upper)  # the design slips before it tips (eq. 13)
    w = rng.omega_sl_min * 1.001 + frac * (upper * 0.999 - rng.omega_sl_min * 1.001)
    c = cycle(d, w, mode)
    red = reduce(d, mode)
    ref = _settled_step(red, w) / red.L
    # both are exact up to the integrator's tolerance (rtol 1e-12): 1e-7 relative is ample
    assert c.valid[0]
    assert c.step[0] == pytest.approx(ref, rel=1e-7, abs=1e-14)


def _settled_step(red, w: float) -> float:
    """The integrated step once the start-up transient has died out: a platform that never
    rests within a cycle (the continuous pattern) carries it for tens of cycles (hypothesis
    found mu = 0.16, a = 0: the fifth cycle 1.5e-6 off the twentieth). Doubles the cycles
    from 5 until the last step changes by less than 1e-12 of itself (the rtol)."""
    n, last = 5, integrate(red, w, n_cycles=5).step
    while n < 320:
        n *= 2
        step = integrate(red, w, n_cycles=n).step
        if abs(step - last) <= 1e-12 * abs(step) + 1e-18:
            return step
        last = step
    return last


def test_continuous_sliding_against_direct_integration(paper):
    """Low friction: no stick in the cycle; the periodic state is found by iteration."""
    d = paper.replace(mu=0.1, a=0.0)
    w = 200.0
    c = cycle(d, w)
    assert c.pattern[0] == "continuous"
    # from rest, the direct integration settles onto the same periodic state; after 40
    # revolutions the transient has decayed below 1e-9 of the step
    ref = integrate(reduce(d), w, n_cycles=40).step
    assert c.step[0] == pytest.approx(ref, rel=1e-7)
