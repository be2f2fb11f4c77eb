"""Operating limits against closed forms and brute force (independent methods)."""

import math

import numpy as np
import pytest

from vibro_design.cycle import cycle
from vibro_design.geometry import senses
from vibro_design.integrate import integrate
from vibro_design.limits import (
    omega_hop,
    omega_onset,
    omega_sl_min,
    omega_tip,
    operating_range,
    theta_sl_min,
)
from vibro_design.reduced import reduce
from vibro_design.statics import reactions

RPM = 2 * math.pi / 60


def eq9_printed(d):
    """The paper's eq. (9), as printed."""
    k = 2 * d.mu / math.sqrt(3)
    return math.sqrt(k * d.g * (3 * d.m + d.M) / (2 * d.m * d.r * math.sqrt(1 + k**2)))


def test_slip_onset_matches_eq9(paper):
    for d in (paper, paper.replace(r=0.004), paper.replace(mu=0.3, M=0.02)):
        assert omega_sl_min(d) == pytest.approx(eq9_printed(d), rel=1e-14)


def test_slip_angle_is_the_maximum_of_the_drive(paper):
    # brute force: the angle where sqrt(3) sin - 2 mu cos (eq. 7's denominator) is largest
    th = np.linspace(0, 2 * math.pi, 2_000_001)
    best = th[np.argmax(math.sqrt(3) * np.sin(th) - 2 * paper.mu * np.cos(th))]
    assert theta_sl_min(paper) == pytest.approx(best, abs=1e-5)  # grid step 3e-6
    # the second-quadrant branch pi - atan(sqrt(3)/(2 mu)), not the printed atan(-...)
    assert theta_sl_min(paper) == pytest.approx(math.pi - math.atan(math.sqrt(3) / (2 * paper.mu)))


def test_rotation_slip_closed_form(paper):
    # torque 3 m r w^2 (2aH) sin(theta) against mu (2H/3)(W + 3 m r w^2 cos theta)
    d = paper
    expect = math.sqrt(d.mu * d.W / (3 * d.m * d.r * math.sqrt(9 * d.a**2 + d.mu**2)))
    assert omega_sl_min(d, "rotation") == pytest.approx(expect, rel=1e-14)


def brute_force_tip(d, mode="translation", direction=0, reverse=False):
    """Lowest omega where any reaction reaches zero: bisection on omega, dense theta grid."""
    s = senses(mode, direction, reverse)
    th = np.linspace(0, 2 * math.pi, 20001)[:, None] * s[None, :]

    def min_reaction(w):
        return reactions(d, th, w, np.abs(s)).min()

    lo, hi = 0.0, 2000.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if min_reaction(mid) > 0 else (lo, mid)
    return hi


@pytest.mark.parametrize("change", [{}, {"r": 0.004}, {"a": 0.3, "h_o": 0.008}, {"a": 0.0}])
def test_tipping_against_brute_force(paper, change):
    d = paper.replace(**change)
    tip = omega_tip(d)
    # the theta grid of 20001 points bounds the error of the brute force at ~1e-7 relative
    assert tip.omega == pytest.approx(brute_force_tip(d), rel=1e-6)


def test_edge_tipping_closed_form(paper):
    # Support B lifts (tipping about edge AC, x = H/3): moments about AC of the weight (arm
    # H/3), the motors' vertical forces (arm H/3 + d2), the horizontal drive sqrt(3) m r w^2
    # sin(theta) at height h_o, and the motor moments n_D + n_F = sqrt(3) m g r sin(theta)
    # about y (eq. 3):  (H/3) W + 2 m r w^2 cos(theta) (H/3 + d2)
    #                   - sqrt(3) m r sin(theta) (w^2 h_o + g) = 0.
    # Its minimum over theta is a quadratic in w^2.
    for d in (paper, paper.replace(r=0.004), paper.replace(a=0.2, h_o=0.006)):
        tip = omega_tip(d)
        assert tip.lifting == ("B",)
        H, g, mr = d.H, d.g, d.m * d.r
        qa = 4 * (H / 3 + d.d2) ** 2 + 3 * d.h_o**2
        qb = 6 * d.h_o * g
        qc = 3 * g**2 - (H * d.W / (3 * mr)) ** 2
        w2 = (-qb + math.sqrt(qb**2 - 4 * qa * qc)) / (2 * qa)
        assert tip.omega == pytest.approx(math.sqrt(w2), rel=1e-12)
        # eq. (12) as printed drops the motor moments n_i of its own eq. (3): it is the same
        # expression with g -> 0 in the sin term, higher by less than 0.2 % here
        a = d.a
        eq12 = math.sqrt(
            (1 + 3 * a) ** -1
            * 2
            * H
            * (1 + 3 * a)
            * d.g
            * (3 * d.m + d.M)
            / (
                2
                * d.m
                * d.r
                * math.sqrt((3 * math.sqrt(3) * d.h_o) ** 2 + (2 * H * (1 + 3 * a)) ** 2)
            )
        )
        assert 0 < eq12 / tip.omega - 1 < 2e-3


