"""Design parameters of the platform, presets, design files and validation.

The symbols are the paper's: r, m, M, l, h_o, a, mu (Table 2) and I (never given in the paper).
SI units inside: [m], [kg], [kg m^2], [rad/s].
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

from . import kernel
from .errors import InputError
from .units import SI_UNIT, parse

#: parameter -> (dimension, description)
PARAMETERS: dict[str, tuple[str, str]] = {
    "r": ("length", "eccentric radius of the imbalance mass"),
    "m": ("mass", "imbalance (eccentric) mass of one motor"),
    "M": ("mass", "platform mass (base with motor bodies)"),
    "l": ("length", "side of the equilateral base"),
    "h_o": ("length", "height of the motor axes above the ground"),
    "a": ("dimensionless", "motor offset ratio: d2 = a H, in [0, 1/3]"),
    "mu": ("dimensionless", "Coulomb friction coefficient at the supports"),
    "I": ("inertia", "yaw inertia of the platform about its centre (default M l^2 / 12)"),
    "omega_motor_max": ("angular_speed", "the motor's speed limit"),
    "g": ("acceleration", "acceleration of gravity"),
    "mass_model": ("choice", "which mass accelerates: 'paper' (M, I) or 'rigid' (M+3m)"),
}

MASS_MODELS = ("paper", "rigid")
DESIGN_VARIABLES = ("r", "m", "M", "l", "h_o", "a", "mu")
#: the parameters a tolerance may name (:mod:`vibro_design.robust.uncertainty`)
UNCERTAIN = (*DESIGN_VARIABLES, "I")


@dataclass(frozen=True)
class Design:
    """One platform design.

    Parameters
    ----------
    r : float
        Eccentric radius of the imbalance mass [m].
    m : float
        Imbalance mass of one motor [kg].
    M : float
        Platform mass, base with the motor bodies [kg]. The normal load is (M + 3m) g.
    l : float
        Side of the equilateral triangular base [m]; its height is H = sqrt(3)/2 l.
    h_o : float
        Height of the motor axes above the ground [m].
    a : float
        Motor offset ratio [-]: the motor tips lie at d2 = a H from the centre along the
        direction of translation (see :mod:`vibro_design.geometry`); a in [0, 1/3].
    mu : float
        Coulomb friction coefficient at the three supports [-].
    I : float or None
        Yaw inertia of the platform about its centre [kg m^2]; ``None`` takes a uniform
        triangular plate, M l^2 / 12.
    omega_motor_max : float
        The motor's speed limit [rad/s] (Table 1: 9000 rpm rated).
    g : float
        Acceleration of gravity [m/s^2].
    mass_model : {"paper", "rigid"}
        ``"paper"``: the base accelerates with mass M and inertia I, as eq. (4) is printed;
        ``"rigid"``: the three imbalance masses ride with the base, M + 3m and I + 3 m d^2.
    """

    r: float
    m: float
    M: float
    l: float
    h_o: float
    a: float
    mu: float
    I: float | None = None
    omega_motor_max: float = 9000.0 * 2.0 * math.pi / 60.0
    g: float = 9.81
    mass_model: str = "paper"
    name: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        validate(self)

    # ----------------------------------------------------------------- derived quantities
    @property
    def H(self) -> float:
        """Height of the triangular base [m]."""
        return kernel.height(self.l)

    @property
    def W(self) -> float:
        """Static normal load (M + 3m) g [N]."""
        return kernel.static_load(self.M, self.m, self.g)

    @property
    def d2(self) -> float:
        """Offset of the motor tips along the translation axis, d2 = a H [m]."""
        return kernel.tip_radius(self.a, self.l) / 2.0

    @property
    def d1(self) -> float:
        """Lateral offset of the motor tips, d1 = sqrt(3) d2 [m] (adopted geometry)."""
        return kernel.SQRT3 * self.d2

    @property
    def rho(self) -> float:
        """Distance of each motor tip from the centre, 2 a H [m]."""
        return kernel.tip_radius(self.a, self.l)

    @property
    def inertia(self) -> float:
        """Yaw inertia of the base about its centre [kg m^2] (I, or M l^2/12)."""
        return self.I if self.I is not None else kernel.plate_inertia(self.M, self.l)

    @property
    def rigid(self) -> float:
        """1.0 when the imbalance masses ride with the base (``mass_model = "rigid"``)."""
        return 1.0 if self.mass_model == "rigid" else 0.0

    @property
    def mass_eff(self) -> float:
        """Mass that accelerates in translation [kg]."""
        return kernel.accelerated_mass(self.M, self.m, self.rigid)

    @property
    def inertia_eff(self) -> float:
        """Yaw inertia that accelerates in rotation [kg m^2]."""
        return kernel.accelerated_inertia(self.inertia, self.m, self.a, self.l, self.rigid)

    @property
    def area(self) -> float:
        """Area of the base [m^2]."""
        return kernel.area(self.l)

    # ----------------------------------------------------------------------- conversions
    def replace(self, **changes) -> Design:
        """A copy with some parameters changed (validated).

        A named design whose parameters change loses its name (a modified preset is no longer
        the preset) unless a new ``name`` is given.
        """
        if "name" not in changes and any(getattr(self, k) != v for k, v in changes.items()):
            changes["name"] = ""
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict:
        """Parameters in SI, with I resolved."""
        d = {k: getattr(self, k) for k in PARAMETERS}
        d["I"] = self.inertia
        return d

    def to_dict(self) -> dict:
        """Plain data (SI, JSON-ready) that :meth:`from_dict` reads back: the seven design
        variables, I (``None``: the plate default M l^2/12), omega_motor_max, g, mass_model
        and the name."""
        out = {k: getattr(self, k) for k in PARAMETERS}
        out["name"] = self.name
        return out

    @classmethod
    def from_dict(cls, data: dict) -> Design:
        """A design from :meth:`to_dict`'s data (numbers SI or strings with units); a key left
        out takes the paper preset's value."""
        if not isinstance(data, dict):
            raise InputError(f"design: expected a table of parameters (got {data!r})")
        changes = {}
        for key, value in data.items():
            if key == "name":
                changes["name"] = "" if value is None else str(value)
            elif value is None and key == "I":
                changes["I"] = None
            else:
                changes[key] = coerce(key, value)
        return paper_design().replace(**{"name": "", **changes})

    def to_toml(self) -> str:
        """Design file text that :func:`load` reads back (SI numbers)."""
        lines = ["# vibro-design design file (SI units)", "[design]"]
        if self.name:  # once: the provenance lines above name it too
            lines.append(f"name = {_toml_string(self.name)}")
        for key in PARAMETERS:
            value = getattr(self, key)
            if value is None:
                continue
            if isinstance(value, str):
                lines.append(f'{key} = "{value}"')
            else:
                lines.append(f"{key} = {float(value)!r}  # [{SI_UNIT.get(PARAMETERS[key][0], '')}]")
        return "\n".join(lines) + "\n"


