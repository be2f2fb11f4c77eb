"""The general slip where it is hard.

A slip that starts as a pivot about one support (the stick test's maximising twist holds
that support at rest) is not a glide of every support: it goes to the general slip, and
the time a support is held while the others slide (a partial stick, which the regularised
slip carries with an error it does not control) is reported. Before, the glide divided by
the held support's zero speed, its drift test compared NaN (False) and DOP853 ran on NaN:
the run never ended.

Each slip is integrated from the origin at zero yaw and moved to the pose (the equations do
not see the pose), so the error control bounds the phase's own displacement. Where CVODES
gives up on a slip (its Newton iteration or error test failing at a stiff instant), the
phase is integrated again by LSODA on the same equations: the run goes on and agrees with
LSODA throughout to 1e-6 of a step per cycle, the general path's bound (the same
equations at the same tolerances; observed 1e-14 m and 9e-13 rad over 0.2 s).
"""

from __future__ import annotations

import json
import math

import numpy as np
from cli_util import run

from vibro_design.design import paper_design
from vibro_design.simulate import Segment, integrator, segment, simulate, slipode
from vibro_design.simulate.dynamics import PlatformModel
from vibro_design.simulate.integrator import Integrator
from vibro_design.simulate.motor import IdealKinematics
from vibro_design.simulate.states import State

RPM = math.pi / 30.0
# unequal speeds (2:1) and offsets: each slip starts pivoting about support A
PIVOT = dict(omega=(2250 * RPM, 2250 * RPM, -1125 * RPM), phase=(0.0, 1.0, 2.0))


def test_a_pivot_twist_is_handed_to_the_general_slip():
    P = PlatformModel(paper_design())
    integ = Integrator(P)
    rA = P.rc[0]
    xi = np.array([rA[1], -rA[0], 1.0])  # rotation about support A: c_A = 0
    xi /= np.linalg.norm(xi * np.array([1.0, 1.0, P.L]))
    assert np.linalg.norm(integ._body_contact(xi), axis=1)[0] < 1e-15
    kin = IdealKinematics(0.0, 1.0, PIVOT["phase"], PIVOT["omega"])
    T = 2 * math.pi / PIVOT["omega"][0]
    t, st = integ._glide(kin, 0.0, T, State("glide", np.zeros(6), xi=xi), T)
    assert t == 0.0 and st.mode == "slip" and not integ.phases  # no glide phase
    assert np.all(np.isfinite(st.y))


def test_a_pivoting_run_ends_and_reports_its_held_time():
    res = simulate(paper_design(), [Segment(0.1, **PIVOT)], record=False, repeat=False)
    assert np.all(np.isfinite(res.pose)) and len(res.cycles) == 3
    # a support held during part of every slip (about 3.5 % of the run here)
    assert 0.01 * 0.1 < res.stats["held_support_s"] < 0.1
    # a command whose supports all slide (or all stop) holds none
    plain = simulate(paper_design(), [segment(None, "translation", 2300 * RPM, 0.1)], glide=False)
    assert plain.stats["held_support_s"] == 0.0


def test_the_command_line_warns_of_a_held_support():
    """The warning, the JSON key; and, this custom command having no axis, its mean velocity
    is the speed of the steady drift (it was the sum of NaN steps, 0): within 10 % of the
    final pose over the time, which also holds the first cycle's transient and a partial
    last cycle (one in 18)."""
    proc = run(
        "simulate", "--mode", "custom", "--omega", "2250rpm,2250rpm,-1125rpm",
        "--phase", "0,57.2958,114.5916", "--duration", "0.5s", "--json",
        check=0, timeout=120,
    )  # fmt: skip
    assert "a support was held while the others slid" in proc.stderr
    assert "Traceback" not in proc.stderr
    data = json.loads(proc.stdout)
    assert data["held_support_s"] > 0.0 and data["mean_step_m"] is None
    assert data["axis"] == {"kind": None, "direction_deg": None}
    net = math.hypot(data["net_velocity_x_m_s"], data["net_velocity_y_m_s"])
    assert abs(data["mean_velocity_m_s"] / net - 1.0) < 0.1


