"""vibro-design: design of vibration-motor mini-robots.

Implements and extends "Analysis and Design of a Novel Mini-platform Employing Vibration
Micro-motors". SI units inside, always. The heavy libraries (numpy, casadi, sympy, scipy,
pandas, matplotlib) are imported on first use, so that ``vibro-design --help`` starts fast:
``vibro_design.Design`` and ``vibro_design.paper_design`` load :mod:`vibro_design.design`
when first asked for.
"""

__version__ = "0.1.0"

__all__ = ["Design", "paper_design", "__version__"]


def __getattr__(name: str):
    if name in ("Design", "paper_design"):
        from . import design

        return getattr(design, name)
    raise AttributeError(f"module 'vibro_design' has no attribute {name!r}")
