"""A schedule run by DC motors in closed loop: the shared phase reference and its run.

The speed loop (:mod:`vibro_design.simulate.control`) makes each motor follow a reference
angle theta_ref,i(t) = the ideal motors' kinematics of a schedule. This module builds that
reference for a command schedule, phase-aligned as :mod:`.compensate` does for ramps:

1. *Spin-up.* Every active motor ramps from rest (at most ``headroom`` of what the motor can
   do, :meth:`SpeedControl.ramp_accel`) to a settling speed below the slip threshold
   (``SETTLE_SPEED`` x omega_sl_min of the command: the platform does not move there), holds
   it ``SETTLE_REVOLUTIONS`` revolutions while the loop settles (its integrator takes up
   the motor's model error), then ramps to the command's speed, reached with s_i theta_i = 0
   (mod 2 pi): the masses then enter the steady cycle together, in the stick between
   theta3 and theta1, at the phase the cycle model assumes. A motor that starts from
   another angle waits first (and settles as much shorter); all reach full speed at the
   same time, a sample instant of the controller (a ramp ending within a held sample would
   leave the shafts behind for the first revolution of the hold).
2. *Hold* at the command's speed for its ``steps`` revolutions and until their last reverse
   slip has ended (:func:`.schedule.slip_end`: at a low friction that slip runs past the
   revolution, theta3 > 2 pi), to the next sample instant: the brake starts in the stick
   that follows, as the open-loop commands stop (:mod:`.schedule`). Braking at 2 pi steps
   in that slip, over a whole revolution, left the speed above the onset of slip when the
   next forward slip opened: a forward slip without its reverse one was added (+109 % per
   translation at mu = 0.15).
3. *Brake* to rest in two ramps (:func:`_brake`): at ``headroom`` of the motor's braking
   acceleration to the settling speed, below the onset of slip (the paper's translation:
   39 deg of rotation, of the 76 deg stick after the last slip; at mu = 0.15, 23 of 29
   deg), then to rest over the fewest radians within
   that acceleration that leave the masses hanging at theta = 0 as they started: a mass
   left at another angle shifts the static load between the supports, and the next
   translation turns (6 % of a 1 mrad rotation on the paper's plan). The forward slip
   starts later at a lower speed, so no slip is lost or added (checked with ideal motors
   following the reference, tests/test_control_sim.py, tests/test_control_review2.py).
   When the first ramp does not fit in the stick (a stick shorter still, nearer the
   continuous cycle) the run says so in words (:attr:`.run.PlanRun.notes`).
4. The command's pause, motors off.

Motors inactive in a command stay where they are (the reference holds their angle; the
drive is off). The reference is continuous over the whole schedule, so every motor starts
each command from the angle the reference left it at; the loop corrects the small
difference between the shaft's and the reference's rest angle during the next spin-up.
"""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi


#: the spin-up settles at this fraction of the slip threshold omega_sl_min (no motion there)
SETTLE_SPEED = 0.95
#: revolutions the loop settles there before the last ramp to the command's speed
SETTLE_REVOLUTIONS = 4


def _spin_up(s, theta, w, w_p, up, settle):
    """Per-motor speed knots [(tau [s], |omega| [rad/s])] of a phase-aligned spin-up, and
    its duration T [s].

    Each active motor waits w_i, ramps at ``up`` to the settling speed w_p, holds it, and
    ramps at ``up`` to w, all ending together at tau = T at full speed with s_i theta_i = 0
    (mod 2 pi). A wait (< one revolution at w_p) shortens that motor's settle by as much:
    its angle falls by w_p w_i, which takes up the angle it starts from.
    """
    t1, t3 = w_p / up, (w - w_p) / up
    period = TWO_PI / w_p
    base = 0.5 * w_p * t1 + w_p * settle + 0.5 * (w_p + w) * t3  # the angle without a wait
    wait = np.mod((s * theta + base) / w_p, period)
    T = t1 + settle + period + t3
    knots = [
        None
        if s[i] == 0
        else [(0.0, 0.0), (wait[i], 0.0), (wait[i] + t1, w_p), (T - t3, w_p), (T, w)]
        for i in range(3)
    ]
    return knots, T


