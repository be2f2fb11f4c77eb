"""Direct numerical integration of the reduced stick-slip model: a check on :mod:`cycle`.

Independent of the closed-form integrals and of the phase logic: the equation of motion
(its force from :func:`vibro_design.kernel.excess`, the one formula) is integrated in time by
:func:`scipy.integrate.solve_ivp` (DOP853), the ends of the slip phases are found as events
(velocity reaching zero), and slip onsets are found by bracketing the Coulomb condition on a
grid of the cycle and Brent's method. Slow; for tests and for users who want a second opinion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import kernel
from .reduced import Reduced


@dataclass
class Integrated:
    """Result of a direct integration over several cycles (SI; rotation in [m] of arc)."""

    step: float  #: net displacement over the last cycle [m] (q; divide by L for rotation)
    t: np.ndarray  #: times of the phase changes [s]
    q: np.ndarray  #: displacement at those times [m]
    phases: list  #: (direction, theta_start, theta_end) of each slip phase [rad]


def integrate(red: Reduced, omega: float, n_cycles: int = 4, rtol: float = 1e-12) -> Integrated:
    """Integrate the reduced model from rest at theta = 0 for ``n_cycles`` revolutions.

    Parameters
    ----------
    red : Reduced
    omega : float
        Spin speed [rad/s].
    n_cycles : int
        Revolutions to integrate; the net step of the last one is returned.
    rtol : float
        Relative tolerance of the integrator (the absolute one is set from the scale of q).
    """
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    A = red.kA * red.mr * omega**2
    muB = red.mu * red.nB * red.mr * omega**2
    muW, mass = red.mu * red.W, red.mass
    period = 2.0 * math.pi / omega
    t_end = n_cycles * period

    def excess(s, t):
        return float(kernel.excess(s, omega * t, A, muB, muW))

    def rhs(s):
        # sliding in direction s the force along +q is s * excess_s
        def f(t, y):
            return [y[1], s * excess(s, t) / mass]

        return f

    scale = red.mr * omega**2 / mass / omega**2 * 1e-3  # displacement scale [m]
    t, q = 0.0, 0.0
    ts, qs, phases = [0.0], [0.0], []
    grid_dt = period / 720.0
    q_at = {}
    while t < t_end:
        # stuck: find the next slip onset by scanning the Coulomb condition
        s_next = 0
        tt = t
        while tt < t_end + period:
            t2 = tt + grid_dt
            if excess(1, t2) > 0:
                s_next = 1
            elif excess(-1, t2) > 0:
                s_next = -1
            if s_next:
                if excess(s_next, tt) < 0:
                    tt = brentq(lambda x, s=s_next: excess(s, x), tt, t2, xtol=1e-15, rtol=1e-15)
                break
            tt = t2
        for k in range(int(t // period) + 1, int(min(tt, t_end) // period) + 1):
            q_at[k] = q  # stuck across a cycle boundary
        t = tt
        if t >= t_end or not s_next:
            break
        s = s_next
        while True:  # slide in direction s, possibly reversing at once
            stop = lambda tt, y, s=s: y[1] * s  # noqa: E731
            stop.terminal, stop.direction = True, -1
            sol = solve_ivp(
                rhs(s),
                (t, t + 3 * period),
                [q, 0.0],
                method="DOP853",
                events=stop,
                rtol=rtol,
                atol=1e-14 * scale + 1e-30,
                dense_output=True,
                max_step=period / 50,
            )
            t_stop = float(sol.t_events[0][0]) if sol.t_events[0].size else float(sol.t[-1])
            for k in range(int(t // period) + 1, int(t_stop // period) + 1):
                q_at[k] = float(sol.sol(k * period)[0])
            q = float(sol.sol(t_stop)[0])
            phases.append((s, omega * t, omega * t_stop))
            ts.append(t_stop)
            qs.append(q)
            t = t_stop
            if t >= t_end:
                break
            if excess(-s, t) > 0:
                s = -s
                continue
            break
    if t < t_end:
        for k in range(int(t // period) + 1, n_cycles + 1):
            q_at[k] = q
    step = q_at.get(n_cycles, q) - q_at.get(n_cycles - 1, 0.0)
    return Integrated(step=step, t=np.array(ts), q=np.array(qs), phases=phases)
