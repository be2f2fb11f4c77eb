"""Steady per-cycle motion of a design at a given spin speed (eqs. 15-21, generalised).

The design-level entry point: builds the reduced model of a command once
(:mod:`vibro_design.reduced`), flags the speeds beyond tipping or lift-off
(:mod:`vibro_design.limits`, on the same reduced model) and solves the phases exactly
(:mod:`vibro_design.phases`, where the patterns are described).
"""

from __future__ import annotations

from .design import Design
from .geometry import Command
from .limits import omega_hop, omega_tip, tip_limit
from .phases import PATTERNS, Cycle, solve
from .reduced import reduce

__all__ = ["Cycle", "PATTERNS", "cycle", "solve"]


def cycle(
    d: Design,
    omega,
    mode: str | Command = "translation",
    direction: float = 0,
    reverse: bool = False,
    check_limits: bool = True,
) -> Cycle:
    """Steady per-cycle motion of a design.

    Parameters
    ----------
    d : Design or Params
        A design, or a batch of designs (:class:`~vibro_design.design.Params` of arrays;
        ``omega`` broadcasts against them).
    omega : float or array
        Spin speed of the active motors [rad/s].
    mode : {"translation", "rotation"} or Command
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
    if not check_limits:
        return solve(red, omega)
    hop = omega_hop(red)
    # tipping of every support at once is the lift-off: labelled so, as in `range`
    return solve(red, omega, tip_limit(omega_tip(red), hop), hop, red.omega_motor)
