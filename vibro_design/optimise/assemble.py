"""Assemble an :class:`~vibro_design.optimise.result.OptResult` from the chosen run: the
NLP's numbers, the cycle model's verdict and numbers, the active set, the rounded design,
the statistics and the warm-start data."""

from __future__ import annotations

import math
import time

from .active import active_set
from .confirm import CHECK_RTOL, reference
from .result import UNITS, OptResult
from .rounding import rounded
from .solve import bounds, disabled_families, parameters


def outputs(r, p) -> dict[str, float]:
    """The NLP's named outputs (omega, step, velocity of each point) at a run."""
    b = r.built
    vals = b.outputs.call({"x": r.x, "p": p})
    return {k: float(vals[k]) for k in b.outputs.name_out()}


def objective_value(st, out: dict) -> float:
    """The NLP's value of the objective of ``st`` among its outputs [SI]."""
    key = {"speed": "velocity", "step": "step", "resolution": "step_res"}[st.objective]
    return out.get(f"metric_{st.objective}", out.get(key, math.nan))


def space_label(space, st) -> str:
    """The space as a result names it: its :attr:`~.space.DesignSpace.label` (its name and
    what was changed in it) and a size rule other than its own."""
    where = space.label
    if st.size_rule != space.constraints.get("size_rule", st.size_rule):
        where += f", size rule {st.size_rule}"
    return where


def design_name(space, st) -> str:
    """The optimum's name: what was optimised, where (the space and what was changed in
    it: "speed optimum, translation, space default with mu in [0.1, 0.8]")."""
    where = f"space {space_label(space, st)}" if space.name else space_label(space, st)
    modes = " + ".join((st.mode, *st.require))
    robust = ""
    if st.uncertainty is not None:
        tol = [f"{k} {t.text()}" for k, t in st.uncertainty.params.items()]
        sp = st.uncertainty.speed
        if sp.value:
            tol.append(f"speed {sp.text('rad/s')}")
        robust = f", robust to {', '.join(tol)}"
    return f"{st.objective} optimum, {modes}, {where}{robust}"


def _message(outcome: str, v, r) -> str:
    if outcome == "optimal":
        return "IPOPT succeeded and the cycle model confirms the result"
    if outcome == "not_confirmed":
        return f"IPOPT succeeded but the cycle model does not confirm the result: {v.reason}"
    return f"no start converged to a feasible point (IPOPT: {r.status}); {v.reason}"


def _stats(runs, r, t_build: float, seed: int) -> dict:
    return {
        "iterations": r.iterations,
        "best_start": r.start,
        "starts": len({x.start for x in runs}),
        "runs": len(runs),
        "converged_starts": len({x.start for x in runs if x.converged}),
        "feasible_starts": len({x.start for x in runs if x.feasible}),
        "converged_runs": sum(x.converged for x in runs),  # a start's walk runs too
        "feasible_runs": sum(x.feasible for x in runs),
        "statuses": [x.status for x in runs],
        "notes": [x.note for x in runs],
        "violation": r.violation,
        "n_variables": r.built.n_x,
        "n_constraints": int(r.built.lbg.size),
        "build_time_s": t_build,
        "ipopt_time_s": sum(x.time_s for x in runs),
        "seed": seed,
        "branches": {pt.tag or "omega": pt.branch for pt in r.spec.points},
    }


def solution_data(r) -> dict:
    """What a warm start needs: the NLP's key, branches, variables and multipliers by name."""
    b = r.built
    return {
        "spec": r.spec.key,
        "branches": {pt.tag: pt.branch for pt in r.spec.points},
        "x": r.values(),
        "lam_x": dict(zip(b.x_names, map(float, r.lam_x))),
        "lam_g": [float(v) for v in r.lam_g],
        "design": r.design_values(),
    }


def _checks(st, v, value, out) -> dict:
    perf = v.performance
    ref = reference(perf, st.objective) if perf is not None else math.nan
    if v.evaluation is not None:
        ref = v.evaluation.objective
    rng = perf.range if perf is not None else None
    checks = {
        "numeric_objective": ref,
        "agrees": bool(
            math.isfinite(ref) and math.isfinite(value) and abs(value / ref - 1.0) <= CHECK_RTOL
        ),  # fmt: skip
        "rtol": CHECK_RTOL,
        # by point, named as stats.branches names them ("omega": the operating point)
        "patterns": {tag or "omega": name for tag, name in v.patterns.items()},
        "pattern_at_omega": v.patterns.get("_res" if st.objective == "resolution" else "", ""),
        "reasons": list(v.reasons),
    }
    if perf is not None:
        checks.update(
            numeric_speed=float(perf.speed),
            numeric_resolution=float(perf.resolution),
            numeric_step_max=float(perf.step_max),
            numeric_omega_max_rad_s=float(rng.omega_max) if rng.feasible else None,
            numeric_omega_onset_rad_s=float(rng.omega_onset),
        )
    if "omega_onset_res" in out:
        checks["nlp_omega_onset_rad_s"] = out["omega_onset_res"]
    return checks


