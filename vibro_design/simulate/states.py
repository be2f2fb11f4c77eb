"""The pieces of a simulated motion: phases, raw events and the integrator's state, and the
speeds that separate sliding from rest (shared by :mod:`.integrator`, :mod:`.glide` and
:mod:`.closedform`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

V_START = 1e-13  # [m/s] initial speed of a slip phase started from rest
V_REG = 1e-11  # [m/s] general slip: friction direction c / sqrt(|c|^2 + V_REG^2)
V_LOW = 1e-10  # [m/s] general slip: a support slower than this has stopped
HELD = 1e-8  # [m/s] general slip: a support slower, while another is 100 times faster, is held


@dataclass
class Phase:
    """One smooth piece of the motion."""

    t0: float
    t1: float
    kind: str  # "glide", "slip", "stick"
    kin: object
    y0: np.ndarray  # state at t0 (x, y, psi, vx, vy, psi_dot)
    sol: object = None  # dense output (slip: 6 states; glide: x, y, psi, sigma)
    xi: np.ndarray | None = None  # glide twist direction


@dataclass
class RawEvent:
    t: float
    kind: str
    supports: tuple
    theta: tuple


@dataclass
class State:
    mode: str  # "stick", "glide", "slip"
    y: np.ndarray
    lifted: np.ndarray = field(default_factory=lambda: np.zeros(3, bool))
    xi: np.ndarray | None = None  # glide: body twist direction (vx, vy, omega), |(v, omega L)| = 1
