"""The cycle model's verdict on an NLP solution: is it the optimum the NLP says it is?

A solution is *confirmed* when the cycle model (:func:`vibro_design.metrics.performance`,
an independent route: its own limits, onset and phase solver on numbers) gives the same
objective within :data:`CHECK_RTOL`, the same slip pattern at the operating point (the
NLP's branch; on a branch edge either neighbour), and the limits on the other metrics hold.
Only then is a result called optimal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import phases
from ..design import Design
from ..metrics import Performance
from .evaluate import CHECK_RTOL, evaluate

OUTCOMES = ("optimal", "not_confirmed", "solver_failed")


@dataclass
class Verdict:
    """The cycle model's check of one solution."""

    confirmed: bool
    reasons: list[str] = field(default_factory=list)
    performance: Performance | None = None
    patterns: dict = field(default_factory=dict)  #: point tag -> the cycle model's pattern
    evaluation: object = None  #: the :class:`~.evaluate.Evaluation` (multi-mode, robust)
    #: robust design: worst cases (mode, quantity, u) the NLP's scenarios miss
    missing: list = field(default_factory=list)

    @property
    def reason(self) -> str:
        return "; ".join(self.reasons)


def reference(perf: Performance, objective: str) -> float:
    """The cycle model's value of an objective [SI]."""
    v = {"speed": perf.speed, "step": perf.step_max, "resolution": perf.resolution}[objective]
    return float(v)


def _pattern_ok(numeric: str, branch: str, on_edge: bool) -> bool:
    if numeric == branch:
        return True
    return on_edge and numeric in ("forward-reverse", "continuous")


def verdict(design: Design, st, value: float, points: dict, outputs: dict | None = None):
    """Check a solution against the cycle model.

    Parameters
    ----------
    design : Design
    st : Settings
    value : float
        The NLP's objective value [SI].
    points : dict
        tag -> (omega [rad/s], branch, on_edge) of the NLP's operating points, or (Point,
        omega, on_edge) (a point of another mode or scenario).
    outputs : dict, optional
        The NLP's outputs (robust design: its commanded speeds and worst cases, for the
        scenarios it misses).
    """
    try:
        ev = evaluate(design, st)
    except Exception as exc:  # noqa: BLE001 - a model failure is a verdict, never hidden
        return Verdict(False, [f"the cycle model failed ({type(exc).__name__}: {exc})"])
    perf = ev.performance[st.mode]
    out = Verdict(True, performance=perf, evaluation=ev)
    ref = ev.objective
    if not (math.isfinite(value) and value > 0):
        out.reasons.append(f"the NLP's {st.objective} is {value!r}")
    elif not math.isfinite(ref):
        out.reasons.append(f"the cycle model gives no {st.objective} (no operating range)")
    elif abs(value / ref - 1.0) > CHECK_RTOL:
        out.reasons.append(
            f"the cycle model's {st.objective} {ref:.7g} differs from the NLP's {value:.7g} "
            f"by {abs(value / ref - 1.0):.2g} (relative)"
        )
    _patterns(design, st, points, out)
    out.reasons += ev.reasons
    if st.robust and outputs is not None:
        out.missing = missing(st, ev, outputs)
        for mode, q, _ in out.missing:
            out.reasons.append(f"the cycle model finds a worse {q} in {mode} than the NLP's "
                               "scenarios")  # fmt: skip
    out.confirmed = not out.reasons
    return out


def _patterns(design: Design, st, points: dict, out: Verdict) -> None:
    """The cycle model's pattern at each point with a cycle (its mode and scenario); the
    points that see the same reduced model are solved in one call."""
    from ..design import Params
    from ..reduced import reduce
    from .formulation import Point
    from .guess import point_params
    from .points import Factors

    fac = Factors(st)
    cycles, groups = [], {}
    for tag, entry in points.items():
        if isinstance(entry[0], Point):
            pt, omega, on_edge = entry
        else:
            omega, branch, on_edge = entry
            pt = Point(tag, "resolution" if tag == "_res" else "max", st.mode, branch)
        if pt.has_cycle:
            cycles.append((tag, pt, on_edge))
            groups.setdefault((pt.mode, pt.scenario), []).append((tag, pt, float(omega)))
    found = {}
    for members in groups.values():
        pt0 = members[0][1]
        red = reduce(point_params(Params.of([design]), [design], pt0, fac), pt0.mode)
        c = phases.solve(red, [w for _, _, w in members])
        names = np.asarray(c.pattern).ravel()
        found.update({tag: str(n) for (tag, _, _), n in zip(members, names, strict=True)})
    for tag, pt, on_edge in cycles:  # in the points' order
        name = out.patterns[tag] = found[tag]
        if not _pattern_ok(name, pt.branch, on_edge):
            where = "the resolution speed" if pt.kind == "resolution" else "the operating speed"
            out.reasons.append(
                f"the cycle model finds {name} at {where} of {tag or 'omega'}, the NLP {pt.branch}"
            )


#: a worst case is missing when the cycle model's is worse than the NLP's by this (relative)
MISSING_RTOL = 1e-7


def missing(st, ev, outputs: dict) -> list:
    """The worst cases (mode, quantity, u) that the cycle model locates over the box and
    the NLP's scenarios miss: the commanded speed beyond a scenario's limits or below its
    onset, or a worse speed or resolution than the NLP's claim."""
    from ..robust.worst import Evaluator
    from .points import base_tag, modes, needs

    out = []
    unc = st.uncertainty
    f_hi, o_hi = unc.speed_factor(1.0)
    f_lo, o_lo = unc.speed_factor(-1.0)
    tol = MISSING_RTOL
    for mode, role in modes(st):
        wc = ev.robust[mode]
        sfx = "" if role == "main" else "_req"
        w = outputs.get(f"omega{base_tag(role, mode)}", math.nan)
        if w * f_hi + o_hi > wc.limit.value * (1 + tol):
            out.append((mode, "limit", wc.limit.u))
        if w * f_lo + o_lo < wc.onset.value * (1 - tol):
            out.append((mode, "onset", wc.onset.u))
        claim = outputs.get(f"metric_speed{sfx}")
        if needs(st, role, "speed") and claim is not None:
            worst = wc.speed
            if not math.isclose(w, wc.omega, rel_tol=1e-8):
                evr = Evaluator(ev_design(ev), unc, mode, st.delta_omega, st.margin)
                worst = evr.worst("speed", evr.speed(w * f_lo + o_lo))
            if not (claim <= worst.value * (1 + tol)):
                out.append((mode, "speed", worst.u))
        claim = outputs.get(f"metric_resolution{sfx}")
        res = wc.resolution
        if needs(st, role, "resolution") and claim is not None and res is not None:
            if not (claim >= res.value * (1 - tol)):
                out.append((mode, "resolution", res.u))
    return out


def ev_design(ev) -> Design:
    """The design an evaluation was made for."""
    return next(iter(ev.robust.values())).design
