"""The inverse map (eq. 22): speed for a desired step, checked against the forward cycle model."""

import math

import numpy as np
import pytest

from vibro_design.control.inverse import inverse, monotonic, step_range, system22
from vibro_design.cycle import cycle
from vibro_design.design import paper_design
from vibro_design.errors import InputError
from vibro_design.reduced import reduce
from vibro_design.units import from_rpm, rpm


@pytest.fixture(scope="module")
def d():
    return paper_design()


def test_paper_5um_step_speed(d):
    inv = inverse(d, 5e-6)
    # the paper: 2256 rpm (rounded to 1 rpm); the model gives 2256.02 rpm
    assert abs(inv.omega_rpm - 2256.0) < 2.0
    assert inv.polished
    # the public forward model (with its limit checks) reproduces the step
    c = cycle(d, inv.omega)
    assert c.pattern[0] == "forward-reverse"
    assert c.step[0] == pytest.approx(5e-6, rel=1e-6)
    # the angles of (22) are those of the event-driven model (same cycle, found differently)
    np.testing.assert_allclose(
        [inv.theta1, inv.theta2, inv.theta3],
        [c.theta1[0], c.theta2[0], c.theta3[0]],
        rtol=0,
        atol=1e-8,
    )


def test_inverse_then_cycle_random_translation(d):
    lim = step_range(d, "translation")
    rng = np.random.default_rng(7)
    steps = np.exp(rng.uniform(np.log(lim.step_min), np.log(lim.step_max), 50))
    for s in steps:
        inv = inverse(d, float(s), limits=lim)
        assert inv.polished
        # contract: inverse then cycle reproduces the step to 1e-6 relative
        assert cycle(d, inv.omega).step[0] == pytest.approx(s, rel=1e-6)
        assert lim.range.omega_onset < inv.omega <= lim.omega_max


def test_inverse_then_cycle_random_rotation_other_design():
    # another design (r = 3 mm, mu = 0.4) and rotation with a small margin: not preset-specific
    d = paper_design(0.003).replace(mu=0.4, a=0.12)
    lim = step_range(d, "rotation", margin=0.0)
    assert lim.feasible
    rng = np.random.default_rng(11)
    for s in rng.uniform(lim.step_min, lim.step_max, 12):
        inv = inverse(d, float(s), "rotation", margin=0.0, limits=lim)
        assert inv.polished
        assert cycle(d, inv.omega, "rotation", check_limits=False).step[0] == pytest.approx(
            s, rel=1e-6
        )


def test_system22_vanishes_at_cycle_solution(d):
    # the event-driven cycle model's angles solve (22): an independent consistency check
    w = from_rpm(2250.0)
    c = cycle(d, w)
    F = system22(reduce(d), float(c.step[0]))
    res = F(np.array([c.theta1[0], c.theta2[0], c.theta3[0], w]))
    assert np.max(np.abs(res)) < 1e-9
    # theta1 is the closed form of eq. (7) on the rising side: alpha + asin(mu W / R)
    red = reduce(d)
    A, B = red.kA * red.mr * w**2, red.nB * red.mr * w**2
    th1 = math.atan2(red.mu * B, A) + math.asin(red.mu * red.W / math.hypot(A, red.mu * B))
    assert c.theta1[0] == pytest.approx(th1, abs=1e-12)


def test_step_is_monotonic_in_range(d):
    # the bracketed root is unique: step strictly increasing from omega_onset to omega_max
    assert monotonic(d, "translation", n=2000)
    assert monotonic(d, "rotation", margin=0.0, n=2000)


def test_rotation_paper_speed_needs_small_margin(d):
    # 5 % margin: no rotation range at all for the paper's design; the message says why,
    # and gives the speed the step needs (2196.4 rpm, 1.0 % below lift-off)
    with pytest.raises(InputError) as err:
        inverse(d, 0.2e-3, "rotation")
    msg = str(err.value)
    assert "no rotation operating range" in msg
    assert "2196.4 rpm" in msg and "`margin`" in msg  # the CLI shows it as --margin
    inv = inverse(d, 0.2e-3, "rotation", margin=0.005)
    # the paper: 2196 rpm; the preset's a was calibrated to it (README), so this checks the
    # inverse against that calibration, not the physics
    assert abs(inv.omega_rpm - 2196.0) < 1.0
    assert cycle(d, inv.omega, "rotation").step[0] == pytest.approx(0.2e-3, rel=1e-6)
    assert inv.omega < d_hop(d)


def d_hop(d):
    from vibro_design.limits import omega_hop

    return omega_hop(d, "rotation")


