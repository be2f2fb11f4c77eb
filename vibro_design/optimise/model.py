"""CasADi expressions of the cycle-level dynamics and the operating limits (translation +x).

Everything here mirrors the numeric core (:mod:`vibro_design.cycle`, :mod:`vibro_design.limits`,
:mod:`vibro_design.statics`) as smooth closed forms, so that the NLP carries the physics itself.

Reduced model, normalised by the drive amplitude m r omega^2 (translation along 0 deg: senses
(D, E, F) = (-1, 0, +1), kA = sqrt(3), nB = 2):

    q        = W / (m r omega^2)                           static load per drive amplitude [-]
    e_s(th)  = s kA sin th - mu q - mu nB cos th           excess force beyond Coulomb [-]
    G_s      = s kA (cos th0 - cos th) - mu q (th - th0) - mu nB (sin th - sin th0)
             = mass omega s v / (m r omega^2)              [rad]
    X_s      = s kA ((th-th0) cos th0 - (sin th - sin th0)) - mu q (th-th0)^2 / 2
               - mu nB (-(cos th - cos th0) - (th-th0) sin th0)
             = mass omega^2 s x / (m r omega^2)            [rad^2]
    step     = m r (X_+(th1, th2) - X_-(th2, th3)) / mass  [m]

so the phase angles depend on (mu, q) only. The paper's pattern (Fig. 5) is the forward slip
from th1 = alpha + beta (f1: e_+(th1) = 0, beta in (0, pi/2)) to th2 (f2: G_+(th1, th2) = 0),
ending inside the reverse window (pi - 2 alpha + th1, 2 pi - th1) so that the reverse slip
starts at once, and the reverse slip from th2 to th3 (f3: G_-(th2, th3) = 0), ending after that
window and before the next cycle (th3 <= th1 + 2 pi).

The functions take CasADi symbols (SX/MX) or plain floats.
"""

from __future__ import annotations

import math

import numpy as np

KA = math.sqrt(3.0)  #: drive per m r omega^2 along +x (two motors at 60 deg to the axis) [-]
NB = 2.0  #: spinning motors (their vertical forces add in phase) [-]
TWO_PI = 2.0 * math.pi
SENSES = (-1.0, 0.0, 1.0)  #: translation +x: motors D, E, F
PHI = np.radians([60.0, 180.0, -60.0])  #: motor axis angles (eq. 3)
CONTACT_ANGLES = np.radians([60.0, 180.0, 300.0])

# inverse of the support-balance matrix for contacts at unit distance (statics._inverse):
# A(R) = diag(1, R, R) A1  =>  A(R)^-1 = A1^-1 diag(1, 1/R, 1/R)
_A1 = np.vstack([np.ones(3), np.sin(CONTACT_ANGLES), -np.cos(CONTACT_ANGLES)])
_A1_INV = np.linalg.inv(_A1)


def _ca():
    import casadi

    return casadi


# ----------------------------------------------------------------------- cycle-level model
def alpha(mu):
    """Phase of the forward excess force, atan2(mu nB, kA) [rad]."""
    return _ca().atan2(mu * NB, KA)


def excess(s, mu, q, th):
    """Excess driving force beyond the Coulomb limit in direction s, per m r omega^2 [-]."""
    ca = _ca()
    return s * KA * ca.sin(th) - mu * q - mu * NB * ca.cos(th)


def G(s, mu, q, th0, th):
    """mass omega s v / (m r omega^2) at th, slip in direction s from rest at th0 [rad]."""
    ca = _ca()
    return (
        s * KA * (ca.cos(th0) - ca.cos(th))
        - mu * q * (th - th0)
        - mu * NB * (ca.sin(th) - ca.sin(th0))
    )


