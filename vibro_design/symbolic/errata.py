"""The errata table: each printed equation against its derivation, verdicts computed.

The rows come from one builder per equation (:mod:`.errata_translation` for eqs. (2)-(13),
:mod:`.errata_motion` for (14)-(22)); how a verdict is computed is :mod:`.verdict`.
"""

from __future__ import annotations

from . import errata_motion as _mo
from . import errata_translation as _tr
from .printed import printed
from .verdict import VERDICTS, Row, nonzero_at_a_point, sample_point, simplifies_to_zero

#: (label, builder) in equation order; each builder returns its rows
BUILDERS = (
    ("(2)", _tr.eq2),
    ("(3)", _tr.eq3),
    ("(4)", _tr.eq4),
    ("(5)", _tr.eq5),
    ("(6)", _tr.eq6),
    ("(7)", _tr.eq7),
    ("(8)", _tr.eq8),
    ("(9)", _tr.eq9),
    ("(10)", _tr.eq10),
    ("(11)", _tr.eq11),
    ("(12)", _tr.eq12),
    ("(13)", _tr.eq13),
    ("(14)", _mo.eq14),
    ("(15)", _mo.eq15),
    ("(16)-(19)", _mo.eq16_19),
    ("(20)", _mo.eq20),
    ("(21)", _mo.eq21),
    ("(22)", _mo.eq22),
)

_TABLE: list = []


def _order(eq: str) -> float:
    return float(eq.split("-")[0])


def table(progress=None) -> tuple[Row, ...]:
    """All rows, in equation order (built once, then cached).

    Parameters
    ----------
    progress : callable, optional
        Called as ``progress(label)`` after each equation's rows are built (a fresh
        derivation takes seconds: ``vibro-design derive --fresh`` shows it).
    """
    if not _TABLE:
        P = printed()
        rows = []
        for label, build in BUILDERS:
            rows += build(P)
            if progress is not None:
                progress(label)
        rows.sort(key=lambda r_: _order(r_.equation))
        _TABLE.append(tuple(rows))
    return _TABLE[0]


def rows_for(equation: str) -> list[Row]:
    """Rows of one equation id ('10', '14', '16', ...)."""
    return [r_ for r_ in table() if r_.equation == equation]


__all__ = [
    "BUILDERS",
    "Row",
    "VERDICTS",
    "nonzero_at_a_point",
    "rows_for",
    "sample_point",
    "simplifies_to_zero",
    "table",
]
