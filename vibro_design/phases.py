"""Exact steady cycle of the reduced stick-slip model (eqs. 15-21, generalised), vectorised.

The reduced model (:mod:`vibro_design.reduced`) is integrated exactly, phase by phase, with
the closed-form phase integrals of :mod:`vibro_design.kernel` (excess force, G, X). Dividing
the forces by the drive amplitude R leaves two angles: alpha = atan2(mu nB, kA), fixed by
the design and the command, and beta = asin(mu W / R), which falls from pi/2 at the slip
onset towards alpha at lift-off (where W = nB m r omega^2). The forward slip window is
theta - alpha in (beta, pi - beta); the reverse window is the forward one shifted by
pi - 2 alpha with the same force profile (so a reverse slip from rest at its window start is
the forward one shifted, and they cancel).

Starting at rest where the forward window opens, theta1 = alpha + beta, the forward slip
ends at theta2 (the first zero of G+, after the window: G+ falls monotonically outside it,
found by a safeguarded Newton step on the bracket up to the next window). Then:

- ``rest``: beta >= pi/2, the force never reaches the Coulomb limit;
- ``symmetric``: theta2 before the reverse window: a stick, a reverse slip of the same
  profile, a stick; the platform slides back and forth and goes nowhere (net step 0);
- ``forward-reverse``: theta2 inside the reverse window (the paper's pattern, Fig. 5): the
  reverse slip starts at once and ends at theta3 <= theta1 + 2 pi, then a stick;
- ``forward-only``: theta2 after the reverse window (only beyond lift-off in practice);
- ``continuous``: the reverse slip runs into the next forward window, so the platform never
  sticks. The steady cycle is the fixed point forward slip (a -> b), reverse slip
  (b -> a + 2 pi): two equations G+(a, b) = 0, G-(b, a + 2 pi) = 0, solved by Newton from the
  first revolution's angles and checked (residuals, windows).

Each of the first four is the steady cycle from its first revolution (the state returns to
rest before theta1 + 2 pi). A continuous cycle whose Newton solve fails its checks is
reported as ``unconverged`` with NaN numbers, never as a number. Speeds at which a support
unloads (tipping) or the platform lifts off are reported as ``tipping`` / ``lift-off``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import kernel
from .kernel import PI, TWO_PI
from .reduced import Reduced

PATTERNS = ("rest", "symmetric", "forward-reverse", "forward-only", "continuous")
#: pattern codes, then the codes of speeds the model does not cover
NAMES = (*PATTERNS, "unconverged", "tipping", "lift-off", "motor-limit")
REST, SYMMETRIC, FORWARD_REVERSE, FORWARD_ONLY, CONTINUOUS, UNCONVERGED = range(6)
TIPPING, LIFT_OFF, MOTOR_LIMIT = 6, 7, 8
#: a slip or fixed-point residual (normalised by R) below this counts as zero [rad]
_RES_TOL = 1e-11


@dataclass
class Cycle:
    """Steady per-cycle motion, arrays over the speeds (and designs) asked for.

    Angles [rad], displacements [m] (translation) or [rad] (rotation). ``theta1`` is where
    the forward (drive-direction) slip starts, ``theta2`` where it stops, ``theta3`` where the
    reverse slip that follows stops, ``theta_reverse_start`` where that reverse slip starts;
    NaN where the pattern has no such event. The events follow each other within one
    revolution from the forward start: theta1 in [0, 2 pi) and
    theta1 <= theta2 <= theta3 <= theta1 + 2 pi (so theta2 and theta3 may exceed 2 pi; a
    continuous cycle's theta3 is theta1 + 2 pi). ``forward`` and ``reverse`` are the
    displacements of the two slips along the command's nominal axis; ``step`` their sum.
    """

    omega: np.ndarray
    theta1: np.ndarray
    theta2: np.ndarray
    theta3: np.ndarray
    theta_reverse_start: np.ndarray
    forward: np.ndarray
    reverse: np.ndarray
    step: np.ndarray
    code: np.ndarray
    mode: str = "translation"
    reduced: Reduced | None = field(default=None, repr=False)

    @property
    def pattern(self) -> np.ndarray:
        """Pattern names (see module docstring), an array of str."""
        return np.asarray(NAMES)[self.code]

    @property
    def velocity(self) -> np.ndarray:
        """Average velocity, step omega / (2 pi) [m/s] (rotation [rad/s])."""
        return self.step * self.omega / TWO_PI

    @property
    def valid(self) -> np.ndarray:
        """True where the model holds (no tipping, no lift-off, converged)."""
        return self.code < UNCONVERGED


# -------------------------------------------------------------------------- slip phases
def slide_end(s, th0, A, muB, muW, alpha_s, beta):
    """End of a slip in direction s from rest at th0 inside (or at the start of) its window.

    Inside the window (theta - alpha_s in (beta, pi - beta)) G_s rises; after it G_s falls
    monotonically, and is negative again where the next window opens (its integral over a
    revolution is -2 pi muW). So the end is the one root on [window end, next window start],
    found by Newton steps on G_s (derivative: the excess force) kept inside the shrinking
    bracket, bisection where a step would leave it. Vectorised, to machine precision.
    """
    th0, A, muB, muW, alpha_s, beta = np.broadcast_arrays(th0, A, muB, muW, alpha_s, beta)
    lo = th0 + np.mod(alpha_s + PI - beta - th0, TWO_PI)
    lo = np.where(lo - th0 > PI - 2.0 * beta + 1e-12, th0, lo)  # th0 at the window end
    hi = lo + PI + 2.0 * beta
    g_lo = kernel.G(s, th0, lo, A, muB, muW)
    g_hi = kernel.G(s, th0, hi, A, muB, muW)
    x = np.where(g_lo > 0, lo + g_lo * (hi - lo) / (g_lo - g_hi), lo)  # secant start
    out = x.copy()
    act = np.arange(x.size)
    x, lo, hi = x.ravel(), lo.ravel(), hi.ravel()
    th0, A, muB, muW = th0.ravel(), A.ravel(), muB.ravel(), muW.ravel()
    for _ in range(100):
        g = kernel.G(s, th0, x, A, muB, muW)
        pos = g > 0.0
        lo = np.where(pos, x, lo)
        hi = np.where(pos, hi, x)
        e = kernel.excess(s, x, A, muB, muW)
        with np.errstate(divide="ignore", invalid="ignore"):
            xn = x - g / e
        ok = (e < 0.0) & (xn >= lo) & (xn <= hi)
        x_new = np.where(ok, xn, 0.5 * (lo + hi))
        done = (np.abs(x_new - x) <= 4e-16 * np.abs(x)) | (hi - lo <= 4e-16 * np.abs(hi))
        out.flat[act[done]] = x_new[done]
        keep = ~done
        if not np.any(keep):
            break
        act, x, lo, hi = act[keep], x_new[keep], lo[keep], hi[keep]
        th0, A, muB, muW = th0[keep], A[keep], muB[keep], muW[keep]
    else:
        out.flat[act] = x
    return out


def _continuous(a, b, A, muB, muW, al, beta):
    """Fixed point of a continuous cycle: forward a -> b, reverse b -> a + 2 pi (Newton).

    Returns a, b and a flag that the solution holds: residuals below tolerance, a inside the
    forward window and b inside the reverse one (so each slip ends at its first zero).
    """
    for _ in range(60):
        F1 = kernel.G(1.0, a, b, A, muB, muW)
        F2 = kernel.G(-1.0, b, a + TWO_PI, A, muB, muW)
        # d G(th0 -> th) / d th0 = -excess(th0), d / d th = excess(th)
        j11 = -kernel.excess(1.0, a, A, muB, muW)
        j12 = kernel.excess(1.0, b, A, muB, muW)
        j21 = kernel.excess(-1.0, a, A, muB, muW)
        j22 = -kernel.excess(-1.0, b, A, muB, muW)
        det = j11 * j22 - j12 * j21
        with np.errstate(divide="ignore", invalid="ignore"):
            da = (F1 * j22 - F2 * j12) / det
            db = (j11 * F2 - j21 * F1) / det
        big = np.maximum(np.abs(da), np.abs(db))
        lim = np.where(big > 0.3, 0.3 / np.where(big > 0, big, 1.0), 1.0)  # damped steps
        da = np.where(np.isfinite(da), da * lim, 0.0)
        db = np.where(np.isfinite(db), db * lim, 0.0)
        a, b = a - da, b - db
        if np.all(big < 1e-15):
            break
    F1 = kernel.G(1.0, a, b, A, muB, muW)
    F2 = kernel.G(-1.0, b, a + TWO_PI, A, muB, muW)
    ok = (np.abs(F1) < _RES_TOL) & (np.abs(F2) < _RES_TOL)
    ok &= kernel.excess(1.0, a, A, muB, muW) >= -_RES_TOL
    ok &= kernel.excess(-1.0, b, A, muB, muW) >= -_RES_TOL
    ok &= (b > a) & (b < a + TWO_PI)
    return a, b, ok


def _steady(al, beta):
    """Pattern codes and the phase angles of the steady cycle (normalised, alpha > 0).

    Returns code, th1, th2, th_rev (reverse start), th3, fwd, rev (normalised X).
    """
    n = al.shape
    nan = np.full(n, np.nan)
    code = np.full(n, REST)
    th1, th2, thr, th3 = nan.copy(), nan.copy(), nan.copy(), nan.copy()
    fwd, rev = np.zeros(n), np.zeros(n)
    moving = beta < PI / 2.0
    if not np.any(moving):
        return code, th1, th2, thr, th3, fwd, rev
    idx = np.nonzero(moving)
    a_, b_ = al[idx], beta[idx]
    A, muB, muW = kernel.normalised(a_, b_)
    t1 = kernel.theta1(a_, b_)
    t2 = slide_end(1.0, t1, A, muB, muW, a_, b_)
    f = kernel.X(1.0, t1, t2, A, muB, muW)
    open_ = kernel.reverse_window_start(a_, b_)
    close = kernel.reverse_window_end(a_, b_)
    c = np.where(t2 < open_, SYMMETRIC, np.where(t2 > close, FORWARD_ONLY, FORWARD_REVERSE))
    # symmetric: the reverse slip from rest at its window start is the forward one shifted
    shift = PI - 2.0 * a_
    r_start = np.where(c == SYMMETRIC, open_, np.where(c == FORWARD_REVERSE, t2, np.nan))
    t3 = np.where(c == SYMMETRIC, t2 + shift, np.nan)
    r = np.where(c == SYMMETRIC, -f, 0.0)
    fr = c == FORWARD_REVERSE
    if np.any(fr):
        t3_fr = slide_end(-1.0, t2[fr], A[fr], muB[fr], muW[fr], PI - a_[fr], b_[fr])
        t3[fr] = t3_fr
        r[fr] = -kernel.X(-1.0, t2[fr], t3_fr, A[fr], muB[fr], muW[fr])
        cont = np.zeros_like(fr)
        cont[fr] = t3_fr > t1[fr] + TWO_PI
        if np.any(cont):
            k = cont
            # the next forward slip starts at once at t3: Newton on the fixed point
            a0 = t3[k] - TWO_PI
            b0 = slide_end(1.0, a0, A[k], muB[k], muW[k], a_[k], b_[k])
            a, b, ok = _continuous(a0, b0, A[k], muB[k], muW[k], a_[k], b_[k])
            c[k] = np.where(ok, CONTINUOUS, UNCONVERGED)
            t1[k], t2[k], r_start[k], t3[k] = a, b, b, a + TWO_PI
            f[k] = kernel.X(1.0, a, b, A[k], muB[k], muW[k])
            r[k] = -kernel.X(-1.0, b, a + TWO_PI, A[k], muB[k], muW[k])
    # report angles from the forward start in [0, 2 pi)
    base = np.mod(t1, TWO_PI) - t1
    code[idx] = c
    th1[idx], th2[idx], thr[idx], th3[idx] = t1 + base, t2 + base, r_start + base, t3 + base
    fwd[idx], rev[idx] = f, r
    return code, th1, th2, thr, th3, fwd, rev


def solve(
    red: Reduced,
    omega,
    omega_tip=math.inf,
    omega_hop=math.inf,
    omega_motor=math.inf,
) -> Cycle:
    """Steady cycle of a reduced model at each omega [rad/s] (vectorised).

    ``omega`` broadcasts against the reduced model's arrays (a batch of designs); speeds at
    or beyond ``omega_tip``, ``omega_hop`` or above ``omega_motor`` (numbers or arrays) get
    the pattern ``tipping``, ``lift-off`` or ``motor-limit`` and NaN numbers.
    """
    omega = np.asarray(omega, dtype=float)
    if omega.ndim == 0:
        omega = omega[None]
    if np.any(~np.isfinite(omega)) or np.any(omega < 0):
        from .errors import InputError

        raise InputError("omega: must be finite and >= 0 [rad/s]", "omega")
    kA, nB, mu, W, mr, mass = _broadcast(red, omega)
    omega = np.broadcast_to(omega, kA.shape)
    sign = np.where(kA >= 0, 1.0, -1.0)  # a reversed command is the mirror image
    kAf = np.abs(kA)
    al = kernel.alpha(kAf, nB, mu)
    with np.errstate(divide="ignore", invalid="ignore"):
        sb = kernel.sin_beta(kAf, nB, mu, W, mr, omega)
    # at the threshold itself the force only touches the limit: no slip
    beta = np.where(sb < 1.0 - 1e-13, np.arcsin(np.clip(sb, 0.0, 1.0)), PI / 2.0)
    beta = np.where(np.isfinite(sb) & (kAf > 0), beta, PI / 2.0)
    code, th1, th2, thr, th3, fwd, rev = _steady(al, beta)
    out_scale = np.broadcast_to(np.asarray(red.L, dtype=float), kA.shape)
    scale = kernel.step_scale(kAf, nB, mu, mr, mass) * sign / out_scale
    fwd, rev = fwd * scale, rev * scale
    step = np.where(code == SYMMETRIC, 0.0, fwd + rev)
    over = (omega >= omega_tip) | (omega >= omega_hop) | (omega > omega_motor)
    if np.any(over):
        limit = np.where(
            omega >= np.minimum(omega_tip, omega_hop),
            np.where(np.asarray(omega_hop) <= omega_tip, LIFT_OFF, TIPPING),
            MOTOR_LIMIT,
        )
        code = np.where(over, limit, code)
        th1, th2, thr, th3 = (np.where(over, np.nan, t) for t in (th1, th2, thr, th3))
    bad = code >= UNCONVERGED
    nan = np.nan
    return Cycle(
        omega=omega,
        theta1=th1,
        theta2=th2,
        theta3=th3,
        theta_reverse_start=thr,
        forward=np.where(bad, nan, fwd),
        reverse=np.where(bad, nan, rev),
        step=np.where(bad, nan, step),
        code=code,
        mode=red.mode,
        reduced=red,
    )


def _broadcast(red: Reduced, omega: np.ndarray):
    arrs = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (red.kA, red.nB, red.mu, red.W, red.mr, red.mass)),
        omega,
    )
    return [np.array(a) for a in arrs[:-1]]
