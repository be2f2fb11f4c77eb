"""Stretches that repeat (:mod:`vibro_design.simulate.repeat`): re-used, moved to the pose,
against every stretch integrated (``repeat=False``).

Tolerances:

- the premise, by the integrator alone: a run from a rotated and shifted pose is the run
  from the origin moved rigidly, to 1e-7 of the step per cycle summed (each slip is
  integrated in its own frame; observed 6e-13 m after 4 cycles of 12 µm);
- re-used against integrated: each cycle's step within 1e-6 of the largest step, the bound
  the general path keeps against the cycle model per cycle (tests/test_simulate_slipstop;
  an integrated cycle differs from the one re-used by its own error, observed up to 3e-7);
  the final pose and the trace's positions within that bound summed over the cycles (the
  errors of integrated cycles add up along the path; observed 3.5e-11 m over 38 cycles of
  1.2e-5 m, i.e. 8e-8 of a step per cycle); the events the same, at the same instants to
  1e-12 s (they fall in stretches that are integrated either way).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from vibro_design.design import paper_design
from vibro_design.simulate import DCMotor, segment, simulate
from vibro_design.simulate.motor import IdealKinematics
from vibro_design.simulate.repeat import ANGLE_TOL, Repeats
from vibro_design.simulate.states import State

RPM = math.pi / 30.0
W = 2300 * RPM

CASES = {
    # the general 3-DOF slip (CVODES) translating and rotating, from a turned pose
    "general translation": ([segment(None, "translation", W, 0.8)], {"glide": False}),
    "general rotation": (
        [segment(None, "rotation", 2200 * RPM, 0.8)],
        {"glide": False, "pose0": (1e-3, -2e-3, 0.7)},
    ),
    # a phase offset: no closed form; glides handed over to the general slip
    "phase offset": (
        [segment(None, "translation", W, 0.8, phase=(0.0, 0.3, 0.0))],
        {"pose0": (0.0, 0.0, 0.2)},
    ),
    # the event-driven glide (DOP853), at 120 degrees
    "event-driven glide": (
        [segment(None, "translation", W, 0.8, direction=120)],
        {"closed_form": False},
    ),
    # two segments; the stored stretches are kept across segments (a stretch is keyed by
    # the motor angles and speeds, not by its segment)
    "two segments": (
        [segment(None, "translation", W, 0.4), segment(None, "rotation", 2200 * RPM, 0.4)],
        {"glide": False},
    ),
}


def _pair(segs, kw, record=True):
    a = simulate(paper_design(), segs, record=record, repeat=False, **kw)
    b = simulate(paper_design(), segs, record=record, repeat=True, **kw)
    return a, b


@pytest.mark.parametrize("name", list(CASES))
def test_reused_stretches_match_every_stretch_integrated(name):
    segs, kw = CASES[name]
    a, b = _pair(segs, kw)
    assert a.stats["repeats"] == 0
    assert b.stats["repeats"] >= 0.5 * len(b.cycles)  # most cycles re-used
    assert a.stats["held_support_s"] == b.stats["held_support_s"] == 0.0  # no partial stick
    ca, cb = a.cycles, b.cycles
    assert len(ca) == len(cb) > 20
    # each cycle within 1e-6 of the largest step of its segment (metres or radians)
    L = 0.05  # a length that turns an angle into metres (the base's size) [m]
    tol_m = tol_rad = 0.0  # the per-cycle bounds summed along the path
    for i, seg in enumerate(segs):
        sa = ca["step"].to_numpy()[ca["segment"] == i]
        sb = cb["step"].to_numpy()[cb["segment"] == i]
        tol = 1e-6 * float(np.abs(sa).max())
        assert np.abs(sb - sa).max() <= tol, i
        rot = seg.axis()[0] == "rotation"
        tol_m += sa.size * tol * (L if rot else 1.0)
        tol_rad += sa.size * tol * (1.0 if rot else 1.0 / L)
    pa, pb = np.array(a.pose), np.array(b.pose)
    assert np.hypot(*(pb[:2] - pa[:2])) <= tol_m
    assert abs(pb[2] - pa[2]) <= tol_rad
    # the trace: positions at a's sample times (b's phase boundaries differ by < 1e-12 s)
    t = a.trace["t"].to_numpy()
    for col, tol in (("x", tol_m), ("y", tol_m), ("psi", tol_rad)):
        ref = a.trace[col].to_numpy()
        got = np.interp(t, b.trace["t"].to_numpy(), b.trace[col].to_numpy())
        assert np.abs(got - ref).max() <= tol, col
    # at the sample times both traces have: the motors and the reactions, which the
    # re-used phases take from the segment they are re-used in (the same formulas at the
    # same instants: 1e-12 of their scale; observed 0), and the same phase at 99 % of them
    # (a slip's onset may start by a glide of 1e-6 revolution in one run and not the other)
    _, ia, ib = np.intersect1d(t, b.trace["t"].to_numpy(), return_indices=True)
    assert ia.size > 0.9 * t.size
    A, B = a.trace.iloc[ia], b.trace.iloc[ib]
    for col in ("theta_D", "theta_E", "theta_F", "omega_D", "omega_F", "N_A", "N_B", "N_C"):
        ref, got = A[col].to_numpy(), B[col].to_numpy()
        assert np.abs(got - ref).max() <= 1e-12 * (np.abs(ref).max() + 1.0), col
    assert (A["phase"].to_numpy() == B["phase"].to_numpy()).mean() >= 0.99


def test_the_motion_from_a_moved_pose_is_the_moved_motion():
    """The premise, by the integrator alone: the simulation does not see the pose (its
    stick test, the glides handed to the general slip, each slip integrated in its own
    frame and moved)."""
    seg = [segment(None, "translation", W, 0.1, phase=(0.0, 0.3, 0.0))]
    p0 = np.array([2e-3, -1e-3, 0.9])
    a = simulate(paper_design(), seg, record=True, repeat=False, glide=False)
    b = simulate(paper_design(), seg, record=True, repeat=False, glide=False, pose0=tuple(p0))
    t = a.trace["t"].to_numpy()
    c, s = math.cos(p0[2]), math.sin(p0[2])
    x, y = a.trace["x"].to_numpy(), a.trace["y"].to_numpy()
    want = np.column_stack([p0[0] + c * x - s * y, p0[1] + s * x + c * y])
    got = np.column_stack(
        [np.interp(t, b.trace["t"], b.trace["x"]), np.interp(t, b.trace["t"], b.trace["y"])]
    )
    assert float(np.hypot(x, y).max()) > 5e-5  # it travelled
    # the two runs' slips start from states equal to rounding, each integrated in its own
    # frame: 1e-7 of the step per cycle, summed (the bound of the far-from-the-origin test
    # in tests/test_simulate_general_robust.py; observed 6e-13 m after 4 cycles of 12 µm,
    # 1.3e-8 a cycle; L = 0.05 m turns it into yaw, observed 3.9e-13 rad)
    n = len(a.cycles) + 1
    bound = 1e-7 * float(np.abs(a.cycles["step"]).max()) * n
    assert np.abs(got - want).max() <= bound
    psi = np.interp(t, b.trace["t"], b.trace["psi"]) - p0[2]
    assert np.abs(psi - a.trace["psi"].to_numpy()).max() <= bound / 0.05


def test_events_are_kept_and_found_at_the_same_instants():
    """Tipping every cycle (2500 rpm, on_event="continue"): the stretches with an event are
    never stored, so each event is integrated and found as before."""
    seg = [segment(None, "translation", 2500 * RPM, 0.3)]
    kw = {"on_event": "continue", "closed_form": False}
    a, b = _pair(seg, kw, record=False)
    assert len(a.events) == len(b.events) > 5
    assert b.stats["repeats"] > 0
    for ea, eb in zip(a.events, b.events):
        assert ea.kind == eb.kind and ea.supports == eb.supports
        assert abs(ea.t - eb.t) <= 1e-12


def _ramp(seg, factor):
    return dataclasses.replace(seg, omega_end=tuple(factor * w for w in seg.omega))


@pytest.mark.parametrize(
    "segs, kw",
    [
        ([_ramp(segment(None, "translation", W, 0.3), 1.04)], {"glide": False}),
        ([segment(None, "translation", W, 0.3, voltage=1.5)], {"motor": DCMotor()}),
    ],
    ids=["ramp", "dc motor"],
)
def test_nothing_repeats_where_the_speeds_vary(segs, kw):
    res = simulate(paper_design(), segs, record=False, **kw)
    assert res.stats["repeats"] == 0


def test_only_constant_speeds_of_ideal_motors_can_repeat():
    from vibro_design.simulate.repeat import repeatable

    assert repeatable(IdealKinematics(0.0, 1.0, (0.0, 0.0, 0.0), (W, -W, 0.0)))
    # a ramp (its rest angles never recur, so the run above cannot tell)
    assert not repeatable(IdealKinematics(0.0, 1.0, (0.0, 0.0, 0.0), (W, -W, 0.0), (W, -W, W)))


def test_the_key_bins_the_angles():
    reps = Repeats()
    st = State("stick", np.zeros(6))
    kin = IdealKinematics(0.0, 1.0, (0.1, 0.2, 0.3), (W, W, W))
    k0 = reps.key(kin, 0.01, st)
    # the same instant: the same key; the angles moved by two bins: another
    assert reps.key(kin, 0.01, st) == k0
    assert reps.key(kin, 0.01 + 2.0 * ANGLE_TOL / W, st) != k0
    # the mode and the speeds are part of it
    assert reps.key(kin, 0.01, State("glide", np.zeros(6))) != k0
    kin2 = IdealKinematics(0.0, 1.0, (0.1, 0.2, 0.3), (W, W, 1.001 * W))
    assert reps.key(kin2, 0.01, st) != k0


def test_a_start_a_little_off_is_integrated_not_reused():
    """A second segment restarting the motors 1e-4 rad off the first's start angles (the
    state at rest, in a stick): its stretches are integrated, not taken from the first
    segment's, so its lateral drift (the phase offset's) is the integrated one."""
    T = 2 * math.pi / W
    first = segment(None, "translation", W, 8.05 * T)  # ends inside a stick
    second = segment(None, "translation", W, 8.0 * T, phase=(1e-4, 0.0, 0.0))
    a, b = _pair([first, second], {"glide": False}, record=False)
    sa, sb = a.cycles["step"].to_numpy(), b.cycles["step"].to_numpy()
    big = float(np.abs(sa).max())
    assert np.abs(sb - sa).max() <= 1e-6 * big
    dy_a = a.cycles["dy"].to_numpy()[-6:]
    assert np.abs(dy_a).min() > 1e-4 * big  # the offset steers the second segment
    assert np.abs(b.cycles["dy"].to_numpy()[-6:] - dy_a).max() <= 1e-6 * big


def test_the_move_turns_positions_and_velocities_about_the_start():
    from vibro_design.simulate.repeat import Motion, MovedSolution

    y_from = np.array([1.0, 0.0, 0.3, 0.0, 0.0, 0.0])
    y_to = np.array([5.0, 6.0, 0.3 + math.pi / 2, 0.0, 0.0, 0.0])
    mv = Motion(y_from, y_to, dt=2.0)
    z = np.array([2.0, 0.0, 0.4, 1.0, 0.0, 7.0])  # 1 m ahead along x, moving along x
    want = [5.0, 7.0, 0.4 + math.pi / 2, 0.0, 1.0, 7.0]
    np.testing.assert_allclose(mv.rows(z, True), want, rtol=1e-15, atol=1e-15)
    # a glide's rows (x, y, psi, sigma): sigma is body-frame and stays
    want = [5.0, 7.0, 0.4 + math.pi / 2, 1.0]
    np.testing.assert_allclose(mv.rows(z[:4], False), want, rtol=1e-15, atol=1e-15)
    sol = MovedSolution(lambda t: np.outer(z, np.ones_like(t)) * (t == 1.0), mv, True)
    np.testing.assert_allclose(sol(np.array([3.0]))[:, 0], mv.rows(z, True), atol=1e-15)


def test_a_stretch_reused_after_a_turn_turns_its_velocities():
    """Translate, rotate (4.4e-3 rad), translate again from the first segment's angles: the
    third segment re-uses the first's stretches turned by the yaw between them. Velocities
    within 1e-6 of the peak speed, the general path's per-cycle bound (observed 7.6e-8; an
    unturned velocity would be off by 4.4e-3 of it)."""
    T = 2 * math.pi / W
    segs = [
        segment(None, "translation", W, 6.05 * T),
        segment(None, "rotation", 2200 * RPM, 20.0 * T),
        segment(None, "translation", W, 6.0 * T),
    ]
    a, b = _pair(segs, {"glide": False})
    assert b.stats["repeats"] > 0 and abs(a.pose[2]) > 4e-3
    t = a.trace["t"].to_numpy()
    vmax = float(np.hypot(a.trace["vx"], a.trace["vy"]).max())
    for col in ("vx", "vy"):
        got = np.interp(t, b.trace["t"].to_numpy(), b.trace[col].to_numpy())
        assert np.abs(got - a.trace[col].to_numpy()).max() <= 1e-6 * vmax, col
    # the re-used phases' motor angles and reactions are the third segment's (the same
    # formulas at the same instants: 1e-12; the first segment's angles are 164 rad behind)
    _, ia, ib = np.intersect1d(t, b.trace["t"].to_numpy(), return_indices=True)
    for col in ("theta_D", "theta_F", "N_A", "N_B"):
        ref, got = a.trace[col].to_numpy()[ia], b.trace[col].to_numpy()[ib]
        assert np.abs(got - ref).max() <= 1e-12 * (np.abs(ref).max() + 1.0), col
