"""Worst cases of a design over an uncertainty box, by the cycle model.

For a design, a mode and an :class:`~vibro_design.robust.uncertainty.Uncertainty` (a box of
parameter tolerances and a speed error e), the robust figures are (issue 12):

- the **window** of commanded speeds omega that work in every scenario of the box: no
  scenario tips, lifts off or exceeds the motor at omega (1 + e) (with the margin: omega (1 +
  e) <= (1 - margin) x the scenario's first limit), and every scenario has net motion at
  omega (1 - e) (above its own omega_onset). With an absolute speed error de, omega +- de.
  So omega_hi = min_s (1 - margin) limit_s / (1 + e), omega_lo = max_s onset_s / (1 - e);
  the design is robustly feasible when the window is at least delta_omega wide, omega_lo +
  delta_omega <= omega_hi (the robust counterpart of omega_onset + delta_omega <=
  omega_max), and a commanded omega works when omega_lo <= omega <= omega_hi;
- the **speed**: the smallest average velocity over the scenarios and the speed error, for
  the commanded omega (by default omega_hi, the fastest commanded speed that works
  everywhere): the velocity rises with omega, so it is the velocity at the slowest actual
  speed omega (1 - e) (taken at the commanded omega it would leave the speed error out,
  and a Monte Carlo sample could be slower than the worst case);
- the **resolution**: the largest step at the scenario's own omega_onset + delta_omega.

Each worst case is located by :func:`locate`: the box's grid (17 points per axis for one
uncertain parameter, the 3^k grid for up to four, else the corners and the centre), then
coordinate scans of 17 points from the best, and, where the best lies inside the box, a
zoom to 1e-7 of the box. The worst cases found so lie at corners (README "Robust design",
``tests/test_robust.py``): the limits, the onset and the speed are monotone in every
parameter; the step at onset + delta_omega is not monotone in mu (it falls, then rises), so
its worst case is at one end or the other depending on the design. The locator assumes
neither.
Every scenario goes through the cycle model as one batch (:func:`vibro_design.metrics.
performance`, :func:`vibro_design.phases.solve`) at the designs of
:meth:`Uncertainty.at <vibro_design.robust.uncertainty.Uncertainty.at>`.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from .. import phases
from ..cycle import cycle
from ..design import Design
from ..limits import operating_range
from ..metrics import performance
from ..reduced import reduce
from ..settings import DELTA_OMEGA, MARGIN
from .uncertainty import Uncertainty

#: quantity -> +1 when its worst case is its smallest value, -1 when its largest
SENSE = {"limit": 1.0, "onset": -1.0, "speed": 1.0, "resolution": -1.0}
N_SCAN = 17  #: points of a coordinate scan across [-1, 1]
ZOOM_TOL = 1e-7  #: the zoom stops at this half-width (in box units)
#: the default commanded speed lies this far (relative) below the window's top, so that no
#: scenario runs exactly at its limit (where the cycle model counts the reaction that just
#: touches zero as tipping)
INSIDE = 1e-9


def _key(values, sense: float) -> np.ndarray:
    """What :func:`locate` minimises: sense x value, NaN (no such value) the worst."""
    v = np.asarray(values, dtype=float) * sense
    return np.where(np.isfinite(v), v, -np.inf)


def grid(k: int) -> np.ndarray:
    """The first candidates of a k-dimensional box [-1, 1]^k, shape (n, k)."""
    if k == 0:
        return np.zeros((1, 0))
    if k == 1:
        return np.linspace(-1.0, 1.0, N_SCAN)[:, None]
    levels = (-1.0, 0.0, 1.0) if k <= 4 else (-1.0, 1.0)
    pts = np.array(list(itertools.product(levels, repeat=k)), dtype=float)
    return pts if k <= 4 else np.vstack([pts, np.zeros((1, k))])


def locate(fun, k: int, sense: float, rounds: int = 2) -> tuple[np.ndarray, float]:
    """The worst position u in [-1, 1]^k of ``fun`` (a function of an (n, k) array of
    positions returning n values) and its value: the smallest (sense +1) or largest (-1).

    The grid, then coordinate scans from the best, zoomed where the best is interior.
    """
    U = grid(k)
    kv = _key(fun(U), sense)
    # ties (a plateau, e.g. no motion anywhere) go to the point farthest from the centre
    ties = kv <= np.min(kv) + 1e-15 * abs(np.min(kv)) if np.isfinite(np.min(kv)) else kv == kv[0]
    j = int(np.argmax(np.where(ties, np.abs(U).sum(1), -1.0)))
    u, best = U[j].copy(), float(kv[j])
    for _ in range(rounds if k else 0):
        moved = False
        for i in range(k):
            u, best, changed = _scan(fun, u, best, i, sense)
            moved |= changed
        if not moved:
            break
    return u, _value(best, sense)


def _scan(fun, u, best, i: int, sense: float):
    """A coordinate scan of axis i from u, zoomed where its best is interior."""
    ts = np.linspace(-1.0, 1.0, N_SCAN)
    h = 2.0 / (N_SCAN - 1)
    changed = False
    while True:
        U = np.repeat(u[None, :], ts.size, 0)
        U[:, i] = ts
        kv = _key(fun(U), sense)
        j = int(np.argmin(kv))
        if kv[j] < best - 1e-15 * abs(best):
            u, best, changed = U[j].copy(), float(kv[j]), True
        interior = -1.0 < u[i] < 1.0
        if not interior or h <= ZOOM_TOL:
            return u, best, changed
        ts = np.clip(np.linspace(u[i] - h, u[i] + h, 9), -1.0, 1.0)
        h /= 4.0


def _value(key: float, sense: float) -> float:
    return key * sense if math.isfinite(key) else math.nan


@dataclass
class Worst:
    """The worst case of one quantity over the box.

    Attributes
    ----------
    quantity : str
        ``limit`` (the first limit times 1 - margin [rad/s]), ``onset`` [rad/s], ``speed``
        [m/s] or [rad/s], ``resolution`` [m] or [rad].
    value : float
        NaN where the quantity does not exist in the worst scenario.
    u : tuple
        Its position in the box (one number in [-1, 1] per uncertain parameter).
    at : dict
        Parameter -> its value in that scenario [SI].
    effect : dict
        Parameter -> ``"none"`` (the quantity does not depend on it: any value is as bad),
        ``"end"`` (worst at an end of its tolerance) or ``"inside"``; filled by
        :func:`worst_case` with ``effects=True``.
    """

    quantity: str
    value: float
    u: tuple
    at: dict
    effect: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {
            "value": _num(self.value),
            "u": list(self.u),
            "at": dict(self.at),
            "effect": dict(self.effect),
        }


@dataclass
class ModeWorst:
    """The robust figures of one mode (SI; rotation rad, rad/s); see module docstring."""

    mode: str
    omega: float  #: the commanded speed [rad/s]
    omega_lo: float  #: lowest commanded speed with net motion in every scenario [rad/s]
    omega_hi: float  #: highest commanded speed within every scenario's limits [rad/s]
    limit: Worst
    onset: Worst
    speed: Worst
    resolution: Worst | None
    nominal_speed: float  #: the nominal design's velocity at ``omega``
    nominal_resolution: float
    design: Design | None = None  #: the nominal design

    unc: Uncertainty | None = None

    @property
    def omega_slow(self) -> float:
        """The slowest actual speed at the commanded one, omega (1 - e) [rad/s]: where the
        worst speed is taken."""
        f, o = self.unc.speed_factor(-1.0) if self.unc is not None else (1.0, 0.0)
        return self.omega * f + o

    delta_omega: float = 0.0  #: the speed-control precision [rad/s]
    margin: float = 0.0  #: the window's margin below every scenario's first limit [-]
    resolution_margin: float = 0.0  #: the margin within which a resolution exists [-]

    def with_effects(self) -> ModeWorst:
        """Each worst case's :attr:`Worst.effect` (which tolerances it does not depend on,
        and whether it lies at an end of each or inside), at the position it was found at:
        the same quantities the location used, evaluated at the two ends of each tolerance.
        Returns self."""
        ev = Evaluator(self.design, self.unc, self.mode, self.delta_omega, self.margin,
                       self.resolution_margin)  # fmt: skip
        slow = self.omega_slow
        ok = math.isfinite(slow) and slow > 0
        speed_fun = ev.speed(slow) if ok else (lambda U: np.full(len(U), np.nan))
        for wc, fun in ((self.limit, ev.limit), (self.onset, ev.onset),
                        (self.speed, speed_fun), (self.resolution, ev.resolution)):  # fmt: skip
            if wc is not None:
                wc.effect = ev.effects(wc, fun)
        return self

    @property
    def feasible(self) -> bool:
        """The window is at least delta_omega wide, and at the commanded omega every
        scenario moves at omega (1 - e) and stays within its limits at omega (1 + e)."""
        tol = 1e-9 * abs(self.omega_hi) if math.isfinite(self.omega_hi) else 0.0
        return bool(
            math.isfinite(self.omega_lo)
            and self.omega_lo + self.delta_omega <= self.omega_hi + tol
            and self.omega_lo <= self.omega + tol
            and self.omega <= self.omega_hi + tol
        )

    def to_dict(self) -> dict:
        """Plain data (JSON keys with SI units)."""
        u, su = ("m", "m_s") if self.mode == "translation" else ("rad", "rad_s")
        out = {
            "mode": self.mode,
            "feasible": self.feasible,
            "omega_rad_s": _num(self.omega),
            "omega_lo_rad_s": _num(self.omega_lo),
            "omega_hi_rad_s": _num(self.omega_hi),
            "omega_slow_rad_s": _num(self.omega_slow),
            "delta_omega_rad_s": float(self.delta_omega),
            f"speed_{su}": _num(self.speed.value),
            f"nominal_speed_{su}": _num(self.nominal_speed),
            f"resolution_{u}": _num(self.resolution.value) if self.resolution else None,
            f"nominal_resolution_{u}": _num(self.nominal_resolution),
            "worst_cases": {
                q: w.to_dict()
                for q, w in (
                    ("speed", self.speed),
                    ("limit", self.limit),
                    ("onset", self.onset),
                    ("resolution", self.resolution),
                )
                if w is not None
            },
        }
        return out


def _num(x):
    return float(x) if x is not None and math.isfinite(x) else None


class Evaluator:
    """The cycle model's quantities of the scenarios of one design, mode and box."""

    def __init__(self, d: Design, unc: Uncertainty, mode: str, delta_omega: float, margin,
                 resolution_margin=None):  # fmt: skip
        self.d, self.unc, self.mode = d, unc, mode
        self.delta_omega, self.margin = float(delta_omega), float(margin)
        #: the margin of the operating range within which a resolution exists
        self.resolution_margin = float(margin if resolution_margin is None else resolution_margin)
        self.k = len(unc.names)
        self._perf: dict = {}

    def _performance(self, U, margin=None):
        margin = self.margin if margin is None else margin
        key = (margin, np.asarray(U, float).tobytes())
        if key not in self._perf:
            batch = self.unc.at(self.d, U)
            self._perf[key] = performance(batch, self.mode, self.delta_omega, margin)
        return self._perf[key]

    def limit(self, U):
        """(1 - margin) x the first limit of each scenario [rad/s]."""
        return np.asarray(self._performance(U).range.omega_max, float)

    def onset(self, U):
        return np.asarray(self._performance(U).range.omega_onset, float)

    def resolution(self, U):
        """The step at each scenario's omega_onset + delta_omega, within its operating range
        (:attr:`resolution_margin`) [m] or [rad]."""
        return np.asarray(self._performance(U, self.resolution_margin).resolution, float)

    def speed(self, omega: float):
        """The velocity of each scenario at the speed ``omega`` (NaN where the cycle model
        has no moving cycle: at or beyond a limit, or below the onset)."""

        def f(U):
            c = cycle(self.unc.at(self.d, U), omega, self.mode)  # limits checked
            return np.where(c.valid, c.velocity, np.nan)

        return f

    def scenario(self, u) -> dict:
        """Parameter -> its value at box position u [SI]."""
        b = self.unc.at(self.d, np.asarray(u, float)[None, :])
        return {k: float(np.asarray(getattr(b, k)).ravel()[0]) for k in self.unc.names}

    def worst(self, q: str, fun) -> Worst:
        u, v = locate(fun, self.k, SENSE[q])
        return Worst(q, v, tuple(float(x) for x in u), self.scenario(u))

    def effects(self, w: Worst, fun) -> dict:
        """For each parameter: does the quantity depend on it at the worst case, and is the
        worst at an end of its tolerance or inside?"""
        out = {}
        for i, k in enumerate(self.unc.names):
            U = np.repeat(np.asarray(w.u, float)[None, :], 2, 0)
            U[:, i] = (-1.0, 1.0)
            lo, hi = np.asarray(fun(U), float)
            same = np.isfinite(lo) and np.isfinite(hi) and abs(hi - lo) <= 1e-12 * abs(lo)
            out[k] = "none" if same else ("end" if abs(w.u[i]) == 1.0 else "inside")
        return out


