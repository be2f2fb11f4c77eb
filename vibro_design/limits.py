"""Operating limits: slip (eqs. 7-9, 14), net-motion onset, tipping (10-12), lift-off.

All speeds in [rad/s]. The closed forms come from the reduced model
(:mod:`vibro_design.reduced`); tipping comes from the reactions at the three supports
(:mod:`vibro_design.statics`), minimised over the cycle, so every support, edge and vertex
is considered, with the motor moments n_i of eq. (3) included.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import phases as _cycle
from .design import Design
from .geometry import CONTACTS, senses
from .reduced import Reduced, reduce
from .settings import MARGIN
from .statics import reactions

TWO_PI = 2.0 * math.pi


def omega_sl_min(d: Design, mode: str = "translation") -> float:
    """Lowest speed at which the platform slips at all [rad/s] (eq. 9; rotation eq. 14).

    The drive beyond the Coulomb limit is m r omega^2 (kA sin theta - mu nB cos theta) - mu W,
    whose maximum over theta is m r omega^2 sqrt(kA^2 + mu^2 nB^2) - mu W.
    """
    red = reduce(d, mode)
    if abs(red.kA) < 1e-12:
        return math.inf  # no drive (rotation with a = 0): the platform lifts before it slips
    return math.sqrt(red.mu * red.W / (red.mr * math.hypot(red.kA, red.mu * red.nB)))


def theta_sl_min(d: Design, mode: str = "translation") -> float:
    """Angle at which slip first occurs, alpha + pi/2 [rad] (eq. 8, second quadrant)."""
    return reduce(d, mode).alpha + math.pi / 2.0


def _onset_gap(red: Reduced, omega: float) -> float:
    """Forward velocity (times mass omega / (m r omega^2)) when the reverse window opens.

    Negative: the forward slip has ended before the reverse window (zero net step).
    Positive: the forward slip runs into the reverse window and the net step is forward.
    """
    w2 = omega**2
    A, B = abs(red.kA) * red.mr * w2, red.nB * red.mr * w2
    R = math.hypot(A, red.mu * B)
    if R <= red.mu * red.W:
        return -1.0
    alpha = math.atan2(red.mu * B, A)
    th1 = alpha + math.asin(red.mu * red.W / R)
    th_rev = th1 + math.pi - 2.0 * alpha
    G = _cycle._G(1.0, th1, th_rev, A, B, red.mu * red.W, red.mu)
    return float(G / (red.mr * w2))


def omega_onset(d: Design, mode: str = "translation") -> float:
    """Lowest speed with a non-zero net step [rad/s].

    Between omega_sl_min and this speed the forward and reverse slips are separated by sticks
    and cancel exactly (see :mod:`vibro_design.cycle`); net motion starts where the forward
    slip still runs when the reverse window opens, theta2 = theta1 + pi - 2 alpha. Found by
    bracketing and Brent's method on that condition.
    """
    from scipy.optimize import brentq

    red = reduce(d, mode)
    lo = omega_sl_min(d, mode) * (1.0 + 1e-9)
    if not math.isfinite(lo):
        return math.inf
    if _onset_gap(red, lo) >= 0:
        return lo
    hi = lo
    for _ in range(200):
        hi *= 1.05
        if _onset_gap(red, hi) > 0:
            break
    else:
        return math.inf
    return brentq(lambda w: _onset_gap(red, w), hi / 1.05, hi, xtol=1e-12, rtol=1e-14)


@dataclass(frozen=True)
class Tip:
    """Where and how the platform first loses a support.

    Attributes
    ----------
    omega : float
        Lowest speed at which a normal reaction reaches zero [rad/s].
    theta : float
        Angle of the imbalance masses (motor sense +1) at which it happens [rad].
    lifting : tuple of str
        The supports whose reaction reaches zero ("B": tipping about edge AC; "A", "C":
        about vertex B; all three: lift-off).
    """

    omega: float
    theta: float
    lifting: tuple[str, ...]

    @property
    def kind(self) -> str:
        """``edge`` (one support lifts), ``vertex`` (two) or ``lift-off`` (three)."""
        return {1: "edge", 2: "vertex", 3: "lift-off"}[len(self.lifting)]

    @property
    def pivot(self) -> str:
        """The edge or vertex the platform pivots about (``-`` for lift-off)."""
        rest = [c for c in CONTACTS if c not in self.lifting]
        return "".join(rest) if rest else "-"


def reaction_harmonics(
    d: Design, mode: str = "translation", direction: float = 0, reverse: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Coefficients of the reactions over a cycle: N_k = c0 + cs sin(theta) + cc cos(theta).

    With the masses in phase (theta_i = s_i theta) every load is affine in sin(theta) and
    cos(theta), and so is every reaction. The coefficients are affine in omega^2:
    c0 (static), cs = as_ + bs omega^2 (as_ from the motor moments n_i), cc = bc omega^2.

    Returns
    -------
    c0, as_, bs, bc : arrays, shape (3,)
        [N], [N], [N s^2], [N s^2] for supports A, B, C.
    s : array, shape (3,)
        The senses used.
    """
    s = senses(mode, direction, reverse)
    act = np.abs(s)
    th = np.array([0.0, math.pi / 2.0, math.pi])[:, None] * s[None, :]
    # evaluate at a reference speed where the centrifugal loads are of the order of the
    # weight, so that the differences below keep their precision
    w_ref = d.W / (d.m * d.r)
    N0 = reactions(d, th, 0.0, act)
    N1 = reactions(d, th, math.sqrt(w_ref), act)
    c0 = 0.5 * (N0[0] + N0[2])
    as_ = N0[1] - c0
    bc = 0.5 * ((N1[0] - N1[2]) - (N0[0] - N0[2])) / w_ref
    bs = ((N1[1] - 0.5 * (N1[0] + N1[2])) - as_) / w_ref
    return c0, as_, bs, bc, s


