"""Differential evolution over the cycle model: the independent global search that the
optimiser's tests and ``benchmarks/optimise.py`` compare the NLP with.

scipy's differential evolution (with its polish) over the free variables of a design space,
calling :func:`vibro_design.metrics.performance` for the candidates (one design per call, as
scipy calls it, or the whole population at once), the geometric rules enforced by
projection (l clipped to the size rule, a into the window where the motors fit, h_o raised to
its lower limits: a different route to the feasible set than the NLP's constraints) and the
limits on the other metrics by a penalty. Only a design that meets every limit counts as a
result. It searches the numeric model directly, whatever the slip pattern.
"""

from __future__ import annotations

import math
import time

import numpy as np


def project(space, X: np.ndarray, size_rule: str):
    """Candidate designs (columns of X, the free variables) projected onto the geometric
    rules; returns the values of every design variable and a feasibility mask."""
    n = X.shape[1]
    vals = {k: np.full(n, float(v)) for k, v in space.fixed.items() if k in _VARS}
    vals.update({k: X[i].astype(float) for i, k in enumerate(space.free)})
    c = space.constraints
    l_max = {"side": c["max_side"], "area": math.sqrt(4 * c["max_area"] / math.sqrt(3))}
    l_lim = min(l_max.values()) if size_rule == "both" else l_max[size_rule]
    ok = np.ones(n, bool)
    if "l" in space.bounds:
        vals["l"] = np.minimum(vals["l"], l_lim)
    else:
        ok &= vals["l"] <= l_lim * (1 + 1e-12)
    H = math.sqrt(3) / 2 * vals["l"]
    a_lo = c["motor_diameter"] / (2 * H * math.sin(2 * math.pi / 3))
    a_hi = (H / 3 - c["motor_length"] / 2) / (2 * H)
    if "a" in space.bounds:
        a_lo, a_hi = np.maximum(a_lo, space.bounds["a"][0]), np.minimum(a_hi, space.bounds["a"][1])
        ok &= a_lo <= a_hi
        vals["a"] = np.clip(vals["a"], a_lo, np.maximum(a_lo, a_hi))
    else:
        ok &= (vals["a"] >= a_lo * (1 - 1e-12)) & (vals["a"] <= a_hi * (1 + 1e-12))
    h_lo = np.maximum(
        vals["r"] + c["ground_clearance"], c["motor_diameter"] / 2 + c["base_clearance"]
    )
    if "h_o" in space.bounds:
        vals["h_o"] = np.maximum(vals["h_o"], h_lo)
        ok &= vals["h_o"] <= space.bounds["h_o"][1] * (1 + 1e-12)
    else:
        ok &= vals["h_o"] >= h_lo * (1 - 1e-12)
    return vals, ok


_VARS = ("r", "m", "M", "l", "h_o", "a", "mu")


def objective_function(space, st, counter: list):
    """f(X) for DE (minimised; vectorised over the columns of X): the cycle model's metric
    of the projected designs, a penalty for the limits on the other metrics."""
    from vibro_design.design import Params
    from vibro_design.metrics import performance

    probe = space.design({k: lo for k, (lo, hi) in space.bounds.items()})
    sign = 1.0 if st.objective == "resolution" else -1.0
    scale = {"speed": 1e3, "step": 1e6, "resolution": 1e9}[st.objective]

    def f(X):
        X = np.asarray(X, float)
        one = X.ndim == 1
        X = X[:, None] if one else X
        counter[0] += X.shape[1]
        vals, ok = project(space, X, st.size_rule)
        n = X.shape[1]
        p = Params(
            **{k: vals[k] for k in _VARS},
            g=np.full(n, probe.g),
            I=np.full(n, probe.inertia) if probe.I is not None else vals["M"] * vals["l"] ** 2 / 12,
            rigid=np.full(n, probe.rigid),
            omega_motor_max=np.full(n, probe.omega_motor_max),
        )
        perf = performance(p, st.mode, st.delta_omega, st.margin)
        metric = {"speed": perf.speed, "step": perf.step_max, "resolution": perf.resolution}
        if getattr(st, "uncertainty", None) is not None:
            metric = robust_metrics(p, probe, st, st.mode)
        v = np.asarray(metric[st.objective], float) * scale
        for mode in getattr(st, "require", ()):
            if st.uncertainty is not None:
                ok = ok & np.isfinite(robust_metrics(p, probe, st, mode)["speed"])
            else:
                pr = performance(p, mode, st.delta_omega, st.margin)
                ok = ok & np.asarray(pr.range.feasible) & np.isfinite(pr.resolution)
        pen = np.zeros(n)
        for lim, val, s in ((st.min_speed, metric["speed"], 1), (st.min_step, metric["step"], 1),
                            (st.max_resolution, metric["resolution"], -1)):  # fmt: skip
            if lim is not None:
                rel = s * (np.asarray(val, float) / lim - 1.0)
                pen += np.where(np.isfinite(rel), np.maximum(-rel, 0.0), 1.0)
        bad = ~ok | ~np.isfinite(v) | (v <= 0)
        worst = 1e6 if sign > 0 else 0.0
        out = np.where(bad, worst, sign * v) + np.where(bad, 0.0, 1e3 * pen)
        f.strict = np.where(bad | (pen > 0), np.nan, v / scale)  # feasible values [SI]
        return float(out[0]) if one else out

    return f


