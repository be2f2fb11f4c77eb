"""The optimiser's result: the design, its operating point, the cycle model's verdict, the
active set with sensitivities, the rounded design, and what a warm start needs.

:meth:`OptResult.to_dict` is the one serialisation (the ``--json`` output, the study
records, the report's ``--result`` file); :meth:`OptResult.from_dict` reads it back. SI keys;
a rotation result carries its angles and angular speeds with ``_rad`` / ``_rad_s`` suffixes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..design import DESIGN_VARIABLES, Design
from ..metrics import Performance

#: mode -> (step unit, speed unit) of the keys
UNITS = {"translation": ("m", "m_s"), "rotation": ("rad", "rad_s")}
_OBJECTIVE_UNIT = {"speed": 1, "step": 0, "resolution": 0}


@dataclass
class OptResult:
    """Result of :func:`vibro_design.optimise.optimise` (SI units; rotation rad, rad/s).

    ``optimal`` is true only when IPOPT succeeded *and* the cycle model confirms the result
    (``outcome == "optimal"``); otherwise ``outcome`` is ``"not_confirmed"`` or
    ``"solver_failed"`` and ``message`` says what happened. ``speed`` and ``resolution`` are
    the cycle model's; ``objective_value``, ``omega``, ``step`` and ``velocity`` the NLP's.
    """

    status: str
    success: bool
    objective: str
    objective_value: float
    design: Design
    omega: float
    step: float
    velocity: float
    speed: float
    resolution: float
    bounds: dict[str, tuple[float, float]]
    active: list[dict]
    stats: dict
    solve_time_s: float
    omega_onset: float = math.nan
    omega_max: float = math.nan
    limited_by: str = ""
    checks: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)
    mode: str = "translation"
    confirmed: bool = False
    outcome: str = "solver_failed"
    message: str = ""
    pattern: str = ""
    rounded_design: Design | None = None
    rounded_performance: Performance | None = None
    rounding: dict = field(default_factory=dict)
    solution: dict = field(default_factory=dict)
    #: mode -> the cycle model's figures (role, commanded speed, performance, robust)
    modes: dict = field(default_factory=dict)
    #: mode -> commanded speed [rad/s] (the design file's ``[operating]`` table)
    operating: dict = field(default_factory=dict)

    @property
    def optimal(self) -> bool:
        """IPOPT succeeded and the cycle model confirms the result."""
        return self.outcome == "optimal"

    # ------------------------------------------------------------------ serialisation
    def to_dict(self) -> dict:
        """Plain data (JSON-ready, SI keys); :meth:`from_dict` reads it back."""
        d = self.design
        su, vu = UNITS[self.mode]
        vel = "velocity" if self.mode == "translation" else "angular_velocity"
        unit = (su, vu.replace("_", "/"))[_OBJECTIVE_UNIT[self.objective]]
        out = {
            "outcome": self.outcome,
            "optimal": self.optimal,
            "confirmed": self.confirmed,
            "message": self.message,
            "status": self.status,
            "success": self.success,
            "mode": self.mode,
            "objective": self.objective,
            "objective_value": self.objective_value,
            "objective_unit": unit,
            "name": d.name,
            "design": {k: getattr(d, k) for k in DESIGN_VARIABLES},
            "design_extra": _extra(d),
            "omega_rad_s": self.omega,
            "omega_rpm": self.omega * 60.0 / (2.0 * math.pi),
            "pattern": self.pattern,
            f"step_{su}": self.step,
            f"{vel}_{vu}": self.velocity,
            f"speed_{vu}": self.speed,
            f"resolution_{su}": self.resolution,
            "omega_onset_rad_s": self.omega_onset,
            "omega_max_rad_s": self.omega_max,
            "limited_by": self.limited_by,
            "bounds": {k: list(v) for k, v in self.bounds.items()},
            "active": self.active,
            "checks": self.checks,
            "rounded": self._rounded_dict(),
            "settings": self.settings,
            "stats": self.stats,
            "solve_time_s": self.solve_time_s,
            "solution": self.solution,
            "modes": self.modes,
            "operating": {f"{m}_omega_rad_s": w for m, w in self.operating.items()},
        }
        return out

    def to_json(self) -> dict:
        """Alias of :meth:`to_dict` (the former name)."""
        return self.to_dict()

    def _rounded_dict(self) -> dict:
        out = dict(self.rounding)
        rd = self.rounded_design
        out["design"] = {k: getattr(rd, k) for k in DESIGN_VARIABLES} if rd else None
        rp = self.rounded_performance
        out["performance"] = rp.to_dict() if rp is not None else None
        return out

    @classmethod
    def from_dict(cls, data: dict) -> OptResult:
        """The result from :meth:`to_dict`'s data."""
        mode = data.get("mode", "translation")
        su, vu = UNITS[mode]
        vel = "velocity" if mode == "translation" else "angular_velocity"
        design = _design(data["design"], data.get("design_extra") or {}, data.get("name", ""))
        rd = data.get("rounded") or {}
        r_design = r_perf = None
        if rd.get("design"):
            r_design = _design(rd["design"], data.get("design_extra") or {}, design.name)
        if rd.get("performance"):
            r_perf = Performance.from_dict(rd["performance"])
        rounding = {k: v for k, v in rd.items() if k not in ("design", "performance")}
        return cls(
            status=data["status"],
            success=bool(data["success"]),
            objective=data["objective"],
            objective_value=_num(data["objective_value"]),
            design=design,
            omega=_num(data["omega_rad_s"]),
            step=_num(data.get(f"step_{su}")),
            velocity=_num(data.get(f"{vel}_{vu}")),
            speed=_num(data.get(f"speed_{vu}")),
            resolution=_num(data.get(f"resolution_{su}")),
            bounds={k: tuple(v) for k, v in (data.get("bounds") or {}).items()},
            active=list(data.get("active") or []),
            stats=dict(data.get("stats") or {}),
            solve_time_s=_num(data.get("solve_time_s")),
            omega_onset=_num(data.get("omega_onset_rad_s")),
            omega_max=_num(data.get("omega_max_rad_s")),
            limited_by=data.get("limited_by") or "",
            checks=dict(data.get("checks") or {}),
            settings=dict(data.get("settings") or {}),
            mode=mode,
            confirmed=bool(data.get("confirmed", False)),
            outcome=data.get("outcome", "solver_failed"),
            message=data.get("message", ""),
            pattern=data.get("pattern", ""),
            rounded_design=r_design,
            rounded_performance=r_perf,
            rounding=rounding,
            solution=dict(data.get("solution") or {}),
            modes=dict(data.get("modes") or {}),
            operating={
                k[: -len("_omega_rad_s")]: float(v)
                for k, v in (data.get("operating") or {}).items()
                if v is not None
            },
        )


def _num(v) -> float:
    return math.nan if v is None else float(v)


def _extra(d: Design) -> dict:
    return {
        "I_kg_m2": d.inertia,
        "I_given_kg_m2": d.I,
        "omega_motor_max_rad_s": d.omega_motor_max,
        "g_m_s2": d.g,
        "mass_model": d.mass_model,
    }


def _design(values: dict, extra: dict, name: str) -> Design:
    """A design from the ``design`` and ``design_extra`` tables."""
    data = {k: float(v) for k, v in values.items()}
    if "I_given_kg_m2" in extra:
        data["I"] = extra["I_given_kg_m2"]
    for key, src in (("omega_motor_max", "omega_motor_max_rad_s"), ("g", "g_m_s2")):
        if extra.get(src) is not None:
            data[key] = float(extra[src])
    if extra.get("mass_model"):
        data["mass_model"] = str(extra["mass_model"])
    return Design.from_dict({**data, "name": name or ""})


def design_of(data: dict) -> Design:
    """The optimum's design out of :meth:`OptResult.to_dict`'s data (the ``design`` and
    ``design_extra`` tables and the name): the one reader, used by the report too."""
    return _design(data["design"], data.get("design_extra") or {}, data.get("name", ""))
