"""The paper's 1-DOF platform of Section II (Figs. 1-2), simulated in time.

A platform of mass M on two supports, constrained to the y axis, carries one motor whose mass
m turns at omega in a vertical plane (eqs. 1-2): the lateral force m r omega^2 sin(theta)
against the Coulomb friction of the normal load (M + m) g + m r omega^2 cos(theta), with true
stick (the platform stays at rest while the lateral force is within mu times the load).

This is the kernel's reduced equation with A = m r omega^2, muB = mu m r omega^2,
muW = mu (M + m) g (:mod:`vibro_design.kernel`), so it runs through the simulator's closed-form
phases (:mod:`.closedform`): each slip's velocity and displacement are the kernel's ``G`` and
``X``, it starts where the kernel's ``excess`` turns positive and ends at the root of ``G``;
the forces shown (f_oy, the normal load, the friction) are the kernel's excess of the two
directions, (excess+ - excess-) / 2 and -(excess+ + excess-) / (2 mu).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..kernel import excess
from .closedform import ClosedGlide, _Direction, _up_roots, glide_end

TWO_PI = 2.0 * math.pi


@dataclass
class OneDofRun:
    """Time series of a 1-DOF run (SI): t, y, v, f_oy, N (= f_az + f_bz), friction."""

    t: np.ndarray
    y: np.ndarray
    v: np.ndarray
    f_oy: np.ndarray
    N: np.ndarray
    friction: np.ndarray
    omega: float
    mu: float

    @property
    def steps(self) -> np.ndarray:
        """Net displacement of each full revolution [m]."""
        T = TWO_PI / self.omega
        n = int(math.floor(self.t[-1] / T + 1e-9))
        yk = np.interp(np.arange(n + 1) * T, self.t, self.y)
        return np.diff(yk)


def simulate_1dof(
    M: float,
    m: float,
    r: float,
    mu: float,
    omega: float,
    duration: float,
    g: float = 9.81,
    samples_per_rev: int = 400,
) -> OneDofRun:
    """Simulate the 1-DOF platform of Section II.

    Parameters
    ----------
    M, m : float
        Platform mass and rotating mass [kg].
    r : float
        Eccentric radius [m].
    mu : float
        Friction coefficient [-].
    omega : float
        Spin speed [rad/s] (> 0).
    duration : float
        [s]
    samples_per_rev : int
        Samples of the returned series per revolution.
    """
    if not (omega > 0 and duration > 0):
        raise InputError("1-DOF run: omega and duration must be > 0")
    A = m * r * omega**2
    muB, muW = mu * A, mu * (M + m) * g
    if A >= (M + m) * g:
        raise InputError("1-DOF run: the platform lifts off (m r omega^2 >= (M + m) g)")
    dirs = {}
    for s in (1.0, -1.0):
        # the kernel's excess of direction s as a harmonic c0 + a sin + b cos (probed)
        c0 = float(excess(s, 0.5 * math.pi, A, muB, muW) + excess(s, -0.5 * math.pi, A, muB, muW))
        c0 *= 0.5
        a = float(excess(s, 0.5 * math.pi, A, muB, muW)) - c0
        b = float(excess(s, 0.0, A, muB, muW)) - c0
        dirs[s] = _Direction(np.array([s, 0.0, 0.0]), M, c0, a, b, _up_roots(c0, a, b))
    pieces = []  # (phi0, phi1, s or 0, glide or None, y0)
    phi, phi_end, y = 0.0, omega * duration, 0.0
    while phi < phi_end:
        starts = {s: d.next_up(phi) for s, d in dirs.items()}
        s = min(starts, key=starts.get)
        ps = starts[s]
        if ps >= phi_end:
            pieces.append((phi, phi_end, 0.0, None, y))
            break
        if ps > phi:
            pieces.append((phi, ps, 0.0, None, y))
        k = math.floor(ps / TWO_PI) * TWO_PI
        d = dirs[s]
        pe = glide_end(d, ps - k, 0.0, omega) + k
        glide = ClosedGlide(d, k / omega, ps - k, omega, 0.0, np.array([0.0, 0.0, 0.0]))
        pieces.append((ps, min(pe, phi_end), s, glide, y))
        y = y + s * float(glide.sigma_S(min(pe, phi_end) - k)[1])
        phi = pe
    n = max(2, int(duration * omega / TWO_PI * samples_per_rev) + 1)
    tt = np.linspace(0.0, duration, n)
    yy, vv = np.zeros(n), np.zeros(n)
    moving = np.zeros(n, bool)
    ph = omega * tt
    for p0, p1, s, glide, y0 in pieces:
        sel = (ph >= p0) & (ph <= p1)
        if glide is None:
            yy[sel] = y0
            continue
        sg, S = glide.sigma_S(ph[sel] - (glide.t0 * omega))
        yy[sel], vv[sel] = y0 + s * S, s * sg
        moving[sel] = True
    ep, em = excess(1.0, ph, A, muB, muW), excess(-1.0, ph, A, muB, muW)
    f = 0.5 * (ep - em)
    N = -0.5 * (ep + em) / mu
    fr = np.where(moving & (np.abs(vv) > 0), -np.sign(vv) * mu * N, -f)
    return OneDofRun(t=tt, y=yy, v=vv, f_oy=f, N=N, friction=fr, omega=omega, mu=mu)
