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

from .. import phases
from ..design import Design
from ..metrics import Performance, performance

#: relative agreement of the NLP's objective with the cycle model's. IPOPT solves to 1e-10
#: and the cycle model's limits and phase ends are exact to ~1e-13, so 1e-6 is loose.
CHECK_RTOL = 1e-6

OUTCOMES = ("optimal", "not_confirmed", "solver_failed")


@dataclass
class Verdict:
    """The cycle model's check of one solution."""

    confirmed: bool
    reasons: list[str] = field(default_factory=list)
    performance: Performance | None = None
    patterns: dict = field(default_factory=dict)  #: point tag -> the cycle model's pattern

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


def verdict(design: Design, st, value: float, points: dict) -> Verdict:
    """Check a solution against the cycle model.

    Parameters
    ----------
    design : Design
    st : Settings
    value : float
        The NLP's objective value [SI].
    points : dict
        tag -> (omega [rad/s], branch, on_edge) of the NLP's operating points.
    """
    try:
        perf = performance(design, st.mode, st.delta_omega, st.margin)
    except Exception as exc:  # noqa: BLE001 - a model failure is a verdict, never hidden
        return Verdict(False, [f"the cycle model failed ({type(exc).__name__}: {exc})"])
    out = Verdict(True, performance=perf)
    ref = reference(perf, st.objective)
    if not (math.isfinite(value) and value > 0):
        out.reasons.append(f"the NLP's {st.objective} is {value!r}")
    elif not math.isfinite(ref):
        out.reasons.append(f"the cycle model gives no {st.objective} (no operating range)")
    elif abs(value / ref - 1.0) > CHECK_RTOL:
        out.reasons.append(
            f"the cycle model's {st.objective} {ref:.7g} differs from the NLP's {value:.7g} "
            f"by {abs(value / ref - 1.0):.2g} (relative)"
        )
    from ..reduced import reduce

    red = reduce(design, st.mode)
    for tag, (omega, branch, on_edge) in points.items():
        c = phases.solve(red, [omega])
        name = str(c.pattern[0])
        out.patterns[tag] = name
        if not _pattern_ok(name, branch, on_edge):
            where = "the resolution speed" if tag == "_res" else "the operating speed"
            out.reasons.append(f"the cycle model finds {name} at {where}, the NLP {branch}")
    limits = (
        ("min_speed", st.min_speed, perf.speed, 1),
        ("min_step", st.min_step, perf.step_max, 1),
        ("max_resolution", st.max_resolution, perf.resolution, -1),
    )
    for name, lim, val, sense in limits:
        if lim is None:
            continue
        ok = math.isfinite(val) and sense * (val - lim) >= -CHECK_RTOL * lim
        if not ok:
            out.reasons.append(f"{name} {lim:.4g} does not hold in the cycle model ({val:.4g})")
    out.confirmed = not out.reasons
    return out
