"""Open-loop control (the paper's Section VI): the inverse map omega = f^-1(step) (eq. 22),
path plans and motor command schedules, transient compensation for DC motors."""

from .inverse import Inverse, StepRange, inverse, step_range

__all__ = ["Inverse", "StepRange", "inverse", "step_range"]