#: the domain of each parameter [SI]: far wider than any vibration-motor platform, narrow
#: enough that the model's arithmetic holds (no overflow of omega^4 terms, no underflow)
DOMAIN: dict[str, tuple[float, float, str]] = {
    "r": (1e-6, 1.0, "m"),
    "m": (1e-9, 100.0, "kg"),
    "M": (1e-6, 1000.0, "kg"),
    "l": (1e-4, 10.0, "m"),
    "h_o": (1e-6, 10.0, "m"),
    "g": (1e-12, 1000.0, "m/s^2"),
    "mu": (1e-12, 100.0, ""),
    "I": (1e-15, 1e3, "kg*m^2"),
    "omega_motor_max": (1e-3, 1e6, "rad/s"),
}


def _in_domain(key: str, v) -> None:
    lo, hi, unit = DOMAIN[key]
    u = f" {unit}" if unit else ""
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise InputError(f"{key}: must be a finite number{f' [{unit}]' if unit else ''} "
                         f"(got {v!r})", key)  # fmt: skip
    if key == "mu" and v <= 0:
        raise InputError(f"mu: the friction coefficient must be > 0 (got {v:g})", "mu")
    if v <= 0:
        raise InputError(f"{key}: must be a positive number [{unit}] (got {v:g})", key)
    # the domain is a sanity range, not physics: a value a round-off (1e-12) past an edge,
    # e.g. exp(log(lo)) of an optimiser's bound, is at that edge
    if not lo * (1.0 - 1e-12) <= v <= hi * (1.0 + 1e-12):
        raise InputError(f"{key}: must lie in [{lo:g}, {hi:g}]{u} (got {v:.12g}{u})", key)