def test_out_of_range_messages(d):
    lim = step_range(d)
    with pytest.raises(InputError, match=r"below the design's resolution.*27\.49 nm.*11\.95 µm"):
        inverse(d, 0.5 * lim.step_min)
    with pytest.raises(InputError, match=r"above the step at omega_max.*needs .* rpm"):
        inverse(d, 20e-6)
    with pytest.raises(InputError, match="even without margin"):
        inverse(d, 50e-6)
    for bad in (0.0, -5e-6, math.nan, math.inf):
        with pytest.raises(InputError, match="positive"):
            inverse(d, bad)
    with pytest.raises(InputError, match="mode"):
        inverse(d, 5e-6, "hop")
    with pytest.raises(InputError, match="margin"):
        inverse(d, 5e-6, margin=1.5)


def test_range_ends_are_the_metrics(d):
    from vibro_design.metrics import performance

    lim = step_range(d)
    p = performance(d)
    assert lim.step_min == pytest.approx(p.resolution, rel=1e-12)
    assert lim.step_max == pytest.approx(p.step_max, rel=1e-12)
    # ends of the range are commandable and give their speeds back
    assert inverse(d, lim.step_max, limits=lim).omega == pytest.approx(lim.omega_max, rel=1e-9)
    assert rpm(inverse(d, lim.step_min, limits=lim).omega) == pytest.approx(
        rpm(lim.omega_min), abs=1e-6
    )


@pytest.mark.parametrize(
    "step, margin, words, end",
    [
        (11.9512e-6, 0.05, "is above the step at omega_max", r" to (\S+ µm) \(at omega_max"),
        (27.49e-9, 0.05, "is below the design's resolution", r"steps: (\S+ nm) \(resolution"),
        (40.22e-6, 0.0, "is above the step at omega_max", r" to (\S+ µm) \(at omega_max"),
        (40.2201e-6, 0.05, "is above the step at omega_max", r"margin the step exceeds (\S+ µm)"),
    ],
)
def test_a_step_just_outside_the_range_prints_apart_from_the_end_it_passes(
    d, step, margin, words, end
):
    """`inverse --step 11.9512um` said "translation step 11.95 µm is above the step at
    omega_max: ... to 11.95 µm": both numbers rounded to four digits. They are printed with
    the digits that tell them apart."""
    import re

    with pytest.raises(InputError, match=words) as info:
        inverse(d, step, margin=margin)
    text = str(info.value)
    asked = re.match(r"translation step (\S+ [nµ]m) ", text).group(1)
    passed = re.search(end, text).group(1)
    assert asked != passed, text
    assert float(asked.split()[0]) == pytest.approx(
        step * (1e9 if "nm" in asked else 1e6), rel=1e-4
    )


def test_a_range_narrower_than_the_speed_precision_is_not_called_no_operating_range():
    """With delta_omega 664 rpm the paper's translation has an operating range (2183.9 to
    2300.2 rpm: `range` shows it, with its speed) but no commandable step: inverse said "the
    design has no translation operating range", contradicting `range`. It says what is
    missing now; a design without a range (the paper's rotation at 5 %) still says so."""
    from vibro_design.control import step_range
    from vibro_design.design import paper_design

    d = paper_design()
    narrow = step_range(d, "translation", 0.05, 664 * 2 * math.pi / 60)
    assert narrow.range.feasible and not narrow.feasible
    text = narrow.describe()
    assert (
        text.startswith("no translation step can be commanded")
        and "no translation operating" not in text
    )
    assert "2183.9 to 2300.2 rpm (116.3 rpm wide" in text and "narrower than the 664 rpm" in text
    # a precision a hair wider than the range prints apart from its width
    hair = step_range(d, "translation", 0.05, 116.4 * 2 * math.pi / 60).describe()
    assert "(116.3 rpm wide" in hair and "narrower than the 116.4 rpm" in hair, hair
    none = step_range(d, "rotation", 0.05, 5 * 2 * math.pi / 60)
    assert not none.range.feasible
    assert none.describe().startswith("the design has no rotation operating range")


def test_the_speed_a_step_needs_prints_apart_from_the_limits_it_passes():
    """11.96 µm needs a hair above omega_max (2300.2 rpm): it printed "needs 2300.2 rpm, 5.0%
    below tipping" beside "omega_max = 2300.2 rpm (95 % of tipping)"; 40.21 µm, a hair below
    tipping, "needs 2421.2 rpm, 0.0% below tipping at 2421.2 rpm"."""
    import re

    from cli_util import run

    for step in ("11.96um", "40.21um"):
        err = run("inverse", "--step", step).stderr
        m = re.search(r"the step needs ([\d.]+) rpm, ([\d.]+)% below tipping at ([\d.]+) rpm", err)
        assert m, err
        need, below, tip = m.groups()
        assert need != tip and float(below) > 0, err
        assert need != "2300.2" and below != "5.0", err