def _lsoda_everywhere(monkeypatch):
    init = integrator.Integrator.__init__

    def init2(self, *a, **k):
        init(self, *a, **k)
        self.slip_method = "lsoda"

    monkeypatch.setattr(integrator.Integrator, "__init__", init2)


TURN = [segment(None, "translation", 2300 * RPM, 0.1), segment(None, "rotation", 2200 * RPM, 0.1)]


def _close(a, b):
    """Poses and steps within 1e-6 of the largest step per cycle, summed over the cycles."""
    n = len(a.cycles)
    assert n == len(b.cycles) > 5
    tr = a.cycles["segment"] == 0
    s_m = float(np.abs(a.cycles["step"][tr]).max())
    s_rad = float(np.abs(a.cycles["step"][~tr]).max())
    assert np.abs(a.cycles["step"] - b.cycles["step"])[tr].max() <= 1e-6 * s_m
    assert np.abs(a.cycles["step"] - b.cycles["step"])[~tr].max() <= 1e-6 * s_rad
    assert np.hypot(*(np.array(a.pose[:2]) - b.pose[:2])) <= 1e-6 * s_m * n
    assert abs(a.pose[2] - b.pose[2]) <= 1e-6 * s_rad * n


def test_a_slip_begun_translating_under_a_rotation_drive_matches_lsoda(monkeypatch):
    """Translating at 8 mm/s when a rotation segment begins (CVODES gave up in the slip that
    follows, at its corrector, before each phase was integrated in its own frame): the run
    agrees with LSODA on every slip."""
    a = simulate(paper_design(), TURN, record=False, closed_form=False, repeat=False)
    _lsoda_everywhere(monkeypatch)
    b = simulate(paper_design(), TURN, record=False, closed_form=False, repeat=False)
    assert b.stats["slip_fallbacks"] == 0
    _close(a, b)


def test_the_fallback_takes_over_whatever_slip_fails(monkeypatch):
    """Every CVODES slip made to fail: each is integrated by LSODA, and counted."""
    a = simulate(paper_design(), TURN, record=False, closed_form=False, repeat=False)

    def fail(self, *args):
        raise RuntimeError('CVode returned "CV_CONV_FAILURE" (made to fail)')

    monkeypatch.setattr(slipode.CvodesSlip, "run", fail)
    b = simulate(paper_design(), TURN, record=False, closed_form=False, repeat=False)
    assert b.stats["slip_fallbacks"] >= 1
    _close(a, b)


def test_far_from_the_origin_the_steps_are_those_at_the_origin():
    """Each general slip is integrated from the origin at zero yaw and moved to the pose, so
    CVODES's error control (relative to the state) bounds the phase's own displacement, not
    the position: 0.3 m and 12 m away, turned by 2 and 100 rad, the steps are those at the
    origin to 1e-7 of the step (observed 2.8e-8 and 9.4e-9, rounding-level differences in
    the starts; integrating the absolute pose gave 5.5e-7 and 4.0e-7)."""
    seg = [segment(None, "translation", 2300 * RPM, 0.6)]
    ref = simulate(paper_design(), seg, record=False, glide=False, repeat=False)
    big = float(np.abs(ref.cycles["step"]).max())
    for pose in [(0.3, -0.2, 2.0), (10.0, -7.0, 100.0)]:
        res = simulate(paper_design(), seg, record=False, glide=False, repeat=False, pose0=pose)
        assert np.abs(res.cycles["step"] - ref.cycles["step"]).max() <= 1e-7 * big, pose


