"""Speed and resolution of a design, as the tool defines them (README, "Definitions").

- Speed: the average velocity at omega_max [m/s] (rotation [rad/s]).
- Resolution: the net step at omega_onset + delta_omega [m] (rotation [rad]): the smallest
  step that a speed control of precision delta_omega can command reliably.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .cycle import cycle
from .design import Design
from .limits import OperatingRange, operating_range
from .settings import DELTA_OMEGA, MARGIN


@dataclass(frozen=True)
class Performance:
    """Speed and resolution of one mode of a design (NaN where the range is empty)."""

    range: OperatingRange
    delta_omega: float
    step_max: float  #: net step at omega_max [m] or [rad]
    speed: float  #: average velocity at omega_max [m/s] or [rad/s]
    resolution: float  #: net step at omega_onset + delta_omega [m] or [rad]


def performance(
    d: Design,
    mode: str = "translation",
    delta_omega: float = DELTA_OMEGA,
    margin: float = MARGIN,
    rng: OperatingRange | None = None,
) -> Performance:
    """Speed and resolution of a design (see module docstring)."""
    rng = rng or operating_range(d, mode, margin)
    nan = math.nan
    if not rng.feasible:
        return Performance(rng, delta_omega, nan, nan, nan)
    c = cycle(d, rng.omega_max, mode, check_limits=False)
    step_max, speed = float(c.step[0]), float(c.velocity[0])
    w_res = rng.omega_onset + delta_omega
    res = (
        float(cycle(d, w_res, mode, check_limits=False).step[0]) if w_res <= rng.omega_max else nan
    )
    return Performance(rng, delta_omega, step_max, speed, res)
