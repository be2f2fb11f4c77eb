"""Motor transients: their effect on the achieved steps, and a compensating schedule.

The paper's closing remark (Section VI): the inertia of the spinning masses makes the motors
spin up and down in finite time, which disturbs the steps. Two motor models are used:

``ramp`` (the spin-up / spin-down transients alone)
    The DC motor of :mod:`vibro_design.simulate.motor` driven bang-bang: full voltage
    ``V_max`` to spin up, reversed full voltage to brake. Over the few milliseconds this
    takes the speed changes almost linearly (the no-load speed at 1.6 V, ~17000 rpm, is far
    above the ~2250 rpm targets), so it is modelled as a linear ramp of the ideal motors
    (:class:`vibro_design.simulate.Segment` with ``omega_end``). The ramp times are
    computed from the DC motor's equation (:func:`ramp_times`, gravity torque of the
    eccentric included).

    *Uncompensated* (the paper's schedule): each command switches on at its start, the speed
    ramps up from 0, holds, and ramps down after the nominal duration steps 60 / omega. The
    first step is cut short (the slip starts at a lower speed) and the ramp-down may add or
    take a slip: the achieved displacement differs from steps x step.

    *Compensated* (phase-aligned transients, ``compensate=True``): in the steady cycle the
    platform sticks between theta3 (~330 deg) and theta1 (~76 deg) of the next revolution
    (Fig. 5). The ramp-up is started at the mass angle -omega t_up / 2 so that full speed is
    reached exactly at theta = 0, inside that stick; then exactly ``steps`` revolutions at
    full speed; the ramp-down starts at theta = 2 pi steps and ends (after omega t_down / 2
    of rotation) before theta1. Both transients then fall in the stick and every
    revolution is a full steady step. The cost is the pre-roll time t_up. At a low friction
    the last reverse slip may end past the revolution (theta3 > 2 pi): the ramp-down then
    starts where it ends (:func:`.schedule.slip_end`), not in it; the stick that follows is
    shorter, and the simulation says whether the spin-down still falls in it.

``dc`` (the DC motor with its steady voltage)
    :func:`dc_run` drives the motors at the steady voltage of the command's speed after a
    full-voltage kick (the steady voltage, ~0.71 V, is below the 0.8 V starting voltage of
    Table 1). The gravity torque of the eccentric, m g r, makes the shaft speed ripple by
    about +-10 % within each revolution, more than the whole operating window of the
    paper's design (onset 2184 rpm to tipping 2421 rpm, +-5 %): the steps are then erratic
    (see README, "Open-loop control"). No open-loop schedule fixes that; it needs speed
    control of the motors, as the paper concludes for synchronisation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class Ramps:
    """Linear spin-up and spin-down times of a motor at one speed.

    Attributes
    ----------
    omega : float
        Target speed [rad/s].
    t_up : float
        Spin-up time from rest [s].
    t_down : float
        Spin-down (braking) time to rest [s].
    """

    omega: float
    t_up: float
    t_down: float

    @property
    def theta_up(self) -> float:
        """Mass rotation during the (linear) spin-up, omega t_up / 2 [rad]."""
        return 0.5 * self.omega * self.t_up

    @property
    def theta_down(self) -> float:
        """Mass rotation during the (linear) spin-down, omega t_down / 2 [rad]."""
        return 0.5 * self.omega * self.t_down


def ramp_times(d, omega: float, motor=None) -> Ramps:
    """Bang-bang spin-up and braking times of the DC motor at a speed.

    Integrates the DC motor's shaft equation (:meth:`DCMotor.rhs`: back-EMF, friction and
    the eccentric's gravity torque) from rest under +V_max until the speed reaches omega,
    and from omega under -V_max until it stops.

    Parameters
    ----------
    d : Design
    omega : float
        Target speed [rad/s], > 0.
    motor : DCMotor, optional
        Default :func:`vibro_design.simulate.identify_table1` (Table 1).

    Returns
    -------
    Ramps
    """
    from scipy.integrate import solve_ivp

    from ..simulate import identify_table1

    motor = motor or identify_table1(m=d.m, g=d.g)

    def run(V, y0, target, direction):
        def rhs(t, y):
            return [y[1], float(motor.rhs(d, np.array([V]), np.array([y[0]]), np.array([y[1]]))[0])]

        def hit(t, y):
            return y[1] - target

        hit.terminal = True
        hit.direction = direction
        sol = solve_ivp(rhs, (0.0, 1.0), y0, events=hit, rtol=1e-10, atol=1e-12, max_step=1e-4)
        if not sol.t_events[0].size:
            raise RuntimeError("the motor did not reach the speed within 1 s")
        return float(sol.t_events[0][0])

    t_up = run(motor.V_max, [0.0, 0.0], omega, 1.0)
    t_down = run(-motor.V_max, [0.0, omega], 1e-9 * omega, -1.0)
    return Ramps(float(omega), t_up, t_down)


def ramp_segments(schedule, ramps: dict, compensate: bool) -> tuple[list, list[float]]:
    """Simulator segments of a schedule with finite spin-up and spin-down.

    Parameters
    ----------
    schedule : Schedule
    ramps : dict
        omega [rad/s] -> :class:`Ramps` for each command's speed.
    compensate : bool
        Phase-aligned transients (see module docstring) instead of the paper's timing.

    Returns
    -------
    segments : list of Segment
    bounds : list of float
        Start time of each command and the end of the run [s].
    """
    from ..simulate import Segment
    from .schedule import slip_end

    segs, bounds, t = [], [0.0], 0.0
    for c in schedule.commands:
        r = ramps[c.omega]
        s = np.asarray(c.senses, dtype=float)
        w = s * c.omega
        zero = (0.0, 0.0, 0.0)
        if compensate:
            phase = tuple(float(v) for v in s * (-r.theta_up))
            hold = slip_end(c.steps, c.omega, c.theta3)  # the braking starts in the stick
        else:
            phase = zero
            hold = max(c.duration - r.t_up, 0.0)
        up = Segment(duration=r.t_up, omega=zero, omega_end=tuple(w), phase=phase)
        parts = [up]
        if hold > 0:
            parts.append(Segment(duration=hold, omega=tuple(w), continuous=True))
        parts.append(Segment(duration=r.t_down, omega=tuple(w), omega_end=zero, continuous=True))
        if c.pause > 0:
            parts.append(Segment(duration=c.pause, omega=zero))
        segs += parts
        t += sum(p.duration for p in parts)
        bounds.append(t)
    return segs, bounds


def run_plan(
    d, schedule, motor: str = "ideal", compensate: bool = False, speed_control=None, **options
):
    """Simulate a schedule with ideal motors, ramped (DC, bang-bang) motors or DC motors.

    Parameters
    ----------
    d : Design
    schedule : Schedule
    motor : {"ideal", "ramp", "dc"}
        ``ideal``: instant speeds (the paper's Fig. 8). ``ramp``: the DC motor's bang-bang
        spin-up and braking as linear ramps (:func:`ramp_times`), with the paper's timing
        or, ``compensate=True``, phase-aligned. ``dc``: the DC motor at steady voltage
        (:func:`dc_run`); ``compensate`` is then rejected: no open-loop schedule removes
        the ripple (module docstring); with ``speed_control`` the DC motors run in closed
        loop on the phase-aligned reference (:func:`.closed_loop.run_closed_loop`).
    speed_control : SpeedControl or None
        The closed-loop drive (``motor="dc"`` only).
    **options
        Passed to :func:`vibro_design.simulate.simulate`.

    Returns
    -------
    PlanRun
    """
    from ..errors import InputError
    from .run import run_schedule

    if speed_control is not None:
        if motor != "dc":
            raise InputError("speed_control: controls DC motors (motor='dc')", "speed_control")
        from .closed_loop import run_closed_loop

        return run_closed_loop(d, schedule, speed_control, **options)
    if motor == "ideal":
        if compensate:
            raise InputError("compensate: ideal motors have no transients to compensate")
        return run_schedule(d, schedule, **options)
    if motor == "ramp":
        ramps = {c.omega: ramp_times(d, c.omega) for c in schedule.commands}
        segs, bounds = ramp_segments(schedule, ramps, compensate)
        run = _run_segments(d, schedule, segs, bounds, "ramp", **options)
        run.compensated = compensate
        return run
    if motor == "dc":
        if compensate:
            raise InputError(
                "compensate: not available for the DC motor at steady voltage (its speed "
                "ripple from the eccentric's weight exceeds the operating window); use "
                "`motor` ramp",
                "compensate",
            )
        return dc_run(d, schedule, **options)
    raise InputError(f"motor {motor!r}: must be one of ideal, ramp, dc", "motor")


def _run_segments(d, schedule, segs, bounds, label, motor="ideal", **options):
    from .run import finish, simulate_to_rest

    w = min(c.omega for c in schedule.commands)
    res = simulate_to_rest(d, segs, w, motor=motor, pose0=schedule.start, **options)
    return finish(d, schedule, res.trace, res.pose, bounds, res.events, res.stopped, label)


def dc_run(d, schedule, kick: float = 0.015, dc_motor=None, **options):
    """Simulate a schedule with DC motors: a full-voltage kick, then the steady voltage.

    Each command is simulated from rest (motors stopped, masses at theta = 0) at the pose
    the previous one reached, as if the motors had come to rest between commands; its pause
    follows it in the trace's time, the platform at rest (the bounds count it to the
    command, as :func:`.run.run_schedule`'s do). The
    simulator's DC motor is not run through a change of sense or a spin-down to rest: its
    shaft friction switches at zero speed, which the integrator handles very slowly.

    Parameters
    ----------
    d : Design
    schedule : Schedule
    kick : float
        Full-voltage start at the beginning of each command [s] (the steady voltage is
        below the starting voltage), included in the command's duration.
    dc_motor : DCMotor, optional
        Default :func:`vibro_design.simulate.identify_table1`.

    Returns
    -------
    PlanRun
    """
    import pandas as pd

    from ..simulate import Segment, identify_table1, simulate
    from .run import finish

    m = dc_motor or identify_table1(m=d.m, g=d.g)
    pose = tuple(schedule.start)
    traces, bounds, events, t0, stopped = [], [0.0], [], 0.0, False
    for c in schedule.commands:
        s = np.asarray(c.senses, dtype=float)
        V = m.voltage_for(c.omega)
        k = min(kick, c.duration)
        parts = [Segment(duration=k, voltage=tuple(s * m.V_max))]
        if c.duration > k:
            parts.append(Segment(duration=c.duration - k, voltage=tuple(s * V)))
        res = simulate(d, parts, motor=m, pose0=pose, **options)
        tr = res.trace.copy()
        tr["t"] = tr["t"] + t0
        traces.append(tr)
        events += list(res.events)
        pose = tuple(float(v) for v in res.pose)
        t0 += c.duration + c.pause  # the pause: motors at rest, the platform still
        bounds.append(t0)
        if res.stopped:
            stopped = True
            break
    trace = pd.concat(traces, ignore_index=True)
    while len(bounds) < len(schedule.commands) + 1:
        bounds.append(bounds[-1])
    return finish(d, schedule, trace, pose, bounds, events, stopped, "dc")
