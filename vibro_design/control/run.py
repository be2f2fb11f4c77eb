"""Run a command schedule through the time-domain simulator and compare with the plan."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .schedule import Schedule, pose_error


@dataclass
class PlanRun:
    """A simulated schedule.

    Attributes
    ----------
    schedule : Schedule
    trace : pandas.DataFrame
        The simulator's trace (t [s], x [m], y [m], psi [rad], ...).
    pose : tuple of float
        Final pose (x [m], y [m], psi [rad]).
    achieved : list of dict
        Per command: commanded and achieved motion, per step, and the relative error
        (:func:`achieved_per_command`).
    error : dict
        Final pose error against the plan's target (:func:`schedule.pose_error`).
    events : list
        Tipping / lift-off events reported by the simulator.
    stopped : bool
        True when the simulation stopped at an event.
    motor : str
        ``ideal`` or ``dc``.
    bounds : list of float
        Start time of each command in the trace and the end of the run [s] (len = commands
        + 1; a command's pause, and the last one's settling, counted to it): the times
        ``achieved`` is measured between and the figure (:mod:`.figure`) marks the plan at.
    compensated : bool
        Phase-aligned transients (:mod:`.compensate`, :mod:`.closed_loop`).
    speed_control : dict or None
        Closed-loop DC motors: the loop's figures
        (:func:`vibro_design.simulate.loopfigures.loop_figures`).
    reference : tuple of arrays or None
        Closed loop: the speeds the loop followed, (t [s] (k,), omega [rad/s] (k, 3)),
        piecewise linear between the knots (:func:`.closed_loop.reference_knots`).
    """

    schedule: Schedule
    trace: object
    pose: tuple[float, float, float]
    achieved: list[dict]
    error: dict
    events: list = field(default_factory=list)
    stopped: bool = False
    motor: str = "ideal"
    bounds: list[float] = field(default_factory=list)
    compensated: bool = False
    speed_control: dict | None = None
    reference: tuple | None = None

    @property
    def durations(self) -> list[float]:
        """The time each command took in the run, from :attr:`bounds` [s] (its pause, and
        the last one's settling, included; compensated or not)."""
        return [b - a for a, b in zip(self.bounds[:-1], self.bounds[1:])]

    def summary(self) -> dict:
        """Plain-data summary (SI)."""
        return {
            "motor": self.motor,
            "compensated": self.compensated,
            "speed_control": self.speed_control,
            "final_pose": dict(zip(("x_m", "y_m", "psi_rad"), self.pose)),
            "target_pose": dict(zip(("x_m", "y_m", "psi_rad"), self.schedule.target)),
            "pose_error": self.error,
            "commands": self.achieved,
            "stopped": self.stopped,
            "events": [
                {"t_s": e.t, "kind": e.kind, "supports": list(e.supports)} for e in self.events
            ],
        }


def scales(schedule: Schedule) -> tuple[float, float]:
    """Total commanded translation [m] and rotation [rad] of a schedule's plan."""
    length = sum(
        math.hypot(*c.displacement[:2]) for c in schedule.commands if c.mode == "translation"
    )
    angle = sum(abs(c.displacement[2]) for c in schedule.commands if c.mode == "rotation")
    return length, angle


def pose_at(trace, t) -> np.ndarray:
    """Pose (x, y, psi) interpolated in the trace at times t [s], shape (n, 3)."""
    tt = trace["t"].to_numpy()
    t = np.atleast_1d(np.asarray(t, dtype=float))
    return np.column_stack([np.interp(t, tt, trace[k].to_numpy()) for k in ("x", "y", "psi")])


def run_bounds(bounds, trace) -> list[float]:
    """The bounds of a run's commands: the planned ones, the last one moved to the end of
    the trace when the run went on (motors spinning down, ``settle``), which counts to the
    last command.

    Parameters
    ----------
    bounds : sequence of float
        Start time of each command and the end of the last one as run [s].
    trace : pandas.DataFrame
        The simulator's trace (its ``t`` [s]).

    Returns
    -------
    list of float
        [s], len(bounds).
    """
    out = [float(b) for b in bounds]
    out[-1] = max(out[-1], float(trace["t"].iloc[-1]))
    return out


def achieved_per_command(schedule: Schedule, trace, bounds) -> list[dict]:
    """Commanded and achieved motion of each command.

    Parameters
    ----------
    schedule : Schedule
    trace : pandas.DataFrame
    bounds : sequence of float
        Start time of each command and the end of the run [s] (len = commands + 1): the
        motion of command k is the pose change between bounds k and k+1 (a DC motor's
        spin-down counts to the command that caused it).

    Returns
    -------
    list of dict
        Per command, with the unit of its mode in the keys (``u`` = ``m`` for a
        translation, ``rad`` for a rotation): ``commanded_u`` (steps x step),
        ``achieved_u``, ``per_step_u`` (achieved / steps), ``rel_error`` ((achieved -
        commanded) / commanded: > 0 an overshoot, whatever the sense) and the achieved
        ``dx_m, dy_m, dpsi_rad``. Signs: a translation is measured along its own world
        direction (commanded > 0; achieved < 0 when the platform went backwards), a rotation
        as psi is, anticlockwise positive (the plan file's ``angle``, ``dpsi_rad``): a
        clockwise command's commanded and achieved are < 0.
    """
    P = pose_at(trace, bounds)
    out = []
    for k, c in enumerate(schedule.commands):
        dp = P[k + 1] - P[k]
        if c.mode == "translation":
            u = "m"
            ax = np.asarray(c.displacement[:2]) / math.hypot(*c.displacement[:2])
            commanded = c.step * c.steps
            achieved = float(dp[:2] @ ax)
        else:
            u = "rad"
            commanded = math.copysign(c.step * c.steps, c.displacement[2])
            achieved = float(dp[2])
        out.append(
            {
                "index": c.index,
                "segment": c.segment,
                "mode": c.mode,
                "steps": c.steps,
                f"commanded_{u}": commanded,
                f"achieved_{u}": achieved,
                f"per_step_{u}": achieved / c.steps,
                "rel_error": (achieved - commanded) / commanded,
                "dx_m": float(dp[0]),
                "dy_m": float(dp[1]),
                "dpsi_rad": float(dp[2]),
            }
        )
    return out


def run_schedule(
    d,
    schedule: Schedule,
    motor="ideal",
    durations: list[float] | None = None,
    idle=None,
    settle: float = 0.0,
    **solver_options,
) -> PlanRun:
    """Simulate a schedule and compare the result with the plan.

    Parameters
    ----------
    d : Design
    schedule : Schedule
    motor : "ideal" or DCMotor
        The simulator's motor model.
    durations : list of float, optional
        Command durations to run instead of the schedule's [s] (compensation).
    idle : list of tuple, optional
        Signed speeds held during each command's pause [rad/s] (see
        :meth:`Schedule.segments`).
    settle : float
        Motors-off time appended at the end, so that spinning-down motors finish [s].
    **solver_options
        Passed to :func:`vibro_design.simulate.simulate`.

    Returns
    -------
    PlanRun
    """
    from ..simulate import Segment, simulate

    segs = schedule.segments(durations, idle)
    if settle > 0:
        segs.append(Segment(duration=float(settle), omega=(0.0, 0.0, 0.0)))
    res = simulate(d, segs, motor=motor, pose0=schedule.start, **solver_options)
    durs = [c.duration for c in schedule.commands] if durations is None else list(durations)
    bounds = [0.0]
    for c, dur in zip(schedule.commands, durs):
        bounds.append(bounds[-1] + dur + c.pause)
    bounds = run_bounds(bounds, res.trace)
    achieved = achieved_per_command(schedule, res.trace, bounds)
    L, A = scales(schedule)
    err = pose_error(res.pose, schedule.target, L, A)
    return PlanRun(
        schedule=schedule,
        trace=res.trace,
        pose=tuple(float(v) for v in res.pose),
        achieved=achieved,
        error=err,
        events=list(res.events),
        stopped=bool(res.stopped),
        motor="ideal" if motor == "ideal" else "dc",
        bounds=bounds,
    )
