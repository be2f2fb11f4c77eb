"""Non-dominated filter and exact 2-D hypervolume for speed (max) against resolution (min).

A point p dominates q when p.speed >= q.speed and p.resolution <= q.resolution with one of
them strict. The front, sorted by increasing resolution, then has strictly increasing speed
(it is monotone).

Hypervolume: the area of the set of (resolution, speed) that some front point dominates and
that dominates the reference point (resolution_ref, speed_ref). With ``scale="log"`` the
resolution axis is log10(resolution [m]) (the resolutions of a design space span decades),
so the area is in [decades x m/s]; with ``scale="linear"`` in [m x m/s]. For a front sorted
by increasing resolution x_1 < ... < x_n (speeds y_1 < ... < y_n) it is exactly

    HV = sum_i (x_{i+1} - x_i) (y_i - y_ref),  x_{n+1} = x_ref,

counting only points that dominate the reference point.
"""

from __future__ import annotations

import math

import numpy as np


def nondominated(speed, resolution) -> np.ndarray:
    """Indices of the non-dominated points, sorted by increasing resolution.

    NaN points are never on the front; of exact duplicates the first is kept.

    Parameters
    ----------
    speed : array_like
        Speeds [m/s] (maximised).
    resolution : array_like
        Resolutions [m] (minimised).
    """
    s = np.asarray(speed, dtype=float)
    r = np.asarray(resolution, dtype=float)
    ok = np.flatnonzero(np.isfinite(s) & np.isfinite(r))
    # sort by resolution ascending, then speed descending, then index (stable)
    order = ok[np.lexsort((ok, -s[ok], r[ok]))]
    keep = []
    best = -math.inf
    for i in order:
        if s[i] > best:
            keep.append(int(i))
            best = s[i]
    return np.array(keep, dtype=int)


def counted(
    speed, resolution, ref_speed: float, ref_resolution: float, scale: str = "log"
) -> np.ndarray:
    """Which points the hypervolume counts: those that dominate the reference point
    (faster than ``ref_speed`` [m/s] and finer than ``ref_resolution`` [m]; a positive
    resolution on the log scale), as a mask."""
    s = np.asarray(speed, dtype=float)
    r = np.asarray(resolution, dtype=float)
    return (s > ref_speed) & (r < ref_resolution) & (r > 0 if scale == "log" else True)


def hypervolume(
    speed, resolution, ref_speed: float, ref_resolution: float, scale: str = "log"
) -> float:
    """Exact hypervolume of a set of points (see the module docstring) [decades m/s] or [m m/s]."""
    s = np.asarray(speed, dtype=float)
    r = np.asarray(resolution, dtype=float)
    idx = nondominated(s, r)
    s, r = s[idx], r[idx]
    inside = counted(s, r, ref_speed, ref_resolution, scale)
    s, r = s[inside], r[inside]
    if s.size == 0:
        return 0.0
    x = np.log10(r) if scale == "log" else r
    x_ref = math.log10(ref_resolution) if scale == "log" else ref_resolution
    widths = np.diff(np.append(x, x_ref))
    return float(np.sum(widths * (s - ref_speed)))
