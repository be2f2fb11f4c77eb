"""Where a design's landmark speeds lie against its limits, and why a mode has no operating
range, in one set of words: ``vibro-design range`` and ``check`` (their table cells and
warnings, :mod:`vibro_design.cli.range_words`), the step-against-omega figures
(:mod:`vibro_design.plots`) and the report say it alike.

Speeds [rad/s] in; ``rpm`` is the formatter of a speed the caller shows (the command line's
"2250.0 rpm (235.62 rad/s)", a figure's "2250 rpm").
"""

from __future__ import annotations

import math

from .fmt import percent
from .limits import OperatingRange, limit_words


def own_limit(r: OperatingRange) -> tuple[str, float]:
    """The platform's own first limit, the motor's speed limit aside: (its name, its speed
    [rad/s]). Up to it the cycle model describes the platform, so a speed below it (the slip
    onset, the net-motion onset) is a property of the design even when the motor cannot
    reach it; past it (a support lifts) the model's number describes no real motion."""
    lim = {k: float(v) for k, v in r.limits.items() if k != "motor"}
    name = min(lim, key=lim.get)
    return name, lim[name]


def lies(x: float, r: OperatingRange) -> str:
    """Where a speed [rad/s] lies: ``reached`` (below the first limit), ``past motor`` (past
    the motor's speed limit, below the platform's own limits), ``never`` (infinite: no drive
    in this mode) or ``past limit`` (past tipping, lift-off or the model's validity)."""
    if x < r.first_limit:
        return "reached"
    if not math.isfinite(x):
        return "never"
    return "past motor" if x < own_limit(r)[1] else "past limit"


def speed_cell(x: float, r: OperatingRange, rpm) -> str:
    """A landmark speed [rad/s] (the slip onset, the net-motion onset) as a table shows it:
    the speed, with a note when past the motor's speed limit, or "—" and why."""
    where = lies(x, r)
    if where == "reached":
        return rpm(x)
    if where == "past motor":
        return f"{rpm(x)}, past {limit_words('motor')}"
    if where == "never":
        return "— (never: no drive in this mode)"
    return f"— ({limit_words(own_limit(r)[0])} first)"


def no_range(r: OperatingRange, rpm) -> tuple[str, str] | None:
    """Why a mode has no operating range (None when it has one), in two forms from one
    reading of the limits: ``(sentence, reason)``. ``sentence`` says it by itself, as the
    command line's warning does (``no operating range with a 5% margin: net motion starts
    at ...``); ``reason`` is what follows a heading "no operating range:" in a figure or
    the report. The margin's bound is said by its speed, "above 2107.2 rpm, 95% of
    lift-off": without a range there is no omega_max (the tables and JSON say none)."""
    if r.feasible:
        return None
    first, limit = limit_words(r.limited_by), rpm(r.first_limit)
    own, own_speed = own_limit(r)
    if not r.slips_before_limit:
        where = lies(r.omega_sl_min, r)
        if where == "never":
            reason = "the platform never slips (no drive in this mode)"
        elif where == "past motor":
            reason = (
                f"the platform reaches {first} ({limit}) before it slips ({rpm(r.omega_sl_min)})"
            )
        else:
            reason = (
                f"the platform reaches {limit_words(own)} ({rpm(own_speed)}) before it slips: "
                "slip-before-tip (eq. 13) fails"
            )
            return reason, reason
        return f"{reason}: no operating range", reason
    where = lies(r.omega_onset, r)
    if where == "reached":
        reason = (
            f"net motion starts at {rpm(r.omega_onset)}, above {rpm(r.omega_max)}, "
            f"{percent(1 - r.margin)} of {first}"
        )
        return f"no operating range with a {percent(r.margin)} margin: {reason}", reason
    if where == "past motor":
        reason = f"net motion starts at {rpm(r.omega_onset)}, past {first} ({limit})"
    else:
        reason = (
            f"the platform reaches {limit_words(own)} ({rpm(own_speed)}) before net motion starts"
        )
    return f"no operating range: {reason}", reason


#: what a scenario that fails does, by the limit's name (limits.LIMIT_NAMES) or a Monte
#: Carlo sample's cause (robust.check.CAUSES)
FAIL_VERBS = {
    "tipping": "tip",
    "lift-off": "lift off",
    "motor": "exceed the motor's speed limit",
    "motor-limit": "exceed the motor's speed limit",
    "validity": "leave the cycle model's validity",
    "no-motion": "do not move",
    "unmodelled": "leave the cycle model's patterns",
}


def failing_words(f: dict, fast: str, slow: str) -> str:
    """Why a design has no worst speed over its tolerances at its commanded speed, from
    :func:`vibro_design.robust.worst.failing` (``limit``, ``no_motion``): "some scenarios tip
    at the fastest actual speed ω(1 + 2%)" and/or "some scenarios do not move at the slowest
    actual speed ..."; ``fast`` and ``slow`` name those speeds as the caller shows them. ""
    when nothing fails."""
    if not f:
        return ""
    parts = []
    if f.get("limit"):
        verb = FAIL_VERBS.get(f["limit"], "fail")
        parts.append(f"some scenarios {verb} at the fastest actual speed {fast}")
    if f.get("no_motion"):
        parts.append(f"some scenarios do not move at the slowest actual speed {slow}")
    return " and ".join(parts)
