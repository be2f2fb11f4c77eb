"""Printed figures checked against a second, independent method, where an audit of the
rule ("every number the tool prints agrees with a second method in a test") found none.
The integrations start from the same reduced model (:mod:`vibro_design.reduced`, checked
against the 3-DOF statics and the simulator elsewhere): they are independent of the cycle
model's phase solution and closed-form integrals, not of the reduction.

- the resolution (the net step at omega_onset + delta_omega, a small difference of two
  slips that nearly cancel) against the direct integration of the equation of motion;
- the cycle's phase angles and its forward and reverse slips against the same integration;
- the tipping angle against a dense grid of the reactions, the slip-onset angle of each mode
  against a dense grid of the excess force;
- ``check``'s speed percentiles with a speed error alone against the quantiles of the
  uniform speed band (the velocity rises with omega: its percentiles are the velocity at
  the band's quantiles), within a binomial bound.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from vibro_design import kernel
from vibro_design.cycle import cycle
from vibro_design.design import paper_design
from vibro_design.geometry import senses
from vibro_design.integrate import integrate
from vibro_design.limits import omega_tip, operating_range
from vibro_design.metrics import performance
from vibro_design.reduced import reduce
from vibro_design.robust import Uncertainty
from vibro_design.robust.check import check
from vibro_design.statics import reactions

RPM = 2 * math.pi / 60
DW = 5 * RPM  # the default speed precision [rad/s]


def settled_step(red, w: float) -> float:
    """The integrated step once the start-up transient has died out: the last step of n + 1
    revolutions against that of n, from n = 2 (a pattern that rests within each revolution
    repeats from the second), doubling n until they agree within 1e-9: near the onset the
    step is a difference of slips a thousand times larger, each integrated to rtol 1e-12."""
    n = 2
    while True:
        last, step = (integrate(red, w, n_cycles=k).step for k in (n, n + 1))
        if abs(step - last) <= 1e-9 * abs(step) + 1e-20 or n >= 128:
            return step
        n *= 2


designs = st.fixed_dictionaries(
    {
        "r": st.floats(0.002, 0.004),
        "M": st.floats(0.02, 0.06),
        "mu": st.floats(0.2, 0.8),
        "a": st.floats(0.02, 1 / 3),
        "h_o": st.floats(0.003, 0.008),
    }
)


# --------------------------------------------------------------------------- resolution
@pytest.mark.parametrize("mode", ["translation", "rotation"])
def test_the_paper_s_resolution_against_direct_integration(mode):
    """The paper's design (rotation with the margin of 0.5 % within which it has a range):
    the resolution against solve_ivp at omega_onset + delta_omega. Both are exact up to the
    integrator's rtol 1e-12 on slips some thousand times the net step: 1e-6 is ample."""
    margin = 0.05 if mode == "translation" else 0.005
    d = paper_design()
    p = performance(d, mode, DW, margin)
    assert math.isfinite(p.resolution)
    red = reduce(d, mode)
    ref = settled_step(red, p.range.omega_onset + DW) / red.L
    assert p.resolution == pytest.approx(ref, rel=1e-6)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(p=designs, mode=st.sampled_from(["translation", "rotation"]))
def test_the_resolution_of_random_designs_against_direct_integration(p, mode):
    d = paper_design().replace(**p)
    perf = performance(d, mode, DW, 0.0)
    assume(math.isfinite(perf.resolution))  # a range at least delta_omega wide
    red = reduce(d, mode)
    ref = settled_step(red, perf.range.omega_onset + DW) / red.L
    assert perf.resolution == pytest.approx(ref, rel=1e-6, abs=1e-15)


# ----------------------------------------------------------------- angles and the slips
CASES = [
    ("paper at 2250 rpm", {}, "translation", 2250 * RPM),
    # the default space's speed optimum: its reverse slip ends past a revolution
    ("speed optimum", {"r": 4e-3, "M": 0.02, "h_o": 4e-3, "a": 0.05333333, "mu": 0.3},
     "translation", 146.262),
    ("paper's 0.2 mrad rotation", {}, "rotation", 2196.39 * RPM),
]  # fmt: skip


@pytest.mark.parametrize(("label", "change", "mode", "w"), CASES, ids=[c[0] for c in CASES])
def test_the_cycle_s_angles_and_slips_against_direct_integration(label, change, mode, w):
    """theta1 (forward slip starts), theta2 (it stops), the reverse start and theta3 (the
    reverse slip stops), and each slip's displacement, against the slip phases solve_ivp
    finds in the last revolution of a settled run (events where the velocity reaches zero;
    onsets by Brent's method on the Coulomb condition: 1e-15). 1e-9 rad and 1e-9 relative
    leave room for the event location's tolerance."""
    d = paper_design().replace(**change)
    c = cycle(d, w, mode)
    assert c.pattern[0] == "forward-reverse", c.pattern[0]
    red = reduce(d, mode)
    run = integrate(red, w, n_cycles=8)
    # the last forward slip that starts in the last full revolution, and the reverse after it
    i = max(k for k, (s, a, _) in enumerate(run.phases) if s > 0 and a < 7 * 2 * math.pi)
    (s1, a1, b1), (s2, a2, b2) = run.phases[i], run.phases[i + 1]
    assert (s1, s2) == (1, -1)
    base = 2 * math.pi * math.floor(a1 / (2 * math.pi))
    for got, want in ((a1, c.theta1), (b1, c.theta2), (a2, c.theta_reverse_start), (b2, c.theta3)):
        assert got - base == pytest.approx(float(want[0]), abs=1e-9), label
    q = run.q  # q at the start (0) and at the end of every slip [m]
    forward, reverse = (q[i + 1] - q[i]) / red.L, (q[i + 2] - q[i + 1]) / red.L
    assert float(c.forward[0]) == pytest.approx(forward, rel=1e-9)
    assert float(c.reverse[0]) == pytest.approx(reverse, rel=1e-9)


