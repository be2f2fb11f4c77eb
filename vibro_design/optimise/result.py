"""The optimiser's result: the design, its operating point, the active set with sensitivities.

Sensitivities are relative: the relative gain of the objective (speed up, step up, resolution
down) per relative relaxation of a bound or constraint, read from the multipliers. For a
variable with a log transform z = log x the bound multiplier is already d log f / d log bound;
every inequality family carries a relaxation parameter eps (see
:mod:`vibro_design.optimise.problem`) whose multiplier lam_p is d(-log f)/d eps. The pattern
families are relaxed in radians (gain per radian); a bound at 0 (a = 0) per unit of a.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..design import DESIGN_VARIABLES, Design
from .problem import A_SCALE, FAMILIES, Built, Run, _rows, disabled_families

ACTIVE_TOL = 1e-7  #: a constraint (scaled to O(1)) within this of its bound is active

_UNITS = {
    "speed": "m/s",
    "step": "m",
    "resolution": "m",
}


@dataclass
class OptResult:
    """Result of :func:`vibro_design.optimise.optimise` (SI units)."""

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

    def to_json(self) -> dict:
        """The ``--json`` object (SI keys)."""
        d = self.design
        return {
            "status": self.status,
            "success": self.success,
            "objective": self.objective,
            "objective_value": self.objective_value,
            "objective_unit": _UNITS[self.objective],
            "design": {k: getattr(d, k) for k in DESIGN_VARIABLES},
            "design_extra": {
                "I_kg_m2": d.inertia,
                "omega_motor_max_rad_s": d.omega_motor_max,
                "g_m_s2": d.g,
                "mass_model": d.mass_model,
            },
            "omega_rad_s": self.omega,
            "omega_rpm": self.omega * 60.0 / (2.0 * math.pi),
            "step_m": self.step,
            "velocity_m_s": self.velocity,
            "speed_m_s": self.speed,
            "resolution_m": self.resolution,
            "omega_onset_rad_s": self.omega_onset,
            "omega_max_rad_s": self.omega_max,
            "limited_by": self.limited_by,
            "bounds": {k: list(v) for k, v in self.bounds.items()},
            "active": self.active,
            "checks": self.checks,
            "settings": self.settings,
            "stats": self.stats,
            "solve_time_s": self.solve_time_s,
        }


#: the geometric rules and the only design variables they involve
GEOMETRY_VARS = {
    "size_side": ("l",),
    "size_area": ("l",),
    "motors_on_base": ("a", "l"),
    "motors_clear": ("a", "l"),
    "motor_height": ("h_o",),
    "imbalance_clearance": ("h_o", "r"),
}


def active_set(b: Built, r: Run, lbx, ubx, lbg, ubg, space, st) -> list[dict]:
    """Active bounds and constraint families with their relative sensitivities."""
    out = []
    for k in b.free:
        i = b.x_index[k]
        lam = float(r.lam_x[i])
        lo, hi = space.bounds[k]
        z = float(r.x[i])
        at_lo = abs(z - lbx[i]) <= 1e-7 * max(1.0, abs(lbx[i]))
        at_hi = abs(z - ubx[i]) <= 1e-7 * max(1.0, abs(ubx[i]))
        if not (at_lo or at_hi):
            continue
        side = "upper" if at_hi else "lower"
        bound = hi if side == "upper" else lo
        entry = {"name": k, "kind": side, "bound": bound}
        if k == "a":
            if bound == 0.0:
                entry["sensitivity"] = None
                entry["sensitivity_per_unit"] = abs(lam) / A_SCALE
            else:
                entry["sensitivity"] = abs(lam) * abs(bound) / A_SCALE
        else:
            entry["sensitivity"] = abs(lam)
        entry["description"] = f"{side} bound of {k}"
        out.append(entry)
    off = disabled_families(b, st)
    for fam in FAMILIES:
        if fam not in b.g_slices or fam in off:
            continue
        if fam in GEOMETRY_VARS and not set(GEOMETRY_VARS[fam]) & set(b.free):
            continue  # a rule on fixed parameters only: relaxing it changes nothing
        rows = _rows(b.g_slices[fam])
        slack = float(np.min(r.g[rows] - lbg[rows]))
        if slack > ACTIVE_TOL:
            continue
        gain = float(r.lam_p[b.eps_index[fam]])  # lam_p = -d f / d eps (checked by FD)
        entry = {
            "name": fam,
            "kind": "constraint",
            "sensitivity": gain,
            "description": FAMILIES[fam],
        }
        if fam.startswith("pattern"):
            entry["sensitivity_unit"] = "per rad"
        out.append(entry)
    return out


def multipliers_note() -> str:
    return (
        "sensitivity: relative gain of the objective per relative relaxation of the bound or "
        "constraint (from the multipliers)"
    )
