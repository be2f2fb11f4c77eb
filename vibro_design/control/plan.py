"""Path plan files (TOML): a sequence of translations and rotations.

A plan file::

    [plan]
    name = "paper, Section VI"
    frame = "world"        # directions in the world frame O (default) or the body frame B
    margin = 0.005         # safety margin of the operating range used by the inverse map
    delta_omega = "5rpm"   # speed-control precision (sets the smallest commandable step)
    pause = "0s"           # motors off between commands
    start = { x = "0um", y = "0um", psi = "0mrad" }

    [[segments]]
    kind = "translate"
    distance = "25um"
    direction = "0deg"     # angle to the x-axis of the plan's frame
    step = "5um"           # or: steps = 5

    [[segments]]
    kind = "rotate"
    angle = "1mrad"        # anticlockwise positive
    steps = 5

    [simulation]           # optional: how `vibro-design plan` runs it
    motor = "ideal"        # "ramp": DC-motor spin-up/down; "dc": DC motor at steady voltage
    compensate = false     # ramp: phase-aligned spin-up / spin-down (control.compensate)
    speed_control = "none" # dc: "pi" runs the motors in closed loop (control.closed_loop)

Quantities are text with a unit or bare SI numbers. Every unknown key raises
:class:`~vibro_design.errors.InputError` naming its path (``segments[2].stpe``).

Frames. ``world``: a direction is the angle to the world x-axis, whatever the platform's
heading; the schedule converts it to the body frame with the heading the plan has reached
(open loop: the *planned* psi, not a measured one). ``body``: the angle to the body x-axis.
The paper's third segment, "25 µm at 1 mrad to the x-axis" after a 1 mrad rotation, is then
the body direction 0 deg in the world frame: a pure (D, F) command.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, ValidationError, field_validator, model_validator

from .. import fmt
from ..errors import InputError
from ..tomlfile import read_toml
from ..units import parse

FRAMES = ("world", "body")
MOTOR_MODELS = ("ideal", "ramp", "dc")
#: the longest translation and the largest rotation of one segment: far beyond any plan of
#: a micro-robot, small enough that the step counts stay integers [m], [rad]
MAX_DISTANCE = 10.0
MAX_ANGLE = 200.0 * math.pi


def _q(value, dimension: str, name: str) -> float:
    """A quantity (text with unit or bare SI number) -> SI float."""
    try:
        return parse(value, dimension, name)
    except InputError as exc:
        raise ValueError(str(exc)) from None


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Pose(_Model):
    """A pose in the world frame: x [m], y [m], psi [rad] (anticlockwise)."""

    x: float = 0.0
    y: float = 0.0
    psi: float = 0.0

    @field_validator("x", "y", mode="before")
    @classmethod
    def _len(cls, v, info):
        return _q(v, "length", info.field_name)

    @field_validator("psi", mode="before")
    @classmethod
    def _ang(cls, v, info):
        return _q(v, "angle", info.field_name)


class PlanSegment(_Model):
    """One plan segment: translate a distance along a direction, or rotate by an angle.

    Attributes
    ----------
    kind : {"translate", "rotate"}
    distance : float
        Translation distance [m] (> 0; translate only).
    direction : float
        Direction of the translation, angle to the x-axis of the plan's frame [rad].
    angle : float
        Rotation angle [rad], anticlockwise positive (rotate only).
    step : float or None
        Step size per motor revolution [m] or [rad]; or
    steps : int or None
        number of steps (exactly one of the two).
    """

    kind: Literal["translate", "rotate"]
    distance: float | None = None
    direction: float = 0.0
    angle: float | None = None
    step: float | None = None
    steps: int | None = None

    @field_validator("distance", mode="before")
    @classmethod
    def _dist(cls, v):
        return None if v is None else _q(v, "length", "distance")

    @field_validator("direction", mode="before")
    @classmethod
    def _dir(cls, v):
        return _q(v, "angle", "direction")

    @field_validator("angle", mode="before")
    @classmethod
    def _angle(cls, v):
        return None if v is None else _q(v, "angle", "angle")

    @model_validator(mode="before")
    @classmethod
    def _step(cls, data):
        # the dimension of step follows the kind: a length to translate, an angle to rotate
        if isinstance(data, dict) and data.get("kind") not in ("translate", "rotate"):
            return data  # the kind itself is wrong: let its own check name it
        if isinstance(data, dict) and data.get("step") is not None:
            dim = "angle" if data.get("kind") == "rotate" else "length"
            data = {**data, "step": _q(data["step"], dim, "step")}
        return data

    @model_validator(mode="after")
    def _check(self):
        if self.kind == "translate":
            if self.distance is None:
                raise ValueError("a translate segment needs distance")
            if self.angle is not None:
                raise ValueError("angle: not allowed in a translate segment (use direction)")
            if not 0 < self.distance <= MAX_DISTANCE:
                raise ValueError(
                    f"distance: must lie in (0, {MAX_DISTANCE:g}] m (got {self.distance:g} m)"
                )
            if not math.isfinite(self.direction):
                raise ValueError("direction: must be finite")
        else:
            if self.angle is None:
                raise ValueError("a rotate segment needs angle")
            if self.distance is not None:
                raise ValueError("distance: not allowed in a rotate segment")
            if self.angle == 0:
                raise ValueError("angle: must be non-zero")
            if not abs(self.angle) <= MAX_ANGLE:
                raise ValueError(
                    f"angle: must lie within ±{MAX_ANGLE:g} rad, 100 turns (got {self.angle:g} rad)"
                )
        if (self.step is None) == (self.steps is None):
            raise ValueError("give exactly one of step or steps")
        if self.steps is not None and self.steps < 1:
            raise ValueError(f"steps: must be >= 1 (got {self.steps})")
        if self.step is not None and not self.step > 0:
            raise ValueError(f"step: must be > 0 (got {self.step})")
        return self

    @property
    def amount(self) -> float:
        """Distance [m] or |angle| [rad]."""
        return self.distance if self.kind == "translate" else abs(self.angle)

    @property
    def nominal_step(self) -> float:
        """The requested step size [m] or [rad] (amount / steps when steps is given)."""
        return self.step if self.step is not None else self.amount / self.steps


class Simulation(_Model):
    """How the plan is simulated."""

    motor: Literal["ideal", "ramp", "dc"] = "ideal"
    compensate: bool = False
    speed_control: Literal["none", "pi"] = "none"


class PlanHeader(_Model):
    """Plan-wide settings."""

    name: str = ""
    frame: Literal["world", "body"] = "world"
    margin: float = 0.05
    delta_omega: float = 5.0 * 2.0 * math.pi / 60.0
    pause: float = 0.0
    start: Pose = Pose()

    @field_validator("delta_omega", mode="before")
    @classmethod
    def _dw(cls, v):
        return _q(v, "angular_speed", "delta_omega")

    @field_validator("pause", mode="before")
    @classmethod
    def _pause(cls, v):
        return _q(v, "time", "pause")

    @model_validator(mode="after")
    def _check(self):
        if not 0.0 <= self.margin < 1.0:
            raise ValueError(f"margin: must lie in [0, 1) (got {self.margin})")
        if not self.delta_omega > 0:
            raise ValueError("delta_omega: must be > 0")
        if not self.pause >= 0:
            raise ValueError("pause: must be >= 0")
        return self


class Plan(_Model):
    """A path plan: header, segments, simulation settings."""

    plan: PlanHeader = PlanHeader()
    segments: list[PlanSegment]
    simulation: Simulation = Simulation()

    @model_validator(mode="after")
    def _nonempty(self):
        if not self.segments:
            raise ValueError("segments: the plan needs at least one segment")
        return self


def _loc(loc) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part in ("translate", "rotate"):  # discriminator tags of Literal unions
            continue
        else:
            out += ("." if out else "") + str(part)
    return out


def _message(exc: ValidationError, source: str) -> str:
    err = exc.errors()[0]
    where = _loc(err["loc"])
    msg = err["msg"].removeprefix("Value error, ")
    if err["type"] == "extra_forbidden":
        msg = "unknown key"
    elif err["type"] == "missing":
        msg = "missing required key"
    return f"{source}: {where + ': ' if where else ''}{msg}"


def parse_plan(data: dict, source: str = "plan") -> Plan:
    """Validate a plan given as a dict (the parsed TOML).

    Raises
    ------
    InputError
        Naming the key path and the rule, e.g. ``plan.toml: segments[1].stpe: unknown key``.
    """
    try:
        return Plan.model_validate(data)
    except ValidationError as exc:
        raise InputError(_message(exc, source)) from None


def load_plan(path: str | Path) -> Plan:
    """Read and validate a plan file (TOML).

    Every message about the file starts with its name: ``example plan NAME`` for a shipped
    example, ``plan file PATH`` for any other (:func:`vibro_design.examples.file_label`).
    """
    from ..examples import file_label

    path = Path(path)
    source = file_label(path, "plan")
    return parse_plan(read_toml(path, source), source)


# ------------------------------------------------------------------------ schedule builder
SECTOR = math.pi / 3.0  #: the six body directions 0, 60, ..., 300 deg are pi/3 apart
_ANGLE_TOL = 1e-12  #: a direction within this of a basis direction is that direction [rad]


def basis_command(k: int) -> tuple[int, bool]:
    """Motor pattern of body direction 60 k deg: (direction 0/120/240, reverse).

    Even k: the paper's directions 0, 120, 240. Odd k: the reverse of the opposite one
    (60 = reversed 240, 180 = reversed 0, 300 = reversed 120).
    """
    k %= 6
    if k % 2 == 0:
        return 60 * k, False
    return (60 * k + 180) % 360, True


def decompose(phi_b: float, distance: float) -> list[tuple[int, float]]:
    """Split a body-frame displacement into the two adjacent basis directions.

    Parameters
    ----------
    phi_b : float
        Direction in the body frame [rad].
    distance : float
        Length of the displacement [m].

    Returns
    -------
    list of (k, c)
        Basis direction 60 k deg and its (non-negative) length c [m]; one entry when phi_b is
        a basis direction. The vector sum of c e_k equals the displacement exactly.
    """
    x = phi_b / SECTOR
    k = math.floor(x)
    frac = (x - k) * SECTOR
    if frac < _ANGLE_TOL:
        return [(k % 6, distance)]
    if SECTOR - frac < _ANGLE_TOL:
        return [((k + 1) % 6, distance)]
    s60 = math.sin(SECTOR)
    return [
        (k % 6, distance * math.sin(SECTOR - frac) / s60),
        ((k + 1) % 6, distance * math.sin(frac) / s60),
    ]


def _n_steps(amount: float, nominal: float, step_min: float) -> int:
    """Number of equal steps: the fewest with step <= nominal, but each >= step_min."""
    n = max(1, math.ceil(amount / nominal - 1e-9))
    if math.isfinite(step_min) and step_min > 0:
        n = max(1, min(n, math.floor(amount / step_min * (1 + 1e-12))))
    return n


def _never_at_rest(d, inv) -> str:
    """Why a step whose cycle is ``continuous`` cannot be planned open loop, and the largest
    step that can.

    In the continuous pattern the reverse slip runs into the next forward one: the platform
    never sticks. Its step per revolution is that of the steady cycle, which a command from
    rest reaches only after many revolutions (the first ones differ), and when the motors
    stop the platform slides on: ``steps`` x ``step`` is not where it comes to rest. An
    open-loop step has to end at rest, as the paper's forward-reverse cycle does.
    """
    from ..phases import solve
    from ..reduced import reduce
    from ..units import rpm
    from .inverse import last_stick

    lim = inv.limits
    mode = inv.mode
    what = (
        f"a {mode} step of {fmt.step(inv.target, mode)} needs {rpm(inv.omega):.1f} rpm, where "
        "the platform never comes to rest (the cycle is continuous: each reverse slip runs "
        "into the next forward slip), so the step does not end where the plan puts it; an "
        "open-loop step must end at rest (a stick in every cycle)"
    )
    if str(solve(reduce(d, mode), lim.omega_min).pattern[0]) != "forward-reverse":
        return what + ", which no step of this design does: give it more friction"
    w, top = last_stick(d, mode, lim.omega_min, inv.omega)
    show = lambda x, n: fmt.step(x, mode, n)  # noqa: E731
    n = fmt.digits_apart(show, inv.target, top)
    return f"{what}, which steps up to {show(top, n)} (at {rpm(w):.1f} rpm) do: take smaller steps"


def build_schedule(d, plan: Plan):
    """Turn a plan into a motor command schedule (open loop).

    Translations along a direction that is not one of the six body directions 0, 60, ...,
    300 deg are decomposed into the two adjacent ones (each with its own number of steps,
    sized by the segment's step; executed one after the other). The world direction of a
    ``frame = "world"`` plan is converted to the body frame with the planned heading. A
    component smaller than the design's resolution cannot be commanded: it is dropped, and
    the position error it leaves is reported in ``Schedule.residual`` and ``notes``. Each
    command runs its motors until its last step has ended at rest
    (:func:`.schedule.command_duration`), so that the planned pose is where the platform
    stays; a step whose cycle never comes to rest is refused.

    Parameters
    ----------
    d : Design
    plan : Plan

    Returns
    -------
    Schedule

    Raises
    ------
    InputError
        A step outside the achievable range (naming the segment and the range), or one
        whose cycle never comes to rest (:func:`_never_at_rest`).
    """
    import numpy as np

    from ..geometry import senses
    from .inverse import inverse, step_range
    from .schedule import Command, Schedule, command_duration, rotate

    h = plan.plan
    limits = {}
    cache = {}

    def lim(mode):
        if mode not in limits:
            limits[mode] = step_range(d, mode, h.margin, h.delta_omega)
        return limits[mode]

    def solution(i, mode, step):
        key = (mode, step)
        if key not in cache:
            try:
                inv = inverse(d, step, mode, h.margin, h.delta_omega, lim(mode))
            except InputError as exc:
                raise InputError(f"segments[{i}]: {exc}") from None
            if inv.pattern != "forward-reverse":
                raise InputError(f"segments[{i}]: {_never_at_rest(d, inv)}")
            cache[key] = inv
        return cache[key]

    start = (h.start.x, h.start.y, h.start.psi)
    pose = np.array(start, dtype=float)  # planned pose (what the commands add up to)
    target = np.array(start, dtype=float)  # the plan's pose
    commands, targets, notes = [], [], []
    t = 0.0
    for i, seg in enumerate(plan.segments):
        parts = []  # (mode, body_dir_deg, direction, reverse, steps, step, world displacement)
        mode = "rotation" if seg.kind == "rotate" else "translation"
        res = lim(mode).step_min
        if seg.nominal_step < res * (1 - 1e-9):
            show = lambda x, n, mode=mode: fmt.step(x, mode, n)  # noqa: E731
            n = fmt.digits_apart(show, seg.nominal_step, res)
            raise InputError(
                f"segments[{i}]: a step of {fmt.step(seg.nominal_step, mode, n)} is below the "
                f"design's resolution ({fmt.step(res, mode, n)}): use fewer, larger steps"
            )
        if seg.kind == "rotate":
            step_min = lim("rotation").step_min
            n = _n_steps(seg.amount, seg.nominal_step, step_min)
            reverse = seg.angle < 0
            step = seg.amount / n
            parts.append(("rotation", math.nan, 0, reverse, n, step, (0.0, 0.0, seg.angle)))
            target = target + np.array([0.0, 0.0, seg.angle])
        else:
            # the planned heading (rotations are planned exactly: pose psi == target psi)
            psi = pose[2]
            phi_w = seg.direction if h.frame == "world" else seg.direction + psi
            phi_b = phi_w - psi
            dist_world = seg.distance * np.array([math.cos(phi_w), math.sin(phi_w)])
            target = target + np.array([*dist_world, 0.0])
            comps = decompose(phi_b, seg.distance)
            if len(comps) > 1:
                notes.append(
                    f"segments[{i}]: body direction {math.degrees(phi_b) % 360:.6g} deg "
                    "decomposed into "
                    + " + ".join(f"{fmt.length(c, 6)} along {60 * k} deg" for k, c in comps)
                )
            step_min = lim("translation").step_min
            for k, c in comps:
                if c <= 1e-12 * seg.distance:
                    continue
                if c < step_min:
                    notes.append(
                        f"segments[{i}]: the {fmt.length(c)} component along body "
                        f"{60 * k} deg is below the resolution ({fmt.length(step_min)}) "
                        "and is dropped"
                    )
                    continue
                n = _n_steps(c, seg.nominal_step, step_min)
                direction, reverse = basis_command(k)
                dxy = rotate(c * np.array([math.cos(k * SECTOR), math.sin(k * SECTOR)]), pose[2])
                parts.append(("translation", 60.0 * k, direction, reverse, n, c / n, (*dxy, 0.0)))
        for mode, bdir, direction, reverse, n, step, disp in parts:
            inv = solution(i, mode, step)
            w = inv.omega
            dur = command_duration(n, w, inv.theta1, inv.theta3)  # the last step ended at rest
            pose = pose + np.array(disp)
            s = senses(mode, direction, reverse)
            commands.append(
                Command(
                    index=len(commands),
                    segment=i,
                    mode=mode,
                    body_direction_deg=bdir,
                    direction_deg=int(direction),
                    reverse=bool(reverse),
                    senses=tuple(int(v) for v in s),
                    omega=float(w),
                    steps=int(n),
                    step=float(step),
                    duration=float(dur),
                    t_start=float(t),
                    pause=float(h.pause),
                    displacement=tuple(float(v) for v in disp),
                    pose_end=tuple(float(v) for v in pose),
                    theta1=float(inv.theta1),
                    theta3=float(inv.theta3),
                )
            )
            t += dur + h.pause
        targets.append(tuple(float(v) for v in target))
    residual = tuple(float(p - q) for p, q in zip(pose, target))
    return Schedule(commands, start, targets, residual, notes, h.name)
