"""How the command line says where a design's landmark speeds lie against its limits: the
range table's cells and the warning for a mode without an operating range (``range`` and
``check`` say it alike)."""

from __future__ import annotations

from ..range_words import lies, no_range, own_limit, speed_cell  # noqa: F401
from .common import rpm_str


def reached(x, r) -> str:
    """A table cell: the speed, with a note when past the motor's speed limit, or "—" and why
    (:func:`vibro_design.range_words.speed_cell`)."""
    return speed_cell(x, r, rpm_str)


def range_warning(mode: str, r) -> str | None:
    """The warning for a mode with no operating range (None when it has one); it quotes only
    speeds the table shows (:func:`reached`)."""
    got = no_range(r, rpm_str)
    return None if got is None else f"{mode}: {got[0]}"


def outside_validity(pattern: str, d) -> str:
    """How a speed outside the cycle model's validity is said, by its ``pattern``
    (``tipping``, ``lift-off``, ``motor-limit``, another the model does not cover), alike by
    ``cycle``, ``check`` and ``report``: "past tipping (a support unloads)"."""
    words = {
        "tipping": "past tipping (a support unloads)",
        "lift-off": "past lift-off (the platform leaves the ground)",
        "motor-limit": f"above the motor's limit ({rpm_str(d.omega_motor_max)})",
    }
    return words.get(pattern, f"in a pattern the model does not cover ({pattern})")
