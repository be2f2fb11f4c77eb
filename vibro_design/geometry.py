"""Explicit base and motor geometry (the paper's lost Fig. 4), adopted here.

Body frame B: origin at the centre (centroid) of the base, in the ground plane; x along the
first translation direction, z up.

Contacts
    A, B, C at the vertices of the equilateral triangle of side l, at polar angles 60, 180 and
    300 deg and distance 2H/3 from the centre (H = sqrt(3)/2 l). The edge AC is perpendicular
    to x, at x = +H/3; vertex B is at x = -2H/3.
Motors
    D, E, F with axes e_i = (cos phi_i, sin phi_i), phi_i = 60, 180, -60 deg (eq. 3). The
    horizontal force of motor i is m r omega^2 sin(theta_i) u_i with u_i = (-sin phi_i, cos
    phi_i), applied at the motor tip p_i, at height h_o.
Motor tips
    p_i = -2 a H e_i: on the lines from the centre to the edge midpoints (polar angles 240, 0
    and 120 deg for D, E, F), at distance 2 a H. Motors D and F then sit at x = -d2 with
    d2 = a H and y = -/+ d1 with d1 = sqrt(3) d2. This is the one layout that keeps the
    threefold symmetry, the mirror symmetry of each translation axis (so a translation
    command gives no yaw moment) and the paper's eqs. (10)-(13) and (21) together; eq. (14)
    then differs (see the errata). For a > 1/6 the tips overhang the edges of the base.
Senses
    A motor spinning with sense s has theta_i = s omega t: translation along 0 deg is
    (D, E, F) = (-1, 0, +1), along 120 deg (+1, -1, 0) (the paper's Fig. 7: omega_d = +2250
    rpm, omega_e = -2250 rpm), along 240 deg (0, +1, -1); reversing a command negates the
    senses. Rotation anticlockwise (+z) is (-1, -1, -1), clockwise (+1, +1, +1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from . import kernel
from .errors import InputError

CONTACTS = ("A", "B", "C")
MOTORS = ("D", "E", "F")
CONTACT_ANGLES_DEG = (60.0, 180.0, 300.0)
PHI_DEG = (60.0, 180.0, -60.0)
DIRECTIONS_DEG = (0, 120, 240)
MODES = ("translation", "rotation")

_TRANSLATION_SENSES = {0: (-1, 0, 1), 120: (1, -1, 0), 240: (0, 1, -1)}

#: unit vectors of the supports A, B, C seen from the centre, shape (3, 2)
CONTACT_DIRECTIONS = np.column_stack(
    [np.cos(np.radians(CONTACT_ANGLES_DEG)), np.sin(np.radians(CONTACT_ANGLES_DEG))]
)
#: motor axes e_i of D, E, F, shape (3, 2)
AXES = np.column_stack([np.cos(np.radians(PHI_DEG)), np.sin(np.radians(PHI_DEG))])
#: directions u_i of the horizontal actuation forces (eq. 3), e_i turned by +90 deg
FORCES = np.column_stack([-AXES[:, 1], AXES[:, 0]])
#: directions of the motor tips from the centre: p_i = -2 a H e_i
TIP_DIRECTIONS = -AXES
#: inverse of the vertical balance matrix [1; y_k; -x_k] for supports at unit distance
CONTACTS_INVERSE = np.linalg.inv(
    np.vstack([np.ones(3), CONTACT_DIRECTIONS[:, 1], -CONTACT_DIRECTIONS[:, 0]])
)


def contact_positions(d) -> np.ndarray:
    """Positions of the supports A, B, C in frame B [m], shape (3, 2)."""
    return kernel.contact_radius(d.l) * CONTACT_DIRECTIONS


def motor_axes(d=None) -> np.ndarray:
    """Unit axis vectors e_i of motors D, E, F, shape (3, 2)."""
    return AXES.copy()


def force_directions(d=None) -> np.ndarray:
    """Unit directions u_i of the horizontal actuation forces (eq. 3), shape (3, 2)."""
    return FORCES.copy()


def motor_tips(d) -> np.ndarray:
    """Positions p_i of the motor tips (where the imbalance force acts) [m], shape (3, 2)."""
    return kernel.tip_radius(d.a, d.l) * TIP_DIRECTIONS


def senses(mode: str = "translation", direction: float = 0, reverse: bool = False) -> np.ndarray:
    """Senses of rotation (D, E, F) for an actuation command.

    Parameters
    ----------
    mode : {"translation", "rotation"}
    direction : {0, 120, 240}
        Translation direction [deg] (ignored for rotation).
    reverse : bool
        Translation: move the other way. Rotation: clockwise instead of anticlockwise.

    Returns
    -------
    numpy.ndarray
        Integer senses in {-1, 0, +1}, shape (3,).
    """
    if mode == "translation":
        try:
            value = float(direction)
        except (TypeError, ValueError):
            value = math.nan
        if not math.isfinite(value):
            raise InputError(
                f"direction {direction}: a translation command runs along 0, 120 or 240 deg",
                "direction",
            )
        key = int(round(value)) % 360
        if key not in _TRANSLATION_SENSES or abs(value % 360 - key) > 1e-9:
            hint = (
                f"; {value % 360:g} deg is {(key + 180) % 360} deg reversed (add reverse)"
                if key in (60, 180, 300) and abs(value % 360 - key) <= 1e-9
                else ""
            )
            raise InputError(
                f"direction {direction}: a translation command runs along 0, 120 or 240 deg"
                f"{hint} (other directions are planned as combinations, see `vibro-design plan`)",
                "direction",
            )
        s = np.array(_TRANSLATION_SENSES[key], dtype=float)
    elif mode == "rotation":
        s = -np.ones(3)
    else:
        raise InputError(f"mode {mode!r}: must be one of {', '.join(MODES)}", "mode")
    return -s if reverse else s


@dataclass(frozen=True)
class Command:
    """An actuation command and the geometric constants of its reduced model.

    Parameters
    ----------
    mode : {"translation", "rotation"}
    direction : {0, 120, 240}
        Translation direction [deg] (0 for rotation).
    reverse : bool
        Backwards (translation) or clockwise (rotation).
    """

    mode: str = "translation"
    direction: float = 0
    reverse: bool = False

    def __post_init__(self) -> None:
        senses(self.mode, self.direction, self.reverse)  # validates
        if self.mode == "rotation":
            object.__setattr__(self, "direction", 0)

    @cached_property
    def senses(self) -> np.ndarray:
        """Senses (D, E, F) in {-1, 0, +1}."""
        return senses(self.mode, self.direction, self.reverse)

    @property
    def nB(self) -> float:
        """Number of spinning motors: their vertical forces add up in phase [-]."""
        return float(np.abs(self.senses).sum())

    @cached_property
    def drive(self) -> tuple[float, float]:
        """(kA0, kA1): the drive per m r omega^2 along the nominal axis is kA0 + kA1 a.

        Translation: the senses' force directions projected on the direction's axis.
        Rotation: their moment about +z at the tips (radius 2 a H), over the supports'
        radius 2H/3, so that q = (2H/3) psi; signed, a reversed command gives kA < 0.
        """
        s = self.senses
        if self.mode == "translation":
            return float((s[:, None] * FORCES).sum(0) @ axis_vector(self.direction)), 0.0
        arm = kernel.tip_radius(1.0, 1.0) / kernel.contact_radius(1.0)  # per unit a
        return 0.0, float((s * cross2(TIP_DIRECTIONS, FORCES)).sum()) * arm

    @property
    def label(self) -> str:
        """E.g. ``translation 120 deg``, ``rotation clockwise``."""
        if self.mode == "rotation":
            return "rotation " + ("clockwise" if self.reverse else "anticlockwise")
        return f"translation {int(self.direction)} deg" + (" reversed" if self.reverse else "")


def axis_vector(direction_deg: float) -> np.ndarray:
    """Unit vector of a direction in the base plane [-], shape (2,)."""
    t = math.radians(direction_deg)
    return np.array([math.cos(t), math.sin(t)])


def cross2(p: np.ndarray, f: np.ndarray) -> np.ndarray:
    """z-component of the planar cross product p x f (broadcasting over leading axes)."""
    return p[..., 0] * f[..., 1] - p[..., 1] * f[..., 0]


def fits_on_base(d) -> bool:
    """True when every motor tip lies on the base (a <= 1/6 in the adopted layout)."""
    return kernel.tip_radius(d.a, d.l) <= kernel.height(d.l) / 3.0 + 1e-15


def describe(d) -> dict:
    """Geometry as plain data (SI), for reports and JSON."""
    return {
        "H_m": d.H,
        "d1_m": d.d1,
        "d2_m": d.d2,
        "tip_radius_m": d.rho,
        "contacts_m": {k: list(map(float, p)) for k, p in zip(CONTACTS, contact_positions(d))},
        "motor_tips_m": {k: list(map(float, p)) for k, p in zip(MOTORS, motor_tips(d))},
        "motor_axes_deg": dict(zip(MOTORS, PHI_DEG)),
        "inertia_kg_m2": d.inertia,
        "area_m2": d.area,
        "tips_on_base": fits_on_base(d),
    }
