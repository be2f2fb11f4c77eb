"""Motor command schedules: which motors, which sense, which speed, how long.

A :class:`Schedule` is the open-loop program built from a plan
(:func:`vibro_design.control.plan.build_schedule`): a list of :class:`Command`, each a pure
translation along one of the six body directions 0, 60, ..., 300 deg (0/120/240 and their
reverses) or a pure rotation, run at the speed omega the inverse map gives for its step,
for ``steps`` motor revolutions: duration = steps 2 pi / omega (= steps 60 / omega in rpm,
Section VI). :meth:`Schedule.segments` turns it into the simulator's segments.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..units import rpm

TWO_PI = 2.0 * math.pi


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
        record carries null.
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
        steps 2 pi / omega [s].
    t_start : float
        Start time in the schedule [s].
    pause : float
        Motors off after the command [s].
    displacement : tuple of float
        Planned world displacement (dx [m], dy [m], dpsi [rad]).
    pose_end : tuple of float
        Planned world pose at the end (x [m], y [m], psi [rad]).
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

    @property
    def omega_rpm(self) -> float:
        return rpm(self.omega)

    @property
    def t_end(self) -> float:
        """End of the command, pause included [s]."""
        return self.t_start + self.duration + self.pause

    @property
    def motors(self) -> str:
        """Active motors with their senses, e.g. 'D-, F+'."""
        return ", ".join(f"{m}{'+' if s > 0 else '-'}" for m, s in zip("DEF", self.senses) if s)

    @property
    def signed_omega(self) -> tuple[float, float, float]:
        """Signed speeds of D, E, F [rad/s] (sense * omega)."""
        return tuple(float(s * self.omega) for s in self.senses)

    def record(self) -> dict:
        """Flat SI record for CSV / JSON."""
        u = "m" if self.mode == "translation" else "rad"
        return {
            "index": self.index,
            "segment": self.segment,
            "mode": self.mode,
            "body_direction_deg": self.body_direction_deg,
            # a rotation has no direction: null, not the 0 of the translation pattern
            "direction_deg": self.direction_deg if self.mode == "translation" else None,
            "reverse": self.reverse,
            "motors": self.motors,
            "sense_D": self.senses[0],
            "sense_E": self.senses[1],
            "sense_F": self.senses[2],
            "omega_rad_s": self.omega,
            "omega_rpm": self.omega_rpm,
            "steps": self.steps,
            f"step_{u}": self.step,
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


def pose_error(pose, target, scale_length: float, scale_angle: float) -> dict:
    """Pose error against a target, absolute and relative.

    Parameters
    ----------
    pose, target : sequence of float
        (x [m], y [m], psi [rad]).
    scale_length : float
        Length the position error is made relative to (the plan's total translation) [m].
    scale_angle : float
        Angle the heading error is made relative to (the plan's total rotation) [rad].

    Returns
    -------
    dict
        ``dx_m, dy_m, dpsi_rad, position_m`` (Euclidean) and the relative
        ``position_rel, psi_rel`` (NaN when the scale is zero).
    """
    dx, dy, dpsi = (float(p - t) for p, t in zip(pose, target))
    pos = math.hypot(dx, dy)
    rel = lambda e, s: e / s if s > 0 else math.nan  # noqa: E731
    return {
        "dx_m": dx,
        "dy_m": dy,
        "dpsi_rad": dpsi,
        "position_m": pos,
        "position_rel": rel(pos, scale_length),
        "psi_rel": rel(abs(dpsi), scale_angle),
    }


def rotate(v, psi: float) -> np.ndarray:
    """Rotate a planar vector by psi [rad] (body -> world)."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])
