"""The cycle-level physics, once: every formula of the per-cycle model and its limits.

Each function takes plain numbers, numpy arrays (broadcasting: a batch of designs and
speeds in one call) or CasADi symbols (``SX``/``MX``, for the design NLP) and returns the same
kind; :func:`ns` picks the elementary functions. Nothing else in the package restates these
formulas: the numeric core (:mod:`~vibro_design.statics`, :mod:`~vibro_design.reduced`,
:mod:`~vibro_design.phases`, :mod:`~vibro_design.limits`), the plots, the simulator's
closed-form phases and the optimiser's NLP all call them. The sympy derivation
(:mod:`vibro_design.symbolic`) is their test oracle (``tests/test_kernel.py``).

Symbols are the paper's: r, m, M, l, h_o, a, mu, g (Table 2), omega, theta; H the height of
the base, W = (M + 3m) g the static normal load. The geometry (which way each motor pushes,
where the supports are) enters as the constants of a command
(:class:`vibro_design.geometry.Command`), never typed here.

The reduced model of a pure translation or rotation (see :mod:`vibro_design.reduced`):

    mass q'' = kA m r omega^2 sin(theta) - sign(q') mu (W + nB m r omega^2 cos theta)

In a slip in direction s (= +1 forward, -1 reverse) that starts at rest at theta0, with
A = kA m r omega^2, muB = mu nB m r omega^2 and muW = mu W (all [N]):

    excess_s(theta)  = s A sin(theta) - muB cos(theta) - muW    force beyond the Coulomb limit
    G_s(theta0, th)  = integral of excess_s = mass omega s q'(theta)                  [N rad]
    X_s(theta0, th)  = integral of G_s      = mass omega^2 s (q(theta) - q(theta0))   [N rad^2]

Dividing A, muB, muW by the drive amplitude R = m r omega^2 sqrt(kA^2 + (mu nB)^2) gives
(cos alpha, sin alpha, sin beta): the phase angles depend on alpha = atan2(mu nB, kA) (fixed
by the design and the command) and beta = asin(mu W / R) (falling with omega) alone.
"""

from __future__ import annotations

import math

import numpy as np

SQRT3 = math.sqrt(3.0)
PI = math.pi
TWO_PI = 2.0 * math.pi


# ---------------------------------------------------------------------------- back ends
class _NumpyOps:
    """The elementary functions on numbers and numpy arrays."""

    sin = staticmethod(np.sin)
    cos = staticmethod(np.cos)
    sqrt = staticmethod(np.sqrt)
    atan2 = staticmethod(np.arctan2)
    asin = staticmethod(np.arcsin)
    fmax = staticmethod(np.maximum)
    fmin = staticmethod(np.minimum)
    fabs = staticmethod(np.abs)

    @staticmethod
    def where(cond, a, b):
        return np.where(cond, a, b)


class _CasadiOps:
    """The same names on CasADi symbols (imported on first use)."""

    def __init__(self):
        import casadi

        self.sin, self.cos, self.sqrt = casadi.sin, casadi.cos, casadi.sqrt
        self.atan2, self.asin = casadi.atan2, casadi.asin
        self.fmax, self.fmin, self.fabs = casadi.fmax, casadi.fmin, casadi.fabs
        self.where = casadi.if_else


class _MathOps:
    """The same names on plain Python numbers (math: ten times cheaper than numpy on a
    scalar, for the scalar paths such as the simulator's closed-form phases)."""

    sin, cos, sqrt = staticmethod(math.sin), staticmethod(math.cos), staticmethod(math.sqrt)
    atan2, asin, fabs = staticmethod(math.atan2), staticmethod(math.asin), staticmethod(abs)
    fmax, fmin = staticmethod(max), staticmethod(min)

    @staticmethod
    def where(cond, a, b):
        return a if cond else b


NUMPY = _NumpyOps()
MATH = _MathOps()
_CASADI: list = []
_PLAIN = (float, int)


def ns(*args):
    """The back end for these arguments: CasADi when any is a CasADi object, math when all
    are plain Python numbers, else numpy."""
    plain = True
    for x in args:
        t = type(x)
        if t in _PLAIN:
            continue
        plain = False
        if t.__module__.startswith("casadi"):
            if not _CASADI:
                _CASADI.append(_CasadiOps())
            return _CASADI[0]
    return MATH if plain else NUMPY


