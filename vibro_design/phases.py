"""Exact phase-by-phase solution of the reduced stick-slip model (eqs. 15-21, generalised).

The reduced model (:mod:`vibro_design.reduced`) is integrated exactly, phase by phase: within
a slip phase in direction s that starts at rest at theta_s the velocity and displacement are
closed forms (the integrals of eqs. 16-19),

    mass omega   s q'(theta) = G_s = s kA' (cos theta_s - cos theta) - mu W (theta - theta_s)
                                     - mu nB' (sin theta - sin theta_s)
    mass omega^2 s q(theta)  = integral of G_s

(kA' = kA m r omega^2, nB' = nB m r omega^2), and the phase ends at the first zero of G_s,
bracketed exactly: G_s rises inside the slip window of direction s and falls monotonically
outside it. A phase starts when the driving force crosses the Coulomb limit (the windows
theta - alpha_s in (beta, pi - beta), alpha_+ = alpha, alpha_- = pi - alpha, beta =
asin(mu W / R), R = m r omega^2 sqrt(kA^2 + mu^2 nB^2)), or at once when the previous phase
ends inside the other window. The sequence of phases is followed until it repeats, which
gives the steady cycle whatever the pattern:

- ``rest``: the force never reaches the Coulomb limit (omega <= omega_sl_min);
- ``symmetric``: a forward and a reverse slip separated by sticks. The reverse window is the
  forward one shifted by pi - 2 alpha, with the same force profile, so the two slips cancel
  exactly: the platform slides back and forth and goes nowhere;
- ``forward-reverse``: the paper's pattern (Fig. 5): the forward slip lasts into the reverse
  window, so the reverse slip starts at once at theta2 and is cut short; stick after theta3;
- ``forward-only``: the forward slip outlasts the reverse window;
- ``continuous``: no stick in the cycle (the steady state is then found by iteration).

Speeds at which a support unloads (tipping) or the platform lifts off are reported as
``tipping`` / ``lift-off`` with NaN numbers: the model does not hold there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .reduced import Reduced

TWO_PI = 2.0 * math.pi
PATTERNS = ("rest", "symmetric", "forward-reverse", "forward-only", "continuous")


@dataclass
class Cycle:
    """Steady per-cycle motion, arrays over omega. Angles [rad], displacements [m] or [rad].

    ``theta1`` is where the forward (drive-direction) slip starts, ``theta2`` where it stops,
    ``theta3`` where the reverse slip that follows stops; NaN where the pattern has no such
    event. ``forward`` and ``reverse`` are the displacements of the forward and reverse slips
    along the command's nominal axis (translation [m]; rotation [rad]); ``step`` their sum.
    """

    omega: np.ndarray
    theta1: np.ndarray
    theta2: np.ndarray
    theta3: np.ndarray
    theta_reverse_start: np.ndarray
    forward: np.ndarray
    reverse: np.ndarray
    step: np.ndarray
    pattern: np.ndarray
    mode: str = "translation"
    reduced: Reduced | None = field(default=None, repr=False)

    @property
    def velocity(self) -> np.ndarray:
        """Average velocity, step omega / (2 pi) [m/s] (rotation [rad/s])."""
        return self.step * self.omega / TWO_PI

    @property
    def valid(self) -> np.ndarray:
        """True where the model holds (no tipping, no lift-off, converged)."""
        return np.isin(self.pattern, PATTERNS)


# ------------------------------------------------------------------------- phase integrals
def _G(s, th0, th, A, B, muW, mu):
    """mass*omega * s*velocity at theta, slip in direction s from rest at th0 [N rad]."""
    return (
        s * A * (np.cos(th0) - np.cos(th)) - muW * (th - th0) - mu * B * (np.sin(th) - np.sin(th0))
    )


def _X(s, th0, th, A, B, muW, mu):
    """mass*omega^2 * s*displacement from th0 to th [N rad^2]."""
    dt = th - th0
    return (
        s * A * (dt * np.cos(th0) - (np.sin(th) - np.sin(th0)))
        - muW * dt**2 / 2.0
        - mu * B * (-(np.cos(th) - np.cos(th0)) - dt * np.sin(th0))
    )


def _excess(s, th, A, B, muW, mu):
    """Driving force beyond the Coulomb limit in direction s [N]."""
    return s * A * np.sin(th) - muW - mu * B * np.cos(th)


def _next_mod(th, target):
    """Smallest angle >= th congruent to target mod 2 pi."""
    return th + np.mod(target - th, TWO_PI)


def _slide_end(s, th0, A, B, muW, mu, alpha_s, beta, iters=64, max_windows=200):
    """End of a slip phase that starts at rest at th0 (vectorised; exact bracketing)."""
    end_window = _next_mod(th0, alpha_s + math.pi - beta)
    gap = math.pi + 2.0 * beta
    lo = end_window.copy()
    hi = end_window + gap
    todo = _G(s, th0, hi, A, B, muW, mu) >= 0.0
    k = 0
    while np.any(todo):
        k += 1
        if k > max_windows:
            raise RuntimeError("slip phase did not end within the search horizon")
        lo = np.where(todo, lo + TWO_PI, lo)
        hi = np.where(todo, hi + TWO_PI, hi)
        todo = todo & (_G(s, th0, hi, A, B, muW, mu) >= 0.0)
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        pos = _G(s, th0, mid, A, B, muW, mu) > 0.0
        lo = np.where(pos, mid, lo)
        hi = np.where(pos, hi, mid)
    return 0.5 * (lo + hi)


def _phases(red: Reduced, omega: np.ndarray, max_events: int = 400, tol: float = 1e-11):
    """Follow the phase sequence for each omega until it repeats.

    Returns per omega a list of phases (s, theta_start, theta_end, displacement) forming one
    steady cycle (or several revolutions, n_rev), and a convergence flag.
    """
    w2 = omega**2
    A = red.kA * red.mr * w2
    B = red.nB * red.mr * w2
    mu, muW = red.mu, red.mu * red.W
    R = np.sqrt(A**2 + (mu * B) ** 2)
    moving = R > muW * (1.0 + 1e-13)  # at the threshold itself the force only touches the limit
    n = omega.size
    out = [([], 1, True) for _ in range(n)]
    if not np.any(moving):
        return out
    idx = np.nonzero(moving)[0]
    A, B, Rm, om = A[idx], B[idx], R[idx], omega[idx]
    alpha = np.arctan2(mu * B, A)  # the same for all omega
    beta = np.arcsin(muW / Rm)
    alpha_s = {1: alpha, -1: math.pi - alpha}
    start_of = {s: alpha_s[s] + beta for s in (1, -1)}

    m = idx.size
    # begin at rest at the first forward window start (any start converges to the cycle)
    s_cur = np.ones(m)
    th = start_of[1].copy()
    phases = [[] for _ in range(m)]
    post_stick = [{1: [0]} for _ in range(m)]  # direction -> phase indices after a stick
    done = np.zeros(m, bool)
    result = [None] * m
    for _ in range(max_events):
        act = ~done
        if not np.any(act):
            break
        th_end = np.empty(m)
        for s in (1, -1):
            sel = act & (s_cur == s)
            if np.any(sel):
                th_end[sel] = _slide_end(
                    s, th[sel], A[sel], B[sel], muW, mu, alpha_s[s][sel], beta[sel]
                )
        dx = np.where(act, s_cur * _X(s_cur, th, th_end, A, B, muW, mu), 0.0)
        # next phase: at once if the end lies inside a window, else at the next window start
        nxt_s = np.zeros(m)
        nxt_th = np.full(m, np.inf)
        stuck = np.ones(m, bool)
        for s in (1, -1):
            inside = _excess(s, th_end, A, B, muW, mu) > 0.0
            cand = np.where(inside, th_end, _next_mod(th_end, start_of[s]))
            better = cand < nxt_th
            nxt_th = np.where(better, cand, nxt_th)
            nxt_s = np.where(better, s, nxt_s)
            stuck = np.where(better, ~inside, stuck)
        for j in np.nonzero(act)[0]:
            phases[j].append((s_cur[j], th[j], th_end[j], dx[j] / (red.mass * om[j] ** 2)))
            k = len(phases[j])  # index of the next phase
            sn = int(nxt_s[j])
            if stuck[j]:
                prev = post_stick[j].get(sn)
                if prev:
                    first = prev[0]
                    span = nxt_th[j] - phases[j][first][1]
                    n_rev = max(1, int(round(span / TWO_PI)))
                    result[j] = (phases[j][first:], n_rev, True)
                    done[j] = True
                    continue
                post_stick[j].setdefault(sn, []).append(k)
            else:
                # no stick: converged when the start angle repeats after one revolution
                same = [
                    i
                    for i, ph in enumerate(phases[j])
                    if ph[0] == sn and abs(nxt_th[j] - ph[1] - TWO_PI) < tol
                ]
                if same:
                    result[j] = (phases[j][same[-1] :], 1, True)
                    done[j] = True
                    continue
        s_cur = np.where(done, s_cur, nxt_s)
        th = np.where(done, th, nxt_th)
    for j in range(m):
        if result[j] is None:  # not converged: report the last revolution, flagged
            ph = phases[j]
            last = [p for p in ph if p[1] >= ph[-1][2] - TWO_PI]
            result[j] = (last, 1, False)
        out[idx[j]] = result[j]
    return out


def _classify(ph, n_rev) -> str:
    if not ph:
        return "rest"
    if n_rev != 1:
        return "other"
    # stick after phase i: the next phase starts later than phase i ends (the tolerance
    # covers the convergence tolerance of the continuous-sliding iteration)
    sticks = []
    for i, p in enumerate(ph):
        nxt = ph[(i + 1) % len(ph)]
        start_next = nxt[1] + (TWO_PI if i + 1 == len(ph) else 0.0)
        sticks.append(start_next - p[2] > 1e-9)
    if not any(sticks):
        return "continuous"
    first = next((i for i, p in enumerate(ph) if p[0] > 0), None)
    if first is None:
        return "other"
    signs = [p[0] for p in ph[first:] + ph[:first]]
    sticks = sticks[first:] + sticks[:first]
    if signs == [1.0]:
        return "forward-only"
    if signs == [1.0, -1.0]:
        return "symmetric" if sticks[0] else "forward-reverse"
    return "other"


def solve(
    red: Reduced,
    omega,
    omega_tip: float = math.inf,
    omega_hop: float = math.inf,
    omega_motor: float = math.inf,
) -> Cycle:
    """Steady cycle of a reduced model at each omega [rad/s] (vectorised).

    Speeds at or beyond ``omega_tip``, ``omega_hop`` or above ``omega_motor`` get the pattern
    ``tipping``, ``lift-off`` or ``motor-limit`` and NaN numbers.
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if np.any(~np.isfinite(omega)) or np.any(omega < 0):
        from .errors import InputError

        raise InputError("omega: must be finite and >= 0 [rad/s]")
    sign = 1.0 if red.kA >= 0 else -1.0
    # the reversed command is the mirror image: solve it as forward and mirror the result
    red_f = (
        red
        if sign > 0
        else Reduced(-red.kA, red.nB, red.W, red.mu, red.mr, red.mass, red.L, red.mode)
    )
    n = omega.size
    nan = np.full(n, np.nan)
    th1, th2, th3, thr = nan.copy(), nan.copy(), nan.copy(), nan.copy()
    fwd, rev, step = np.zeros(n), np.zeros(n), np.zeros(n)
    pattern = np.empty(n, dtype=object)
    ok = (omega < omega_tip) & (omega < omega_hop) & (omega <= omega_motor)
    res = _phases(red_f, np.where(ok, omega, 0.0))
    for j in range(n):
        if not ok[j]:
            if omega[j] >= min(omega_tip, omega_hop):
                pattern[j] = "lift-off" if omega_hop <= omega_tip else "tipping"
            else:
                pattern[j] = "motor-limit"
            fwd[j] = rev[j] = step[j] = np.nan
            continue
        ph, n_rev, conv = res[j]
        pat = _classify(ph, n_rev) if conv else "unconverged"
        pattern[j] = pat
        if not ph:
            continue
        f = sum(p[3] for p in ph if p[0] > 0) / n_rev
        r = sum(p[3] for p in ph if p[0] < 0) / n_rev
        net = f + r
        if pat == "symmetric" and abs(net) <= 1e-9 * abs(f):
            net = 0.0  # the two slips are one profile shifted: they cancel (rounding left)
        fwd[j], rev[j], step[j] = f, r, net
        first = next(i for i, p in enumerate(ph) if p[0] > 0)
        th1[j] = np.mod(ph[first][1], TWO_PI)
        th2[j] = th1[j] + ph[first][2] - ph[first][1]
        after = ph[(first + 1) % len(ph)] if len(ph) > 1 else None
        if after is not None and after[0] < 0:
            off = th2[j] - ph[first][2]
            if after[1] < ph[first][1]:
                off += TWO_PI
            thr[j] = after[1] + off
            th3[j] = after[2] + off
        if pat not in PATTERNS:
            fwd[j] = rev[j] = step[j] = np.nan
    scale = 1.0 if red.mode == "translation" else 1.0 / red.L
    return Cycle(
        omega=omega,
        theta1=th1,
        theta2=th2,
        theta3=th3,
        theta_reverse_start=thr,
        forward=sign * fwd * scale,
        reverse=sign * rev * scale,
        step=sign * step * scale,
        pattern=pattern,
        mode=red.mode,
        reduced=red,
    )