def test_trace_friction_at_a_general_slips_start_is_coulombs():
    """At a general slip's first instants every support is slower than V_REG, where the
    regularised direction it is integrated with gives almost no friction (the trace showed
    0.002 N between 0.18 N samples, a spike in ``simulate --plot``). The trace gives the
    Coulomb friction there: each support's mu N_k (the body is about to slip), and a total
    continuous with the next sample's (within 5 %: 1/300 of a revolution later)."""
    import numpy as np

    from vibro_design.design import paper_design
    from vibro_design.simulate import Segment, simulate
    from vibro_design.simulate.states import V_REG

    d = paper_design()
    seg = Segment(duration=0.1, omega=(2250 * RPM, 0.0, -2250 * RPM),
                  phase=(0.0, 0.0, math.radians(15.0)))  # fmt: skip
    tr = simulate(d, seg, samples_per_cycle=300).trace
    v = tr[["vx", "vy"]].abs().max(axis=1).to_numpy()
    slip = (tr["phase"] == "slip").to_numpy()
    psi_dot = tr["psi_dot"].abs().to_numpy()
    at_rest = np.nonzero(slip & (v + psi_dot * d.l < V_REG))[0]
    at_rest = at_rest[at_rest + 1 < len(tr)]
    assert at_rest.size >= 3  # one at each slip's start
    fx = tr[[f"Fx_{k}" for k in "ABC"]].to_numpy()
    fy = tr[[f"Fy_{k}" for k in "ABC"]].to_numpy()
    N = tr[[f"N_{k}" for k in "ABC"]].to_numpy()
    f = np.hypot(fx, fy)
    np.testing.assert_allclose(f[at_rest], d.mu * N[at_rest], rtol=1e-9)
    total = np.hypot(fx.sum(1), fy.sum(1))
    np.testing.assert_allclose(total[at_rest], total[at_rest + 1], rtol=0.05)


def test_the_friction_recorded_at_a_slip_s_start_balances_the_drive():
    """At a slip's start (lambda* = 1: every random drive below scaled to it) the friction
    the trace records (``result._at_rest_friction``) must hold the body in equilibrium:
    the forces and the yaw moment of the drive and the three frictions sum to zero, each
    friction within its cone. An independent check of the slip twist's friction (the
    maximum-power principle gives the friction directions, the balance is not imposed on
    them), and of the pivot case, where one support does not slide (the first version
    divided by its zero contact speed: NaN in 27 of 2000 such drives)."""
    import numpy as np

    from vibro_design.simulate.glide import GlideMixin
    from vibro_design.simulate.result import _at_rest_friction

    P = PlatformModel(paper_design())

    class Probe(GlideMixin):
        pass

    integ = Probe()
    integ.P = P
    rng = np.random.default_rng(1)
    W = P.design.M * P.design.g
    n = 2000
    N = np.full((n, 3), W / 3) * rng.uniform(0.3, 1.7, (n, 3))
    F = rng.normal(0, 0.5, (n, 2)) * P.mu * W
    Mz = rng.normal(0, 0.5, n) * P.mu * W * P.L
    lam, _ = P.utilisation(F, Mz, N)
    k = (1 + 1e-12) / lam  # lambda* is linear in the drive: scaled to the slip's start
    F, Mz = F * k[:, None], Mz * k
    lam, xi = P.utilisation(F, Mz, N)
    assert np.all(lam >= 1.0)
    fx, fy = _at_rest_friction(integ, F, Mz, N, np.ones(n), np.zeros(n))
    assert np.all(np.isfinite(fx)) and np.all(np.isfinite(fy))
    # to 1e-6 of the friction capacity: the slip twist is stickmargin's minimiser, whose
    # direction carries ~1e-8 of it into the balance (6.8e-8 at most over these drives; a
    # friction direction off by the pivot's or a sign is off by order 1)
    scale = P.mu * W
    np.testing.assert_allclose(F[:, 0] + fx.sum(1), 0.0, atol=1e-6 * scale)
    np.testing.assert_allclose(F[:, 1] + fy.sum(1), 0.0, atol=1e-6 * scale)
    moment = Mz + (P.rc[:, 0] * fy - P.rc[:, 1] * fx).sum(1)
    np.testing.assert_allclose(moment, 0.0, atol=1e-6 * scale * P.L)
    assert np.all(np.hypot(fx, fy) <= P.mu * N * (1 + 1e-9))
    cb = np.array([integ._body_contact(np.array([x[0], x[1], x[2] / P.L])) for x in xi])
    sp = np.linalg.norm(cb, axis=2)
    assert np.sum(sp.min(1) <= 1e-12 * sp.max(1)) >= 100  # the pivots are among them