def window(unc: Uncertainty, limit: float, onset: float) -> tuple[float, float]:
    """(omega_lo, omega_hi): the commanded speeds whose actual speeds omega f + o stay above
    the highest onset (slowest edge of the speed error) and within the lowest limit
    (fastest edge)."""
    f_hi, o_hi = unc.speed_factor(+1.0)
    f_lo, o_lo = unc.speed_factor(-1.0)
    with np.errstate(invalid="ignore"):
        hi = np.where(np.isfinite(limit), (np.asarray(limit, float) - o_hi) / f_hi, np.nan)
        lo = np.where(np.isfinite(onset) & (f_lo > 0),
                      (np.asarray(onset, float) - o_lo) / max(f_lo, 1e-300), np.nan)  # fmt: skip
    if np.ndim(hi) == 0:
        return float(lo), float(hi)
    return lo, hi


def worst_case(
    d: Design,
    unc: Uncertainty,
    mode: str = "translation",
    delta_omega: float = DELTA_OMEGA,
    margin: float = MARGIN,
    omega: float | None = None,
    resolution: bool = True,
    effects: bool = False,
    resolution_margin: float | None = None,
) -> ModeWorst:
    """The robust figures of a design in one mode (see module docstring).

    Parameters
    ----------
    d : Design
        The nominal design.
    unc : Uncertainty
    mode : {"translation", "rotation"}
    delta_omega : float
        Speed-control precision of the resolution [rad/s].
    margin : float
        omega_max = (1 - margin) x the first limit, in every scenario.
    omega : float, optional
        The commanded speed [rad/s]; default omega_hi (1 - :data:`INSIDE`), the fastest that
        works everywhere.
    resolution : bool
        Locate the worst resolution too.
    effects : bool
        Say, for each worst case, which parameters it does not depend on
        (:attr:`Worst.effect`).
    resolution_margin : float, optional
        The margin of the operating range within which a resolution exists (omega_onset +
        delta_omega <= (1 - margin) x the first limit, as ``range``); default ``margin``.
        ``check`` locates its window without a margin and its resolution with one.
    """
    ev = Evaluator(d, unc, mode, delta_omega, margin, resolution_margin)
    lim = ev.worst("limit", ev.limit)
    on = ev.worst("onset", ev.onset)
    lo, hi = window(unc, lim.value, on.value)
    w = hi * (1.0 - INSIDE) if omega is None else float(omega)
    f_lo, o_lo = unc.speed_factor(-1.0)
    slow = w * f_lo + o_lo
    if not (math.isfinite(w) and w > 0):
        w = math.nan
    ok = math.isfinite(slow) and slow > 0
    speed_fun = ev.speed(slow) if ok else (lambda U: np.full(len(U), np.nan))
    sp = ev.worst("speed", speed_fun)
    res = ev.worst("resolution", ev.resolution) if resolution else None
    nom = performance(d, mode, delta_omega, ev.resolution_margin)
    nom_speed = math.nan
    if math.isfinite(w):
        c = cycle(d, w, mode)  # NaN at or beyond a limit: the nominal design tips there
        nom_speed = float(c.velocity[0]) if c.valid[0] else math.nan
    out = ModeWorst(
        mode, w, lo, hi, lim, on, sp, res, nom_speed, float(nom.resolution), d, unc,
        float(delta_omega), float(margin), ev.resolution_margin,
    )  # fmt: skip
    return out.with_effects() if effects else out