def _toml_string(text: str) -> str:
    """A TOML basic string (quotes and backslashes escaped)."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def validate(d: Design) -> None:
    """Check each parameter against its rule; raise :class:`InputError` naming it."""
    for key in ("r", "m", "M", "l", "h_o", "g", "mu", "omega_motor_max"):
        _in_domain(key, getattr(d, key))
    if d.I is not None:
        _in_domain("I", d.I)
    if not (
        isinstance(d.a, int | float) and math.isfinite(d.a) and 0.0 <= d.a <= 1.0 / 3.0 + 1e-12
    ):
        got = f"{d.a:g}" if isinstance(d.a, int | float) else repr(d.a)
        raise InputError(f"a: must lie in [0, 1/3] (got {got})", "a")
    if d.mass_model not in MASS_MODELS:
        raise InputError(
            f"mass_model: must be one of {', '.join(MASS_MODELS)} (got {d.mass_model!r})",
            "mass_model",
        )


def physical_warnings(d: Design) -> list[str]:
    """Designs that the model accepts but a builder should think twice about."""
    out = []
    if d.h_o < d.r * (1.0 - 1e-9):  # (not for a solver's h_o = r to rounding)
        out.append(
            f"h_o = {d.h_o * 1e3:.3g} mm is below r = {d.r * 1e3:.3g} mm: the imbalance mass "
            "would hit the ground"
        )
    return out


# ----------------------------------------------------------------------- kernel inputs
@dataclass(frozen=True)
class Params:
    """What the physics kernel takes: the parameters of one design, of a batch of designs
    (numpy arrays, one entry per design) or CasADi symbols. SI units.

    ``I`` is resolved (the plate default filled in) and ``rigid`` is 1.0 for
    ``mass_model = "rigid"``, 0.0 for ``"paper"``.
    """

    r: object
    m: object
    M: object
    l: object
    h_o: object
    a: object
    mu: object
    g: object
    I: object
    rigid: object
    omega_motor_max: object

    @classmethod
    def of(cls, designs) -> Params:
        """The parameters of a design (floats) or of a sequence of designs (arrays)."""
        import numpy as np

        if isinstance(designs, Design):
            d = designs
            return cls(
                d.r, d.m, d.M, d.l, d.h_o, d.a, d.mu, d.g, d.inertia, d.rigid, d.omega_motor_max
            )
        ds = list(designs)
        cols = {
            "r": [d.r for d in ds],
            "m": [d.m for d in ds],
            "M": [d.M for d in ds],
            "l": [d.l for d in ds],
            "h_o": [d.h_o for d in ds],
            "a": [d.a for d in ds],
            "mu": [d.mu for d in ds],
            "g": [d.g for d in ds],
            "I": [d.inertia for d in ds],
            "rigid": [d.rigid for d in ds],
            "omega_motor_max": [d.omega_motor_max for d in ds],
        }
        return cls(**{k: np.asarray(v, dtype=float) for k, v in cols.items()})


# ---------------------------------------------------------------------------------- presets
#: Offset ratio a of the paper preset. The paper gives none; this value puts the 0.2 mrad
#: rotation step at 2196 rpm, the paper's own open-loop example (see README, "Defaults").
PAPER_A = 0.078


def paper_design(r: float = 0.002) -> Design:
    """The paper's design (Tables 1 and 2), with the eccentric radius r [m] (2 mm default)."""
    return Design(
        r=r, m=0.001, M=0.030, l=0.05, h_o=0.004, a=PAPER_A, mu=0.5, name="paper (Table 2)"
    )


PRESETS = {"paper": paper_design}


# ------------------------------------------------------------------------- files and --set
def coerce(key: str, value) -> float | str | None:
    """Convert one parameter value (number or text with a unit) to SI."""
    if key not in PARAMETERS:
        known = ", ".join(PARAMETERS)
        raise InputError(f"unknown parameter {key!r} (known: {known})")
    dim = PARAMETERS[key][0]
    if dim == "choice":
        return str(value)
    if key == "I" and isinstance(value, str) and value.strip().lower() in ("auto", "none", ""):
        return None
    # units.parse: a number with a unit, or (dimensionless) a number or a fraction "1/6"
    return parse(value, dim, key)


def apply_settings(design: Design, settings: list[str] | tuple[str, ...]) -> Design:
    """Apply ``NAME=VALUE`` strings (units allowed) to a design."""
    changes = {}
    for item in settings:
        if "=" not in item:
            raise InputError(f"setting {item!r}: expected NAME=VALUE, e.g. r=2mm", "setting")
        key, value = (s.strip() for s in item.split("=", 1))
        if key in changes:
            raise InputError(f"{key}: given twice", key)
        try:
            changes[key] = coerce(key, value)
        except InputError as exc:
            if exc.param:  # names the parameter already: --set r
                raise
            raise InputError(f"setting: {exc}", "setting") from None
    if not changes:
        return design
    label = ", ".join(s.strip() for s in settings)
    changed = design.replace(**changes)
    if changed.name == "" and design.name:
        changed = dataclasses.replace(changed, name=f"{design.name} with {label}")
    return changed


#: the keys of a design file's ``[operating]`` table: commanded speeds, read by ``check``
OPERATING_KEYS = ("translation_omega", "rotation_omega")


