"""The optimum rounded to what can be built, and re-checked by the cycle model.

Manufacturable precision (:data:`PRECISION`): lengths r, l, h_o to 0.01 mm, masses m, M to
0.01 g, the offset ratio a to 1e-4 (4 um of tip position on a 5 cm base) and mu to 0.001.
Each free variable is rounded down or up onto that grid, inside its bounds; of the (at most
2^7) combinations the geometric rules are checked exactly (the NLP's own terms,
:func:`~vibro_design.optimise.families.geometry_terms`, with no relaxation), the rest by the
cycle model (batched :func:`~vibro_design.metrics.performance`), and the best that meets
every limit is the rounded design. Fixed variables are left as given.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from ..design import DESIGN_VARIABLES, Design, Params
from ..metrics import performance
from .confirm import reference
from .families import geometry_terms

#: grid of each design variable [SI]
PRECISION = {"r": 1e-5, "l": 1e-5, "h_o": 1e-5, "m": 1e-5, "M": 1e-5, "a": 1e-4, "mu": 1e-3}


#: a value within this many grid steps of a grid point is on it (a solver's 0.29999999997)
_SNAP = 1e-6


def _clean(k: int, q: float) -> float:
    return float(f"{k * q:.12g}")


def candidates(value: float, lo: float, hi: float, q: float) -> list[float]:
    """The grid points next to ``value`` inside [lo, hi] (``value`` itself when the bounds
    hold no grid point)."""
    k_lo, k_hi = math.ceil(lo / q - _SNAP), math.floor(hi / q + _SNAP)
    if k_lo > k_hi:
        return [value]
    ks = {min(max(math.floor(value / q + _SNAP), k_lo), k_hi)}
    ks.add(min(max(math.ceil(value / q - _SNAP), k_lo), k_hi))
    vals = [_clean(k, q) for k in sorted(ks)]
    return [min(max(v, lo), hi) for v in vals]


def _geometry_ok(space, designs: list[Design], off: set) -> np.ndarray:
    """The geometric rules (the NLP's own terms, no relaxation) at each candidate."""
    p = Params.of(designs)
    terms = geometry_terms(p, space.constraints)
    ok = np.ones(len(designs), bool)
    for name, v in terms.items():
        if name not in off:
            ok &= np.asarray(v) >= -1e-12
    return ok


def _meets(st, perf, j: int) -> bool:
    def at(v):
        return float(np.asarray(v).ravel()[j])

    if st.min_speed is not None and not at(perf.speed) >= st.min_speed:
        return False
    if st.min_step is not None and not at(perf.step_max) >= st.min_step:
        return False
    return not (st.max_resolution is not None and not at(perf.resolution) <= st.max_resolution)


def rounded(space, st, exact: Design, off: set, name: str) -> dict:
    """The rounded optimum and its cycle-model numbers.

    Returns
    -------
    dict
        ``design`` (a :class:`Design`, or None when no rounded design meets the limits),
        ``performance``, ``objective_value`` [SI], ``precision`` and ``reason``.
    """
    free = [k for k in DESIGN_VARIABLES if k in space.bounds]
    lists = [candidates(getattr(exact, k), *space.bounds[k], PRECISION[k]) for k in free]
    designs = [exact.replace(**dict(zip(free, c)), name=name) for c in itertools.product(*lists)]
    designs = [d for d, ok in zip(designs, _geometry_ok(space, designs, off)) if ok]
    out = {"design": None, "performance": None, "objective_value": math.nan}
    out["precision"] = {k: PRECISION[k] for k in free}
    if not designs:
        out["reason"] = "no rounded design meets the geometric rules"
        return out
    if not st.single:
        return _rounded_general(st, designs, out, exact)
    perf = performance(Params.of(designs), st.mode, st.delta_omega, st.margin)
    values = np.atleast_1d(np.asarray(reference_batch(perf, st.objective), float))
    sign = 1.0 if st.objective == "resolution" else -1.0
    best, best_j = math.inf, None
    for j, v in enumerate(values):
        if math.isfinite(v) and v > 0 and _meets(st, perf, j) and sign * v < best:
            best, best_j = sign * v, j
    if best_j is None:
        out["reason"] = "no rounded design meets the limits in the cycle model"
        return out
    d = designs[best_j]
    one = performance(d, st.mode, st.delta_omega, st.margin)
    out.update(design=d, performance=one, objective_value=reference(one, st.objective))
    out["reason"] = ""
    return out


def reference_batch(perf, objective: str):
    return {"speed": perf.speed, "step": perf.step_max, "resolution": perf.resolution}[objective]


#: multi-mode and robust rounding: the candidates fully evaluated, best estimate first
MAX_FULL = 8


def _estimates(st, designs: list[Design], exact: Design) -> np.ndarray:
    """An estimate of each candidate's objective (NaN where it fails a requirement):
    exact for nominal modes (batched performance), robust modes at the exact optimum's
    worst-case positions (:func:`vibro_design.robust.worst.at_positions`)."""
    from .evaluate import evaluate
    from .points import modes

    n = len(designs)
    batch = Params.of(designs)
    ok = np.ones(n, bool)
    value = np.full(n, np.nan)
    ev0 = evaluate(exact, st) if st.robust else None
    for mode, role in modes(st):
        perf = performance(batch, mode, st.delta_omega, st.margin)
        if role == "req":
            ok &= np.asarray(perf.range.feasible) & np.isfinite(np.asarray(perf.resolution))
        if st.robust:
            from ..robust.worst import at_positions

            wc = ev0.robust[mode]
            pos = {q: getattr(wc, q).u for q in ("limit", "onset", "speed")}
            if wc.resolution is not None:
                pos["resolution"] = wc.resolution.u
            est = at_positions(designs, st.uncertainty, mode, pos, st.delta_omega, st.margin)
            ok &= est["omega_lo"] + st.delta_omega <= est["omega_hi"]
            speed, res, omega = est["speed"], est["resolution"], est["omega_hi"]
        else:
            speed, res = np.asarray(perf.speed), np.asarray(perf.resolution)
            omega = np.asarray(perf.range.omega_max)
        lims = ((st.min_speed, st.max_resolution) if role == "main"
                else (st.req_min_speed, st.req_max_resolution))  # fmt: skip
        with np.errstate(invalid="ignore"):
            if lims[0] is not None:
                ok &= speed >= lims[0]
            if lims[1] is not None:
                ok &= res <= lims[1]
            if role == "main":
                if st.robust:  # the step at the slowest actual speed
                    f, o = st.uncertainty.speed_factor(-1.0)
                    omega = omega * f + o
                value = {"speed": speed, "resolution": res,
                         "step": speed * 2.0 * math.pi / omega}[st.objective]  # fmt: skip
    return np.where(ok & np.isfinite(value) & (value > 0), value, np.nan)


def _rounded_general(st, designs: list[Design], out: dict, exact: Design) -> dict:
    """Multi-mode and robust rounding: the candidates ranked by their estimates, then
    fully evaluated by the cycle model (:func:`~vibro_design.optimise.evaluate.evaluate`),
    best first, until one meets every requirement."""
    from .evaluate import evaluate

    est = _estimates(st, designs, exact)
    sign = 1.0 if st.objective == "resolution" else -1.0
    keys = np.where(np.isnan(est), np.inf, sign * est)
    order = [int(j) for j in np.argsort(keys, kind="stable") if np.isfinite(keys[j])]
    for j in order[:MAX_FULL]:
        ev = evaluate(designs[j], st)
        if ev.ok:
            out.update(design=designs[j], performance=ev.performance[st.mode])
            out.update(objective_value=ev.objective, evaluation=ev, reason="")
            return out
    out["reason"] = "no rounded design meets the requirements in the cycle model"
    return out
