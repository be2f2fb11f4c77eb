"""Operating limits: slip (eqs. 7-9, 14), net-motion onset, tipping (10-12), lift-off.

All speeds in [rad/s]. Every limit is computed on the reduced model of a command
(:mod:`vibro_design.reduced`), built once, with the formulas of :mod:`vibro_design.kernel`;
tipping comes from the harmonics of the three support reactions, minimised over the cycle in
closed form, so every support, edge and vertex is considered, with the motor moments n_i of
eq. (3) included. The functions take a design and a command, or a reduced model whose
fields may be arrays (a batch of designs): they are vectorised.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import kernel
from . import phases as _phases
from .design import Design
from .geometry import CONTACTS, Command
from .kernel import PI
from .reduced import Reduced, reduce
from .settings import MARGIN, check_margin

#: supports whose tipping speeds agree to this (relative) lift together [-]
TIE_RTOL = 1e-9


def _red(d, mode="translation", direction=0, reverse=False) -> Reduced:
    return d if isinstance(d, Reduced) else reduce(d, mode, direction, reverse)


def _out(x):
    """A Python float for a single value, else the array."""
    x = np.asarray(x, dtype=float)
    return float(x) if x.ndim == 0 else x


# ------------------------------------------------------------------------------- slip
def omega_sl_min(d: Design | Reduced, mode: str = "translation"):
    """Lowest speed at which the platform slips at all [rad/s] (eq. 9; rotation eq. 14).

    The excess force m r omega^2 (kA sin theta - mu nB cos theta) - mu W peaks at
    m r omega^2 sqrt(kA^2 + mu^2 nB^2) - mu W. Infinite without drive (rotation with a = 0).
    """
    red = _red(d, mode)
    kA = np.abs(np.asarray(red.kA, dtype=float))
    with np.errstate(divide="ignore"):
        w = kernel.omega_sl_min(kA, red.nB, red.mu, red.W, red.mr)
    return _out(np.where(kA > 0, w, np.inf))


def theta_sl_min(d: Design | Reduced, mode: str = "translation"):
    """Angle at which slip first occurs, alpha + pi/2 [rad] (eq. 8, second quadrant)."""
    red = _red(d, mode)
    return _out(kernel.theta_sl_min(np.abs(red.kA), red.nB, red.mu))


def omega_onset(d: Design | Reduced, mode: str = "translation"):
    """Lowest speed with a non-zero net step [rad/s].

    Between omega_sl_min and this speed the forward and reverse slips are separated by sticks
    and cancel exactly (see :mod:`vibro_design.phases`); net motion starts where the forward
    slip still runs when the reverse window opens. That condition depends on alpha (fixed by
    the design) and beta alone: :func:`vibro_design.kernel.onset_gap` decreases strictly in
    beta on (alpha, pi/2), from > 0 at lift-off (beta = alpha) to < 0 at the slip onset
    (beta = pi/2), so it has exactly one root beta_on, found by Newton steps kept inside the
    bracket. Then sin(beta_on) = mu W / (m r omega^2 |(kA, mu nB)|) gives the speed. The onset
    therefore always lies below lift-off.
    """
    red = _red(d, mode)
    kA = np.abs(np.asarray(red.kA, dtype=float))
    al = np.asarray(kernel.alpha(kA, red.nB, red.mu), dtype=float)
    lo, hi = al.copy(), np.full_like(al, PI / 2.0)
    b = 0.5 * (lo + hi)
    for _ in range(100):
        g = kernel.onset_gap(al, b)
        lo, hi = np.where(g > 0, b, lo), np.where(g > 0, hi, b)
        slope = kernel.onset_gap_slope(al, b)
        with np.errstate(divide="ignore", invalid="ignore"):
            bn = b - g / slope
        ok = (slope < 0) & (bn >= lo) & (bn <= hi)
        b_new = np.where(ok, bn, 0.5 * (lo + hi))
        if np.all(np.abs(b_new - b) <= 4e-16 * np.abs(b)):
            b = b_new
            break
        b = b_new
    with np.errstate(divide="ignore", invalid="ignore"):
        R1 = red.mr * np.sqrt(kA**2 + (red.mu * red.nB) ** 2)  # drive amplitude per omega^2
        w = np.sqrt(red.mu * red.W / (R1 * np.sin(b)))
    return _out(np.where((kA > 0) & (al < PI / 2.0), w, np.inf))


# ---------------------------------------------------------------------------- tipping
@dataclass(frozen=True)
class Tip:
    """Where and how the platform first loses a support.

    Attributes
    ----------
    omega : float or array
        Lowest speed at which a normal reaction reaches zero [rad/s].
    theta : float or array
        Angle of the imbalance masses (motor sense +1) at which it happens [rad].
    lifts : array of bool, shape (..., 3)
        Which of the supports A, B, C reach zero together (within 1e-9).
    """

    omega: object
    theta: object
    lifts: np.ndarray

    @property
    def lifting(self) -> tuple[str, ...]:
        """The supports whose reaction reaches zero ("B": tipping about edge AC; "A", "C":
        about vertex B; all three: lift-off); one design only."""
        return tuple(c for c, lift in zip(CONTACTS, np.asarray(self.lifts)) if lift)

    @property
    def kind(self) -> str:
        """``edge`` (one support lifts), ``vertex`` (two) or ``lift-off`` (three)."""
        return {0: "none", 1: "edge", 2: "vertex", 3: "lift-off"}[len(self.lifting)]

    @property
    def pivot(self) -> str | None:
        """The edge or vertex the platform pivots about (None for lift-off or no tipping)."""
        rest = [c for c in CONTACTS if c not in self.lifting]
        return "".join(rest) if rest and len(rest) < 3 else None


def reaction_harmonics(
    d: Design, mode: str = "translation", direction: float = 0, reverse: bool = False
):
    """Coefficients of the reactions over a cycle: N_k = c0 + (as_ + bs omega^2) sin(theta)
    + bc omega^2 cos(theta), as arrays of shape (3,) for A, B, C, and the senses used."""
    red = _red(d, mode, direction, reverse)
    return (
        *(np.array(v, dtype=float) for v in (red.c0, red.as_, red.bs, red.bc)),
        red.command.senses,
    )


def omega_tip(
    d: Design | Reduced, mode: str = "translation", direction: float = 0, reverse: bool = False
) -> Tip:
    """Lowest speed at which any support unloads, over the whole cycle [rad/s].

    Each support's speed is the positive root of a quadratic in omega^2
    (:func:`vibro_design.kernel.tip_speed_squared`); tipping is the smallest of the three,
    and supports whose roots tie (to 1e-9) lift together.
    """
    red = _red(d, mode, direction, reverse)
    c0, as_, bs, bc = (
        np.stack(np.broadcast_arrays(*v), -1) for v in (red.c0, red.as_, red.bs, red.bc)
    )
    w = kernel.tip_speed_squared(c0, as_, bs, bc)
    wmin = w.min(-1)
    k = np.argmin(w, -1)
    take = lambda v: np.take_along_axis(v, k[..., None], -1)[..., 0]  # noqa: E731
    finite = np.isfinite(wmin)
    with np.errstate(invalid="ignore"):
        theta = np.where(
            finite & (wmin > 0),
            np.mod(
                kernel.tip_angle(take(as_), take(bs), take(bc), np.where(finite, wmin, 0)), 2.0 * PI
            ),
            np.nan,
        )
        lifts = finite[..., None] & (w <= wmin[..., None] * (1.0 + TIE_RTOL))
    return Tip(_out(np.sqrt(wmin)), _out(theta), lifts)


def tip_limit(tip: Tip, hop):
    """The tipping speed as a limit of its own [rad/s]: inf where it is the lift-off (every
    support unloads at once, at ``hop`` to TIE_RTOL), else ``tip.omega``."""
    lifts_all = np.all(np.asarray(tip.lifts), -1)
    same = lifts_all & (np.asarray(tip.omega) >= np.asarray(hop) * (1.0 - TIE_RTOL))
    return _out(np.where(same, np.inf, tip.omega))


def omega_hop(d: Design | Reduced, mode: str = "translation"):
    """Speed at which the whole platform leaves the ground [rad/s]: W = nB m r omega^2.

    With nB motors in phase the total normal load is W + nB m r omega^2 cos theta.
    Rotation (nB = 3): the paper's omega_tip of eq. (14).
    """
    red = _red(d, mode)
    return _out(kernel.omega_hop(red.W, red.nB, red.mr))


# ----------------------------------------------------------------------------- validity
def omega_validity(d: Design | Reduced, mode: str, upper, lower=None):
    """Lowest speed below ``upper`` at which the cycle model finds no steady cycle [rad/s].

    Only a continuous cycle is found iteratively (every other pattern is exact from its
    first revolution), and along omega the patterns run rest, symmetric, forward-reverse,
    continuous (tests/test_phases.py): so the model can fail only at the top of the range.
    When the pattern just below ``upper`` is not continuous it holds throughout (inf);
    otherwise 32 speeds from ``lower`` (default omega_sl_min) to ``upper`` are checked and
    the first failure is refined by bisection.
    """
    red = _red(d, mode)
    upper = np.asarray(upper, dtype=float)
    lo0 = np.asarray(omega_sl_min(red) if lower is None else lower, dtype=float)
    shape = np.broadcast(upper, lo0, np.asarray(red.kA)).shape
    upper = np.broadcast_to(upper, shape).ravel()
    lo0 = np.broadcast_to(lo0, shape).ravel()
    out = np.full(upper.shape, np.inf)
    flat = _subset(red, shape, slice(None))
    top = np.where(np.isfinite(upper) & (upper > lo0), upper * (1.0 - 1e-9), 0.0)
    check = (top > 0) & (_phases.solve(flat, top).code >= _phases.CONTINUOUS)
    if np.any(check):
        idx = np.nonzero(check)[0]
        sub = _subset(red, shape, idx)
        grid = np.linspace(lo0[idx] * (1.0 + 1e-9), top[idx], 32)  # (32, k)
        bad = _phases.solve(sub, grid).code == _phases.UNCONVERGED
        anyb = bad.any(0)
        j = np.argmax(bad, 0)
        cols = np.arange(idx.size)
        lo, hi = grid[np.maximum(j - 1, 0), cols], grid[j, cols]
        for _ in range(40 if np.any(anyb) else 0):
            mid = 0.5 * (lo + hi)
            ok = _phases.solve(sub, mid).code != _phases.UNCONVERGED
            lo, hi = np.where(ok, mid, lo), np.where(ok, hi, mid)
        out[idx] = np.where(anyb, hi, np.inf)
    return _out(out.reshape(shape))


def _subset(red: Reduced, shape, idx) -> Reduced:
    """The reduced model of the designs at flat indices ``idx`` of a batch of ``shape``."""
    import dataclasses

    def pick(v):
        return np.broadcast_to(np.asarray(v, dtype=float), shape).ravel()[idx]

    return dataclasses.replace(
        red,
        kA=pick(red.kA),
        W=pick(red.W),
        mu=pick(red.mu),
        mr=pick(red.mr),
        mass=pick(red.mass),
        L=pick(red.L),
        c0=tuple(pick(v) for v in red.c0),
        as_=tuple(pick(v) for v in red.as_),
        bs=tuple(pick(v) for v in red.bs),
        bc=tuple(pick(v) for v in red.bc),
        omega_motor=pick(red.omega_motor),
    )


# ------------------------------------------------------------------------ the range
LIMIT_NAMES = ("tipping", "lift-off", "motor", "validity")

#: each limit as said in a sentence ("95 % of the motor's speed limit"); the names of
#: :data:`LIMIT_NAMES` stay the values of ``limited_by`` (JSON, tables of names)
LIMIT_WORDS = {
    "tipping": "tipping",
    "lift-off": "lift-off",
    "motor": "the motor's speed limit",
    "validity": "the end of the cycle model's validity",
}


def limit_words(name: str) -> str:
    """A limit's name as said in a sentence.

    Parameters
    ----------
    name : str
        A value of :attr:`OperatingRange.limited_by` (one of :data:`LIMIT_NAMES`).

    Returns
    -------
    str
        Its words (:data:`LIMIT_WORDS`): ``motor`` -> "the motor's speed limit"; a name it
        does not know is returned as it is.
    """
    return LIMIT_WORDS.get(str(name), str(name))


@dataclass(frozen=True)
class OperatingRange:
    """Operating range of one motion mode. Speeds [rad/s]; numbers, or arrays for a batch.

    ``omega_max`` is the smallest of tipping, lift-off, the motor limit and the end of the
    cycle model's validity, times (1 - margin); ``limited_by`` names which.
    """

    mode: str
    omega_sl_min: object
    theta_sl_min: object
    omega_onset: object
    tip: Tip
    omega_hop: object
    omega_motor: object
    omega_validity: object
    margin: float

    @property
    def omega_tip(self):
        return self.tip.omega

    @property
    def _tip_limit(self):
        """Tipping as a limit of its own: not when it is the lift-off (all three at once)."""
        return tip_limit(self.tip, self.omega_hop)

    @property
    def limits(self) -> dict:
        """Limit name -> speed [rad/s] (tipping left out when it is the lift-off)."""
        return {
            "tipping": _out(self._tip_limit),
            "lift-off": self.omega_hop,
            "motor": self.omega_motor,
            "validity": self.omega_validity,
        }

    @property
    def first_limit(self):
        """The smallest of the limits, before the margin [rad/s]."""
        lim = self.limits
        return _out(np.minimum.reduce([np.asarray(lim[k], dtype=float) for k in LIMIT_NAMES]))

    @property
    def limited_by(self):
        lim = np.stack(
            np.broadcast_arrays(*(np.asarray(self.limits[k], float) for k in LIMIT_NAMES)), -1
        )
        names = np.asarray(LIMIT_NAMES)[np.argmin(lim, -1)]
        return str(names) if names.ndim == 0 else names

    @property
    def omega_max(self):
        return _out(np.asarray(self.first_limit) * (1.0 - self.margin))

    @property
    def feasible(self):
        """True when the platform moves somewhere in the range: omega_onset < omega_max."""
        f = np.asarray(self.omega_onset) < np.asarray(self.omega_max)
        return bool(f) if f.ndim == 0 else f

    @property
    def slips_before_limit(self):
        """The platform slips before its first limit (eq. 13)."""
        f = np.asarray(self.omega_sl_min) < np.asarray(self.first_limit)
        return bool(f) if f.ndim == 0 else f

    # ------------------------------------------------------------------ serialisation
    def to_dict(self, prefix: str = "") -> dict:
        """Plain data (SI keys, JSON-ready; one design). A speed the platform does not reach
        before its first limit (the slip onset, the net-motion onset) is ``None``, and so is
        ``omega_max`` when there is no range. :meth:`from_dict` reads it back."""
        first = self.first_limit

        def reached(x):
            return float(x) if x < first else None

        p = prefix
        return {
            f"{p}mode": self.mode,
            f"{p}omega_sl_min_rad_s": reached(self.omega_sl_min),
            f"{p}theta_sl_min_rad": float(self.theta_sl_min) if self.slips_before_limit else None,
            f"{p}omega_onset_rad_s": reached(self.omega_onset),
            f"{p}slips_before_limit": self.slips_before_limit,
            f"{p}omega_tip_min_rad_s": float(self.tip.omega),
            f"{p}tip_lifting": list(self.tip.lifting),
            f"{p}tip_pivot": self.tip.pivot,
            f"{p}tip_theta_rad": float(self.tip.theta),
            f"{p}omega_hop_rad_s": float(self.omega_hop),
            f"{p}omega_motor_rad_s": float(self.omega_motor),
            f"{p}omega_validity_rad_s": float(self.omega_validity),
            f"{p}omega_max_rad_s": float(self.omega_max) if self.feasible else None,
            f"{p}limited_by": self.limited_by,
            f"{p}feasible": self.feasible,
            f"{p}margin": float(self.margin),
        }

    @classmethod
    def from_dict(cls, data: dict, prefix: str = "") -> OperatingRange:
        """The range from :meth:`to_dict`'s data (``None`` speeds read as never reached)."""

        def num(key, missing=math.inf):
            v = data.get(prefix + key)
            return missing if v is None else float(v)

        lifting = data.get(prefix + "tip_lifting") or []
        return cls(
            mode=str(data.get(prefix + "mode", "translation")),
            omega_sl_min=num("omega_sl_min_rad_s"),
            theta_sl_min=num("theta_sl_min_rad", math.nan),
            omega_onset=num("omega_onset_rad_s"),
            tip=Tip(
                num("omega_tip_min_rad_s"),
                num("tip_theta_rad", math.nan),
                np.array([c in lifting for c in CONTACTS]),
            ),
            omega_hop=num("omega_hop_rad_s"),
            omega_motor=num("omega_motor_rad_s"),
            omega_validity=num("omega_validity_rad_s"),
            margin=num("margin", MARGIN),
        )


def range_of(red: Reduced, margin: float = MARGIN) -> OperatingRange:
    """Operating range on a reduced model (arrays for a batch)."""
    check_margin(margin)
    tip = omega_tip(red)
    hop = omega_hop(red)
    motor = _out(red.omega_motor)
    upper = np.minimum(np.minimum(np.asarray(tip.omega), np.asarray(hop)), np.asarray(motor))
    sl = omega_sl_min(red)
    return OperatingRange(
        mode=red.mode,
        omega_sl_min=sl,
        theta_sl_min=theta_sl_min(red),
        omega_onset=omega_onset(red),
        tip=tip,
        omega_hop=hop,
        omega_motor=motor,
        omega_validity=omega_validity(red, red.mode, upper, lower=sl),
        margin=margin,
    )


def operating_range(
    d: Design, mode: str | Command = "translation", margin: float = MARGIN
) -> OperatingRange:
    """Operating range of a design for translation (any of the three directions) or rotation."""
    return range_of(reduce(d, mode), margin)
