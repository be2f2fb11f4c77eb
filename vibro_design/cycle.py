"""Steady per-cycle motion of a design at a given spin speed (eqs. 15-21, generalised).

The design-level entry point: builds the reduced model of a command
(:mod:`vibro_design.reduced`), flags the speeds beyond tipping or lift-off
(:mod:`vibro_design.limits`) and solves the phases exactly (:mod:`vibro_design.phases`,
where the patterns are described).
"""

from __future__ import annotations

import math

from .design import Design
from .limits import omega_hop, omega_tip
from .phases import _G, _X, PATTERNS, TWO_PI, Cycle, _excess, solve
from .reduced import reduce

__all__ = ["Cycle", "PATTERNS", "TWO_PI", "cycle", "solve", "_G", "_X", "_excess"]


def cycle(
    d: Design,
    omega,
    mode: str = "translation",
    direction: float = 0,
    reverse: bool = False,
    check_limits: bool = True,
) -> Cycle:
    """Steady per-cycle motion of a design.

    Parameters
    ----------
    d : Design
    omega : float or array
        Spin speed of the active motors [rad/s].
    mode : {"translation", "rotation"}
    direction : {0, 120, 240}
        Translation direction [deg].
    reverse : bool
        Reverse the senses (translation backwards, rotation clockwise).
    check_limits : bool
        Flag speeds at or beyond tipping, lift-off or the motor's limit (pattern ``tipping``,
        ``lift-off``, ``motor-limit``: NaN numbers).

    Returns
    -------
    Cycle
        Steps along the nominal axis: [m] for translation, [rad] (anticlockwise +) for
        rotation.
    """
    red = reduce(d, mode, direction, reverse)
    tip = hop = motor = math.inf
    if check_limits:
        tip = omega_tip(d, mode, direction, reverse).omega
        hop = omega_hop(d, mode)
        motor = d.omega_motor_max
    return solve(red, omega, tip, hop, motor)
