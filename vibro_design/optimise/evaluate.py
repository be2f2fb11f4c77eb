"""The cycle model's figures of a design under an optimisation's settings: the objective,
every requirement, and the commanded speeds — for one mode, several modes and robust design.

This is the independent route the NLP is confirmed by (:mod:`~vibro_design.optimise.confirm`)
and the rounded design is chosen with (:mod:`~vibro_design.optimise.rounding`):

- nominal: :func:`vibro_design.metrics.performance` of each mode (its own limits, onset and
  phase solver on numbers); a required mode must have a range with its resolution defined
  (omega_onset + delta_omega <= omega_max) and meet its limits;
- robust: :func:`vibro_design.robust.worst.worst_case` of each mode (the worst cases located
  over the whole uncertainty box by the cycle model), commanded at the top of its window.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..design import Design
from ..metrics import Performance, performance
from ..robust.worst import INSIDE

#: relative agreement of the NLP's objective with the cycle model's. IPOPT solves to 1e-10
#: and the cycle model's limits and phase ends are exact to ~1e-13, so 1e-6 is loose.
CHECK_RTOL = 1e-6

UNIT = {"translation": ("m", "m/s"), "rotation": ("rad", "rad/s")}


@dataclass
class Evaluation:
    """The cycle model's figures of one design (SI; rotation rad, rad/s)."""

    objective: float  #: the cycle model's value of the objective (NaN: none)
    reasons: list = field(default_factory=list)  #: requirements it fails
    performance: dict = field(default_factory=dict)  #: mode -> nominal Performance
    robust: dict = field(default_factory=dict)  #: mode -> robust.worst.ModeWorst
    operating: dict = field(default_factory=dict)  #: mode -> commanded speed [rad/s]

    @property
    def ok(self) -> bool:
        return not self.reasons and math.isfinite(self.objective) and self.objective > 0

    def speed(self, mode: str) -> float:
        """The mode's speed: the worst over the box (robust) or the nominal one."""
        if mode in self.robust:
            return self.robust[mode].speed.value
        return float(self.performance[mode].speed)

    def resolution(self, mode: str) -> float:
        if mode in self.robust:
            res = self.robust[mode].resolution
            return res.value if res is not None else math.nan
        return float(self.performance[mode].resolution)


def _objective(st, ev: Evaluation) -> float:
    m = st.mode
    if st.objective == "speed":
        return ev.speed(m)
    if st.objective == "resolution":
        return ev.resolution(m)
    if m in ev.robust:  # the step at the slowest actual speed, where the speed is taken
        w = ev.robust[m].omega_slow
        return ev.speed(m) * 2.0 * math.pi / w if math.isfinite(w) else math.nan
    return float(ev.performance[m].step_max)


def evaluate(design: Design, st) -> Evaluation:
    """The cycle model's objective, requirements and commanded speeds (module docstring)."""
    from .points import modes

    ev = Evaluation(math.nan)
    for mode, role in modes(st):
        perf = performance(design, mode, st.delta_omega, st.margin)
        ev.performance[mode] = perf
        top = float(perf.range.omega_max) * (1.0 - INSIDE)  # not exactly on a limit
        ev.operating[mode] = top if perf.range.feasible else math.nan
        if st.robust:
            from ..robust.worst import worst_case

            # the resolution always: a front places every point by it
            wc = worst_case(design, st.uncertainty, mode, st.delta_omega, st.margin)
            ev.robust[mode] = wc
            ev.operating[mode] = wc.omega
            if not wc.feasible:
                ev.reasons.append(_window_reason(mode, wc))
        if role == "req":
            _required(st, mode, perf, ev)
    ev.objective = _objective(st, ev)
    _limits(st, ev)
    return ev


def _window_reason(mode: str, wc) -> str:
    if not math.isfinite(wc.omega_lo):
        return f"{mode}: some scenario of the uncertainty box has no net motion"
    return (
        f"{mode}: the window of commanded speeds that work in every scenario is narrower "
        f"than delta_omega (net motion from {wc.omega_lo:.6g} rad/s, the limits up to "
        f"{wc.omega_hi:.6g} rad/s)"
    )


def _required(st, mode: str, perf: Performance, ev: Evaluation) -> None:
    rng = perf.range
    if not rng.feasible:
        ev.reasons.append(f"the required mode {mode} has no operating range")
    elif not math.isfinite(float(perf.resolution)):
        ev.reasons.append(
            f"the required mode {mode}: omega_onset + delta_omega lies above omega_max"
        )


def _limits(st, ev: Evaluation) -> None:
    su, vu = UNIT[st.mode]
    checks = [
        ("min_speed", st.min_speed, ev.speed(st.mode), 1, vu),
        ("max_resolution", st.max_resolution, ev.resolution(st.mode), -1, su),
    ]
    if st.min_step is not None:
        step = _objective(type(st)(**{**_fields(st), "objective": "step"}), ev)
        checks.append(("min_step", st.min_step, step, 1, su))
    for mode in st.require:
        su_r, vu_r = UNIT[mode]
        checks += [
            (f"{mode} min_speed", st.req_min_speed, ev.speed(mode), 1, vu_r),
            (f"{mode} max_resolution", st.req_max_resolution, ev.resolution(mode), -1, su_r),
        ]
    for name, lim, val, sense, unit in checks:
        if lim is None:
            continue
        ok = math.isfinite(val) and sense * (val - lim) >= -CHECK_RTOL * lim
        if not ok:
            ev.reasons.append(f"{name} {lim:.4g} {unit} does not hold in the cycle model "
                              f"({val:.4g})")  # fmt: skip


def _fields(st) -> dict:
    import dataclasses

    return {f.name: getattr(st, f.name) for f in dataclasses.fields(st)}
