"""Tolerances of a design: which parameters are uncertain, by how much, and the speed error.

An :class:`Uncertainty` is a box: each uncertain parameter lies anywhere within
x (1 +/- p) (relative, ``mu=20%``) or x +/- dx (absolute, ``mu=0.1``, ``M=2g``), independently,
and the motor runs at omega (1 +/- e) (``2%``) or omega +/- de (``30rpm``). Robust design takes
the worst case over the box; :mod:`vibro_design.robust.check` samples it uniformly.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass, field

import numpy as np

from ..design import PARAMETERS, UNCERTAIN, Design, Params, coerce
from ..errors import InputError
from ..units import parse

#: the parameters that may be uncertain: :data:`vibro_design.design.UNCERTAIN` (the others
#: are geometry choices or constants); the design parameters a scenario moves (I last: it
#: may follow M and l)
SCENARIO_PARAMS = ("r", "m", "M", "l", "h_o", "a", "mu", "I")


def scenario_params(p: Params, f: dict, o: dict, I_plate, I_fixed, I_uncertain) -> Params:
    """A design as an uncertainty scenario sees it: every parameter of
    :data:`SCENARIO_PARAMS` moved to x f + o (the factors ``f`` and offsets ``o`` by name).

    The yaw inertia follows the scenario's M and l when the design uses the plate default
    (``I_plate`` = 1) and I is not uncertain itself (``I_uncertain`` = 0); an uncertain I
    moves around the nominal design's resolved inertia; a given, certain I stays. Plain
    arithmetic, so it runs on numbers, numpy arrays and CasADi symbols alike (the NLP's
    scenarios and the cycle model's worst-case search use this one mapping).
    """
    from .. import kernel

    moved = {k: getattr(p, k) * f[k] + o[k] for k in SCENARIO_PARAMS if k != "I"}
    follow = I_plate * kernel.plate_inertia(moved["M"], moved["l"]) + (1.0 - I_plate) * I_fixed
    inertia = I_uncertain * (p.I * f["I"] + o["I"]) + (1.0 - I_uncertain) * follow
    return dataclasses.replace(p, **moved, I=inertia)


@dataclass(frozen=True)
class Tolerance:
    """One half-width: ``relative`` (a fraction of the nominal value) or absolute [SI]."""

    value: float
    relative: bool

    def half_width(self, nominal: float) -> float:
        """The half-width in SI for a nominal value."""
        return self.value * abs(nominal) if self.relative else self.value

    def text(self, unit: str = "") -> str:
        if self.relative:
            return f"±{100 * self.value:.4g} %"
        return f"±{self.value:.4g}{(' ' + unit) if unit else ''}"

    def shown(self, name: str) -> str:
        """'±20 %' or '±3 mm': for a person, an absolute tolerance in the display unit of
        the parameter ``name`` (:data:`vibro_design.fmt.DISPLAY`)."""
        from .. import fmt

        return self.text() if self.relative else f"±{fmt.param(name, self.value)}"


def _tolerance(name: str, text: str, dimension: str) -> Tolerance:
    t = str(text).strip()
    if t.endswith("%"):
        try:
            v = float(t[:-1]) / 100.0
        except ValueError:
            raise InputError(f"{name}: {text!r} is not a percentage", name) from None
        rel = True
    else:
        if dimension in ("dimensionless", "choice"):
            try:
                v = float(t)
            except ValueError:
                if t[:1] in "0123456789.+-" and any(c.isalpha() for c in t):  # a unit on it
                    why = (f": {name} is dimensionless: give its tolerance without a unit, a "
                           "number or a percentage (0.02 or 2%)")  # fmt: skip
                else:
                    why = " is not a number or a percentage"
                raise InputError(f"{name}: {text!r}{why}", name) from None
        else:
            try:
                v = parse(t, dimension, f"`{name}`")
            except InputError as exc:
                raise InputError(str(exc), name) from None
        rel = False
    if not (math.isfinite(v) and v >= 0):
        raise InputError(f"{name}: the tolerance must be >= 0 (got {text!r})", name)
    if rel and v >= 1.0:
        raise InputError(f"{name}: a relative tolerance must be below 100 % (got {text!r})", name)
    return Tolerance(v, rel)


@dataclass(frozen=True)
class Uncertainty:
    """Tolerances of the uncertain parameters and of the motor speed.

    Attributes
    ----------
    params : dict
        Parameter name -> :class:`Tolerance`.
    speed : Tolerance
        Speed error: relative (a fraction of omega) or absolute [rad/s].
    source : str
        Where the tolerances were given, for messages: ``""`` for the ``uncertain``
        parameter (``--uncertain`` on the command line), else the file and its table
        (``"space file s.toml: uncertainty"``), which a message names with the key
        (``space file s.toml: uncertainty.mu: ...``). Not part of the tolerances: two
        boxes of different sources are equal.
    """

    params: dict = field(default_factory=dict)
    speed: Tolerance = Tolerance(0.0, True)
    source: str = field(default="", compare=False)

    @classmethod
    def parse(cls, items=(), speed_error: str | None = None) -> Uncertainty:
        """From ``NAME=TOL`` strings (``mu=20%``, ``mu=0.1``, ``M=2g``) and a speed error
        (``2%`` or ``30rpm``)."""
        params = {}
        for item in items:
            if "=" not in str(item):
                raise InputError(
                    f"uncertain {item!r}: expected NAME=TOLERANCE, e.g. mu=20% or M=2g",
                    "uncertain",
                )
            key, text = (s.strip() for s in str(item).split("=", 1))
            if key not in UNCERTAIN:
                raise InputError(
                    f"uncertain {key!r}: not an uncertain parameter (one of "
                    f"{', '.join(UNCERTAIN)})",
                    "uncertain",
                )
            if key in params:
                raise InputError(f"uncertain {key}: given twice", "uncertain")
            try:
                params[key] = _tolerance(key, text, PARAMETERS[key][0])
            except InputError as exc:  # a tolerance's error, not the parameter's (--set)
                raise InputError(f"uncertain {exc}", "uncertain") from None
        speed = (
            Tolerance(0.0, True)
            if speed_error is None
            else _tolerance("speed_error", speed_error, "angular_speed")
        )
        return cls(params, speed)

    @property
    def empty(self) -> bool:
        return not self.params and self.speed.value == 0.0

    def bounds(self, d: Design, where: dict | None = None) -> dict[str, tuple[float, float]]:
        """name -> (lo, hi) of each uncertain parameter around the design [SI]; checked to
        stay a valid design (e.g. mu > 0, a in [0, 1/3]).

        ``where``: name -> the words that say where the design's value lies (``" (the low
        end of its range)"``), for the message. A box that leaves the domain is an
        InputError of ``uncertain`` (or naming :attr:`source` and the key, when the
        tolerances came from a file), its values in display units (mm, g: as a person
        types them)."""
        from .. import fmt

        out = {}
        for k, tol in self.params.items():
            x = d.inertia if k == "I" else getattr(d, k)
            h = tol.half_width(x)
            lo, hi = x - h, x + h
            for v in (lo, hi):
                try:
                    d.replace(**{k: coerce(k, v)})
                except InputError as exc:
                    rule = re.sub(r"\s*\(got [^()]*\)$", "", str(exc)).removeprefix(f"{k}: ")
                    name = f"{self.source}.{k}" if self.source else f"uncertain {k}"
                    raise InputError(
                        f"{name}: {tol.shown(k)} around {fmt.param(k, x)}"
                        f"{(where or {}).get(k, '')} leaves the parameter's domain ({k} would "
                        f"reach {fmt.param(k, v)}; {rule})",
                        None if self.source else "uncertain",
                    ) from None
            out[k] = (lo, hi)
        return out

    def speed_range(self, omega: float) -> tuple[float, float]:
        """(lowest, highest) actual speed for a commanded omega [rad/s]."""
        h = self.speed.half_width(omega)
        return max(omega - h, 0.0), omega + h

    @property
    def names(self) -> tuple[str, ...]:
        """The uncertain parameters, in a fixed order (of :data:`UNCERTAIN`): the axes of a
        position u in the box [-1, 1]^k."""
        return tuple(k for k in UNCERTAIN if k in self.params)

    def factors(self, u) -> tuple[dict, dict]:
        """The scenario at box position ``u`` (one number in [-1, 1] per name of
        :attr:`names`) as factors and offsets: x_s = x f + o (relative: f = 1 + p u, o = 0;
        absolute: f = 1, o = dx u)."""
        f, o = {}, {}
        for k, uk in zip(self.names, u):
            t = self.params[k]
            f[k], o[k] = (1.0 + t.value * uk, 0.0) if t.relative else (1.0, t.value * uk)
        return f, o

    def speed_factor(self, sign: float) -> tuple[float, float]:
        """The actual speed omega f + o at the edge ``sign`` (+1: fastest, -1: slowest) of
        the speed error."""
        s = self.speed
        return (1.0 + sign * s.value, 0.0) if s.relative else (1.0, sign * s.value)

    def at(self, d: Design, U) -> Params:
        """The designs at box positions ``U`` (shape (n, k), columns in the order of
        :attr:`names`) as a batch, through :func:`scenario_params` (the mapping the NLP's
        scenarios use)."""
        U = np.atleast_2d(np.asarray(U, dtype=float))
        n = U.shape[0]
        base = Params.of([d] * n)
        f = {k: np.ones(n) for k in SCENARIO_PARAMS}
        o = {k: np.zeros(n) for k in SCENARIO_PARAMS}
        for j, k in enumerate(self.names):
            t = self.params[k]
            f[k] = 1.0 + t.value * U[:, j] if t.relative else np.ones(n)
            o[k] = np.zeros(n) if t.relative else t.value * U[:, j]
        plate = 1.0 if d.I is None else 0.0
        fixed = 0.0 if d.I is None else float(d.I)
        return scenario_params(base, f, o, plate, fixed, 1.0 if "I" in self.params else 0.0)

    def sample(self, d: Design, n: int, rng: np.random.Generator):
        """n designs drawn uniformly and independently from the box around d, as a batch.

        Returns
        -------
        params : Params
            Arrays of n designs (I follows M when I is not uncertain and the design uses the
            plate default M l^2 / 12).
        u_speed : array (n,)
            Uniform in [-1, 1]: the actual speed is omega + u * half-width.
        """
        base = Params.of([d] * n)
        vals = {f: np.array(getattr(base, f), dtype=float) for f in base.__dataclass_fields__}
        for k, (lo, hi) in self.bounds(d).items():
            vals[k] = rng.uniform(lo, hi, n)
        if "I" not in self.params and d.I is None:
            from .. import kernel

            vals["I"] = kernel.plate_inertia(vals["M"], vals["l"])
        u = rng.uniform(-1.0, 1.0, n)
        return Params(**vals), u

    @classmethod
    def from_dict(cls, data: dict) -> Uncertainty:
        """The uncertainty of :meth:`describe`'s data."""
        params = {
            k: Tolerance(float(v["tolerance"]), bool(v["relative"]))
            for k, v in (data.get("params") or {}).items()
        }
        sp = data.get("speed_error") or {"tolerance": 0.0, "relative": True}
        return cls(params, Tolerance(float(sp["tolerance"]), bool(sp["relative"])))

    def describe(self) -> dict:
        """Plain data for JSON and reports."""
        return {
            "params": {
                k: {"tolerance": t.value, "relative": t.relative} for k, t in self.params.items()
            },
            "speed_error": {"tolerance": self.speed.value, "relative": self.speed.relative},
        }


def tune_speed_error(path) -> tuple[float, dict]:
    """The relative worst speed error of a closed-loop drive from a ``vibro-design tune
    --json`` file (its ``speed_error_max``) [-], and what the file says of it (``file``,
    ``controller``, ``speed_error_max``, and ``meets_target`` when it has one).

    Raises
    ------
    InputError
        Naming ``speed_error`` and the file: missing, not JSON, or without a relative
        ``speed_error_max`` in [0, 1).
    """
    import json
    from pathlib import Path

    p = Path(path)
    try:
        data = json.loads(p.read_text())
    except FileNotFoundError:
        raise InputError(f"speed_error {path}: no such file", "speed_error") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"speed_error {path}: not a JSON file ({exc})", "speed_error") from None
    v = data.get("speed_error_max") if isinstance(data, dict) else None
    if isinstance(v, bool) or not isinstance(v, int | float) or not (0 <= v < 1):
        raise InputError(
            f"speed_error {path}: no relative speed_error_max in [0, 1) (give the output of "
            "`vibro-design tune --json`)",
            "speed_error",
        )
    source = {"file": str(p), "controller": data.get("controller"), "speed_error_max": v}
    if "meets_target" in data:
        source["meets_target"] = data["meets_target"]
    return float(v), source
