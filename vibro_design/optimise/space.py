"""Design spaces: which of r, m, M, l, h_o, a, mu are free (within bounds) and which fixed.

A design-space file (TOML) has a ``[bounds]`` table (``name = [lo, hi]``, units allowed), a
``[fixed]`` table (``name = value``: design variables held fixed and the other design
parameters, omega_motor_max, g, mass_model, I) and a ``[constraints]`` table (the size rule and
the motor's dimensions). A design variable named in neither table is fixed at the paper
preset's value (Table 2, r = 2 mm, a = 0.078). ``studies/design_space.toml`` is the default
space; a copy ships as package data.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from ..design import DESIGN_VARIABLES, PARAMETERS, Design, coerce, paper_design
from ..errors import InputError
from ..tomlfile import read_toml
from ..units import parse

MOTOR_DIAMETER = 4.0e-3  #: SE-S4E, Table 1 [m]
MOTOR_LENGTH = 14.4e-3  #: SE-S4E, Table 1 [m]

SIZE_RULES = ("side", "area", "both")
#: The default size rule. The paper asks for a side of at most 5 cm (Sec. IV.4, the workspace
#: limit on H) and, earlier, for "less than 5 cm^2" (Sec. III); its own Table 2 design has
#: l = 5 cm, an area of 10.8 cm^2, so it meets the first and breaks the second. The side rule
#: is the one the paper's design satisfies, so it is the default; "area" and "both" are options.
DEFAULT_SIZE_RULE = "side"

#: constraint settings -> (dimension, default [SI], description)
CONSTRAINTS: dict[str, tuple[str, float | str, str]] = {
    "size_rule": ("choice", DEFAULT_SIZE_RULE, "side: l <= max_side; area: base area <= max_area"),
    "max_side": ("length", 0.05, "largest side of the base (Sec. IV.4: 5 cm)"),
    "max_area": ("area", 5e-4, "largest base area (Sec. III: 5 cm^2)"),
    "motor_length": ("length", MOTOR_LENGTH, "motor length (Table 1: 14.4 mm)"),
    "motor_diameter": ("length", MOTOR_DIAMETER, "motor diameter (Table 1: 4 mm)"),
    "base_clearance": (
        "length",
        1e-3,
        "height of the base plate's top above the ground (supports + plate): "
        "h_o >= motor radius + base_clearance",
    ),
    "ground_clearance": (
        "length",
        0.0,
        "the imbalance mass clears the ground: h_o >= r + ground_clearance",
    ),
}

_EXTRA_FIXED = ("I", "omega_motor_max", "g", "mass_model")

MODES = ("translation", "rotation")
#: the metric limits of a mode: name -> (metric, dimension in translation, in rotation)
_LIMIT_KEYS = {
    f"{kind}_{mode}_{metric}": (mode, f"{kind}_{metric}", dims[mode == "rotation"])
    for mode in MODES
    for kind, metric, dims in (
        ("min", "speed", ("velocity", "angular_speed")),
        ("max", "resolution", ("length", "angle")),
    )
}


def parse_requirements(table: dict, where: str) -> dict:
    """The ``[requirements]`` table of a space or study file: ``require`` (a mode or a list
    of modes that must have an operating range) and the limits ``min_rotation_speed``,
    ``max_rotation_resolution``, ``min_translation_speed``, ``max_translation_resolution``
    (units allowed). Returns {"require": tuple, "limits": {mode: {"min_speed": ..,
    "max_resolution": ..}}} [SI]."""
    require = table.get("require", [])
    if isinstance(require, str):
        require = [require]
    if not isinstance(require, list) or any(m not in MODES for m in require):
        raise InputError(f"{where}.require: a mode or a list of modes ({', '.join(MODES)})")
    limits: dict = {}
    for key, v in table.items():
        if key == "require":
            continue
        if key not in _LIMIT_KEYS:
            known = ", ".join(["require", *_LIMIT_KEYS])
            raise InputError(f"{where}.{key}: unknown (known: {known})")
        mode, name, dim = _LIMIT_KEYS[key]
        if isinstance(v, bool) or not isinstance(v, int | float | str):
            raise InputError(f"{where}.{key}: {v!r} is not a quantity")
        x = parse(v, dim, f"{where}.{key}")
        if not (math.isfinite(x) and x > 0):
            raise InputError(f"{where}.{key}: must be > 0 (got {v!r})")
        limits.setdefault(mode, {})[name] = x
    return {"require": tuple(dict.fromkeys(require)), "limits": limits}


def parse_uncertainty(table: dict, where: str):
    """The ``[uncertainty]`` table of a space or study file: ``NAME = "TOL"`` per uncertain
    parameter (``mu = "20%"``, ``M = "2g"``) and ``speed_error`` (``"2%"``, ``"30rpm"``);
    an :class:`~vibro_design.robust.uncertainty.Uncertainty` (None when empty)."""
    from ..robust.uncertainty import Uncertainty

    items = [f"{k}={v}" for k, v in table.items() if k != "speed_error"]
    se = table.get("speed_error")
    try:
        unc = Uncertainty.parse(items, None if se is None else str(se))
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None
    return None if unc.empty else unc


def default_space_path() -> Path:
    """The shipped default design space (package data)."""
    return Path(__file__).resolve().parent.parent / "data" / "design_space.toml"


@dataclass(frozen=True)
class DesignSpace:
    """Bounds of the free design variables and values of the fixed ones (SI).

    Attributes
    ----------
    bounds : dict
        name -> (lo, hi) for the free variables among r, m, M, l, h_o, a, mu [SI].
    fixed : dict
        name -> value for the fixed design variables (every one not in ``bounds``) and the
        other design parameters (I, omega_motor_max, g, mass_model) [SI].
    constraints : dict
        Size rule and motor dimensions (see :data:`CONSTRAINTS`), SI.
    name : str
        The space's name (a file's ``name``, else its stem).
    changes : tuple of dict
        What the command line changed in the named space (see :meth:`replace`); results
        name the space by :attr:`label`.
    """

    bounds: dict[str, tuple[float, float]]
    fixed: dict[str, float | str] = field(default_factory=dict)
    constraints: dict[str, float | str] = field(default_factory=dict)
    name: str = ""
    #: {"require": modes, "limits": {mode: {"min_speed", "max_resolution"}}} (SI)
    requirements: dict = field(default_factory=dict)
    #: robust design: the tolerances (an Uncertainty) or None
    uncertainty: object = None
    #: what was changed in the named space (the command line's --bound, --set and --design),
    #: in order: each ``{"name": variable, "bounds": [lo, hi]}`` (freed) or ``{"name": ..,
    #: "value": ..}`` (fixed) [SI], with ``"source"``, the option that changed it
    changes: tuple = ()

    def __post_init__(self) -> None:
        bounds = {k: (float(v[0]), float(v[1])) for k, v in self.bounds.items()}
        fixed = dict(self.fixed)
        for k in bounds:
            if k not in DESIGN_VARIABLES:
                raise InputError(
                    f"bounds.{k}: not a design variable (free variables: "
                    f"{', '.join(DESIGN_VARIABLES)})"
                )
            fixed.pop(k, None)
        for k in fixed:
            if k not in DESIGN_VARIABLES and k not in _EXTRA_FIXED:
                raise InputError(f"fixed.{k}: unknown parameter (known: {', '.join(PARAMETERS)})")
        preset = paper_design()
        for k in DESIGN_VARIABLES:
            if k not in bounds and k not in fixed:
                fixed[k] = getattr(preset, k)
        for k, (lo, hi) in bounds.items():
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise InputError(f"bounds.{k}: must be finite (got [{lo}, {hi}])")
            if lo > hi:
                raise InputError(f"bounds.{k}: lower bound {lo} exceeds upper bound {hi}")
            if k == "a":
                if lo < 0 or hi > 1.0 / 3.0 + 1e-12:
                    raise InputError(f"bounds.a: must lie within [0, 1/3] (got [{lo}, {hi}])")
            elif lo <= 0:
                raise InputError(f"bounds.{k}: must be positive (got [{lo}, {hi}])")
        cons = {k: v[1] for k, v in CONSTRAINTS.items()}
        for k, v in self.constraints.items():
            if k not in CONSTRAINTS:
                raise InputError(f"constraints.{k}: unknown (known: {', '.join(CONSTRAINTS)})")
            cons[k] = v
        if cons["size_rule"] not in SIZE_RULES:
            raise InputError(
                f"constraints.size_rule: must be one of {', '.join(SIZE_RULES)} "
                f"(got {cons['size_rule']!r})"
            )
        for k, v in cons.items():
            if k == "size_rule":
                continue
            ok = isinstance(v, int | float) and math.isfinite(v) and v >= 0
            if not ok or (v == 0 and k not in ("base_clearance", "ground_clearance")):
                raise InputError(f"constraints.{k}: must be a positive number (got {v!r})")
        object.__setattr__(self, "bounds", bounds)
        object.__setattr__(self, "fixed", fixed)
        object.__setattr__(self, "constraints", cons)
        # validates the fixed values (and a mid-box point) as a design
        self.design(self.centre())

    # ------------------------------------------------------------------------ constructors
    @classmethod
    def default(cls) -> DesignSpace:
        """The default design space (studies/design_space.toml, shipped as package data)."""
        return cls.from_toml(default_space_path())

    @classmethod
    def from_toml(cls, path: str | Path) -> DesignSpace:
        """Read a design-space file; :class:`InputError` names the key on bad content."""
        p = Path(path)
        data = read_toml(p, f"space file {path}")
        try:
            space = cls.from_dict(data, name=p.stem)
        except InputError as exc:
            raise InputError(f"space file {path}: {exc}") from None
        if space.uncertainty is None:
            return space
        # a box that leaves a parameter's domain is found later (at the space's corners):
        # its message names this file's table, not a command-line option
        unc = replace(space.uncertainty, source=f"space file {path}: uncertainty")
        return replace(space, uncertainty=unc)

    @classmethod
    def from_dict(cls, data: dict, name: str = "") -> DesignSpace:
        """Build a space from the tables of a design-space file (units allowed)."""
        tables = ("bounds", "fixed", "constraints", "requirements", "uncertainty")
        for key in data:
            if key not in (*tables, "name", "description"):
                raise InputError(f"{key}: unknown table (known: {', '.join(tables)}, name)")
        bounds = {}
        for k, v in _table(data, "bounds").items():
            if not (isinstance(v, list) and len(v) == 2):
                raise InputError(f"bounds.{k}: expected [lo, hi] (got {v!r})")
            if k not in DESIGN_VARIABLES:
                raise InputError(
                    f"bounds.{k}: not a design variable (free variables: "
                    f"{', '.join(DESIGN_VARIABLES)})"
                )
            bounds[k] = (_value(k, v[0], "bounds"), _value(k, v[1], "bounds"))
        fixed = {k: _value(k, v, "fixed") for k, v in _table(data, "fixed").items()}
        both = sorted(set(bounds) & set(fixed))
        if both:
            raise InputError(f"{both[0]}: both free ([bounds]) and fixed ([fixed])")
        cons = {}
        for k, v in _table(data, "constraints").items():
            if k not in CONSTRAINTS:
                raise InputError(f"constraints.{k}: unknown (known: {', '.join(CONSTRAINTS)})")
            dim = CONSTRAINTS[k][0]
            if dim == "choice":
                cons[k] = str(v)
            elif isinstance(v, bool) or not isinstance(v, int | float | str):
                raise InputError(f"constraints.{k}: {v!r} is not a quantity")
            else:
                cons[k] = parse(v, dim, f"constraints.{k}")
        req = parse_requirements(_table(data, "requirements"), "requirements")
        unc = parse_uncertainty(_table(data, "uncertainty"), "uncertainty")
        if not req["require"] and not req["limits"]:
            req = {}
        return cls(bounds, fixed, cons, str(data.get("name", name)), req, unc)

    @classmethod
    def from_data(cls, data: dict) -> DesignSpace:
        """The space of :meth:`as_dict`'s data (SI; e.g. a study task's)."""
        from ..robust.uncertainty import Uncertainty

        req = data.get("requirements") or {}
        if req:
            req = {"require": tuple(req.get("require", ())), "limits": req.get("limits", {})}
        unc = data.get("uncertainty")
        return cls(
            {k: tuple(v) for k, v in data["bounds"].items()},
            dict(data.get("fixed", {})),
            dict(data.get("constraints", {})),
            data.get("name", ""),
            req,
            Uncertainty.from_dict(unc) if unc else None,
            tuple(dict(c) for c in data.get("changes") or ()),
        )

    # ------------------------------------------------------------------------ operations
    def replace(
        self, bounds=None, fixed=None, constraints=None, name=None, source=None
    ) -> DesignSpace:
        """A copy with some variables freed (``bounds``) or fixed (``fixed``), merged in.

        A name in ``bounds`` becomes free within the given bounds; a name in ``fixed`` becomes
        fixed at the given value; the others keep their status. With ``source`` (the option
        that asks for it, e.g. ``"--set mu=0.5"``, or a dict: name -> its option) each actual
        change of ``bounds`` and ``fixed`` is recorded in :attr:`changes`, so that
        :attr:`label` says it.
        """
        b = {k: v for k, v in self.bounds.items() if k not in (fixed or {})}
        b.update(bounds or {})
        f = {k: v for k, v in self.fixed.items() if k not in (bounds or {})}
        f.update(fixed or {})
        c = {**self.constraints, **(constraints or {})}
        changes = list(self.changes)
        if source is not None:
            new = self._changes(bounds or {}, fixed or {}, source)
            names = {c["name"] for c in new}  # a variable changed again: its last change
            changes = [c for c in changes if c["name"] not in names] + new
        return replace(
            self,
            bounds=b,
            fixed=f,
            constraints=c,
            name=self.name if name is None else name,
            changes=tuple(changes),
        )

    def _changes(self, bounds: dict, fixed: dict, source) -> list[dict]:
        """The records of freeing ``bounds`` and fixing ``fixed``, where they change the
        space (a variable fixed at the value it already has, to the last digits a file's
        number keeps, is no change); ``source``: the option (str) or name -> option."""

        def src(k: str) -> str:
            return str(source.get(k, "")) if isinstance(source, dict) else str(source)

        def same(a, b) -> bool:
            if isinstance(a, int | float) and isinstance(b, int | float):
                return math.isclose(a, b, rel_tol=1e-12, abs_tol=0.0)
            return a == b

        out = []
        for k, (lo, hi) in bounds.items():
            if self.bounds.get(k) != (float(lo), float(hi)):
                out.append({"name": k, "bounds": [float(lo), float(hi)], "source": src(k)})
        now = self.design(self.centre())
        for k, v in fixed.items():
            if k in self.bounds or not same(getattr(now, k, None), v):
                out.append({"name": k, "value": v, "source": src(k)})
        return out

    def centre(self) -> dict[str, float]:
        """A mid-box point of the free variables (geometric mid-point; half the upper bound
        where the lower one is 0) [SI]: the point the space's fixed values are validated
        at, and the base of a ``--set``."""
        return {
            k: math.sqrt(lo * hi) if lo > 0 else 0.5 * hi for k, (lo, hi) in self.bounds.items()
        }

    @property
    def label(self) -> str:
        """The space as results name it: its name and what was changed in it, in display
        units ("default with mu in [0.1, 0.8]", "default with mu = 0.5 and M = 30 g");
        "a custom space" (with its changes) when it has no name."""
        from .. import fmt

        base = self.name or "a custom space"
        words = []
        for c in self.changes:
            k = c["name"]
            if "bounds" in c:
                lo, hi = c["bounds"]
                words.append(f"{k} in [{fmt.param(k, lo)}, {fmt.param(k, hi)}]")
            else:
                v = c["value"]
                words.append(f"{k} = {'default' if v is None else fmt.param(k, v)}")
        if not words:
            return base
        text = words[0] if len(words) == 1 else f"{', '.join(words[:-1])} and {words[-1]}"
        return f"{base} with {text}"

    @property
    def free(self) -> tuple[str, ...]:
        """Free variables, in the order of DESIGN_VARIABLES."""
        return tuple(k for k in DESIGN_VARIABLES if k in self.bounds)

    def design(self, values: dict[str, float] | None = None, name: str = "") -> Design:
        """The design at given values of the free variables (others fixed)."""
        params = dict(self.fixed)
        params.update(values or {})
        return Design(**params, name=name)

    def contains(self, d: Design, rtol: float = 1e-9) -> bool:
        """True when a design's free variables lie within the bounds."""
        for k, (lo, hi) in self.bounds.items():
            v = getattr(d, k)
            tol = rtol * max(abs(lo), abs(hi))
            if not lo - tol <= v <= hi + tol:
                return False
        return True

    def as_dict(self) -> dict:
        """Plain data (SI) for JSON and reports."""
        out = {
            "name": self.name,
            "bounds": {k: list(v) for k, v in self.bounds.items()},
            "fixed": dict(self.fixed),
            "constraints": dict(self.constraints),
        }
        if self.requirements:
            out["requirements"] = {
                "require": list(self.requirements.get("require", ())),
                "limits": self.requirements.get("limits", {}),
            }
        if self.uncertainty is not None:
            out["uncertainty"] = self.uncertainty.describe()
        if self.changes:
            out["changes"] = [dict(c) for c in self.changes]
        return out


def _table(data: dict, key: str) -> dict:
    t = data.get(key, {})
    if not isinstance(t, dict):
        raise InputError(f"[{key}] must be a table")
    return t


def _value(key: str, value, table: str):
    try:
        return coerce(key, value)
    except InputError as exc:
        raise InputError(f"{table}.{key}: {exc}") from None
