"""Study files (``studies/*.toml``): the schema, validated with pydantic.

A study file names what to compute and where to write it. Two kinds:

- ``kind = "front"``: the Pareto front of speed (maximise) against resolution (minimise) over
  a design space, by an epsilon-constraint sweep (:mod:`vibro_design.study.runner`); an
  optional ``[sweep]`` repeats the front for several values of one parameter.
- ``kind = "baseline"``: one design's operating range, step and velocity against omega
  (no optimiser).

Numbers are SI; strings may carry units (``"2mm"``, ``"5rpm"``, ``"0.5um"``). Unknown keys,
wrong types and empty design spaces are errors naming the key's path
(:func:`load_study` raises :class:`~vibro_design.errors.InputError`).
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from ..design import DESIGN_VARIABLES, PARAMETERS, coerce
from ..errors import InputError
from ..tomlfile import read_toml
from ..units import SI_UNIT, parse

#: design parameters other than the design variables that a space may fix
EXTRA_FIXED = ("I", "omega_motor_max", "g", "mass_model")
#: most solves a front study may ask for (anchors, epsilon points, refinements, per sweep
#: value): about a quarter of an hour on two cores at 0.2 s a solve
MAX_SOLVES = 5000
#: a dask scheduler address: optional scheme, host name, IPv4 or [IPv6], and a port
_ADDRESS = re.compile(
    r"^(?:(?:tcp|tls)://)?(?:[A-Za-z0-9](?:[A-Za-z0-9.-]{0,251}[A-Za-z0-9])?|\[[0-9A-Fa-f:.]+\])"
    r":(\d{1,5})$"
)


def check_address(address: str, name: str = "address") -> str:
    """A dask scheduler address ``[tcp://|tls://]host:port``; :class:`InputError` naming
    ``name`` otherwise."""
    a = str(address).strip()
    m = _ADDRESS.match(a)
    if not m or not 1 <= int(m.group(1)) <= 65535:
        raise InputError(
            f"{name} {address!r}: not a scheduler address (expected tcp://HOST:PORT, "
            "e.g. tcp://127.0.0.1:8786)",
            name,
        )
    return a


def _si(value: Any, dimension: str, name: str) -> float:
    """A number (SI) or a string with a unit, to SI; ValueError naming ``name`` otherwise."""
    if isinstance(value, bool):
        raise ValueError(f"{name}: expected a number or a quantity with a unit, got {value!r}")
    if not isinstance(value, int | float | str):
        raise ValueError(f"{name}: expected a number or a quantity with a unit, got {value!r}")
    try:
        return parse(value, dimension, name)
    except InputError as exc:
        raise ValueError(str(exc)) from None


def _variable_si(key: str, value: Any) -> float:
    if key not in DESIGN_VARIABLES:
        raise ValueError(f"unknown design variable {key!r} (known: {', '.join(DESIGN_VARIABLES)})")
    return _si(value, PARAMETERS[key][0], key)


def _fixed_value(key: str, value: Any) -> float | str | None:
    """A fixed value: a design variable, or one of the other design parameters (I,
    omega_motor_max, g, mass_model), to SI."""
    if key in DESIGN_VARIABLES:
        return _variable_si(key, value)
    if key not in EXTRA_FIXED:
        known = ", ".join((*DESIGN_VARIABLES, *EXTRA_FIXED))
        raise ValueError(f"unknown parameter {key!r} (known: {known})")
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise ValueError(f"{key}: expected a number or a quantity with a unit, got {value!r}")
    try:
        return coerce(key, value)
    except InputError as exc:
        raise ValueError(str(exc)) from None


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class StudyInfo(_Strict):
    """``[study]``: name, kind, output folder, seed."""

    name: str = Field(min_length=1, max_length=200)
    kind: Literal["front", "baseline"] = "front"
    description: str = ""
    output: str = Field(default="", description="results folder, relative to the current directory")
    seed: int = Field(default=0, ge=0, lt=2**32)

    @field_validator("name")
    @classmethod
    def _name(cls, v):
        # the default results folder is results/<name>: one plain folder name, one line
        if v.strip() in (".", "..") or any(c in v for c in "/\\") or not v.isprintable():
            raise ValueError(
                f"{v!r}: must be a plain folder name (no '/', '\\', control characters, "
                "'.' or '..')"
            )
        return v

    @field_validator("output")
    @classmethod
    def _output(cls, v):
        if not v.isprintable():
            raise ValueError(f"{v!r}: no control characters in a folder name")
        return v


class Space(_Strict):
    """``[space]``: the design space.

    ``base = "default"`` starts from the optimiser's default space
    (``studies/design_space.toml``); a path starts from another space file (relative to the
    study file); ``"paper"``: no base bounds, the paper's design for every fixed value.
    ``bounds``, when given, replaces the set of free variables: exactly these are free,
    ``[lower, upper]`` each; ``fixed`` fixes variables or sets the other design parameters
    (I, omega_motor_max, g, mass_model); it wins over ``bounds`` and the base. ``design``: a
    design file (relative to the study file) whose values the variables that are not free,
    and the other design parameters, take (below ``fixed``, above the base's fixed values).
    """

    base: str = "default"
    design: str | None = None
    bounds: dict[str, tuple[Any, Any]] | None = None
    fixed: dict[str, Any] = Field(default_factory=dict)

    @field_validator("bounds")
    @classmethod
    def _bounds_si(cls, v):
        if v is None:
            return None
        out = {}
        for key, (lo, hi) in v.items():
            lo_si, hi_si = _variable_si(key, lo), _variable_si(key, hi)
            if not (math.isfinite(lo_si) and math.isfinite(hi_si) and lo_si < hi_si):
                raise ValueError(f"{key}: the lower bound must be below the upper ({lo!r}, {hi!r})")
            out[key] = (lo_si, hi_si)
        if not out:
            raise ValueError("empty design space: give at least one free variable")
        return out

    @field_validator("fixed")
    @classmethod
    def _fixed_si(cls, v):
        return {key: _fixed_value(key, value) for key, value in v.items()}


class Objectives(_Strict):
    """``[objectives]``: speed is maximised, resolution minimised (the product's front)."""

    maximise: Literal["speed"] = "speed"
    minimise: Literal["resolution"] = "resolution"


class Reference(_Strict):
    """Hypervolume reference point: the worst speed and the worst resolution counted."""

    speed: float = 0.0  #: [m/s]
    resolution: float = 1e-6  #: [m]

    @field_validator("speed", mode="before")
    @classmethod
    def _speed(cls, v):
        return _si(v, "velocity", "speed")

    @field_validator("resolution", mode="before")
    @classmethod
    def _res(cls, v):
        r = _si(v, "length", "resolution")
        if not r > 0:
            raise ValueError("resolution: the reference resolution must be > 0")
        return r


class Front(_Strict):
    """``[front]``: how the front is computed.

    ``method = "epsilon"``: maximise speed subject to resolution <= epsilon for ``points``
    values of epsilon between the two anchors (minimum resolution, maximum speed), spaced
    ``log`` or ``linear`` in resolution; then ``refine`` rounds of ``refine_points`` points
    each, placed in the gaps of the front that lose the most hypervolume. ``hypervolume``:
    the area dominated by the front in the plane (log10 resolution, speed) (``log``) or
    (resolution, speed) (``linear``), up to the reference point.
    """

    method: Literal["epsilon"] = "epsilon"
    points: int = Field(default=15, ge=3, le=500)
    #: rounds of refinement after the grid, each adding ``refine_points`` points in the gaps
    #: of the front that lose the most hypervolume (see runner.refine_gaps)
    refine: int = Field(default=0, ge=0, le=100)
    refine_points: int = Field(default=2, ge=1, le=100)
    spacing: Literal["log", "linear"] = "log"
    hypervolume: Literal["log", "linear"] = "log"
    reference: Reference = Field(default_factory=Reference)


class Model(_Strict):
    """``[model]``: the definitions of speed and resolution."""

    delta_omega: float = Field(default=5.0 * 2.0 * math.pi / 60.0)
    margin: float = 0.05

    @field_validator("delta_omega", mode="before")
    @classmethod
    def _dw(cls, v):
        w = _si(v, "angular_speed", "delta_omega")
        if not w > 0:
            raise ValueError("delta_omega: must be > 0")
        return w

    @field_validator("margin")
    @classmethod
    def _margin(cls, v):
        if not 0.0 <= v < 1.0:
            raise ValueError("margin: must lie in [0, 1)")
        return v


class Solver(_Strict):
    """``[solver]``: options passed to :func:`vibro_design.optimise.optimise`.

    ``multistart``: starts of the two anchors (the box centre, then seeded random points);
    ``multistart_warm``: starts of each epsilon point (its warm start first, then the box
    centre, then seeded random points).
    """

    multistart: int = Field(default=4, ge=1, le=256)  #: starts of the two anchors
    #: starts of each epsilon point: its warm start, then the box centre, then random points
    multistart_warm: int = Field(default=2, ge=1, le=256)
    size_rule: Literal["side", "area", "both"] | None = None


class Executor(_Strict):
    """``[executor]``: where the points run (the CLI's ``--executor``/``--workers`` win)."""

    kind: Literal["serial", "processes", "dask"] = "serial"
    workers: int = Field(default=2, ge=1, le=1024)
    #: a dask scheduler address; empty: a LocalCluster. A study file cannot choose a remote
    #: scheduler on its own (it would receive pickled tasks and send back pickled results):
    #: the address is used only when the user confirms it (see executors.choose_address)
    address: str = Field(default="", description="dask scheduler address; empty: LocalCluster")

    @field_validator("address")
    @classmethod
    def _address(cls, v):
        if not v.strip():
            return ""
        try:
            return check_address(v)
        except InputError as exc:
            raise ValueError(str(exc).removeprefix("address ")) from None


class Sweep(_Strict):
    """``[sweep]``: repeat the front with ``parameter`` fixed at each of ``values``."""

    parameter: str
    values: list[Any] = Field(min_length=1)

    @field_validator("values")
    @classmethod
    def _once(cls, v, info):
        """Each value once: one front per value (a value given twice is solved twice)."""
        try:
            vals = [_variable_si(info.data["parameter"], x) for x in v]
        except (KeyError, ValueError):  # said by _si_values, naming the parameter
            return v
        for j, x in enumerate(vals):
            i = next(i for i, w in enumerate(vals) if math.isclose(x, w, rel_tol=1e-12))
            if i < j:
                a, b = v[i], v[j]
                same = f"{b!r} given twice" if a == b else f"{a!r} and {b!r} are the same value"
                raise ValueError(f"{same} (one front per value: give each once)")
        return v

    @model_validator(mode="after")
    def _si_values(self):
        vals = [_variable_si(self.parameter, v) for v in self.values]
        object.__setattr__(self, "values", vals)
        return self


class Baseline(_Strict):
    """``[baseline]``: one design, step and velocity against omega."""

    design: str = "paper"  #: ``"paper"`` or a design file (relative to the study file)
    omega_min: float | None = None  #: [rad/s]; default 0.9 omega_sl_min
    omega_max: float | None = None  #: [rad/s]; default 1.05 x the first limit
    points: int = Field(default=301, ge=3, le=100_000)

    @field_validator("omega_min", "omega_max", mode="before")
    @classmethod
    def _w(cls, v, info):
        return None if v is None else _si(v, "angular_speed", info.field_name)


class Study(_Strict):
    """A whole study file."""

    study: StudyInfo
    space: Space = Field(default_factory=Space)
    objectives: Objectives = Field(default_factory=Objectives)
    front: Front = Field(default_factory=Front)
    model: Model = Field(default_factory=Model)
    solver: Solver = Field(default_factory=Solver)
    executor: Executor = Field(default_factory=Executor)
    sweep: Sweep | None = None
    baseline: Baseline | None = None
    #: multi-mode and robust fronts: the tables of a space file (README, "Multi-mode and
    #: robust design"), over the base space's own
    requirements: dict[str, Any] | None = None
    uncertainty: dict[str, Any] | None = None

    @field_validator("requirements")
    @classmethod
    def _requirements(cls, v):
        from ..optimise.space import parse_requirements

        v = _robust_table(parse_requirements, v, "requirements")
        if v is not None and isinstance(v.get("require"), str):
            # ``require = "rotation"`` is ``require = ["rotation"]``: one form for every
            # reader of the parsed study (the runner, the figure, study.json)
            v = {**v, "require": [v["require"]]}
        return v

    @field_validator("uncertainty")
    @classmethod
    def _uncertainty(cls, v):
        from ..optimise.space import parse_uncertainty

        return _robust_table(parse_uncertainty, v, "uncertainty")

    @model_validator(mode="after")
    def _kind(self):
        if self.study.kind == "baseline" and self.sweep is not None:
            raise ValueError("sweep: only for kind = 'front'")
        if self.study.kind == "front" and self.baseline is not None:
            raise ValueError("baseline: only for kind = 'baseline'")
        if self.sweep is not None and self.sweep.parameter in self.space.fixed:
            p = self.sweep.parameter
            raise ValueError(
                f"sweep.parameter {p!r}: also fixed by space.fixed.{p} (each sweep value "
                "would replace it); give one of the two"
            )
        n = solves_total(self)
        if n > MAX_SOLVES:
            raise ValueError(
                f"front: {n} solves (2 anchors + points - 1 + refine x refine_points, per sweep "
                f"value): at most {MAX_SOLVES} in one study"
            )
        return self


def _robust_table(parse, v, name: str):
    """Validate a [requirements] / [uncertainty] table (kept as given; the space parses it)."""
    if v is None:
        return None
    try:
        parse(v, name)
    except InputError as exc:
        raise ValueError(str(exc).removeprefix(f"{name}.").removeprefix(f"{name}: ")) from None
    return v


def solves_total(study: Study) -> int:
    """Number of solves of a front study at most (anchors, epsilon points, refinements, every
    sweep value); 0 for a baseline study."""
    if study.study.kind != "front":
        return 0
    groups = len(study.sweep.values) if study.sweep else 1
    f = study.front
    return groups * (2 + f.points - 1 + f.refine * f.refine_points)


def _where(loc: tuple) -> str:
    return ".".join(str(p) for p in loc if not (isinstance(p, str) and p.startswith("function-")))


def format_error(path: str | Path, exc: ValidationError) -> str:
    """One line naming the file, each failing key's path and the rule."""
    parts = []
    for err in exc.errors():
        loc = _where(tuple(p for p in err["loc"] if p not in ("tuple[any,any]",)))
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            msg = "unknown key"
        parts.append(f"{loc}: {msg}" if loc else msg)
    from ..examples import file_label

    return f"{file_label(path)}: " + "; ".join(parts)


def load_study(path: str | Path) -> Study:
    """Read and validate a study file; :class:`InputError` naming the key's path otherwise."""
    p = Path(path)
    from ..examples import file_label

    data = read_toml(p, file_label(path))
    other = {"plan": ("a path plan", "plan"), "bounds": ("a design space", "optimise --space")}
    kind = next((k for k in other if k in data), None) if "study" not in data else None
    if kind is not None:  # another kind of file: what runs it
        what, run = other[kind]
        raise InputError(f"{file_label(path)}: {what} (its [{kind}] table), not a study: run it "
                         f"with `vibro-design {run} {path}`")  # fmt: skip
    try:
        return Study.model_validate(data)
    except ValidationError as exc:
        raise InputError(format_error(path, exc)) from None


def column(var: str) -> str:
    """Column name of a design variable with its SI unit suffix (``r_m``, ``M_kg``, ``mu``)."""
    unit = SI_UNIT.get(PARAMETERS[var][0], "")
    return f"{var}_{unit}" if unit and unit not in ("-", "1") else var