def failing(d: Design, w: dict, mode: str) -> dict | None:
    """Why the worst case over the box fails at the commanded speed, from a worst case's
    dict (:meth:`ModeWorst.to_dict`; ``commanded_works`` false): ``limit`` (the first limit
    of the tightest scenario, which some scenarios reach at the fastest actual speed; None
    when they all stay inside) and ``no_motion`` (some scenario has no net motion at the
    slowest actual speed). None when every scenario works there."""
    if w.get("commanded_works", True):
        return None
    omega = w["omega_rad_s"]
    tol = 1e-12 * abs(omega)
    hi, lo = w.get("omega_hi_rad_s"), w.get("omega_lo_rad_s")
    limit = None
    if hi is None or omega > hi + tol:
        at = (w.get("worst_cases", {}).get("limit") or {}).get("at", {})
        limit = operating_range(d.replace(**at), mode, 0.0).limited_by
    return {"limit": limit, "no_motion": lo is None or omega < lo - tol}


def at_positions(designs, unc: Uncertainty, mode: str, positions: dict, delta_omega: float,
                 margin: float) -> dict:  # fmt: skip
    """The robust figures of many designs with each worst case taken at a given position
    (``positions``: quantity -> u, e.g. those located for a nearby design): arrays of
    omega_lo, omega_hi, the speed at the slow edge of omega_hi and the resolution. An
    estimate for ranking candidates (the rounding); :func:`worst_case` locates the true
    worst cases."""
    from ..design import Params

    def batch(u):
        rows = [unc.at(d, np.asarray(u, float)[None, :]) for d in designs]
        return Params(**{k: np.concatenate([np.atleast_1d(getattr(r, k)) for r in rows])
                         for k in Params.__dataclass_fields__})  # fmt: skip

    lim = performance(batch(positions["limit"]), mode, delta_omega, margin)
    on = performance(batch(positions["onset"]), mode, delta_omega, margin)
    lo, hi = window(unc, np.asarray(lim.range.omega_max, float),
                    np.asarray(on.range.omega_onset, float))  # fmt: skip
    red = reduce(batch(positions["speed"]), mode)
    f_lo, o_lo = unc.speed_factor(-1.0)
    slow = hi * f_lo + o_lo
    ok = np.isfinite(slow) & (slow > 0)
    c = phases.solve(red, np.where(ok, slow, 0.0))
    speed = np.where(ok & c.valid, c.velocity, np.nan)
    res = np.full(len(designs), np.nan)
    if "resolution" in positions:
        res = np.asarray(
            performance(batch(positions["resolution"]), mode, delta_omega, margin).resolution
        )
    return {"omega_lo": lo, "omega_hi": hi, "speed": speed, "resolution": res}
