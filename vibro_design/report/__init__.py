"""The design report (PDF, Typst): :func:`build_report` collects every number the report
shows (:mod:`.collect`), renders them as text (:mod:`.present`, :mod:`.fmt`), draws the
figures (:mod:`.figures`) and compiles the Typst template (:mod:`.build`, ``template.typ``).
"""

from .build import build_report
from .collect import collect

__all__ = ["build_report", "collect"]
