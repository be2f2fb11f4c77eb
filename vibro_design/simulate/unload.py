"""Reactions reaching zero within a stretch of a simulation: the first instant a support
unloads (or a lifted one reloads), and the sample times the stick test adds around the
reactions' dips narrower than its sampling.

The reactions are sums of first harmonics of the motor angles (:mod:`vibro_design.statics`),
sampled ``samples_per_rev`` (96) times per revolution of the fastest motor; a local minimum
near zero is refined (bounded Brent, :func:`.scalar.fminbound`), so a brief dip below zero
between samples, just past the tipping speed, is not missed.
"""

from __future__ import annotations

import math

import numpy as np

from ..roots import brent
from .dynamics import PlatformModel
from .scalar import fminbound


def first_unload(
    Pm: PlatformModel, kin, a: float, b: float, lifted, period: float, samples_per_rev: int = 96
):
    """First instant in (a, b] at which a support unloads (or a lifted one reloads).

    The reactions are sampled ``samples_per_rev`` times per revolution; every local minimum
    below 5 % of the weight is refined (bounded Brent), so brief dips below zero between
    samples are found too; the crossing itself by Brent's method (to 1e-15 s).

    Parameters
    ----------
    Pm : PlatformModel
        The platform (its reactions ``normals`` and weight ``design.W`` [N]).
    kin : motor kinematics
        ``kin(ts)`` the motor angles [rad] and speeds [rad/s] at the times ts, ``kin.scalar(t)``
        at one.
    a, b : float
        The stretch [s].
    lifted : sequence of bool, (3,)
        The supports off the ground at a (their crossing is the reload).
    period : float
        The fastest motor's revolution [s].
    samples_per_rev : int
        Samples of the reactions per revolution.

    Returns
    -------
    (float, int) or None
        The first crossing's instant [s] and support index, or None if none in (a, b].
    """
    if b <= a:
        return None
    n = max(3, int(math.ceil((b - a) / (period / samples_per_rev))) + 1)
    ts = np.linspace(a, b, n)
    N = Pm.normals(*kin(ts))
    small = 0.05 * Pm.design.W
    if not np.any(lifted) and float(N.min()) > small:
        return None  # every sample loaded above 5 % of the weight: nothing to refine
    best = None
    for j in range(3):

        def nj(t, j=j):
            return Pm.normals(*kin.scalar(t))[j]

        g = -N[:, j] if lifted[j] else N[:, j]  # positive before the crossing
        idx = np.nonzero((g[:-1] > 0) & (g[1:] <= 0))[0]
        lo = hi = None
        if idx.size:
            lo, hi = ts[idx[0]], ts[idx[0] + 1]
        if not lifted[j]:
            mins = (
                np.nonzero(
                    (g[1:-1] <= g[:-2]) & (g[1:-1] <= g[2:]) & (g[1:-1] > 0) & (g[1:-1] < small)
                )[0]
                + 1
            )
            for i in mins:
                if lo is not None and ts[i] >= lo:
                    break
                if _vertex(g[i - 1], g[i], g[i + 1]) > 1e-3 * Pm.design.W:
                    continue  # the minimum between the samples stays clear of zero
                x, fx = fminbound(nj, ts[i - 1], ts[i + 1], xatol=1e-13 * period)
                if fx <= 0.0:
                    lo, hi = ts[i - 1], x
                    break
        if lo is None:
            continue
        f = (lambda t, nj=nj: -nj(t)) if lifted[j] else nj
        tj = hi if f(hi) == 0.0 else brent(f, lo, hi, xtol=1e-15)
        if tj <= a:
            continue
        if best is None or tj < best[0]:
            best = (tj, j)
    return best


def with_dips(Pm: PlatformModel, kin, ts: np.ndarray, h: float) -> np.ndarray:
    """The stick test's sample times ``ts`` [s] (a stretch [ts[0], ts[-1]] sampled every
    ``h`` [s] or less), with times added around every dip of a support's reaction that
    is narrower than the spacing.

    lambda* is about the drive over mu N, so where a reaction dips close to zero (just
    below lift-off or tipping) it has features as narrow as the dip: width
    delta = sqrt(2 N_min / N''), which at 96 samples a revolution is below the spacing
    once N_min is within about 1 % of the reaction's swing. A slip window there can lie
    between two samples (a design with a ~ 0.01 in rotation slips for 0.05 rad of the
    revolution). The reactions are sampled every ``h`` from one spacing before the
    stretch to one after it (so that a dip at either end is seen as a minimum, whichever
    stretch it falls in); around each such dip (its minimum and curvature from the
    parabola through three samples: the reactions are first harmonics of the motor
    angles) times at offsets from delta / 8 to the spacing, geometrically spaced, 24 on
    each side, resolve every scale between the dip's width and the grid's; those inside
    the stretch are added."""
    t0, t1 = float(ts[0]), float(ts[-1])
    k = max(2, int(math.ceil((t1 - t0) / h)))
    grid = np.linspace(t0, t1, k + 1)
    step = grid[1] - grid[0]
    grid = np.r_[t0 - step, grid, t1 + step]
    N = Pm.normals(*kin(grid))  # (n, 3)
    a, b, c = N[:-2], N[1:-1], N[2:]
    curv = a - 2.0 * b + c
    with np.errstate(divide="ignore", invalid="ignore"):
        vert = b - (c - a) ** 2 / (8.0 * curv)
        narrow = (b <= a) & (b <= c) & (curv > 0) & (vert > 0) & (vert < 2.0 * curv)
    if not narrow.any():
        return ts
    extra = []
    for i, j in zip(*np.nonzero(narrow), strict=True):
        t_dip = grid[i + 1] + 0.5 * step * (a[i, j] - c[i, j]) / curv[i, j]
        delta = step * math.sqrt(2.0 * vert[i, j] / curv[i, j])
        off = np.geomspace(max(delta / 8.0, 1e-9 * step), step, 24)
        extra.append(t_dip + np.concatenate([-off[::-1], [0.0], off]))
    more = np.concatenate(extra)
    more = more[(more > t0) & (more < t1)]
    return np.unique(np.concatenate([ts, more]))


def _vertex(a: float, b: float, c: float) -> float:
    """The extreme value of the parabola through three equally spaced samples a, b, c.

    Screens a sampled minimum of the reactions before refining it: the reactions are sums
    of first harmonics of the motor angles, and for A cos(theta) sampled 96 times per
    revolution (the fastest motor's) the vertex is within 4.3e-7 A of the true minimum, so
    a vertex above 1e-3 W cannot hide a zero between the samples for any amplitude below
    2000 W."""
    curv = a - 2.0 * b + c
    if curv <= 0.0:
        return b
    return b - (c - a) ** 2 / (8.0 * curv)
