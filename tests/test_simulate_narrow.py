"""The event-driven stick test finds slip windows narrower than its sampling.

Just below lift-off the reactions dip close to zero once a revolution, and the friction
utilisation lambda* ~ drive / (mu N) has features as narrow as the dip. In rotation with a
small offset ratio a the whole operating range lies there: the design below slips for
about 0.05 rad of each revolution, less than the 2 pi / 96 = 0.065 rad between the stick
test's samples. Found by an independent review: the event-driven and general paths stayed
stuck (step 0, where the cycle model and the closed form give 4.3 nm), and with finer
sampling the event-driven glide stalled at the forward slip's end (its reverse slip,
shorter than the integrator's first step, was ended at its own start).
"""

from __future__ import annotations

import math

import pytest

from vibro_design.cycle import cycle
from vibro_design.design import Design
from vibro_design.simulate import segment, simulate

#: rotation just below lift-off: the reactions' minimum is 4e-5 of the weight
NARROW = Design(r=2.25e-3, m=1e-3, M=0.04, l=0.05, h_o=5.14e-3, a=0.0105, mu=1.049)
OMEGA = 249.971  # [rad/s]


def _steps(**kw):
    run = simulate(
        NARROW, [segment(None, "rotation", OMEGA, 4 * 2 * math.pi / OMEGA)], record=False, **kw
    )
    return run.cycles.step.values


@pytest.fixture(scope="module")
def model_step():
    c = cycle(NARROW, OMEGA, "rotation")
    assert c.pattern[0] == "forward-reverse"
    assert c.theta3[0] - c.theta1[0] < 2 * math.pi / 96 * 2.1  # the window: ~2 samples
    return float(c.step[0])


@pytest.mark.parametrize("samples", [96, 200, 500])
def test_the_event_driven_glide_finds_the_narrow_window(model_step, samples):
    # the glide integrates at rtol 1e-10 with position atol 1e-15 m: on a 4.3 nm step the
    # error is a few atol (1e-14 m measured); 1e-13 m is 2.3e-5 of the step
    steps = _steps(closed_form=False, repeat=False, samples_per_rev=samples)
    assert steps == pytest.approx(model_step, abs=1e-13)


def test_the_general_slip_finds_the_narrow_window(model_step):
    # the general slip regularises friction below V_REG and steps its start at V_START:
    # on this 4.3 nm step it is off by 5e-13 m (1.2e-4) at most in the runs measured; the
    # bound 5e-12 m (1.2e-3) still fails the step of 0 the sampling used to give
    steps = _steps(closed_form=False, repeat=False, glide=False)
    assert steps == pytest.approx(model_step, abs=5e-12)


def test_the_closed_form_agrees(model_step):
    # the closed form solves the same glide analytically: to the same 1e-13 m
    assert _steps() == pytest.approx(model_step, abs=1e-13)


@pytest.mark.parametrize(
    ("phase_deg", "kw"),
    [(60, {}), (-60, {}), (60, {"glide": False}), (0, {"samples_per_rev": 64})],
)
def test_a_dip_on_the_boundary_of_the_stick_tests_stretches_is_found(model_step, phase_deg, kw):
    """The stick test samples in stretches of 32 spacings; a dip whose lowest sample fell
    on a stretch's end was a minimum of neither stretch (found by a second review: with
    the motors turned by 60 degrees, or 64 samples a revolution, the step was 0 again).
    The reactions are now sampled one spacing beyond either end."""
    ph = math.radians(phase_deg)
    run = simulate(
        NARROW, [segment(None, "rotation", OMEGA, 4 * 2 * math.pi / OMEGA, phase=(ph, ph, ph))],
        record=False, closed_form=False, repeat=False, **kw,
    )  # fmt: skip
    # the bounds of the two tests above: 1e-13 m on the glide, 5e-12 m on the general slip
    tol = 5e-12 if kw.get("glide") is False else 1e-13
    assert run.cycles.step.values == pytest.approx(model_step, abs=tol)