def test_tipping_same_for_all_directions_and_senses(paper):
    ref = omega_tip(paper).omega
    for direction in (0, 120, 240):
        for reverse in (False, True):
            assert omega_tip(paper, "translation", direction, reverse).omega == pytest.approx(
                ref, rel=1e-12
            )


def test_lift_off(paper):
    # translation: two masses in phase, W = 2 m r w^2; rotation: three, eq. (14)'s omega_tip
    assert omega_hop(paper) == pytest.approx(
        math.sqrt(paper.W / (2 * paper.m * paper.r)), rel=1e-14
    )
    eq14 = math.sqrt(paper.g * (3 + paper.M / paper.m) / (3 * paper.r))
    assert omega_hop(paper, "rotation") == pytest.approx(eq14, rel=1e-14)
    tip = omega_tip(paper, "rotation")
    assert tip.kind == "lift-off" and tip.lifting == ("A", "B", "C")
    assert tip.omega == pytest.approx(eq14, rel=1e-9)


def test_reactions_balance_the_load(paper):
    s = senses("translation", 120)
    th = np.linspace(0, 2 * math.pi, 13)[:, None] * s
    N = reactions(paper, th, 240.0, np.abs(s))
    total = paper.W + 2 * paper.m * paper.r * 240.0**2 * np.cos(th[:, 0])
    np.testing.assert_allclose(N.sum(1), total, rtol=1e-13)
    # at rest the three supports share the weight equally (centre of mass at the centroid)
    N0 = reactions(paper, np.zeros((1, 3)), 0.0, np.zeros(3))
    np.testing.assert_allclose(N0, paper.W / 3, rtol=1e-13)


@pytest.mark.parametrize("mode", ["translation", "rotation"])
@pytest.mark.parametrize("r", [0.002, 0.004])
def test_onset_is_where_net_motion_starts(paper, mode, r):
    d = paper.replace(r=r)
    w_on = omega_onset(d, mode)
    assert w_on > omega_sl_min(d, mode)
    red = reduce(d, mode)
    # below the onset the platform slides back and forth: zero net step, by the cycle model
    # and by direct integration (a second, independent method)
    below = w_on * (1 - 1e-4)
    c = cycle(d, [omega_sl_min(d, mode) * 1.01, below], mode, check_limits=False)
    assert set(c.pattern) == {"symmetric"}
    # the computed slips cancel to rounding (the reported step is then exactly zero)
    assert np.all(np.abs(c.forward + c.reverse) < 1e-9 * np.abs(c.forward))
    assert np.all(c.step == 0.0) and np.all(c.forward > 0)
    assert abs(integrate(red, below).step) < 1e-13
    # just above, it moves forward
    above = w_on * (1 + 1e-3)
    c = cycle(d, above, mode, check_limits=False)
    assert c.pattern[0] == "forward-reverse" and c.step[0] > 0
    assert integrate(red, above).step > 0


def test_operating_range_paper(paper):
    rng = operating_range(paper)
    assert rng.limited_by == "tipping"
    assert rng.omega_max == pytest.approx(0.95 * rng.omega_tip, rel=1e-15)
    assert rng.omega_sl_min < rng.omega_onset < rng.omega_max < rng.omega_tip < rng.omega_hop
    assert rng.feasible
    rot = operating_range(paper, "rotation")
    assert rot.limited_by == "lift-off"
    # the paper's rotation design works only within 1-3 % of lift-off: no range at 5 %
    assert not rot.feasible
    assert operating_range(paper, "rotation", margin=0.02).feasible
