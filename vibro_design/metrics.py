"""Speed and resolution of a design, as the tool defines them (README, "Definitions").

- Speed: the average velocity at omega_max [m/s] (rotation [rad/s]).
- Resolution: the net step at omega_onset + delta_omega [m] (rotation [rad]): the smallest
  step that a speed control of precision delta_omega can command reliably.

:func:`performance` takes a design, or a batch of designs (:class:`~vibro_design.design.Params`
of arrays): the reduced model, the limits and both cycles are computed once, vectorised.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .design import Design, Params
from .geometry import Command
from .limits import OperatingRange, range_of
from .phases import solve
from .reduced import reduce
from .settings import DELTA_OMEGA, MARGIN, check_delta_omega

UNITS = {"translation": ("m", "m_s"), "rotation": ("rad", "rad_s")}


@dataclass(frozen=True)
class Performance:
    """Speed and resolution of one mode of a design (NaN where the range is empty)."""

    range: OperatingRange
    delta_omega: float
    step_max: object  #: net step at omega_max [m] or [rad]
    speed: object  #: average velocity at omega_max [m/s] or [rad/s]
    resolution: object  #: net step at omega_onset + delta_omega [m] or [rad]

    @property
    def mode(self) -> str:
        return self.range.mode

    def to_dict(self, prefix: str = "") -> dict:
        """Plain data (SI keys, JSON-ready; one design): the range's keys
        (:meth:`OperatingRange.to_dict`), the step at omega_max, the speed, the resolution and
        delta_omega; ``None`` where the range is empty. :meth:`from_dict` reads it back."""
        step_u, speed_u = UNITS[self.mode]
        speed_key = "velocity_max" if self.mode == "translation" else "angular_velocity_max"
        return {
            **self.range.to_dict(prefix),
            f"{prefix}step_max_{step_u}": _num(self.step_max),
            f"{prefix}{speed_key}_{speed_u}": _num(self.speed),
            f"{prefix}resolution_{step_u}": _num(self.resolution),
            f"{prefix}delta_omega_rad_s": float(self.delta_omega),
        }

    @classmethod
    def from_dict(cls, data: dict, prefix: str = "") -> Performance:
        """The performance from :meth:`to_dict`'s data."""
        rng = OperatingRange.from_dict(data, prefix)
        step_u, speed_u = UNITS[rng.mode]
        speed_key = "velocity_max" if rng.mode == "translation" else "angular_velocity_max"

        def num(key):
            v = data.get(prefix + key)
            return math.nan if v is None else float(v)

        return cls(
            rng,
            num("delta_omega_rad_s"),
            num(f"step_max_{step_u}"),
            num(f"{speed_key}_{speed_u}"),
            num(f"resolution_{step_u}"),
        )


def _num(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def performance(
    d: Design | Params,
    mode: str | Command = "translation",
    delta_omega: float = DELTA_OMEGA,
    margin: float = MARGIN,
    rng: OperatingRange | None = None,
) -> Performance:
    """Speed and resolution of a design or a batch of designs (see module docstring)."""
    check_delta_omega(delta_omega)
    red = reduce(d, mode)
    rng = rng or range_of(red, margin)
    feasible = np.asarray(rng.feasible)
    w_max = np.where(feasible, rng.omega_max, 0.0)
    w_res = np.asarray(rng.omega_onset) + delta_omega
    res_ok = feasible & (w_res <= np.asarray(rng.omega_max))
    both = solve(red, np.stack(np.broadcast_arrays(w_max, np.where(res_ok, w_res, 0.0))))
    step_max = np.where(feasible, both.step[0], np.nan)
    speed = np.where(feasible, both.velocity[0], np.nan)
    resolution = np.where(res_ok, both.step[1], np.nan)
    f = float if step_max.ndim == 0 else np.asarray
    return Performance(rng, float(delta_omega), f(step_max), f(speed), f(resolution))