def X(s, mu, q, th0, th):
    """mass omega^2 s x / (m r omega^2), slip in direction s from th0 to th [rad^2]."""
    ca = _ca()
    dt = th - th0
    return (
        s * KA * (dt * ca.cos(th0) - (ca.sin(th) - ca.sin(th0)))
        - mu * q * dt**2 / 2.0
        - mu * NB * (-(ca.cos(th) - ca.cos(th0)) - dt * ca.sin(th0))
    )


def net_step_normalised(mu, q, th1, th2, th3):
    """(X_+(th1, th2) - X_-(th2, th3)): the net step times mass / (m r) [rad^2]."""
    return X(1.0, mu, q, th1, th2) - X(-1.0, mu, q, th2, th3)


def cycle_constraints(mu, q, th1, th2, th3, n_path: int = 16):
    """The cycle equations and the phase-pattern constraints of the forward-reverse pattern.

    Returns
    -------
    dict
        name -> (expression, lower, upper). ``f1``-``f3``: the cycle equations (eq. 22);
        ``beta``: th1 - alpha in [0, pi/2] (rising branch); ``reverse_start``: th2 after the
        reverse window opens (the forward slip runs into it, so the reverse starts at once at
        th2: a non-zero net step); ``reverse_window``: th2 before the window closes (else the
        pattern is forward-only); ``reverse_end``: th3 after the window closes (a real reverse
        slip, not the trivial root th3 = th2); ``stick``: th3 <= th1 + 2 pi (the platform
        sticks before the next cycle); ``first_crossing``: G_+ > 0 on (th1, th2) and G_- > 0
        on (th2, th3), sampled at ``n_path`` interior points of a normalised coordinate. The
        window bounds imply first crossings already (G_s rises inside its window and falls
        monotonically outside it); the samples guard the solver's iterates.
    """
    ca = _ca()
    al = alpha(mu)
    out = {
        "f1": (excess(1.0, mu, q, th1), 0.0, 0.0),
        "f2": (G(1.0, mu, q, th1, th2), 0.0, 0.0),
        "f3": (G(-1.0, mu, q, th2, th3), 0.0, 0.0),
        "beta": (th1 - al, 0.0, math.pi / 2.0),
        "reverse_start": (th2 - (th1 + math.pi - 2.0 * al), 0.0, math.inf),
        "reverse_window": (TWO_PI - th1 - th2, 0.0, math.inf),
        "reverse_end": (th3 - (TWO_PI - th1), 0.0, math.inf),
        "stick": (th1 + TWO_PI - th3, 0.0, math.inf),
    }
    if n_path:
        tau = np.arange(1, n_path + 1) / (n_path + 1.0)
        gp = [G(1.0, mu, q, th1, th1 + (th2 - th1) * t) for t in tau]
        gm = [G(-1.0, mu, q, th2, th2 + (th3 - th2) * t) for t in tau]
        out["first_crossing"] = (ca.vertcat(*gp, *gm), 0.0, math.inf)
    return out


def onset_constraints(mu, q, th1):
    """At omega_onset the forward slip ends exactly where the reverse window opens.

    ``f1o``: e_+(th1) = 0; ``onset``: G_+(th1, th1 + pi - 2 alpha) = 0 (alpha does not depend
    on omega); ``beta_o``: th1 - alpha in [0, pi/2].
    """
    al = alpha(mu)
    return {
        "f1o": (excess(1.0, mu, q, th1), 0.0, 0.0),
        "onset": (G(1.0, mu, q, th1, th1 + math.pi - 2.0 * al), 0.0, 0.0),
        "beta_o": (th1 - al, 0.0, math.pi / 2.0),
    }


