"""The one-degree-of-freedom reduction of the platform for a pure translation or rotation.

For a command that drives a pure translation along an axis (or a pure rotation), every
support slides the same way, so the friction is mu times the total normal load, whatever its
distribution (assumption (vii) of the paper is not needed). The motion obeys

    mass * q'' = kA m r omega^2 sin(theta) - sign(q') mu (W + nB m r omega^2 cos theta)

with theta = omega t, q the displacement along the axis [m] (translation) or the arc length
L psi at the supports [m] (rotation, L the distance of each support from the centre), and

- kA: the drive along the axis per m r omega^2 (sqrt(3) for translation, 3 rho / L for
  rotation; signed: a reversed command has kA < 0),
- nB: the number of spinning motors (their vertical forces add up in phase),
- mass: M (or M + 3m) for translation, I / L^2 for rotation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .design import Design
from .geometry import axis_vector, contact_positions, cross2, force_directions, motor_tips, senses


@dataclass(frozen=True)
class Reduced:
    """Coefficients of the reduced 1-DOF model (see module docstring). SI units."""

    kA: float  #: drive per m r omega^2 along the axis [-]
    nB: float  #: normal-load modulation per m r omega^2 [-]
    W: float  #: static normal load [N]
    mu: float  #: friction coefficient [-]
    mr: float  #: m r [kg m]
    mass: float  #: reduced mass [kg]
    L: float  #: q = L * psi for rotation [m]; 1 for translation
    mode: str  #: "translation" or "rotation"

    @property
    def alpha(self) -> float:
        """Phase of the forward excess force, atan2(mu nB, kA) [rad]."""
        return math.atan2(self.mu * self.nB, self.kA)


def reduce(
    d: Design, mode: str = "translation", direction: float = 0, reverse: bool = False
) -> Reduced:
    """Build the reduced model of a design for an actuation command.

    The drive kA is computed from the geometry (senses, force directions, motor tips), as a
    signed projection on the nominal axis of the command (the direction for translation, +z
    for rotation), so a reversed command gives kA < 0.
    """
    s = senses(mode, direction, reverse)
    u = force_directions(d)
    nB = float(np.abs(s).sum())
    if mode == "translation":
        kA = float((s[:, None] * u).sum(0) @ axis_vector(direction))
        return Reduced(kA, nB, d.W, d.mu, d.m * d.r, d.mass_eff, 1.0, mode)
    p = motor_tips(d)
    L = float(np.hypot(*contact_positions(d)[0]))
    kA = float((s * cross2(p, u)).sum()) / L
    return Reduced(kA, nB, d.W, d.mu, d.m * d.r, d.inertia_eff / L**2, L, mode)