# ------------------------------------------------------------------------------ angles
@pytest.mark.parametrize("change", [{}, {"r": 0.004}, {"a": 0.3, "h_o": 0.008}])
def test_the_tipping_angle_against_a_grid_of_the_reactions(change):
    """At omega_tip the lowest support reaction touches zero at one angle: tip.theta, against
    the minimum of the reactions on a grid of 400,001 angles (spacing 1.6e-5 rad), taken at a
    speed just below omega_tip, where it is still positive: within one grid spacing."""
    d = paper_design().replace(**change)
    tip = omega_tip(d)
    s = senses("translation", 0, False)
    grid = np.linspace(0, 2 * math.pi, 400001)
    n = reactions(d, grid[:, None] * s[None, :], tip.omega * (1 - 1e-7), np.abs(s))
    n = np.asarray(n).reshape(len(grid), -1).min(axis=1)
    assert n.min() > 0
    got = float(grid[np.argmin(n)])
    # the argmin of a grid lies within one spacing of the minimum (the shift of the minimum
    # between the two speeds is far smaller: 4e-8 on a ten times finer grid)
    assert abs((got - tip.theta + math.pi) % (2 * math.pi) - math.pi) < 2 * math.pi / 400000


@pytest.mark.parametrize("mode", ["translation", "rotation"])
def test_the_slip_onset_angle_against_a_grid_of_the_excess_force(mode):
    """Just above omega_sl_min the forward excess force (drive past the Coulomb limit) is
    positive on a narrow arc around theta_sl_min only: its grid maximum (400,001 angles)
    lies within a grid spacing of the closed form's angle."""
    d = paper_design()
    rng = operating_range(d, mode)
    red = reduce(d, mode)
    w = rng.omega_sl_min * (1 + 1e-9)
    A = red.kA * red.mr * w**2
    muB, muW = red.mu * red.nB * red.mr * w**2, red.mu * red.W
    th = np.linspace(0, 2 * math.pi, 400001)
    e = np.asarray(kernel.excess(1.0, th, A, muB, muW))
    assert e.max() > 0 > np.percentile(e, 99)  # a narrow arc
    got = float(th[np.argmax(e)])
    assert abs((got - float(rng.theta_sl_min) + math.pi) % (2 * math.pi) - math.pi) < 2e-5


# -------------------------------------------------------------------- check percentiles
def test_check_s_speed_percentiles_against_the_uniform_band():
    """With a speed error ±e alone, every sample moves (the band lies inside the range) and
    the velocity rises with omega (tests/test_cycle.py): the q-th percentile of the speeds is
    the velocity at the q-th quantile of omega (1 + e U), U uniform on [-1, 1]. The sample
    quantile lies within 4 binomial standard deviations of q."""
    d = paper_design()
    rng = operating_range(d)
    w, e, n = 0.5 * (rng.omega_onset + rng.omega_max), 0.02, 2000
    assert rng.omega_onset < w * (1 - e) and w * (1 + e) < rng.omega_max
    r = check(d, Uncertainty.parse([], f"{100 * e}%"), n, seed=5, omega={"translation": w},
              modes=("translation",), simulate=0)["translation"]  # fmt: skip
    out = r.to_dict()
    assert out["feasible_fraction"] == 1.0
    for q, key in ((0.05, "speed_p05_m_s"), (0.5, "speed_p50_m_s"), (0.95, "speed_p95_m_s")):
        sd = math.sqrt(q * (1 - q) / n)
        lo, hi = max(q - 4 * sd, 0.0), min(q + 4 * sd, 1.0)
        v = cycle(d, np.array([w * (1 + e * (2 * lo - 1)), w * (1 + e * (2 * hi - 1))])).velocity
        assert v[0] <= out[key] <= v[1], (key, v, out[key])


# ------------------------------------------------------------------ the simulator's first
@pytest.mark.parametrize(("mu", "rpm"), [(0.5, 2250.0), (0.15, 1500.0)])
def test_simulate_s_first_cycle_step_against_one_integrated_revolution(mu, rpm):
    """`simulate --json`'s first_cycle_step_m (from rest with the masses at theta = 0)
    against solve_ivp over one revolution from the same start. At mu 0.15 the first
    revolution is 62 % above the steady step (the start-up transient): both methods must see
    it. The simulator's rtol 1e-10 on the pose: 1e-8 relative."""
    import json

    from tests.cli_util import run

    out = run("simulate", "--set", f"mu={mu}", "--omega", f"{rpm}rpm", "--duration", "0.2s",
              "--json", check=0)  # fmt: skip
    got = json.loads(out.stdout)["first_cycle_step_m"]
    d = paper_design().replace(mu=mu)
    ref = integrate(reduce(d), rpm * RPM, n_cycles=1).step
    assert got == pytest.approx(ref, rel=1e-8)
