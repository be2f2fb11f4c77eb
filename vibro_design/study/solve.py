"""One point of a front: an optimiser solve and its check by the cycle model.

:func:`solve_point` is a deterministic function of its task (plain JSON-able data): the
objective, the epsilon constraint, the resolved design space, the model's settings, the
solver's options and the stored record of its warm start. It reads no file, so that any
worker, local or remote, computes the same record.
"""

from __future__ import annotations

import math
import time

from ..optimise.evaluate import CHECK_RTOL as _OPT_RTOL

#: relative agreement required between the optimiser's speed/resolution and the cycle
#: model's re-evaluation of the same design: the optimiser's own rule (1e-6; issue 6 asked
#: for 0.5 %, and the points agree to a few 1e-9)
CHECK_RTOL = _OPT_RTOL


def task_space(task: dict):
    """The :class:`~vibro_design.optimise.DesignSpace` of a task."""
    from ..optimise import DesignSpace

    return DesignSpace.from_data(task["space"])


def warm_start(record: dict | None):
    """The optimiser's result of a stored record (:meth:`OptResult.from_dict`: its design and
    its solution), for ``optimise(..., warm_start=...)``; None when that solve failed."""
    if not record or not record.get("success") or not record.get("result"):
        return None
    from ..optimise import OptResult

    return OptResult.from_dict(record["result"])


def check(res, nlp: dict, eps: float | None) -> dict:
    """Compare an optimum's NLP values with the cycle model's evaluation of its design.

    Parameters
    ----------
    res : OptResult
        The optimiser's result; ``res.speed`` and ``res.resolution`` are the cycle model's
        (:func:`vibro_design.metrics.performance` on ``res.design``, computed once there);
        for a robust optimum its worst cases over the box (``res.modes``: the cycle model's
        :func:`vibro_design.robust.worst.worst_case` at its commanded speed).
    nlp : dict
        The NLP's values: ``velocity_m_s`` (objective speed) or ``resolution_m`` (objective
        resolution) [m/s], [m].
    eps : float or None
        The epsilon constraint, resolution <= eps [m].

    Returns
    -------
    dict
        The cycle model's speed, resolution, omega_max and step there; the relative
        differences; ``ok`` when the NLP agrees within :data:`CHECK_RTOL` and the constraint
        holds in the cycle model within the same tolerance.
    """
    speed, resolution, omega_max = float(res.speed), float(res.resolution), float(res.omega_max)
    omega_step = omega_max
    rob = (res.modes.get(res.mode) or {}).get("robust")
    if rob:  # a robust optimum: its worst cases over the box, at its commanded speed
        speed, resolution = _num(rob.get("speed_m_s")), _num(rob.get("resolution_m"))
        omega_max, omega_step = _num(rob.get("omega_rad_s")), _num(rob.get("omega_slow_rad_s"))
    feasible = all(math.isfinite(x) for x in (speed, resolution, omega_max)) and omega_max > 0
    out = {
        "speed_m_s": speed,
        "resolution_m": resolution,
        "omega_max_rad_s": omega_max,
        # the cycle model's velocity is step x omega / (2 pi)
        "step_max_m": speed * 2.0 * math.pi / omega_step if feasible else math.nan,
        "limited_by": res.limited_by,
    }
    if not feasible:
        return {**out, "ok": False, "reason": "cycle model: no operating range"}
    reasons = []
    for name, ref in (("velocity_m_s", speed), ("resolution_m", resolution)):
        v = nlp.get(name)
        if v is None:
            continue
        err = abs(v - ref) / abs(ref)
        out[f"rel_err_{name}"] = err
        if not err <= CHECK_RTOL:
            reasons.append(
                f"NLP and cycle model differ in {name.split('_')[0]} by {err:.2g} (relative; "
                f"the check's tolerance {CHECK_RTOL:g})"
            )
    if eps is not None and not resolution <= eps * (1.0 + CHECK_RTOL):
        reasons.append(f"resolution {resolution:.4g} m above epsilon {eps:.4g} m")
    return {**out, "ok": not reasons, "reason": "; ".join(reasons)}


def _num(x) -> float:
    return math.nan if x is None else float(x)


def _failed(head: dict, status: str, message: str, t0: float) -> dict:
    return {
        **head,
        "status": status,
        "success": False,
        "message": message,
        "solve_time_s": time.perf_counter() - t0,
    }


def prepare(task: dict) -> int:
    """Build, in this process, the NLPs an epsilon point of ``task``'s space solves (maximise
    speed subject to resolution <= epsilon: its cold and warm-started variants), and solve
    nothing; returns this process's id.

    :func:`~vibro_design.optimise.formulation.build` caches each NLP for the process, so a
    pool worker that would otherwise wait for the resolution anchor builds them ahead of the
    epsilon points (about 0.1 s). Results do not change: the same NLP is built either way.
    Robust and multi-mode spaces (whose NLPs depend on their scenarios) are left alone. It
    never fails: an error here is left to the points, whose records then say it.
    """
    import os

    from ..optimise import formulation as fm

    try:
        space = task_space(task)
        if not space.requirements and space.uncertainty is None:
            base = fm.spec_for(space.free, "translation", main=True, res=True)
            for warm in (False, True):
                fm.build(base.variant(warm=warm))
    except Exception:  # noqa: BLE001 (work done ahead only: each point builds what it needs)
        pass
    return os.getpid()


def solve_point(task: dict) -> dict:
    """Solve one point of a front: a deterministic function of ``task`` (a JSON-able dict).

    ``task``: ``objective`` ("speed" or "resolution"), ``max_resolution`` [m] or None,
    ``space`` (a resolved :meth:`DesignSpace.as_dict`), ``delta_omega`` [rad/s], ``margin``,
    ``multistart``, ``size_rule``, ``seed``, ``warm_start`` (the stored record of the warm
    start, or None). Returns the point's record: the optimiser's result
    (:meth:`OptResult.to_dict`) and its check by the cycle model; a failure (infeasible, not
    confirmed, an error of the model) is a record too, kept off the front with its reason.
    """
    from ..optimise import InfeasibleError, optimise

    t0 = time.perf_counter()
    head = {"objective": task["objective"], "max_resolution": task["max_resolution"]}
    kwargs = dict(
        max_resolution=task["max_resolution"],
        delta_omega=task["delta_omega"],
        margin=task["margin"],
        multistart=task["multistart"],
        seed=task["seed"],
        round_design=False,  # a front lists the exact optima (rounding is for --out files)
    )
    if task.get("size_rule"):
        kwargs["size_rule"] = task["size_rule"]
    try:
        kwargs["warm_start"] = warm_start(task.get("warm_start"))
        res = optimise(task_space(task), task["objective"], **kwargs)
    except InfeasibleError as exc:
        return _failed(head, "Infeasible", str(exc), t0)
    except Exception as exc:  # a model failure at one point is reported there, never hidden
        return _failed(head, "Error", f"{type(exc).__name__}: {exc}", t0)
    nlp = (
        {"velocity_m_s": float(res.objective_value)}
        if task["objective"] == "speed"
        else {"resolution_m": float(res.objective_value)}
    )
    return {
        **head,
        "status": res.status,
        "success": bool(res.success),
        "optimal": bool(res.optimal),
        "outcome": res.outcome,
        "message": "" if res.optimal else res.message,
        "result": res.to_dict(),  # the optimiser's own serialisation
        "nlp": nlp,
        "check": check(res, nlp, task["max_resolution"]),
        "solve_time_s": time.perf_counter() - t0,
    }
