"""The paper's 1-DOF platform of Section II (Figs. 1-2), simulated in time.

A platform of mass M on two supports, constrained to the y axis, carries one motor whose mass
m turns at omega in a vertical plane (eqs. 1-2):

    f_oy = m r omega^2 sin(theta),   f_oz = -m g - m r omega^2 cos(theta),  theta = omega t
    M y'' = f_oy - sign(y') mu (f_az + f_bz),   f_az + f_bz = M g - f_oz

with true Coulomb stick: the platform stays at rest while |f_oy| <= mu (f_az + f_bz).
Integrated phase by phase (solve_ivp DOP853 with events: velocity reaching zero, re-slip at
|f_oy| = mu N found by Brent's method on a sampled bracket).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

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
    """
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    if not (omega > 0 and duration > 0):
        raise InputError("1-DOF run: omega and duration must be > 0")
    W = (M + m) * g
    mr = m * r
    if mr * omega**2 >= W:
        raise InputError("1-DOF run: the platform lifts off (m r omega^2 >= (M + m) g)")

    def fo(t):
        th = omega * t
        return mr * omega**2 * np.sin(th), W + mr * omega**2 * np.cos(th)

    def excess(t):
        f, N = fo(t)
        return abs(f) - mu * N

    T = TWO_PI / omega
    h = T / 200
    t = 0.0
    pieces = []  # (t0, t1, sol or None, y0)
    y = 0.0
    while t < duration:
        # stick: find the next re-slip
        ts = np.arange(t, duration + h, h)
        ts[-1] = min(ts[-1], duration)
        ex = excess(ts)
        idx = np.nonzero(ex > 0)[0]
        if idx.size == 0:
            pieces.append((t, duration, None, y))
            break
        i = idx[0]
        t_s = t if i == 0 else brentq(excess, ts[i - 1], ts[i], xtol=1e-15)
        pieces.append((t, t_s, None, y))
        s = 1.0 if fo(t_s)[0] > 0 else -1.0

        def rhs(tt, z, s=s):
            f, N = fo(tt)
            return [z[1], (f - s * mu * N) / M]

        def stop(tt, z, s=s):
            return s * z[1]

        stop.terminal = True
        stop.direction = -1.0
        sol = solve_ivp(
            rhs,
            (t_s, duration),
            [y, 0.0],
            method="DOP853",
            rtol=1e-11,
            atol=[1e-16, 1e-13],
            events=stop,
            dense_output=True,
        )
        pieces.append((t_s, sol.t[-1], sol.sol, y))
        y = float(sol.y[0, -1])
        t = float(sol.t[-1])
        if sol.status == 0:
            break
        # at the stop the next loop sticks, or slides at once the other way (excess > 0)
    tt = np.linspace(0.0, duration, max(2, int(duration / T * samples_per_rev)) + 1)
    yy, vv = np.zeros_like(tt), np.zeros_like(tt)
    moving = np.zeros(tt.size, bool)
    for t0, t1, sol, y0 in pieces:
        sel = (tt >= t0) & (tt <= t1)
        if sol is None:
            yy[sel], vv[sel] = y0, 0.0
        else:
            z = sol(tt[sel])
            yy[sel], vv[sel] = z[0], z[1]
            moving[sel] = True
    f, N = fo(tt)
    fr = np.where(moving & (np.abs(vv) > 0), -np.sign(vv) * mu * N, -f)
    return OneDofRun(t=tt, y=yy, v=vv, f_oy=f, N=N, friction=fr, omega=omega, mu=mu)