def _brake(a0, w, w_p, down):
    """Speed knots [(tau [s], |omega| [rad/s])] of a brake from w to rest, from tau = 0.

    First at ``down`` to the settling speed w_p (below the onset of slip: the platform does
    not move there), then linearly to rest over the fewest radians within ``down`` that
    leave the masses hanging at theta = 0: the brake starts a0 [rad] past it, so the two
    ramps turn the shafts by a multiple of 2 pi minus a0 (mod 2 pi).
    """
    t1 = (w - w_p) / down
    a1 = 0.5 * (w + w_p) * t1
    a_min = 0.5 * w_p * w_p / down
    a3 = a_min + float(np.mod(-(a0 + a1 + a_min), TWO_PI))
    return [(0.0, w), (t1, w_p), (t1 + 2.0 * a3 / w_p, 0.0)]


def _brake_too_slow(c, fast, room, w_sl, down, headroom) -> str:
    """In words: command ``c``'s brake is still above the onset of slip when the next
    forward slip may start (``fast`` > ``room`` [rad])."""
    from ..units import rpm

    return (
        f"command {c.index}: the closed loop's brake ({down:.4g} rad/s², "
        f"{100 * headroom:.0f} % of what the motor gives) takes {math.degrees(fast):.1f}° of "
        f"rotation to fall below the onset of slip ({rpm(w_sl):.1f} rpm), more than the "
        f"{math.degrees(max(room, 0.0)):.1f}° stick after the last reverse slip: the braking "
        "may add a slip, and the command move further than planned (the stick is shorter at "
        "a lower friction)"
    )


def _speed(knots, s, tau):
    """Signed speeds (D, E, F) at tau [s] of the per-motor knots (linear in between)."""
    out = []
    for i in range(3):
        k = knots[i]
        out.append(0.0 if k is None else float(s[i] * np.interp(tau, *zip(*k))))
    return tuple(out)


def reference_segments(d, schedule, motor, ctrl):
    """The reference of a schedule as simulator segments.

    Parameters
    ----------
    d : Design
    schedule : Schedule
    motor : DCMotor
    ctrl : SpeedControl

    Returns
    -------
    segments : list of Segment
        Ideal-motor segments (speeds and linear ramps, angles continuous).
    bounds : list of float
        Start time of each command and the end of the last one [s].
    notes : list of str
        Per command whose first brake ramp does not fall below the onset of slip within
        the stick after its last reverse slip, why its braking may add a slip, in words.
    """
    from ..limits import omega_sl_min
    from ..simulate import Segment
    from .schedule import slip_end, stick_end

    J = motor.inertia(d)
    mgr = d.m * d.g * d.r
    ts = 1.0 / ctrl.sample_rate
    theta = np.zeros(3)
    segs, bounds, notes, t = [], [0.0], [], 0.0
    zero = (0.0, 0.0, 0.0)
    w_sl = {m: omega_sl_min(d, m) for m in {c.mode for c in schedule.commands}}
    for c in schedule.commands:
        s = np.asarray(c.senses, float)
        w = c.omega
        up, down = ctrl.ramp_accel(motor, J, mgr, w)
        w_p = min(SETTLE_SPEED * w_sl[c.mode], 0.9 * w)
        settle = SETTLE_REVOLUTIONS * TWO_PI / w_p
        knots, T = _spin_up(s, theta, w, w_p, up, settle)
        # full speed at a sample instant (a ramp ending within a held sample would leave the
        # shafts behind for the first revolution): later waits, the same angles
        delta = math.ceil((t + T) / ts - 1e-9) * ts - t - T
        knots = [None if k is None else [k[0]] + [(a + delta, v) for a, v in k[1:]] for k in knots]
        T += delta
        taus = sorted({a for k in knots if k is not None for a, _ in k})
        for a, b in zip(taus[:-1], taus[1:]):
            if b - a > 1e-12:
                segs.append(
                    Segment(
                        duration=b - a,
                        omega=_speed(knots, s, a),
                        omega_end=_speed(knots, s, b),
                        continuous=True,
                    )
                )
        # the hold: the steps' whole revolutions and the rest of the last reverse slip (at a
        # low friction it runs past the revolution); the brake starts in the stick after it,
        # at a sample instant (the hold starts at one): a brake starting within a held
        # sample would slow the shafts before the slip has ended
        hold = math.ceil(slip_end(c.steps, w, c.theta3) / ts - 1e-9) * ts
        w3 = tuple(float(v) for v in s * w)
        # the command's hold carries its mode: the loop's figures are measured there
        direction = 0.0 if c.mode == "rotation" else float(c.body_direction_deg)
        segs.append(
            Segment(duration=hold, omega=w3, continuous=True, mode=c.mode, direction=direction)
        )
        brake = _brake(w * hold, w, w_p, down)
        for (a, v0), (b, v1) in zip(brake[:-1], brake[1:]):
            segs.append(
                Segment(
                    duration=b - a,
                    omega=tuple(float(v) for v in s * v0),
                    omega_end=tuple(float(v) for v in s * v1),
                    continuous=True,
                )
            )
        t_down = brake[-1][0]
        if c.pause > 0:
            segs.append(Segment(duration=c.pause, omega=zero, continuous=True))
        spin = np.array(
            [
                0.0 if k is None else np.trapezoid([v for _, v in k], [a for a, _ in k])
                for k in knots
            ]
        )
        turn = np.trapezoid([v for _, v in brake], [a for a, _ in brake])
        theta = theta + s * (spin + w * hold + turn)
        t += T + hold + t_down + c.pause
        bounds.append(t)
        fast = (w * w - w_sl[c.mode] ** 2) / (2.0 * down)  # the angle to fall below the onset
        room = w * (stick_end(c.steps, w, c.theta1) - hold)  # the stick after the last slip
        if fast > room:
            notes.append(_brake_too_slow(c, fast, room, w_sl[c.mode], down, ctrl.headroom))
    return segs, bounds, notes