def omega_tip(
    d: Design, mode: str = "translation", direction: float = 0, reverse: bool = False
) -> Tip:
    """Lowest speed at which any support unloads, over the whole cycle [rad/s].

    The minimum of N_k over a cycle is c0 - sqrt(cs^2 + cc^2) (see
    :func:`reaction_harmonics`); it reaches zero where
    (bs^2 + bc^2) w^2 + 2 as_ bs w + as_^2 - c0^2 = 0, w = omega^2, a quadratic with exactly
    one positive root (as_^2 < c0^2: the platform stands at rest). Tipping is the smallest of
    the three supports' roots; supports whose roots tie (to 1e-9) lift together.
    """
    c0, as_, bs, bc, _ = reaction_harmonics(d, mode, direction, reverse)
    qa = bs**2 + bc**2
    qb = 2.0 * as_ * bs
    qc = as_**2 - c0**2
    # the positive root, in the form free of cancellation: qc < 0 < qa, so the roots have
    # opposite signs; q = -(qb + sign(qb) sqrt(disc)) / 2 gives them as q/qa and qc/q
    disc = np.sqrt(np.maximum(qb**2 - 4.0 * qa * qc, 0.0))
    q = -0.5 * (qb + np.where(qb >= 0, 1.0, -1.0) * disc)
    with np.errstate(divide="ignore", invalid="ignore"):
        roots = np.stack([q / qa, qc / q])
    roots = np.where(np.isfinite(roots) & (roots > 0), roots, np.inf)
    w = np.where(qa > 0, roots.min(0), np.inf)
    # a support already unloaded at the slowest speed (as_^2 >= c0^2: the motor moments
    # m g r alone tip the base, e.g. a huge r): it tips at any speed
    w = np.where(as_**2 >= c0**2, 0.0, w)
    k = int(np.argmin(w))
    if not np.isfinite(w[k]):
        return Tip(math.inf, math.nan, ())
    if w[k] == 0.0:
        return Tip(0.0, math.nan, tuple(CONTACTS[j] for j in range(3) if w[j] == 0.0))
    theta = math.atan2(-(as_[k] + bs[k] * w[k]), -(bc[k] * w[k]))
    lifting = tuple(CONTACTS[j] for j in range(3) if w[j] <= w[k] * (1.0 + 1e-9))
    return Tip(math.sqrt(w[k]), float(np.mod(theta, TWO_PI)), lifting)