# ----------------------------------------------------------------------- design quantities
def height(l):
    """Height H of the equilateral base of side l [m]."""
    return SQRT3 / 2.0 * l


def area(l):
    """Area of the base [m^2]."""
    return SQRT3 / 4.0 * l**2


def contact_radius(l):
    """Distance of each support from the centre, 2H/3 [m]."""
    return 2.0 / 3.0 * height(l)


def tip_radius(a, l):
    """Distance of each motor tip from the centre, 2 a H [m] (adopted geometry)."""
    return 2.0 * a * height(l)


def static_load(M, m, g):
    """Static normal load W = (M + 3m) g [N]."""
    return (M + 3.0 * m) * g


def plate_inertia(M, l):
    """Yaw inertia of a uniform triangular plate, M l^2 / 12 [kg m^2] (the default I)."""
    return M * l**2 / 12.0


def accelerated_mass(M, m, rigid):
    """Mass that accelerates in translation [kg]: M (paper, rigid = 0) or M + 3m (rigid = 1)."""
    return M + rigid * 3.0 * m


def accelerated_inertia(I, m, a, l, rigid):
    """Yaw inertia that accelerates [kg m^2]: I, plus 3 m (2 a H)^2 when the masses ride along."""
    return I + rigid * 3.0 * m * tip_radius(a, l) ** 2


# ------------------------------------------------------------------- reduced coefficients
def drive_coefficient(a, kA0, kA1):
    """Drive kA along the command's axis per m r omega^2 [-]: kA0 + kA1 a.

    Translation: kA1 = 0 (kA0 = sqrt(3) for two motors at 60 deg to the axis); rotation:
    kA0 = 0 (each motor's moment arm is the tip radius 2 a H, over the support radius 2H/3:
    3 a per motor, kA1 = 9 for three).
    """
    return kA0 + kA1 * a


def alpha(kA, nB, mu):
    """Phase of the forward excess force, atan2(mu nB, kA) [rad]."""
    return ns(kA, nB, mu).atan2(mu * nB, kA)


def drive_amplitude(kA, nB, mu, mr, omega):
    """Amplitude R of the drive beyond the static friction, m r omega^2 |(kA, mu nB)| [N]."""
    return mr * omega**2 * ns(kA, nB, mu, mr, omega).sqrt(kA**2 + (mu * nB) ** 2)


def sin_beta(kA, nB, mu, W, mr, omega):
    """sin(beta) = mu W / R: below 1 the platform slips during part of the cycle [-]."""
    return mu * W / drive_amplitude(kA, nB, mu, mr, omega)


def omega_sl_min(kA, nB, mu, W, mr):
    """Lowest speed at which the platform slips at all [rad/s] (eq. 9; rotation eq. 14):
    where the maximum excess force R - mu W reaches zero."""
    f = ns(kA, nB, mu, W, mr)
    return f.sqrt(mu * W / (mr * f.sqrt(kA**2 + (mu * nB) ** 2)))


def theta_sl_min(kA, nB, mu):
    """Angle of the masses at which that first slip happens, alpha + pi/2 [rad] (eq. 8)."""
    return alpha(kA, nB, mu) + PI / 2.0


def omega_hop(W, nB, mr):
    """Lift-off [rad/s]: with nB motors in phase the total normal load W + nB m r omega^2
    cos(theta) reaches zero (rotation: eq. 14's omega_tip)."""
    return ns(W, nB, mr).sqrt(W / (nB * mr))


def theta1(alpha_, beta):
    """Where the forward slip starts from rest, the start of the forward window [rad]."""
    return alpha_ + beta


def step_scale(kA, nB, mu, mr, mass):
    """Displacement per normalised X (X computed with A, muB, muW divided by R) [m/rad^2]:
    m r |(kA, mu nB)| / mass; the step depends on omega only through beta."""
    return mr * ns(kA, nB, mu, mr, mass).sqrt(kA**2 + (mu * nB) ** 2) / mass


# ---------------------------------------------------------------------- phase integrals
def excess(s, th, A, muB, muW):
    """Driving force beyond the Coulomb limit in direction s at theta [N]."""
    f = ns(th, A, muB, muW)
    return s * A * f.sin(th) - muB * f.cos(th) - muW


def G(s, th0, th, A, muB, muW):
    """mass omega s q'(theta) after a slip in direction s from rest at th0 [N rad]."""
    f = ns(th0, th, A, muB, muW)
    return s * A * (f.cos(th0) - f.cos(th)) - muB * (f.sin(th) - f.sin(th0)) - muW * (th - th0)


