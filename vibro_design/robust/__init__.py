"""Designs under tolerances: uncertainty sets and their Monte Carlo check.

- :mod:`.uncertainty`: which parameters are uncertain, by how much, and the speed error;
- :mod:`.check`: a design's feasible fraction, speed and resolution percentiles over samples
  of the uncertainty set, through the cycle model and (a smaller sample) the simulator.
"""

from .uncertainty import Tolerance, Uncertainty

__all__ = ["Tolerance", "Uncertainty"]