def make_result(
    space, st, r, v, runs, t0, opts, lex, final_st, active_from=None, run_space=None
) -> OptResult:
    """The result of the chosen run ``r`` (solved with settings ``final_st`` in
    ``run_space``, default ``space``; ``st``: the optimisation's settings; ``active_from``:
    the run whose active set describes the objective, solved in ``space``)."""
    sub = run_space or space
    b = r.built
    p = parameters(b, sub, final_st)
    out = outputs(r, p)
    value = objective_value(st, out)
    tag = "_res" if st.objective == "resolution" else ""
    omega, step = out.get(f"omega{tag}", math.nan), out.get(f"step{tag}", math.nan)
    success = bool(r.converged and r.feasible)
    outcome = (
        "optimal" if success and v.confirmed else "not_confirmed" if success else "solver_failed"
    )
    name = design_name(space, st)
    design = sub.design(r.design_values(), name=name)
    perf = v.performance
    rng = perf.range if perf is not None else None
    src = active_from or r
    act = active_set(src, bounds(src.built, space, st), space, disabled_families(src.built, st))
    stats = _stats(runs, r, sum(fm_build_times(runs)), opts.seed)
    if lex is not None:
        stats["lexicographic"] = lex
    res = OptResult(
        status=r.status,
        success=success,
        objective=st.objective,
        objective_value=value,
        design=design,
        omega=omega,
        step=step,
        velocity=step * omega / (2.0 * math.pi),
        speed=float(perf.speed) if perf is not None else math.nan,
        resolution=float(perf.resolution) if perf is not None else math.nan,
        bounds=dict(space.bounds),
        active=act,
        stats=stats,
        solve_time_s=0.0,
        omega_onset=float(rng.omega_onset) if rng is not None else math.nan,
        omega_max=float(rng.omega_max) if rng is not None and rng.feasible else math.nan,
        limited_by=str(rng.limited_by) if rng is not None else "",
        checks=_checks(st, v, value, out),
        settings=_settings(space, st, opts),
        mode=st.mode,
        confirmed=bool(v.confirmed),
        outcome=outcome,
        message=_message(outcome, v, r),
        pattern=r.spec.point(tag).branch if r.spec.point(tag) else "",
        solution=solution_data(r),
    )
    if v.evaluation is not None:
        res.modes, res.operating = modes_data(st, v.evaluation)
    if outcome == "optimal" and opts.round_design:
        rd = rounded(space, st, design, disabled_families(b, final_st), name + ", rounded")
        res.rounded_design, res.rounded_performance = rd.pop("design"), rd.pop("performance")
        ev = rd.pop("evaluation", None)
        if res.rounded_design is not None:
            if ev is None:
                from .evaluate import evaluate

                ev = evaluate(res.rounded_design, st)
            rd["modes"], rd["operating"] = modes_data(st, ev)
        res.rounding = rd
    res.solve_time_s = time.perf_counter() - t0
    return res


def modes_data(st, ev) -> tuple[dict, dict]:
    """Per mode of the settings, the cycle model's figures of an evaluation (its role, the
    commanded speed, the nominal performance, the robust worst cases), and the commanded
    speeds by mode [rad/s] (the design file's ``[operating]`` table)."""
    from .points import modes

    out, operating = {}, {}
    for mode, role in modes(st):
        w = ev.operating.get(mode, math.nan)
        rob = _with_effects(ev.robust.get(mode))
        out[mode] = {
            "role": "objective" if role == "main" else "required",
            "omega_rad_s": w if math.isfinite(w) else None,
            "performance": ev.performance[mode].to_dict(),
            "robust": rob.to_dict() if rob is not None else None,
        }
        if math.isfinite(w):
            operating[mode] = w
    return out, operating


def _with_effects(rob):
    """A mode's robust figures with each worst case's ``effect`` (which tolerances it does
    not depend on: :meth:`vibro_design.robust.worst.ModeWorst.with_effects`)."""
    if rob is None or rob.design is None or not math.isfinite(rob.omega):
        return rob
    return rob.with_effects()


def fm_build_times(runs) -> list[float]:
    seen = {}
    for x in runs:
        seen[x.spec] = x.built.build_time_s
    return list(seen.values())


def _settings(space, st, opts) -> dict:
    su, vu = UNITS[st.mode]
    return {
        "objective": st.objective,
        "mode": st.mode,
        f"min_speed_{vu}": st.min_speed,
        f"max_resolution_{su}": st.max_resolution,
        f"min_step_{su}": st.min_step,
        "delta_omega_rad_s": st.delta_omega,
        "margin": st.margin,
        "size_rule": st.size_rule,
        "require": list(st.require),
        **{f"{mode}_min_speed_{UNITS[mode][1]}": st.req_min_speed for mode in st.require},
        **{f"{mode}_max_resolution_{UNITS[mode][0]}": st.req_max_resolution for mode in st.require},
        "uncertainty": st.uncertainty.describe() if st.uncertainty is not None else None,
        "scenarios": [
            {"name": sc.name, "mode": sc.mode, "quantity": sc.quantity, "u": list(sc.u)}
            for sc in st.scenarios
        ],
        "multistart": opts.multistart,
        "lexicographic": opts.lexicographic,
        "space": space_label(space, st),
        "space_name": space.name,
        "space_changes": [dict(c) for c in space.changes],
    }
