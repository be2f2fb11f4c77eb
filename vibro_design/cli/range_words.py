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
