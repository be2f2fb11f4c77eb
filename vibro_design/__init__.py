"""vibro-design: design of vibration-motor mini-robots.

Implements and extends "Analysis and Design of a Novel Mini-platform Employing Vibration
Micro-motors". SI units inside, always. The heavy libraries (casadi, sympy, scipy, pandas,
matplotlib) are imported inside the functions that need them.
"""

__version__ = "0.1.0"

from .design import Design, paper_design  # noqa: E402

__all__ = ["Design", "paper_design", "__version__"]
