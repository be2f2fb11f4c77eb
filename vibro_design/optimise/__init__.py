"""CasADi design optimiser: the best r, m, M, l, h_o, a, mu for speed, resolution or step.

The cycle-level dynamics are in the NLP (see :mod:`vibro_design.optimise.problem`); the
numeric model (:mod:`vibro_design.metrics`) re-evaluates the optimum independently.

>>> from vibro_design.optimise import DesignSpace, optimise
>>> res = optimise(DesignSpace.default(), "speed")    # doctest: +SKIP
"""

from __future__ import annotations

import math
import time

from ..design import Design
from ..errors import InputError
from ..settings import DELTA_OMEGA
from .explain import InfeasibleError
from .result import OptResult
from .space import DEFAULT_SIZE_RULE, DesignSpace

__all__ = ["DesignSpace", "InfeasibleError", "OptResult", "optimise", "DEFAULT_SIZE_RULE"]

#: relative agreement between the NLP and the numeric model below which the check passes
#: (IPOPT solves to 1e-10; the numeric tipping speed is refined to 1e-13 rad)
CHECK_RTOL = 1e-6


def optimise(
    space: DesignSpace,
    objective: str = "speed",
    *,
    min_speed: float | None = None,
    max_resolution: float | None = None,
    min_step: float | None = None,
    delta_omega: float = DELTA_OMEGA,
    margin: float = 0.05,
    size_rule: str | None = None,
    multistart: int = 8,
    seed: int = 0,
    warm_start: OptResult | Design | None = None,
) -> OptResult:
    """Optimal design in a design space (translation along a command axis).

    Parameters
    ----------
    space : DesignSpace
    objective : {"speed", "resolution", "step"}
        speed: maximise the average velocity at omega_max [m/s]; resolution: minimise the
        net step at omega_onset + delta_omega [m]; step: maximise the step at omega_max [m].
    min_speed, max_resolution, min_step : float, optional
        Limits on the other metrics [m/s], [m], [m].
    delta_omega : float
        Speed-control precision of the resolution [rad/s] (5 rpm).
    margin : float
        omega_max = (1 - margin) * the first limit.
    size_rule : {"side", "area", "both"}, optional
        Default: the space's (``side``: l <= 5 cm; see :data:`DEFAULT_SIZE_RULE`).
    multistart : int
        Number of starts (the warm start, the box centre, then seeded log-uniform points).
    seed : int
    warm_start : OptResult or Design, optional
        Start from a previous optimum.

    Returns
    -------
    OptResult

    Raises
    ------
    InfeasibleError
        No design meets the constraints; the message names those that cannot hold together.
    InputError
        Bad settings.
    """
    from ..cycle import cycle
    from ..metrics import performance
    from . import explain, problem
    from .model import paper_eq13
    from .result import active_set

    t0 = time.perf_counter()
    if not isinstance(space, DesignSpace):
        raise InputError("space: expected a DesignSpace")
    if not (isinstance(multistart, int) and multistart >= 1):
        raise InputError(f"multistart {multistart!r}: must be an integer >= 1", "multistart")
    st = problem.Settings(
        objective=objective,
        min_speed=min_speed,
        max_resolution=max_resolution,
        min_step=min_step,
        delta_omega=float(delta_omega),
        margin=float(margin),
        size_rule=size_rule or str(space.constraints["size_rule"]),
    )
    warm = warm_start.design if isinstance(warm_start, OptResult) else warm_start
    b, best, runs, p, (lbx, ubx, lbg, ubg) = problem.solve_space(space, st, multistart, seed, warm)
    diagnosis = None
    if not best.feasible:
        order = sorted(runs, key=lambda r: (r.violation, r.f))[:3]
        # start the diagnosis from the initial guesses (valid cycles from the numeric model)
        be, er, ebounds = explain.elastic_solve(space, st, b, [r.x0 for r in order])
        elastic_ok = er.converged and er.feasible
        conf = explain.conflicts(be, er) if elastic_ok else {}
        if elastic_ok and not conf:
            # the elastic problem found a feasible point that the starts missed: restart there
            import numpy as np

            x0 = np.zeros(b.n_x)
            for name, i in b.x_index.items():
                x0[i] = er.x[be.x_index[name]]
            r2 = problem.run(b, x0, p, lbx, ubx, lbg, ubg, start=len(runs))
            runs.append(r2)
            best = min(runs, key=problem.rank)
        if not best.feasible:
            if conf:
                raise InfeasibleError(
                    "infeasible design space: no design meets "
                    + explain.describe(conf, explain.partners(be, er, ebounds[2], conf)),
                    conf,
                )
            raise InfeasibleError(
                f"no feasible design found from {len(runs)} starts (IPOPT: {best.status}, "
                f"largest violation {best.violation:.3g}; the diagnosis by the elastic problem "
                f"ended with {er.status}); try more starts (--multistart) or a wider space"
            )
        diagnosis = "recovered from the elastic problem"

    values = problem.x_to_values(b, best.x)
    design = space.design(values, name=f"vibro-design optimise --objective {objective}")
    o = b.outputs(best.x, p)
    out = {k: float(o[i]) for i, k in enumerate(b.outputs.name_out())}
    perf = performance(design, "translation", st.delta_omega, st.margin)
    rng = perf.range
    if objective == "resolution":
        omega = out["omega_res"]
        step = out["resolution"]
        value = step
    else:
        omega, step = out["omega"], out["step"]
        value = out["velocity"] if objective == "speed" else step
    velocity = step * omega / (2.0 * math.pi)
    pattern = str(cycle(design, omega, check_limits=False).pattern[0])
    checks = {
        "numeric_speed_m_s": perf.speed,
        "numeric_resolution_m": perf.resolution,
        "numeric_omega_max_rad_s": rng.omega_max if rng.feasible else None,
        "numeric_omega_onset_rad_s": rng.omega_onset,
        "pattern_at_omega": pattern,
        "paper_eq13_holds": bool(paper_eq13(design.mu, design.h_o, design.l, design.a) >= 0),
        "paper_eq13_margin": paper_eq13(design.mu, design.h_o, design.l, design.a),
        "tips_on_base": 2 * design.a * design.H <= design.H / 3,
    }
    if objective == "resolution":
        checks["nlp_omega_onset_rad_s"] = out["omega_onset"]
        ref = perf.resolution
    else:
        ref = perf.speed if objective == "speed" else perf.step_max
    checks["numeric_objective"] = ref
    checks["agrees"] = bool(
        ref is not None and math.isfinite(ref) and abs(value / ref - 1.0) <= CHECK_RTOL
    )
    active = active_set(b, best, lbx, ubx, lbg, ubg, space, st)
    stats = {
        "iterations": best.iterations,
        "best_start": best.start,
        "starts": len(runs),
        "converged_starts": sum(r.converged for r in runs),
        "feasible_starts": sum(r.feasible for r in runs),
        "statuses": [r.status for r in runs],
        "violation": best.violation,
        "n_variables": b.n_x,
        "n_constraints": int(b.lbg.size),
        "build_time_s": b.build_time_s,
        "ipopt_time_s": sum(r.time_s for r in runs),
        "seed": seed,
    }
    if diagnosis:
        stats["note"] = diagnosis
    return OptResult(
        status=best.status,
        success=bool(best.converged and best.feasible),
        objective=objective,
        objective_value=value,
        design=design,
        omega=omega,
        step=step,
        velocity=velocity,
        speed=perf.speed,
        resolution=perf.resolution,
        bounds=dict(space.bounds),
        active=active,
        stats=stats,
        solve_time_s=time.perf_counter() - t0,
        omega_onset=rng.omega_onset,
        omega_max=rng.omega_max if rng.feasible else math.nan,
        limited_by=rng.limited_by,
        checks=checks,
        settings={
            "objective": objective,
            "min_speed_m_s": min_speed,
            "max_resolution_m": max_resolution,
            "min_step_m": min_step,
            "delta_omega_rad_s": st.delta_omega,
            "margin": st.margin,
            "size_rule": st.size_rule,
            "multistart": multistart,
            "space": space.name,
        },
    )