def omega_hop(d: Design, mode: str = "translation") -> float:
    """Speed at which the whole platform leaves the ground [rad/s]: W = nB m r omega^2.

    With nB motors in phase the total normal load is W + nB m r omega^2 cos theta.
    Rotation (nB = 3): the paper's omega_tip of eq. (14).
    """
    red = reduce(d, mode)
    return math.sqrt(red.W / (red.nB * red.mr))


@dataclass(frozen=True)
class OperatingRange:
    """Operating range of one motion mode. Speeds [rad/s].

    ``omega_max`` is the smallest of tipping, lift-off, the motor limit and the end of the
    cycle model's validity, times (1 - margin); ``limited_by`` names which.
    """

    mode: str
    omega_sl_min: float
    theta_sl_min: float
    omega_onset: float
    tip: Tip
    omega_hop: float
    omega_motor: float
    omega_validity: float
    margin: float

    @property
    def omega_tip(self) -> float:
        return self.tip.omega

    @property
    def limits(self) -> dict[str, float]:
        lim = {"lift-off": self.omega_hop}
        if self.tip.kind != "lift-off" or self.tip.omega < self.omega_hop * (1 - 1e-9):
            lim = {"tipping": self.tip.omega, **lim}
        return {**lim, "motor": self.omega_motor, "validity": self.omega_validity}

    @property
    def limited_by(self) -> str:
        lim = self.limits
        return min(lim, key=lim.get)

    @property
    def omega_max(self) -> float:
        return min(self.limits.values()) * (1.0 - self.margin)

    @property
    def feasible(self) -> bool:
        """True when the platform moves somewhere in the range: omega_onset < omega_max."""
        return self.omega_onset < self.omega_max


def omega_validity(d: Design, mode: str, upper: float) -> float:
    """Lowest speed below ``upper`` at which the cycle model finds no steady pattern [rad/s].

    Scanned on 64 speeds between omega_sl_min and ``upper``, refined by bisection; inf when
    the model holds over the whole interval.
    """
    lo0 = omega_sl_min(d, mode)
    if not math.isfinite(upper) or upper <= lo0:
        return math.inf
    red = reduce(d, mode)
    grid = np.linspace(lo0 * (1.0 + 1e-9), upper, 64)  # at lo0 the force only touches the limit
    c = _cycle.solve(red, grid)
    bad = ~c.valid
    if not np.any(bad):
        return math.inf
    j = int(np.argmax(bad))
    lo, hi = grid[max(j - 1, 0)], grid[j]
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if _cycle.solve(red, [mid]).valid[0]:
            lo = mid
        else:
            hi = mid
    return hi


def operating_range(d: Design, mode: str = "translation", margin: float = MARGIN) -> OperatingRange:
    """Operating range of a design for translation (any of the three directions) or rotation."""
    tip = omega_tip(d, mode)
    hop = omega_hop(d, mode)
    upper = min(tip.omega, hop, d.omega_motor_max)
    return OperatingRange(
        mode=mode,
        omega_sl_min=omega_sl_min(d, mode),
        theta_sl_min=theta_sl_min(d, mode),
        omega_onset=omega_onset(d, mode),
        tip=tip,
        omega_hop=hop,
        omega_motor=d.omega_motor_max,
        omega_validity=omega_validity(d, mode, upper),
        margin=margin,
    )
