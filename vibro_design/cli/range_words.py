"""How the command line says where a design's landmark speeds lie against its limits: the
range table's cells and the warning for a mode without an operating range (``range`` and
``check`` say it alike)."""

from __future__ import annotations

import math

from .common import rpm_str


def own_limit(r) -> tuple[str, float]:
    """The platform's own first limit, the motor's speed limit aside: (its name, its speed
    [rad/s]). Up to it the cycle model describes the platform, so a speed below it (the slip
    onset, the net-motion onset) is a property of the design even when the motor cannot
    reach it; past it (a support lifts) the model's number describes no real motion."""
    lim = {k: float(v) for k, v in r.limits.items() if k != "motor"}
    name = min(lim, key=lim.get)
    return name, lim[name]


def lies(x, r) -> str:
    """Where a speed [rad/s] lies: ``reached`` (below the first limit), ``past motor`` (past
    the motor's speed limit, below the platform's own limits), ``never`` (infinite: no drive
    in this mode) or ``past limit`` (past tipping, lift-off or the model's validity)."""
    if x < r.first_limit:
        return "reached"
    if not math.isfinite(x):
        return "never"
    return "past motor" if x < own_limit(r)[1] else "past limit"


def reached(x, r) -> str:
    """A table cell: the speed, with a note when past the motor's speed limit, or "—" and why."""
    from ..limits import limit_words

    where = lies(x, r)
    if where == "reached":
        return rpm_str(x)
    if where == "past motor":
        return f"{rpm_str(x)}, past {limit_words('motor')}"
    if where == "never":
        return "— (never: no drive in this mode)"
    return f"— ({limit_words(own_limit(r)[0])} first)"


def range_warning(mode: str, r, margin: float) -> str | None:
    """The warning for a mode with no operating range (None when it has one); it quotes only
    speeds the table shows (:func:`reached`)."""
    from ..limits import limit_words

    first, limit = limit_words(r.limited_by), rpm_str(r.first_limit)
    own, own_speed = own_limit(r)
    if not r.slips_before_limit:
        where = lies(r.omega_sl_min, r)
        if where == "never":
            return f"{mode}: the platform never slips (no drive in this mode): no operating range"
        if where == "past motor":
            return (
                f"{mode}: the platform reaches {first} ({limit}) before it slips "
                f"({rpm_str(r.omega_sl_min)}): no operating range"
            )
        return (
            f"{mode}: the platform reaches {limit_words(own)} ({rpm_str(own_speed)}) before it "
            "slips: slip-before-tip (eq. 13) fails"
        )
    if r.feasible:
        return None
    where = lies(r.omega_onset, r)
    if where == "reached":
        return (
            f"{mode}: no operating range with a {margin:.0%} margin: net motion starts at "
            f"{rpm_str(r.omega_onset)}, above omega_max = {rpm_str(r.omega_max)} "
            f"({1 - margin:.0%} of {first})"
        )
    if where == "past motor":
        return (
            f"{mode}: no operating range: net motion starts at {rpm_str(r.omega_onset)}, past "
            f"{first} ({limit})"
        )
    return (
        f"{mode}: no operating range: the platform reaches {limit_words(own)} "
        f"({rpm_str(own_speed)}) before net motion starts"
    )