#: the tables a design file may carry besides ``[design]``, and the keys of each:
#: ``[operating]`` (commanded speeds) and ``[uncertainty]`` (the tolerances: an uncertain
#: parameter or ``speed_error``), as ``optimise --out`` writes them and ``check`` reads them
FILE_TABLES: dict[str, tuple[str, ...]] = {
    "operating": OPERATING_KEYS,
    "uncertainty": (*UNCERTAIN, "speed_error"),
}


def _check_tables(data: dict, path) -> None:
    """Refuse what a design file with a ``[design]`` table may not hold: an unknown table,
    an unknown key in ``[operating]`` or ``[uncertainty]``, a value outside the tables (a
    typo is never silently ignored). Their values are checked by
    :func:`vibro_design.designfile.read`, for every command that reads the file."""
    extra = FILE_TABLES
    known = ", ".join(("design", *extra))
    for key, value in data.items():
        if key == "design":
            continue
        if key not in extra:
            if isinstance(value, dict):
                raise InputError(f"design file {path} [{key}]: unknown table (known: {known})")
            raise InputError(
                f"design file {path}: {key}: a value outside the tables (the parameters go in "
                f"[design]; tables: {known})"
            )
        if not isinstance(value, dict):
            raise InputError(f"design file {path}: [{key}] must be a table")
        for k in value:
            if k not in extra[key]:
                what = "not an uncertain parameter" if key == "uncertainty" else "unknown key"
                raise InputError(
                    f"design file {path} [{key}] {k}: {what} (known: {', '.join(extra[key])})"
                )


def _top_level(data: dict, path) -> None:
    """Refuse a file without a ``[design]`` table that holds tables: the parameters of a
    file without one sit at the top level, alone."""
    tables = [k for k, v in data.items() if isinstance(v, dict)]
    unknown = [k for k in tables if k not in FILE_TABLES]
    values = len(tables) < len(data)
    if tables and tables[0] in FILE_TABLES and values:
        raise InputError(
            f"design file {path}: [{tables[0]}] beside parameters at the top level: put "
            "the parameters in a [design] table"
        )
    if unknown:
        raise InputError(
            f"design file {path}: unknown table [{unknown[0]}] (a design file has a [design] table)"
        )
    if tables:
        raise InputError(
            f"design file {path}: no [design] table, only [{'], ['.join(tables)}]: a design "
            "file has its parameters in a [design] table (an empty one takes the paper's "
            "design)"
        )
    if not data:
        raise InputError(f"design file {path}: empty file (expected a [design] table)")


def parse_file(path: str | Path) -> tuple[dict, Design]:
    """Read a design file (TOML): its tables as read, and its design.

    The parameters sit in a ``[design]`` table or at the top level; values are SI numbers or
    strings with units (``r = "2mm"``). A ``preset = "paper"`` key starts from a preset.
    Beside ``[design]`` a file may carry ``[operating]`` and ``[uncertainty]`` (see
    :data:`FILE_TABLES`); any other table or key is refused. Those two tables' values are
    checked by :func:`vibro_design.designfile.read`, the loader every command uses.

    Raises
    ------
    InputError
        Naming the file and the table or key, for a file that cannot be read, an unknown
        table or key, or a parameter outside its domain.
    """
    from .tomlfile import read_toml

    p = Path(path)
    data = read_toml(p, f"design file {path}")
    if "design" in data:
        _check_tables(data, path)
    else:
        _top_level(data, path)
    return data, _design_of(data, path, p.name)


def load(path: str | Path) -> Design:
    """The design of a design file (:func:`parse_file`; :func:`vibro_design.designfile.read`
    also checks the values of its ``[operating]`` and ``[uncertainty]`` tables)."""
    return parse_file(path)[1]


def _design_of(data: dict, path, default_name: str) -> Design:
    """The design of a design file's ``[design]`` table (or top level)."""
    table = data.get("design", data)
    if not isinstance(table, dict):
        raise InputError(f"design file {path}: [design] must be a table")
    table = dict(table)
    preset = table.pop("preset", "paper")
    if preset not in PRESETS:
        raise InputError(
            f"design file {path}: unknown preset {preset!r} (known: {', '.join(PRESETS)})"
        )
    base = PRESETS[preset]()
    changes = {}
    for key, value in table.items():
        if key == "name":
            changes["name"] = str(value)
            continue
        if isinstance(value, dict):
            raise InputError(f"design file {path}: design.{key} must be a value, not a table")
        try:
            changes[key] = coerce(key, value)
        except InputError as exc:
            raise InputError(f"design file {path}: {exc}") from None
    changes.setdefault("name", default_name)
    try:
        return base.replace(**changes)
    except InputError as exc:
        raise InputError(f"design file {path}: {exc}") from None