def de_run(space, st, popsize: int, maxiter: int, seed: int, batched: bool = False):
    """One DE run: (objective value [SI], time [s], evaluations). ``batched``: the whole
    population in one call of the cycle model (else one design per call, scipy's default
    and what a user writes)."""
    from scipy.optimize import differential_evolution

    counter = [0]
    f = objective_function(space, st, counter)
    t0 = time.perf_counter()
    res = differential_evolution(
        f,
        [space.bounds[k] for k in space.free],
        seed=seed,
        popsize=popsize,
        maxiter=maxiter,
        tol=1e-10,
        polish=True,
        vectorized=batched,
        updating="deferred" if batched else "immediate",
    )
    elapsed = time.perf_counter() - t0
    f(np.asarray(res.x)[:, None])
    return float(f.strict[0]), elapsed, counter[0]  # NaN when DE's best breaks a limit


def better(a: float, b: float, objective: str) -> bool:
    return a < b if objective == "resolution" else a > b


def gap(nlp: float, de: float, objective: str) -> float:
    """Relative amount by which DE's best beats the NLP (> 0: DE better)."""
    return (nlp / de - 1.0) if objective == "resolution" else (de / nlp - 1.0)


# ------------------------------------------------------------------------ robust design
def corners(unc, grid_mu: int = 0):
    """Positions of the box the baseline takes the worst case over: every corner (the
    quantities are monotone in each parameter, tests/test_robust.py), and with ``grid_mu``
    that many levels of mu (the resolution's worst case lies inside the mu range)."""
    import itertools

    names = [k for k in ("r", "m", "M", "l", "h_o", "a", "mu", "I") if k in unc.params]
    levels = [
        np.linspace(-1, 1, grid_mu) if (k == "mu" and grid_mu) else (-1.0, 1.0) for k in names
    ]
    return names, [dict(zip(names, c)) for c in itertools.product(*levels)]


def _moved(p, probe, unc, pos: dict):
    """The designs of a batch at one position of the box, from the definition of a
    tolerance (relative x (1 + p u), absolute x + dx u); I follows M and l for the plate
    default unless it is uncertain itself."""
    from vibro_design.design import Params

    vals = {k: np.asarray(getattr(p, k), float) for k in Params.__dataclass_fields__}
    nominal_I = vals["I"]
    for k, u in pos.items():
        if k == "I":
            continue
        t = unc.params[k]
        vals[k] = vals[k] * (1 + t.value * u) if t.relative else vals[k] + t.value * u
    if "I" in pos:
        t = unc.params["I"]
        vals["I"] = (
            nominal_I * (1 + t.value * pos["I"]) if t.relative else nominal_I + t.value * pos["I"]
        )
    elif probe.I is None:
        vals["I"] = vals["M"] * vals["l"] ** 2 / 12
    return Params(**vals)


def robust_metrics(p, probe, st, mode: str) -> dict:
    """The worst-case speed, step and resolution of a batch of designs over the corners of
    the box (README "Robust design": the window of commanded speeds within every corner's
    limits at omega (1 + e) and above every corner's onset at (omega - delta_omega) (1 - e),
    commanded at its top; the speed at the slowest actual speed; NaN without a window)."""
    from vibro_design import phases
    from vibro_design.metrics import performance
    from vibro_design.reduced import reduce

    unc = st.uncertainty
    e = unc.speed
    down = (lambda w: w * (1 - e.value)) if e.relative else (lambda w: w - e.value)
    inv_up = (lambda w: w / (1 + e.value)) if e.relative else (lambda w: w - e.value)
    inv_down = (lambda w: w / (1 - e.value)) if e.relative else (lambda w: w + e.value)
    _, pos = corners(unc)
    moved = [_moved(p, probe, unc, c) for c in pos]
    perfs = [performance(q, mode, st.delta_omega, st.margin) for q in moved]
    hi = inv_up(np.min([np.asarray(x.range.omega_max, float) for x in perfs], 0))
    lo = (
        inv_down(np.max([np.asarray(x.range.omega_onset, float) for x in perfs], 0))
        + st.delta_omega
    )
    ok = np.isfinite(lo) & (lo <= hi)
    slow = down(np.where(ok, hi, 0.0))
    cycles = [phases.solve(reduce(q, mode), np.maximum(slow, 0.0)) for q in moved]
    vel = [np.where(c.valid, c.velocity, np.nan) for c in cycles]
    speed = np.where(ok, np.min(vel, 0), np.nan)
    out = {"speed": speed, "step": speed * 2 * np.pi / np.where(ok, slow, np.nan)}
    if st.objective == "resolution" or st.max_resolution is not None:
        _, grid = corners(unc, 9)
        res = [performance(_moved(p, probe, unc, c), mode, st.delta_omega, st.margin).resolution
               for c in grid]  # fmt: skip
        out["resolution"] = np.where(ok, np.max(res, 0), np.nan)
    else:
        out["resolution"] = np.full(np.shape(speed), np.nan)
    return out
