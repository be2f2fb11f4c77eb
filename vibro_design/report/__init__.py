"""The design report (PDF, Typst): :func:`build_report` collects the design, its operating
range, one cycle, the optimisation result, the Pareto front of a study, the errata and the
assumptions (:mod:`.data`), draws the figures (:mod:`.figures`) and compiles the Typst
template (:mod:`.build`, ``template.typ``)."""

from .build import build_report
from .data import collect

__all__ = ["build_report", "collect"]
