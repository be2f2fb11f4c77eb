"""The one-degree-of-freedom reduction of the platform for a pure translation or rotation.

For a command that drives a pure translation along an axis (or a pure rotation), every
support slides the same way, so the friction is mu times the total normal load, whatever its
distribution (assumption (vii) of the paper is not needed). The motion obeys

    mass * q'' = kA m r omega^2 sin(theta) - sign(q') mu (W + nB m r omega^2 cos theta)

with theta = omega t, q the displacement along the axis [m] (translation) or the arc length
L psi at the supports [m] (rotation, L = 2H/3 the distance of each support from the centre),
and

- kA: the drive along the axis per m r omega^2 (sqrt(3) for translation, 9 a for rotation;
  signed: a reversed command has kA < 0), from the command's geometry,
- nB: the number of spinning motors (their vertical forces add up in phase),
- mass: M (or M + 3m) for translation, I / L^2 (or (I + 3 m (2aH)^2) / L^2) for rotation.

The reduced model also carries the harmonics of the three support reactions over a cycle
(tipping), so that a command is reduced once and every limit and cycle is computed on it.
Built by :func:`reduce` from a :class:`~vibro_design.design.Design`, a batch of designs
(:class:`~vibro_design.design.Params` of arrays) or CasADi symbols: every coefficient comes
from :mod:`vibro_design.kernel`.
"""

from __future__ import annotations

from dataclasses import dataclass

from . import kernel
from .design import Design, Params
from .geometry import AXES, CONTACTS_INVERSE, FORCES, Command


@dataclass(frozen=True)
class Reduced:
    """Coefficients of the reduced 1-DOF model of one command (see module docstring).

    Every field is a number, an array (one entry per design of a batch) or a CasADi
    expression. SI units.
    """

    kA: object  #: drive per m r omega^2 along the axis [-]
    nB: float  #: normal-load modulation per m r omega^2 [-]
    W: object  #: static normal load [N]
    mu: object  #: friction coefficient [-]
    mr: object  #: m r [kg m]
    mass: object  #: reduced mass [kg]
    L: object  #: q = L * psi for rotation [m]; 1 for translation
    mode: str  #: "translation" or "rotation"
    c0: tuple = ()  #: static reactions of A, B, C [N]
    as_: tuple = ()  #: reaction harmonics from the motor moments, sin term [N]
    bs: tuple = ()  #: sin term per omega^2 [N s^2]
    bc: tuple = ()  #: cos term per omega^2 [N s^2]
    omega_motor: object = float("inf")  #: the motor's speed limit [rad/s]
    command: Command | None = None

    @property
    def alpha(self):
        """Phase of the forward excess force, atan2(mu nB, |kA|) [rad]."""
        return kernel.alpha(abs(self.kA), self.nB, self.mu)

    @property
    def scale(self):
        """Step per normalised displacement integral [m/rad^2] (rotation: of arc length)."""
        return kernel.step_scale(self.kA, self.nB, self.mu, self.mr, self.mass)


def reduce(
    d: Design | Params,
    mode: str | Command = "translation",
    direction: float = 0,
    reverse: bool = False,
) -> Reduced:
    """Reduce a design (or a batch, or symbols) for an actuation command.

    Parameters
    ----------
    d : Design or Params
    mode : {"translation", "rotation"} or Command
    direction : {0, 120, 240}
        Translation direction [deg].
    reverse : bool
        Backwards (translation) or clockwise (rotation).
    """
    cmd = mode if isinstance(mode, Command) else Command(mode, direction, reverse)
    p = Params.of(d) if isinstance(d, Design) else d
    kA0, kA1 = cmd.drive
    kA = kernel.drive_coefficient(p.a, kA0, kA1)
    W = kernel.static_load(p.M, p.m, p.g)
    if cmd.mode == "translation":
        L = 1.0
        mass = kernel.accelerated_mass(p.M, p.m, p.rigid)
    else:
        L = kernel.contact_radius(p.l)
        mass = kernel.accelerated_inertia(p.I, p.m, p.a, p.l, p.rigid) / L**2
    c0, as_, bs, bc = kernel.reaction_harmonics(
        cmd.senses, p.m, p.M, p.r, p.l, p.h_o, p.a, p.g, AXES, FORCES, CONTACTS_INVERSE
    )
    return Reduced(
        kA=kA,
        nB=cmd.nB,
        W=W,
        mu=p.mu,
        mr=p.m * p.r,
        mass=mass,
        L=L,
        mode=cmd.mode,
        c0=tuple(c0),
        as_=tuple(as_),
        bs=tuple(bs),
        bc=tuple(bc),
        omega_motor=p.omega_motor_max,
        command=cmd,
    )
