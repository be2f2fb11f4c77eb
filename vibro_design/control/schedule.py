"""Motor command schedules: which motors, which sense, which speed, how long.

A :class:`Schedule` is the open-loop program built from a plan
(:func:`vibro_design.control.plan.build_schedule`): a list of :class:`Command`, each a pure
translation along one of the six body directions 0, 60, ..., 300 deg (0/120/240 and their
reverses) or a pure rotation, run at the speed omega the inverse map gives for its step,
for ``steps`` motor revolutions. Each revolution from rest is one steady cycle (the
forward slip from theta1, the reverse slip to theta3, then a stick to theta1 + 2 pi:
:mod:`vibro_design.phases`), so a command stops its motors in the stick after its last reverse slip
(:func:`command_duration`): after ``steps`` whole revolutions, steps 2 pi / omega (= steps
60 / omega in rpm, Section VI), when theta3 <= 2 pi; in the middle of the stick that
follows when the reverse slip runs into the next revolution (theta3 > 2 pi, at low
friction). Switching the motors off in that slip leaves the platform sliding with nothing
to steer it.
:meth:`Schedule.segments` turns a schedule into the simulator's segments.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..units import rpm

TWO_PI = 2.0 * math.pi


def step_end(j: int, omega: float, theta1: float, theta3: float) -> float:
    """Time from a command's start at which its step ``j`` (1, 2, ...) has ended at rest [s].

    Revolution j of the motors is the j-th steady cycle from rest: its reverse slip ends at
    the mass angle 2 pi (j - 1) + theta3 and the platform sticks until the next forward slip
    at 2 pi j + theta1. The step has ended at the end of revolution j, 2 pi j, when that lies
    in the stick (theta3 <= 2 pi: the paper's steps 60 / omega, Section VI); else (the
    reverse slip runs past 2 pi j) in the middle of the stick, 2 pi (j - 1) + (theta3 +
    theta1 + 2 pi) / 2: the motors may stop up to half the stick early or late and the step
    still ends at rest (stopped at the very end of the slip, a timing error of either sign
    would cut it short or let the platform slide on).

    Parameters
    ----------
    j : int
        Step number, >= 1.
    omega : float
        Motor speed [rad/s], > 0.
    theta1, theta3 : float
        Start of the cycle's forward slip and end of its reverse slip, from the start of a
        revolution [rad] (:attr:`vibro_design.phases.Cycle.theta1`, ``theta3``;
        theta3 <= theta1 + 2 pi). NaN (not known): whole revolutions.
    """
    if theta3 > TWO_PI:  # mid-stick, between the slip's end and the next forward slip
        return 0.5 * (slip_end(j, omega, theta3) + stick_end(j, omega, theta1))
    return slip_end(j, omega, theta3)


def slip_end(j: int, omega: float, theta3: float) -> float:
    """Time from a command's start at which revolution ``j`` is over and its reverse slip has
    ended [s]: (2 pi (j - 1) + max(theta3, 2 pi)) / omega (theta3 NaN: 2 pi j / omega); the
    start of the stick in which a spin-down may begin (:func:`.compensate.ramp_segments`,
    :func:`.closed_loop.reference_segments`)."""
    last = theta3 if theta3 > TWO_PI else TWO_PI
    return (TWO_PI * (j - 1) + last) / omega


def stick_end(j: int, omega: float, theta1: float) -> float:
    """Time from a command's start at which the stick after step ``j`` ends at full speed
    [s]: the forward slip of revolution j + 1 starts, (2 pi j + theta1) / omega. A spin-down
    that begins after :func:`slip_end` adds no slip when the speed has fallen below the onset
    of slip by then (the forward slip starts later at a lower speed)."""
    return (TWO_PI * j + theta1) / omega


def command_duration(steps: int, omega: float, theta1: float, theta3: float) -> float:
    """Motor-on time of a command of ``steps`` steps: until its last step has ended at rest
    (:func:`step_end`) [s]."""
    return step_end(steps, omega, theta1, theta3)


@dataclass(frozen=True)
class Command:
    """One motor command.

    Attributes
    ----------
    index : int
        Position in the schedule.
    segment : int
        Index of the plan segment it belongs to.
    mode : {"translation", "rotation"}
    body_direction_deg : float
        Direction of the translation in the body frame, one of 0, 60, ..., 300 [deg]
        (NaN for a rotation).
    direction_deg : int
        The motor pattern's direction, 0, 120 or 240 [deg] (the paper's Fig. 4); a rotation's
        record carries null for it and for ``body_direction_deg``.
    reverse : bool
        Reversed senses (body direction + 180 deg; clockwise rotation).
    senses : tuple of int
        Senses of motors D, E, F (0: off).
    omega : float
        Spin speed of the active motors [rad/s].
    steps : int
        Number of steps (motor revolutions).
    step : float
        Planned net step per revolution [m] or [rad], > 0.
    duration : float
        Motor-on time, until the last step has ended at rest [s] (:func:`command_duration`:
        steps 2 pi / omega unless the reverse slip runs past the revolution).
    t_start : float
        Start time in the schedule [s].
    pause : float
        Motors off after the command [s].
    displacement : tuple of float
        Planned world displacement (dx [m], dy [m], dpsi [rad]).
    pose_end : tuple of float
        Planned world pose at the end (x [m], y [m], psi [rad]).
    theta1, theta3 : float
        Start of the forward slip and end of the reverse slip of the command's cycle, from
        the start of a revolution [rad] (theta3 > 2 pi: the reverse slip ends in the next
        revolution); they set :attr:`duration` (:func:`command_duration`).
    """

    index: int
    segment: int
    mode: str
    body_direction_deg: float
    direction_deg: int
    reverse: bool
    senses: tuple[int, int, int]
    omega: float
    steps: int
    step: float
    duration: float
    t_start: float
    pause: float
    displacement: tuple[float, float, float]
    pose_end: tuple[float, float, float]
    theta1: float = math.nan
    theta3: float = math.nan

    @property
    def omega_rpm(self) -> float:
        return rpm(self.omega)

    @property
    def t_end(self) -> float:
        """End of the command, pause included [s]."""
        return self.t_start + self.duration + self.pause

    def step_times(self) -> list[float]:
        """Times at which each step has ended at rest, from the schedule's start [s]
        (:func:`step_end`; the last one is the end of the motor command)."""
        ends = (step_end(j, self.omega, self.theta1, self.theta3) for j in range(1, self.steps + 1))
        return [self.t_start + t for t in ends]

    @property
    def motors(self) -> str:
        """Active motors with their senses, e.g. 'D-, F+'."""
        return ", ".join(f"{m}{'+' if s > 0 else '-'}" for m, s in zip("DEF", self.senses) if s)

    @property
    def signed_omega(self) -> tuple[float, float, float]:
        """Signed speeds of D, E, F [rad/s] (sense * omega)."""
        return tuple(float(s * self.omega) for s in self.senses)

    def record(self) -> dict:
        """Flat SI record for CSV / JSON (a rotation's directions None: null, empty in CSV)."""
        translation = self.mode == "translation"
        u = "m" if translation else "rad"
        return {
            "index": self.index,
            "segment": self.segment,
            "mode": self.mode,
            # a rotation has no direction: null (empty in CSV), not NaN nor the 0 of the
            # translation pattern
            "body_direction_deg": self.body_direction_deg if translation else None,
            "direction_deg": self.direction_deg if translation else None,
            "reverse": self.reverse,
            "motors": self.motors,
            "sense_D": self.senses[0],
            "sense_E": self.senses[1],
            "sense_F": self.senses[2],
            "omega_rad_s": self.omega,
            "omega_rpm": self.omega_rpm,
            "steps": self.steps,
            f"step_{u}": self.step,
            "theta1_rad": self.theta1,
            "theta3_rad": self.theta3,
            "duration_s": self.duration,
            "t_start_s": self.t_start,
            "pause_s": self.pause,
            "dx_m": self.displacement[0],
            "dy_m": self.displacement[1],
            "dpsi_rad": self.displacement[2],
            "x_end_m": self.pose_end[0],
            "y_end_m": self.pose_end[1],
            "psi_end_rad": self.pose_end[2],
        }


@dataclass
class Schedule:
    """An open-loop command schedule and the plan it comes from.

    Attributes
    ----------
    commands : list of Command
    start : tuple of float
        Start pose (x [m], y [m], psi [rad]).
    targets : list of tuple
        The plan's pose after each plan segment (world frame) [m, m, rad].
    residual : tuple of float
        Planned pose minus the plan's target from components too small to command
        (below the resolution; dropped) [m, m, rad].
    notes : list of str
        What the builder decided (decompositions, dropped components).
    """

    commands: list[Command]
    start: tuple[float, float, float]
    targets: list[tuple[float, float, float]]
    residual: tuple[float, float, float] = (0.0, 0.0, 0.0)
    notes: list[str] = field(default_factory=list)
    name: str = ""

    @property
    def duration(self) -> float:
        """Total duration, pauses included [s]."""
        return sum(c.duration + c.pause for c in self.commands)

    @property
    def target(self) -> tuple[float, float, float]:
        """The plan's final pose [m, m, rad]."""
        return self.targets[-1]

    @property
    def planned(self) -> tuple[float, float, float]:
        """The final pose the commands add up to [m, m, rad] (target + residual)."""
        return self.commands[-1].pose_end if self.commands else self.start

    def records(self) -> list[dict]:
        return [c.record() for c in self.commands]

    def segments(self, durations: list[float] | None = None, idle=None) -> list:
        """The simulator's segments (:class:`vibro_design.simulate.Segment`).

        Parameters
        ----------
        durations : list of float, optional
            Override of each command's duration [s] (transient compensation).
        idle : list of tuple, optional
            Per command, signed speeds (D, E, F) [rad/s] to hold during the pause instead of
            switching the motors off (pre-spin below the onset of net motion).
        """
        from ..simulate import Segment

        out = []
        for k, c in enumerate(self.commands):
            dur = c.duration if durations is None else durations[k]
            out.append(Segment(duration=float(dur), omega=c.signed_omega))
            if c.pause > 0:
                w = (0.0, 0.0, 0.0) if idle is None else tuple(map(float, idle[k]))
                out.append(Segment(duration=float(c.pause), omega=w))
        return out

    def summary(self) -> dict:
        """Plain-data summary (SI)."""
        return {
            "name": self.name,
            "n_commands": len(self.commands),
            "duration_s": self.duration,
            "start": dict(zip(("x_m", "y_m", "psi_rad"), self.start)),
            "target": dict(zip(("x_m", "y_m", "psi_rad"), self.target)),
            "planned": dict(zip(("x_m", "y_m", "psi_rad"), self.planned)),
            "residual": dict(zip(("x_m", "y_m", "psi_rad"), self.residual)),
            "notes": list(self.notes),
        }


def pose_error(pose, target, scale_length: float, scale_angle: float, radius: float = math.nan):
    """Pose error against a target, absolute and relative.

    Parameters
    ----------
    pose, target : sequence of float
        (x [m], y [m], psi [rad]).
    scale_length : float
        Length the position error is made relative to: the length of the plan's path, the
        sum of its translations' distances (:func:`.run.scales`) [m].
    scale_angle : float
        Angle the heading error is made relative to: the plan's total rotation, the sum of
        its rotations' |angle| [rad].
    radius : float
        Distance of the supports from the centre [m]
        (:func:`vibro_design.kernel.contact_radius`): a heading error moves them by
        |dpsi| radius, the yaw's own position error.

    Returns
    -------
    dict
        ``dx_m, dy_m, dpsi_rad, position_m`` (Euclidean) and the relative
        ``position_rel`` (of the path's length) and ``psi_rel`` (of the rotation), NaN when
        the scale is zero; ``support_shift_m`` (|dpsi| radius) and ``support_shift_rel``
        (of the path's length): how far the yaw moves the supports, which judges the heading
        of a plan without rotation (``psi_rel`` NaN).
    """
    dx, dy, dpsi = (float(p - t) for p, t in zip(pose, target))
    pos = math.hypot(dx, dy)
    rel = lambda e, s: e / s if s > 0 else math.nan  # noqa: E731
    shift = abs(dpsi) * radius
    return {
        "dx_m": dx,
        "dy_m": dy,
        "dpsi_rad": dpsi,
        "position_m": pos,
        "position_rel": rel(pos, scale_length),
        "psi_rel": rel(abs(dpsi), scale_angle),
        "support_shift_m": shift,
        "support_shift_rel": rel(shift, scale_length),
    }


def rotate(v, psi: float) -> np.ndarray:
    """Rotate a planar vector by psi [rad] (body -> world)."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])
