"""Symbols, the adopted geometry and the Newton-Euler equations (eqs. 3-5) in sympy.

Everything here is built from first principles: the imbalance force and moment of a motor
(eq. 3) from the kinematics of a point mass on a circle, the reactions of the three supports
from the tilt part of eqs. (4)-(5), and the slip dynamics from the in-plane part. The geometry
is the adopted one of :mod:`vibro_design.geometry` (contacts at 60/180/300 deg, distance 2H/3;
motor axes e_i at phi_i = 60/180/-60 deg; tips p_i = -2 a H e_i at height h_o).

Conventions: theta is the angle of an imbalance mass from the downward vertical; a motor with
sense s_i has theta_i = s_i theta (s in {-1, 0, +1}; s = 0: at rest, mass at the bottom).
The base's own inertial force is taken in the ground plane (as eqs. (10)-(12) do).
"""

from __future__ import annotations

from functools import cache

import sympy as sp

# ------------------------------------------------------------------------------ symbols
r, m, M, H, h_o, a, mu, g = sp.symbols("r m M H h_o a mu g", positive=True)
I, omega = sp.symbols("I omega", positive=True)
theta = sp.Symbol("theta", real=True)
l = sp.Symbol("l", positive=True)  # side of the base: H = sqrt(3)/2 l
d1, d2 = sp.symbols("d_1 d_2", positive=True)
th1, th2, th3 = sp.symbols("theta_1 theta_2 theta_3", real=True)
#: senses and activities of the motors D, E, F (activity q_i = |s_i|)
sD, sE, sF = sp.symbols("s_D s_E s_F", real=True)
qD, qE, qF = sp.symbols("q_D q_E q_F", nonnegative=True)

W = g * (M + 3 * m)  #: static normal load (M + 3m) g [N]
CONTACTS = ("A", "B", "C")
MOTORS = ("D", "E", "F")
CONTACT_ANGLES = (sp.pi / 3, sp.pi, 5 * sp.pi / 3)
PHI = (sp.pi / 3, sp.pi, -sp.pi / 3)

#: senses (D, E, F) of the commands (vibro_design.geometry.senses)
COMMANDS = {
    "translation 0": (-1, 0, 1),
    "translation 120": (1, -1, 0),
    "translation 240": (0, 1, -1),
    "rotation": (-1, -1, -1),
}


def zhat():
    return sp.Matrix([0, 0, 1])


def contact(k: int) -> sp.Matrix:
    """Position of support k (A, B, C) in frame B, on the ground [m]."""
    ang = CONTACT_ANGLES[k]
    R = 2 * H / 3
    return sp.Matrix([R * sp.cos(ang), R * sp.sin(ang), 0])


def axis(i: int) -> sp.Matrix:
    """Unit axis e_i of motor i (D, E, F)."""
    return sp.Matrix([sp.cos(PHI[i]), sp.sin(PHI[i]), 0])


def force_dir(i: int) -> sp.Matrix:
    """u_i = z x e_i: the horizontal direction in the plane of rotation of motor i."""
    return zhat().cross(axis(i))


def tip(i: int) -> sp.Matrix:
    """Motor tip p_i = -2 a H e_i, at height h_o [m]."""
    return -2 * a * H * axis(i) + h_o * zhat()


def point_mass(i, th, w):
    """Force and moment of the imbalance mass of motor i on the platform (eq. 3).

    The mass m sits at rho = r (sin th u_i - cos th z) from the axis and circles at constant
    speed w: its acceleration is -w^2 rho. The platform supplies m (acc - gvec), so the mass
    pushes back with f = -m (acc - gvec) = m w^2 rho - m g z, at the mass; about the axis point
    the moment is rho x f.

    Parameters
    ----------
    i : int or sympy.Matrix
        Motor index (D, E, F) or its unit axis e (any symbolic direction).
    th, w : sympy expressions
        Angle of the mass [rad] and spin speed [rad/s].

    Returns
    -------
    f, n : sympy.Matrix (3x1)
        Force [N] and moment about the motor tip [N m] in frame B.
    """
    e = axis(i) if isinstance(i, int) else i
    u = zhat().cross(e)
    rho = r * (sp.sin(th) * u - sp.cos(th) * zhat())
    acc = -(w**2) * rho
    f = -m * (acc - (-g) * zhat())
    n = rho.cross(f)
    return f.applyfunc(sp.expand), n.applyfunc(sp.expand)


@cache
def actuation(senses: tuple = (sD, sE, sF), active: tuple = (qD, qE, qF)):
    """Forces and moments of the three motors for senses s_i and activities q_i.

    A motor with activity q (1 spinning, 0 at rest) spins at q omega; sin(s theta) = s sin theta
    and cos(s theta) = cos theta for s in {-1, 0, 1}, so the result is polynomial in (s, q).
    """
    out = []
    w = sp.Symbol("w_", positive=True)
    for i in range(3):
        f, n = point_mass(i, theta, w)
        sub = {w**2: active[i] * omega**2}
        f = f.subs(sub)
        n = n.subs(sub)
        # theta_i = s_i theta
        f = f.subs({sp.sin(theta): senses[i] * sp.sin(theta)})
        n = n.subs({sp.sin(theta): senses[i] * sp.sin(theta)})
        out.append((sp.expand(f), sp.expand(n)))
    return tuple(out)


@cache
def reactions(senses: tuple = (sD, sE, sF), active: tuple = (qD, qE, qF), moments: bool = True):
    """Normal reactions (N_A, N_B, N_C) from eqs. (4)-(5) without tilt.

    Vertical force balance (z part of eq. 4) and the x, y parts of eq. (5) with no tilt
    acceleration: sum of the moments about the centre of the ground plane of the reactions,
    the weight M g (at the centre, on the ground plane) and the actuation of eq. (3) is zero.
    ``moments=False`` drops the motor moments n_i (the printed eqs. (10)-(12) have none).
    """
    N = sp.symbols("N_A N_B N_C")
    F = sp.Matrix([0, 0, 0])
    T = sp.Matrix([0, 0, 0])
    for k in range(3):
        fk = sp.Matrix([0, 0, N[k]])
        F += fk
        T += contact(k).cross(fk)
    F += sp.Matrix([0, 0, -M * g])
    for i, (f, n) in enumerate(actuation(senses, active)):
        F += f
        T += tip(i).cross(f) + (n if moments else sp.zeros(3, 1))
    A, b = sp.linear_eq_to_matrix([F[2], T[0], T[1]], N)
    sol = A.LUsolve(b)
    return tuple(sp.expand(x) for x in sol)


@cache
def drive(senses: tuple):
    """In-plane drive of a command: (force along x, force along y, torque about z) [N, N m].

    The x, y parts of eq. (4) and the z part of eq. (5), without the support forces.
    """
    F = sp.Matrix([0, 0, 0])
    T = sp.Matrix([0, 0, 0])
    act = tuple(abs(s) for s in senses)
    for i, (f, n) in enumerate(actuation(tuple(senses), act)):
        F += f
        T += tip(i).cross(f) + n
    return sp.expand(F[0]), sp.expand(F[1]), sp.expand(T[2])


def normal_total(senses: tuple):
    """Total normal load N_A + N_B + N_C of a command [N]."""
    act = tuple(abs(s) for s in senses)
    return sp.expand(sum(reactions(tuple(senses), act)))


def gyroscopic(Ixx, Iyy, Izz, Ixy, Ixz, Iyz, psid):
    """The term w x I w of eq. (5) for w = (0, 0, psi')."""
    Im = sp.Matrix([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]])
    w = sp.Matrix([0, 0, psid])
    return w.cross(Im * w)