def X(s, th0, th, A, muB, muW):
    """mass omega^2 s (q(theta) - q(th0)) for a slip in direction s from rest at th0
    [N rad^2]."""
    f = ns(th0, th, A, muB, muW)
    dt = th - th0
    s0, c0 = f.sin(th0), f.cos(th0)
    return (
        s * A * (dt * c0 - (f.sin(th) - s0)) - muB * (c0 - f.cos(th) - dt * s0) - muW * dt**2 / 2.0
    )


def normalised(alpha_, beta):
    """(A, muB, muW) divided by the drive amplitude R: (cos alpha, sin alpha, sin beta)."""
    f = ns(alpha_, beta)
    return f.cos(alpha_), f.sin(alpha_), f.sin(beta)


def reverse_window_start(alpha_, beta):
    """Where the reverse window opens [rad]: the forward window shifted by pi - 2 alpha."""
    return theta1(alpha_, beta) + PI - 2.0 * alpha_


def reverse_window_end(alpha_, beta):
    """Where the reverse window closes, alpha_- + pi - beta with alpha_- = pi - alpha [rad]."""
    return TWO_PI - alpha_ - beta


def onset_gap(alpha_, beta):
    """Forward velocity (normalised G) when the reverse window opens, for a forward slip from
    rest at theta1 [rad]. Negative: the slips are separated by a stick and cancel; zero at
    omega_onset; positive: net forward motion. Decreasing in beta on (alpha, pi/2)."""
    A, muB, muW = normalised(alpha_, beta)
    return G(1.0, theta1(alpha_, beta), reverse_window_start(alpha_, beta), A, muB, muW)


def onset_gap_slope(alpha_, beta):
    """d onset_gap / d beta [rad] (the excess at theta1 is zero; muW = sin beta)."""
    A, muB, muW = normalised(alpha_, beta)
    th_r = reverse_window_start(alpha_, beta)
    return excess(1.0, th_r, A, muB, muW) - (PI - 2.0 * alpha_) * ns(alpha_, beta).cos(beta)


# ------------------------------------------------------------------------------ statics
def loads(sin_i, cos_i, w2_i, act_i, m, M, r, l, h_o, a, g, axes, forces):
    """Vertical force and tilt moments that the three supports must balance.

    Parameters
    ----------
    sin_i, cos_i : sequences of three
        sin and cos of the mass angles of motors D, E, F (0 = mass at the bottom).
    w2_i : sequence of three
        Squared spin speeds [rad^2/s^2].
    act_i : sequence of three
        1 for a spinning motor, 0 for one at rest (its mass hangs at the bottom).
    m, M, r, l, h_o, a, g
        Design parameters [SI].
    axes, forces : array (3, 2)
        Motor axes e_i and directions u_i of the horizontal actuation forces (geometry).

    Returns
    -------
    Fz, Mx, My
        Downward force [N] and the moments about x and y [N m] of everything but the
        reactions, about the centre of the ground plane. The actuation forces and moments of
        eq. (3) act at the motor tips p_i = -2 a H e_i, at height h_o.
    """
    mr = m * r
    rho = tip_radius(a, l)
    Fz, Mx, My = M * g, 0.0, 0.0
    for i in range(3):
        ex, ey = float(axes[i][0]), float(axes[i][1])
        ux, uy = float(forces[i][0]), float(forces[i][1])
        fh = act_i[i] * mr * w2_i[i] * sin_i[i]  # horizontal force along u_i
        fz = -m * g - act_i[i] * mr * w2_i[i] * cos_i[i]
        n = -act_i[i] * m * g * r * sin_i[i]  # the motor's moment, along e_i
        Fz = Fz - fz
        Mx = Mx + (-rho * ey) * fz - h_o * fh * uy + n * ex
        My = My + h_o * fh * ux + rho * ex * fz + n * ey
    return Fz, Mx, My


def reactions(Fz, Mx, My, l, contacts_inverse):
    """Normal reactions (N_A, N_B, N_C) [N] from the loads (three supports: determinate).

    ``contacts_inverse`` is the inverse of the balance matrix of supports at unit distance
    (geometry); at distance 2H/3 the moment rows scale by 1/(2H/3).
    """
    Rc = contact_radius(l)
    rhs = (Fz, -Mx / Rc, -My / Rc)
    Ai = contacts_inverse
    return [sum(float(Ai[k][j]) * rhs[j] for j in range(3)) for k in range(3)]