def reference_knots(segments) -> tuple[np.ndarray, np.ndarray]:
    """The reference speeds of :func:`reference_segments`'s segments at their ends.

    Returns
    -------
    t : array (k,)
        Knot times [s]: each segment's start and end.
    omega : array (k, 3)
        Signed speeds of motors D, E, F at the knots [rad/s], linear between them.
    """
    t, w, t0 = [], [], 0.0
    for s in segments:
        w0 = np.asarray(s.omega, float)
        w1 = w0 if s.omega_end is None else np.asarray(s.omega_end, float)
        t += [t0, t0 + s.duration]
        w += [w0, w1]
        t0 += s.duration
    return np.array(t), np.array(w).reshape(-1, 3)


def run_closed_loop(d, schedule, ctrl, dc_motor=None, ideal: bool = False, **options):
    """Simulate a schedule with DC motors in closed loop (or ideal motors on its reference).

    Parameters
    ----------
    d : Design
    schedule : Schedule
    ctrl : SpeedControl
    dc_motor : DCMotor, optional
        Default :func:`vibro_design.simulate.identify_table1`.
    ideal : bool
        Run ideal motors that follow the reference exactly (the loop's ideal; a check).
    **options
        Passed to :func:`vibro_design.simulate.simulate`.

    Returns
    -------
    PlanRun
        With ``control`` the loop's figures (closed loop only).
    """
    from ..simulate import identify_table1, simulate
    from .run import finish

    m = dc_motor or identify_table1(m=d.m, g=d.g)
    segs, bounds, notes = reference_segments(d, schedule, m, ctrl)
    if ideal:
        res = simulate(d, segs, pose0=schedule.start, **options)
    else:
        res = simulate(d, segs, motor=m, speed_control=ctrl, pose0=schedule.start, **options)
    label = "ideal" if ideal else "dc"
    run = finish(d, schedule, res.trace, res.pose, bounds, res.events, res.stopped, label)
    run.speed_control = None if ideal else res.control
    run.reference = reference_knots(segs)
    run.compensated = True
    run.notes = notes
    return run
