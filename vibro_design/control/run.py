"""Run a command schedule through the time-domain simulator and compare with the plan."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .schedule import TWO_PI, Schedule, pose_error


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
        Final pose error against the plan's target (:func:`schedule.pose_error`), relative to
        the plan's path length and rotation (:func:`scales`).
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
    at_rest : bool
        The run ends with the platform at rest (:func:`at_rest`): the final pose is where it
        stays, not a point of a slip.
    notes : list of str
        What the run could not do as planned, in words (closed loop: a brake too slow to
        fall below the onset of slip within the stick, :func:`.closed_loop.reference_segments`).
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
    at_rest: bool = True
    notes: list[str] = field(default_factory=list)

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
            "at_rest": self.at_rest,
            "notes": list(self.notes),
            "target_pose": dict(zip(("x_m", "y_m", "psi_rad"), self.schedule.target)),
            "pose_error": self.error,
            "commands": self.achieved,
            "stopped": self.stopped,
            "events": [
                {"t_s": e.t, "kind": e.kind, "supports": list(e.supports)} for e in self.events
            ],
        }


def scales(schedule: Schedule) -> tuple[float, float]:
    """Length of a plan's path [m] and its total rotation [rad].

    The sums over the plan's segments of the translations' distances and the rotations'
    |angle|, from the poses the plan reaches after each segment (:attr:`Schedule.targets`):
    the path the plan asks for, whatever commands it was split into (a diagonal's two
    components are longer together than the diagonal).
    """
    p = np.array([schedule.start, *schedule.targets], dtype=float)
    step = np.diff(p, axis=0)
    return float(np.hypot(step[:, 0], step[:, 1]).sum()), float(np.abs(step[:, 2]).sum())


def at_rest(trace) -> bool:
    """True when the trace ends with the platform at rest: every velocity zero (a stick;
    the simulator's stick holds them at exactly zero)."""
    last = trace.iloc[-1]
    return bool(last["vx"] == 0.0 and last["vy"] == 0.0 and last["psi_dot"] == 0.0)


def plan_error(d, schedule: Schedule, pose) -> dict:
    """The pose error of a run of a schedule (:func:`.schedule.pose_error`): relative to the
    plan's path length and rotation (:func:`scales`), the yaw also as the shift of the
    supports, at the design's contact radius (:func:`vibro_design.kernel.contact_radius`)."""
    from ..kernel import contact_radius

    L, A = scales(schedule)
    return pose_error(pose, schedule.target, L, A, float(contact_radius(d.l)))


def finish(d, schedule: Schedule, trace, pose, bounds, events, stopped, motor) -> PlanRun:
    """A :class:`PlanRun` from a simulated trace: the achieved motion per command between
    the bounds (the last one moved to the trace's end, :func:`run_bounds`), the final pose
    error (:func:`plan_error`) and whether the run ends at rest (:func:`at_rest`)."""
    bounds = run_bounds(bounds, trace)
    pose = tuple(float(v) for v in pose)
    return PlanRun(
        schedule=schedule,
        trace=trace,
        pose=pose,
        achieved=achieved_per_command(schedule, trace, bounds),
        error=plan_error(d, schedule, pose),
        events=list(events),
        stopped=bool(stopped),
        motor=motor,
        bounds=bounds,
        at_rest=at_rest(trace),
    )


def simulate_to_rest(d, segments, omega: float, **options):
    """Simulate segments of ideal motors and, when the platform still slides at their end,
    again with the motors off for one revolution at ``omega`` (the plan's slowest speed)
    after them, so that the final pose is read at rest.

    Once the motors are off nothing drives the platform: Coulomb friction alone stops a
    slip (of a few mm/s) within milliseconds, well inside one revolution (25 to 45 ms at the
    speeds of a plan); :attr:`PlanRun.at_rest` tells if it did not.

    Returns
    -------
    SimResult
    """
    from ..simulate import Segment, simulate

    res = simulate(d, segments, **options)
    ideal = options.get("motor", "ideal") == "ideal"  # a DC motor is not run down to rest
    if not ideal or res.stopped or res.trace is None or at_rest(res.trace):
        return res
    off = Segment(duration=TWO_PI / omega, omega=(0.0, 0.0, 0.0))
    return simulate(d, [*segments, off], **options)


def pose_at(trace, t) -> np.ndarray:
    """Pose (x, y, psi) interpolated in the trace at times t [s], shape (n, 3)."""
    tt = trace["t"].to_numpy()
    t = np.atleast_1d(np.asarray(t, dtype=float))
    return np.column_stack([np.interp(t, tt, trace[k].to_numpy()) for k in ("x", "y", "psi")])


def run_bounds(bounds, trace) -> list[float]:
    """The bounds of a run's commands: the planned ones, the last one moved to the end of
    the trace when the run went on (motors spinning down, ``settle``, the platform coming to
    rest), which counts to the last command.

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
        commanded) / commanded: > 0 an overshoot, whatever the sense), ``duration_s`` (the
        time the command took in the run, between its bounds [s]: its transients and pause
        included) and the achieved ``dx_m, dy_m, dpsi_rad``. Signs: a translation is
        measured along its own world direction (commanded > 0; achieved < 0 when the
        platform went backwards), a rotation as psi is, anticlockwise positive (the plan
        file's ``angle``, ``dpsi_rad``): a clockwise command's commanded and achieved are
        < 0.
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
                "duration_s": float(bounds[k + 1] - bounds[k]),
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
        Motors-off time appended at the end, so that spinning-down motors finish [s]. Ideal
        motors that leave the platform sliding get one more revolution of motors off
        (:func:`simulate_to_rest`): the final pose is read at rest.
    **solver_options
        Passed to :func:`vibro_design.simulate.simulate`.

    Returns
    -------
    PlanRun
    """
    from ..simulate import Segment

    segs = schedule.segments(durations, idle)
    if settle > 0:
        segs.append(Segment(duration=float(settle), omega=(0.0, 0.0, 0.0)))
    w = min(c.omega for c in schedule.commands)
    res = simulate_to_rest(d, segs, w, motor=motor, pose0=schedule.start, **solver_options)
    durs = [c.duration for c in schedule.commands] if durations is None else list(durations)
    bounds = [0.0]
    for c, dur in zip(schedule.commands, durs):
        bounds.append(bounds[-1] + dur + c.pause)
    label = "ideal" if motor == "ideal" else "dc"
    return finish(d, schedule, res.trace, res.pose, bounds, res.events, res.stopped, label)