def reaction_harmonics(senses, m, M, r, l, h_o, a, g, axes, forces, contacts_inverse):
    """N_k(theta) = c0_k + (as_k + bs_k omega^2) sin(theta) + bc_k omega^2 cos(theta).

    With the masses in phase (theta_i = s_i theta) every load is affine in sin(theta) and
    cos(theta) and in omega^2, so is every reaction; the coefficients are read off
    :func:`loads` exactly, by evaluating it at (sin, cos, omega^2) in {0, 1}.

    Returns
    -------
    c0, as_, bs, bc : lists of three
        [N], [N], [N s^2], [N s^2] for supports A, B, C.
    """
    s = [float(v) for v in senses]
    act = [abs(v) for v in s]

    def N(S, C, w2):
        # an idle motor's mass hangs at the bottom: sin 0, cos 1 (its terms carry act = 0)
        sin_i = [si * S for si in s]
        cos_i = [ai * C + (1.0 - ai) for ai in act]
        F = loads(sin_i, cos_i, [w2] * 3, act, m, M, r, l, h_o, a, g, axes, forces)
        return reactions(*F, l, contacts_inverse)

    # no load depends on omega^2 alone (sin = cos = 0 removes every actuation term); the
    # speed terms are read at omega^2 = W / (m r), where they are of the order of the weight,
    # so that the differences keep their precision
    w_ref = static_load(M, m, g) / (m * r)
    c0 = N(0.0, 0.0, 0.0)
    n_s0, n_s1, n_c1 = N(1.0, 0.0, 0.0), N(1.0, 0.0, w_ref), N(0.0, 1.0, w_ref)
    as_ = [n_s0[k] - c0[k] for k in range(3)]
    bs = [(n_s1[k] - n_s0[k]) / w_ref for k in range(3)]
    bc = [(n_c1[k] - c0[k]) / w_ref for k in range(3)]
    return c0, as_, bs, bc


def min_reaction(c0, cs, cc):
    """Smallest value over a cycle of c0 + cs sin(theta) + cc cos(theta) [N]."""
    return c0 - ns(c0, cs, cc).sqrt(cs**2 + cc**2)


def tip_speed_squared(c0, as_, bs, bc):
    """omega^2 at which the minimum over a cycle of one reaction reaches zero [rad^2/s^2].

    min N = c0 - |(as_ + bs w, bc w)| = 0 with w = omega^2 is the quadratic
    (bs^2 + bc^2) w^2 + 2 as_ bs w + as_^2 - c0^2 = 0. A standing platform has as_^2 < c0^2,
    so the roots have opposite signs; the positive one is taken in the form free of
    cancellation (q = -(qb + sign(qb) sqrt(disc)) / 2, roots q / qa and qc / q). Infinite
    when the support never unloads (qa = 0); zero when it is unloaded at rest (the motor
    moments alone tip the base).
    """
    f = ns(c0, as_, bs, bc)
    if f is MATH:  # the numpy form handles the special cases (no root, unloaded at rest)
        c0, as_, bs, bc, f = (*(np.float64(v) for v in (c0, as_, bs, bc)), NUMPY)
    qa = bs**2 + bc**2
    qb = 2.0 * as_ * bs
    qc = as_**2 - c0**2
    disc = f.sqrt(f.fmax(qb**2 - 4.0 * qa * qc, 0.0))
    q = -0.5 * (qb + f.where(qb >= 0, 1.0, -1.0) * disc)
    if f is NUMPY:
        with np.errstate(divide="ignore", invalid="ignore"):
            r1, r2 = q / qa, qc / q
        r1 = np.where(np.isfinite(r1) & (r1 > 0), r1, np.inf)
        r2 = np.where(np.isfinite(r2) & (r2 > 0), r2, np.inf)
        w = np.where(qa > 0, np.minimum(r1, r2), np.inf)
        return np.where(qc >= 0, 0.0, w)
    # symbolic: a standing platform (qc < 0) whose support does unload (qa > 0); the root
    # qc / q is the positive one when qb >= 0, q / qa otherwise
    return f.where(qb >= 0, qc / q, q / qa)


def tip_angle(as_, bs, bc, w2):
    """Mass angle at which a reaction is smallest at omega^2 = w2 [rad] (in (-pi, pi])."""
    return ns(as_, bs, bc, w2).atan2(-(as_ + bs * w2), -(bc * w2))