# -------------------------------------------------------------------------------- tipping
def _loads(S, C, w2, m, M, r, l, h_o, a, g):
    """Vertical force and tilt moments (statics.loads) for translation +x.

    S, C stand for sin(theta), cos(theta) of the imbalance masses (sense +1); the expressions
    are affine in (S, C), which :func:`reaction_coefficients` exploits.
    """
    H = math.sqrt(3.0) / 2.0 * l
    mr = m * r
    Fz = M * g
    Mx = 0.0
    My = 0.0
    for s, phi in zip(SENSES, PHI):
        e = (math.cos(phi), math.sin(phi))
        u = (-math.sin(phi), math.cos(phi))
        px, py = -2.0 * a * H * e[0], -2.0 * a * H * e[1]
        act = abs(s)
        fh = act * mr * w2 * s * S  # sin(s theta) = s sin(theta) for s = +-1
        fz = -m * g - act * mr * w2 * C  # cos(s theta) = cos(theta)
        n = -act * m * g * r * s * S
        Fz = Fz - fz
        Mx = Mx + py * fz - h_o * fh * u[1] + n * e[0]
        My = My + h_o * fh * u[0] - px * fz + n * e[1]
    return Fz, Mx, My


def reactions(S, C, w2, m, M, r, l, h_o, a, g):
    """Normal reactions (N_A, N_B, N_C) [N] at sin/cos of the imbalance angle S, C."""
    Fz, Mx, My = _loads(S, C, w2, m, M, r, l, h_o, a, g)
    R = 2.0 / 3.0 * (math.sqrt(3.0) / 2.0 * l)
    rhs = (Fz, -Mx / R, -My / R)
    return [sum(_A1_INV[k, j] * rhs[j] for j in range(3)) for k in range(3)]


def reaction_coefficients(w2, m, M, r, l, h_o, a, g):
    """N_k(theta) = c0_k + cs_k sin(theta) + cc_k cos(theta) for each support k = A, B, C.

    Returns three lists (c0, cs, cc) of three expressions [N], affine in omega^2.
    """
    base = reactions(0.0, 0.0, w2, m, M, r, l, h_o, a, g)
    ns = reactions(1.0, 0.0, w2, m, M, r, l, h_o, a, g)
    nc = reactions(0.0, 1.0, w2, m, M, r, l, h_o, a, g)
    cs = [ns[k] - base[k] for k in range(3)]
    cc = [nc[k] - base[k] for k in range(3)]
    return base, cs, cc


def min_reactions(w2, m, M, r, l, h_o, a, g):
    """Minimum over the cycle of each normal reaction, c0 - sqrt(cs^2 + cc^2) [N] (3 exprs)."""
    ca = _ca()
    c0, cs, cc = reaction_coefficients(w2, m, M, r, l, h_o, a, g)
    return [c0[k] - ca.sqrt(cs[k] ** 2 + cc[k] ** 2) for k in range(3)]


def omega_tip_closed_form(d) -> float:
    """Tipping speed of a design from the closed form min_k (c0 - |(cs, cc)|) = 0 [rad/s].

    An independent path to :func:`vibro_design.limits.omega_tip` (grid + golden section);
    used by the tests and for initial guesses.
    """
    from scipy.optimize import brentq

    def f(w2):
        mins = min_reactions(w2, d.m, d.M, d.r, d.l, d.h_o, d.a, d.g)
        return float(min(float(v) for v in mins))

    hop2 = d.W / (NB * d.m * d.r)
    if f(hop2) > 0:
        return math.sqrt(hop2)
    return math.sqrt(brentq(f, 0.0, hop2, xtol=1e-14 * hop2, rtol=1e-15))


# ------------------------------------------------------------------------------- geometry
MOTOR_DIAMETER = 4.0e-3  #: SE-S4E, Table 1 [m]
MOTOR_LENGTH = 14.4e-3  #: SE-S4E, Table 1 [m]


def paper_eq13(mu, h_o, l, a) -> float:
    """The paper's printed slip-before-tip condition (13), as lhs - rhs (>= 0 when it holds)."""
    H = math.sqrt(3.0) / 2.0 * l
    return (
        (math.sqrt(3.0) / (2.0 * mu)) ** 2
        + 1.0
        - ((3.0 * math.sqrt(3.0) * h_o / (2.0 * H)) ** 2 + (1.0 + 3.0 * a) ** 2)
    )
