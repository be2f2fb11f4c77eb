"""A schedule run by DC motors in closed loop: the shared phase reference and its run.

The speed loop (:mod:`vibro_design.simulate.control`) makes each motor follow a reference
angle theta_ref,i(t) = the ideal motors' kinematics of a schedule. This module builds that
reference for a command schedule, phase-aligned as :mod:`.compensate` does for ramps:

1. *Spin-up.* Every active motor i ramps from rest at a constant acceleration (at most
   ``headroom`` of what the motor can do, :meth:`SpeedControl.ramp_accel`) to the command's
   speed, over the angle P_i >= omega^2 / (2 alpha_up) chosen so that s_i theta_i = 0 (mod
   2 pi) when full speed is reached: the masses then enter the steady cycle together, in
   the stick between theta3 and theta1, at the phase the cycle model assumes. Motors that
   need less angle start later (they wait at rest); all reach full speed at the same time,
   a sample instant of the controller (a ramp ending within a sample would leave the
   shafts behind under the held voltage).
2. *Hold* for exactly ``steps`` revolutions at the command's speed.
3. *Brake* to rest over whole revolutions (the fewest within ``headroom`` of the motor's
   braking acceleration; one at the paper's speeds), so that the masses come to rest
   hanging at theta = 0 as they started: a mass left at another angle shifts the static
   load between the supports, and the next translation turns (6 % of a 1 mrad rotation on
   the paper's plan). The speed falls by 11 % before the forward slip window opens
   (theta1 ~ 76 deg) and below the slip speed before its slip could start: no slip is
   lost or added (checked with ideal motors following the reference,
   tests/test_control_sim.py).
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
    """
    from ..simulate import Segment

    J = motor.inertia(d)
    mgr = d.m * d.g * d.r
    theta = np.zeros(3)
    segs, bounds, t = [], [0.0], 0.0
    zero = (0.0, 0.0, 0.0)
    for c in schedule.commands:
        s = np.asarray(c.senses, float)
        w = c.omega
        up, down = ctrl.ramp_accel(motor, J, mgr, w)
        p_min = w * w / (2.0 * up)
        act = s != 0
        P = np.where(act, p_min + np.mod(-s * theta - p_min, TWO_PI), 0.0)
        t_up = 2.0 * P / w
        # full speed at a sample instant: the held voltage of the sample in which a ramp
        # ended mid-way would leave the shafts behind for the first revolution of the hold
        ts = 1.0 / ctrl.sample_rate
        T_up = math.ceil((t + float(t_up.max())) / ts - 1e-9) * ts - t
        start = T_up - t_up  # per motor, from the command's start
        knots = sorted({0.0, *start[act].tolist(), T_up})

        def speed(tau, s=s, start=start, t_up=t_up, act=act, w=w):
            x = np.where(act, np.clip((tau - start) / np.where(act, t_up, 1.0), 0.0, 1.0), 0.0)
            return tuple(float(v) for v in s * w * x)

        for a, b in zip(knots[:-1], knots[1:]):
            if b - a > 1e-12:
                segs.append(
                    Segment(duration=b - a, omega=speed(a), omega_end=speed(b), continuous=True)
                )
        hold = c.steps * TWO_PI / w
        w3 = tuple(float(v) for v in s * w)
        segs.append(Segment(duration=hold, omega=w3, continuous=True))
        # brake over whole revolutions (the masses come to rest hanging at theta = 0, where
        # the next command's spin-up starts): the fewest within the braking acceleration
        turns = max(1, math.ceil(w * w / (2.0 * down) / TWO_PI - 1e-9))
        t_down = 2.0 * turns * TWO_PI / w
        segs.append(Segment(duration=t_down, omega=w3, omega_end=zero, continuous=True))
        if c.pause > 0:
            segs.append(Segment(duration=c.pause, omega=zero, continuous=True))
        theta = theta + s * (P + c.steps * TWO_PI + 0.5 * w * t_down)
        t += T_up + hold + t_down + c.pause
        bounds.append(t)
    return segs, bounds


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
    from .run import PlanRun, achieved_per_command, pose_error, scales

    m = dc_motor or identify_table1(m=d.m, g=d.g)
    segs, bounds = reference_segments(d, schedule, m, ctrl)
    if ideal:
        res = simulate(d, segs, pose0=schedule.start, **options)
    else:
        res = simulate(d, segs, motor=m, speed_control=ctrl, pose0=schedule.start, **options)
    bounds = list(bounds)
    bounds[-1] = max(bounds[-1], float(res.trace["t"].iloc[-1]))
    L, A = scales(schedule)
    run = PlanRun(
        schedule=schedule,
        trace=res.trace,
        pose=tuple(float(v) for v in res.pose),
        achieved=achieved_per_command(schedule, res.trace, bounds),
        error=pose_error(res.pose, schedule.target, L, A),
        events=list(res.events),
        stopped=bool(res.stopped),
        motor="ideal" if ideal else "dc",
        durations=[b - a for a, b in zip(bounds[:-1], bounds[1:])],
    )
    run.speed_control = None if ideal else res.control
    run.compensated = True
    return run
