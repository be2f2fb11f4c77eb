"""The study runner: a study file -> a results folder.

Front studies (``kind = "front"``) compute the Pareto front of speed (maximise) against
resolution (minimise) by an epsilon-constraint sweep with CasADi/IPOPT
(:func:`vibro_design.optimise.optimise`):

1. Two anchors: the fastest design (objective speed, no constraint), whose resolution r_hi
   ends the front, and the finest one (objective resolution), whose resolution r_lo starts it.
2. ``points`` values of epsilon from r_lo (1 + 1e-3) to r_hi (log or linear spacing); at
   each: maximise speed subject to resolution <= epsilon. The last one is the speed anchor.
3. Warm starts by bisection: the ends are solved first (the first warm-started from the
   resolution anchor); then, level after level, the midpoint of each gap between solved
   points, warm-started from the nearer solved neighbour. A level's points are independent
   tasks, run in parallel; each is a deterministic function of its inputs (the epsilon, the
   space, the settings, its warm start), so the front is the same whichever executor ran it.
   Then ``refine`` rounds: each adds ``refine_points`` points at the middle of the gaps of
   the front that lose the most hypervolume, warm-started from the gap's finer end (a
   deterministic function of the results so far: the same whichever executor).
4. Each finished point is stored at once (:class:`~vibro_design.study.store.PointStore`) under
   a key hashing those inputs (including the warm start's key): a study started again
   computes only the missing points.
5. Every optimum is re-evaluated by the cycle model (:func:`vibro_design.metrics.performance`);
   a point whose speed or resolution differs by more than 0.5 % from the optimiser's, or whose
   solve failed, stays in ``points.csv`` with the reason and is kept off the front. The front
   is the non-dominated subset of the remaining points (anchors included).

Baseline studies (``kind = "baseline"``) tabulate one design's step and velocity against
omega with its operating limits (:func:`vibro_design.cycle.cycle`,
:func:`vibro_design.limits.operating_range`); no optimiser.
"""

from __future__ import annotations

import math
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..design import DESIGN_VARIABLES, paper_design
from ..errors import InputError
from . import store as _store
from .front import hypervolume, nondominated
from .schema import Study, column

#: relative agreement required between the optimiser's speed/resolution and the cycle
#: model's re-evaluation of the same design (issue 6 acceptance: 0.5 %)
CHECK_RTOL = 5e-3
#: epsilon of the first front point, relative to the minimum resolution: headroom so that the
#: constraint resolution <= epsilon stays feasible within IPOPT's tolerance
EPS_HEADROOM = 1e-3


# ----------------------------------------------------------------------------- the space
def base_path(study: Study, study_path) -> str:
    """``"default"``, ``"paper"`` or the absolute path of the base space file."""
    b = study.space.base
    if b in ("default", "paper"):
        return b
    p = Path(b)
    if not p.is_absolute() and study_path is not None:
        p = Path(study_path).parent / p
    return str(p.resolve())


def resolve_space(study: Study, study_path: str | Path | None) -> tuple[dict, dict]:
    """Bounds and fixed values of every design variable [SI], from the study's ``[space]``.

    ``base = "default"``: the optimiser's default space; a path: a space file (relative to the
    study file); ``"paper"``: no base bounds, fixed values from the paper's design.
    """
    sp = study.space
    if sp.base == "paper":
        base_bounds: dict = {}
        base_fixed: dict = {}
    else:
        from ..optimise import DesignSpace

        bp = base_path(study, study_path)
        base = DesignSpace.default() if bp == "default" else DesignSpace.from_toml(bp)
        base_bounds = {k: tuple(map(float, v)) for k, v in base.bounds.items()}
        base_fixed = {k: float(v) for k, v in base.fixed.items() if k in DESIGN_VARIABLES}
    bounds = dict(sp.bounds) if sp.bounds is not None else dict(base_bounds)
    for k in sp.fixed:
        bounds.pop(k, None)
    paper = paper_design()
    given = {}
    if sp.design is not None:
        from ..design import load

        p = Path(sp.design)
        if not p.is_absolute() and study_path is not None:
            p = Path(study_path).parent / p
        dfile = load(p)
        given = {k: float(getattr(dfile, k)) for k in DESIGN_VARIABLES}
    fixed = {}
    for k in DESIGN_VARIABLES:
        if k in bounds:
            continue
        fixed[k] = sp.fixed.get(k, given.get(k, base_fixed.get(k, float(getattr(paper, k)))))
    if not bounds:
        raise InputError(
            "space: empty design space: every design variable is fixed "
            "(give space.bounds or leave some variable free)"
        )
    return bounds, fixed


# ----------------------------------------------------------------------- one point's solve
def _warm_start(record: dict | None):
    """The design of a stored record, for ``optimise(..., warm_start=...)`` (None when the
    warm start's own solve failed)."""
    if not record or not record.get("success"):
        return None
    from ..design import Design

    return Design(**record["design"], **record.get("design_extra", {}))


def check(design: dict, delta_omega: float, margin: float, nlp: dict, eps: float | None) -> dict:
    """Re-evaluate an optimum by the cycle model and compare it with the NLP's own numbers.

    Parameters
    ----------
    design : dict
        The optimal design's parameters [SI].
    delta_omega, margin : float
        The study's definitions of resolution [rad/s] and speed [-].
    nlp : dict
        The NLP's values: ``velocity_m_s`` (objective speed) or ``resolution_m`` (objective
        resolution).
    eps : float or None
        The epsilon constraint, resolution <= eps [m].

    Returns
    -------
    dict
        The cycle model's speed, resolution, omega_max, step there; the relative differences;
        ``ok`` when the NLP agrees within :data:`CHECK_RTOL` and the constraint holds in the
        cycle model within the same tolerance.
    """
    from ..design import Design
    from ..metrics import performance

    try:
        p = performance(Design(**design), "translation", delta_omega, margin)
    except Exception as exc:  # a cycle-model failure is reported, never hidden
        return {"ok": False, "reason": f"cycle model failed: {type(exc).__name__}: {exc}"}
    out = {
        "speed_m_s": p.speed,
        "resolution_m": p.resolution,
        "omega_max_rad_s": p.range.omega_max,
        "step_max_m": p.step_max,
        "limited_by": p.range.limited_by,
    }
    if not (math.isfinite(p.speed) and math.isfinite(p.resolution)):
        return {**out, "ok": False, "reason": "cycle model: no operating range"}
    reasons = []
    for name, ref in (("velocity_m_s", p.speed), ("resolution_m", p.resolution)):
        v = nlp.get(name)
        if v is None:
            continue
        err = abs(v - ref) / abs(ref)
        out[f"rel_err_{name}"] = err
        if not err <= CHECK_RTOL:
            reasons.append(f"NLP and cycle model differ in {name.split('_')[0]} by {err:.2%}")
    if eps is not None and not p.resolution <= eps * (1.0 + CHECK_RTOL):
        reasons.append(f"resolution {p.resolution:.4g} m above epsilon {eps:.4g} m")
    return {**out, "ok": not reasons, "reason": "; ".join(reasons)}


def solve_point(task: dict) -> dict:
    """Solve one point of a front: a deterministic function of ``task`` (a JSON-able dict).

    ``task``: ``objective`` ("speed" or "resolution"), ``max_resolution`` [m] or None,
    ``bounds``/``fixed`` [SI], ``delta_omega`` [rad/s], ``margin``, ``multistart``,
    ``size_rule``, ``seed``, ``warm_start`` (the stored record of the warm start, or None).
    Returns the point's record: the optimiser's result and its cycle-model check.
    """
    from ..optimise import DesignSpace, InfeasibleError, optimise

    t0 = time.perf_counter()
    base = task.get("base", "default")
    base_space = (
        DesignSpace.default() if base in ("default", "paper") else DesignSpace.from_toml(base)
    )
    space = base_space.replace(
        bounds={k: tuple(v) for k, v in task["bounds"].items()}, fixed=dict(task["fixed"])
    )
    kwargs = dict(
        max_resolution=task["max_resolution"],
        delta_omega=task["delta_omega"],
        margin=task["margin"],
        multistart=task["multistart"],
        seed=task["seed"],
        warm_start=_warm_start(task.get("warm_start")),
    )
    if task.get("size_rule"):
        kwargs["size_rule"] = task["size_rule"]
    head = {"objective": task["objective"], "max_resolution": task["max_resolution"]}
    try:
        res = optimise(space, task["objective"], **kwargs)
    except InfeasibleError as exc:
        return {
            **head,
            "status": "Infeasible",
            "success": False,
            "message": str(exc),
            "solve_time_s": time.perf_counter() - t0,
        }
    design = {k: float(getattr(res.design, k)) for k in DESIGN_VARIABLES}
    extra = {k: getattr(res.design, k) for k in ("I", "omega_motor_max", "g", "mass_model")}
    rec = {
        **head,
        "status": res.status,
        "success": bool(res.success),
        "objective_value": float(res.objective_value),
        "design": design,
        "design_extra": extra,
        "omega_rad_s": float(res.omega),
        "step_m": float(res.step),
        "velocity_m_s": float(res.velocity),
        "speed_m_s": float(res.speed),
        "resolution_m": float(res.resolution),
        "bounds": {k: [float(a), float(b)] for k, (a, b) in res.bounds.items()},
        "active": [a.get("name") for a in res.active],
        "stats": {k: v for k, v in res.stats.items() if isinstance(v, int | float | str | bool)},
        "solve_time_s": time.perf_counter() - t0,
    }
    nlp = (
        {"velocity_m_s": float(res.objective_value)}
        if task["objective"] == "speed"
        else {"resolution_m": float(res.objective_value)}
    )
    rec["nlp"] = nlp
    rec["check"] = check(
        {**design, **extra}, task["delta_omega"], task["margin"], nlp, task["max_resolution"]
    )
    return rec


# --------------------------------------------------------------------------- the planner
@dataclass
class Task:
    """One point to solve: its stored key, its inputs, and the key of its warm start."""

    key: str
    role: str  # "anchor-speed", "anchor-resolution", "epsilon"
    group: int  # index of the sweep value (0 without a sweep)
    index: int  # index along the epsilon grid (-1 for anchors)
    inputs: dict
    parent: str | None = None


def _eps_grid(r_lo: float, r_hi: float, n: int, spacing: str) -> list[float]:
    lo = r_lo * (1.0 + EPS_HEADROOM)
    if spacing == "log":
        return [lo * (r_hi / lo) ** (k / (n - 1)) for k in range(n - 1)] + [r_hi]
    return [lo + (r_hi - lo) * k / (n - 1) for k in range(n - 1)] + [r_hi]


def bisection_levels(n: int) -> list[list[tuple[int, int]]]:
    """Order of the epsilon points 0..n-2 (n-1 is the speed anchor) as levels of
    (index, warm-start index); warm-start index -1 stands for the resolution anchor.

    Level 0 is point 0 (from the resolution anchor); then each level bisects every gap
    between solved points, warm-starting the midpoint from its nearer solved neighbour (the
    lower one on a tie).
    """
    solved = {0, n - 1}
    levels = [[(0, -1)]]
    while len(solved) < n:
        pts = sorted(solved)
        level = []
        for i, j in zip(pts, pts[1:], strict=False):
            if j - i > 1:
                m = (i + j) // 2
                level.append((m, i if m - i <= j - m else j))
        solved.update(m for m, _ in level)
        levels.append(level)
    return levels


@dataclass
class RunStats:
    computed: int = 0
    reused: int = 0
    solve_time_s: float = 0.0
    batches: list = field(default_factory=list)


class Runner:
    """Runs the tasks of a study through an executor, storing each result as it arrives."""

    def __init__(self, store: _store.PointStore, executor, solve, progress=None):
        self.store, self.executor, self.solve, self.progress = store, executor, solve, progress
        self.stats = RunStats()
        self.records: dict[str, dict] = {}

    def run(self, tasks: list[Task]) -> None:
        todo = []
        for t in tasks:
            rec = self.store.get(t.key)
            if rec is not None:
                self.records[t.key] = rec
                self.stats.reused += 1
                self._advance()
            else:
                warm = self.records.get(t.parent) if t.parent else None
                todo.append((t.key, {**t.inputs, "warm_start": warm}))
        t0 = time.perf_counter()
        for key, rec in self.executor.imap(self.solve, todo):
            self.store.put(key, rec)
            self.records[key] = {**rec, "key": key}
            self.stats.computed += 1
            self.stats.solve_time_s += float(rec.get("solve_time_s", 0.0))
            self._advance()
        self.stats.batches.append(
            {"tasks": len(tasks), "computed": len(todo), "wall_s": time.perf_counter() - t0}
        )

    def _advance(self):
        if self.progress is not None:
            self.progress(1)


def _group_fixed(study: Study, bounds: dict, fixed: dict, g: int) -> tuple[dict, dict]:
    if study.sweep is None:
        return bounds, fixed
    p, v = study.sweep.parameter, study.sweep.values[g]
    b = {k: x for k, x in bounds.items() if k != p}
    if not b:
        raise InputError(f"sweep.parameter {p!r}: fixing it leaves no free variable")
    return b, {**fixed, p: v}


def front_tasks_total(study: Study) -> int:
    """Number of solves of a front study at most (anchors, epsilon points, refinements, every
    sweep value)."""
    groups = len(study.sweep.values) if study.sweep else 1
    f = study.front
    return groups * (2 + f.points - 1 + f.refine * f.refine_points)


def usable(rec: dict) -> bool:
    """A record that may stand on the front: solved, and checked by the cycle model."""
    return bool(rec.get("success")) and bool(rec.get("check", {}).get("ok"))


def refine_gaps(study: Study, tasks: list[Task], records: dict, k: int) -> list[tuple]:
    """The ``k`` gaps of the current front that lose the most hypervolume, as (epsilon at
    the gap's midpoint, key of the gap's finer end, the warm start).

    The loss of a gap between consecutive front points (x_i, y_i), (x_i+1, y_i+1) (x the
    resolution, log10 with a log hypervolume; y the speed) is (x_i+1 - x_i)(y_i+1 - y_i):
    the area between the staircase and the chord. Gaps narrower than 1e-3 relative in
    resolution are left alone. A deterministic function of the stored results.
    """
    import numpy as np

    cand = [t for t in tasks if usable(records[t.key])]
    if len(cand) < 2:
        return []
    s = np.array([records[t.key]["check"]["speed_m_s"] for t in cand])
    r = np.array([records[t.key]["check"]["resolution_m"] for t in cand])
    idx = nondominated(s, r)
    log = study.front.hypervolume == "log"
    x = np.log10(r[idx]) if log else r[idx]
    y = s[idx]
    gaps = []
    for i in range(len(idx) - 1):
        r0, r1 = r[idx[i]], r[idx[i + 1]]
        if r1 <= r0 * (1.0 + 1e-3):
            continue
        loss = (x[i + 1] - x[i]) * (y[i + 1] - y[i])
        mid = math.sqrt(r0 * r1) if study.front.spacing == "log" else 0.5 * (r0 + r1)
        gaps.append((-loss, i, mid, cand[idx[i]].key))
    gaps.sort()
    return [(mid, key) for _, _, mid, key in gaps[:k]]


def run_front(study: Study, study_path, executor, store, solve=solve_point, progress=None):
    """Run a front study; returns (records by key, tasks, run statistics)."""
    from .. import __version__

    bounds, fixed = resolve_space(study, study_path)
    groups = len(study.sweep.values) if study.sweep else 1
    common = {
        "delta_omega": study.model.delta_omega,
        "margin": study.model.margin,
        "size_rule": study.solver.size_rule,
        "seed": study.study.seed,
        "base": base_path(study, study_path),
        "code": __version__,
    }
    runner = Runner(store, executor, solve, progress)
    spaces = [_group_fixed(study, bounds, fixed, g) for g in range(groups)]

    def make(role, g, index, objective, eps, parent):
        b, f = spaces[g]
        starts = study.solver.multistart if parent is None else study.solver.multistart_warm
        inputs = {
            **common,
            "objective": objective,
            "max_resolution": eps,
            "multistart": starts,
            "bounds": {k: list(v) for k, v in b.items()},
            "fixed": f,
        }
        return Task(_store.key_of({**inputs, "parent": parent}), role, g, index, inputs, parent)

    tasks: list[Task] = []
    anchors = []
    for g in range(groups):
        a_s = make("anchor-speed", g, -1, "speed", None, None)
        a_r = make("anchor-resolution", g, -1, "resolution", None, None)
        anchors.append((a_s, a_r))
    runner.run([t for pair in anchors for t in pair])
    tasks += [t for pair in anchors for t in pair]

    n = study.front.points
    grids: dict[int, list[float]] = {}
    keys: dict[int, dict[int, str]] = {}
    for g, (a_s, a_r) in enumerate(anchors):
        rs, rr = runner.records[a_s.key], runner.records[a_r.key]
        if not (rs.get("success") and rr.get("success")):
            continue
        r_hi, r_lo = rs["resolution_m"], rr["resolution_m"]
        if not r_lo * (1.0 + EPS_HEADROOM) < r_hi:
            continue  # speed and resolution do not conflict: the front is one point
        grids[g] = _eps_grid(r_lo, r_hi, n, study.front.spacing)
        keys[g] = {n - 1: a_s.key, -1: a_r.key}
    for level in bisection_levels(n):
        batch = []
        for g in grids:
            for idx, parent in level:
                t = make("epsilon", g, idx, "speed", grids[g][idx], keys[g][parent])
                keys[g][idx] = t.key
                batch.append(t)
        runner.run(batch)
        tasks += batch
    group_tasks = {g: [t for t in tasks if t.group == g] for g in grids}
    for rnd in range(study.front.refine):
        batch = []
        for g in grids:
            new = refine_gaps(study, group_tasks[g], runner.records, study.front.refine_points)
            for j, (eps, parent) in enumerate(new):
                idx = n + rnd * study.front.refine_points + j
                t = make("refine", g, idx, "speed", eps, parent)
                batch.append(t)
                group_tasks[g].append(t)
        if not batch:
            break
        runner.run(batch)
        tasks += batch
    # points that were never needed (anchors failed / no conflict) still count as done
    missing = front_tasks_total(study) - len(tasks)
    if progress is not None and missing > 0:
        progress(missing)
    return runner.records, tasks, runner.stats, (bounds, fixed)


# --------------------------------------------------------------------------- the tables
def _reason(rec: dict) -> str:
    if not rec.get("success"):
        return f"solve failed: {rec.get('status')}" + (
            f" ({rec['message']})" if rec.get("message") else ""
        )
    chk = rec.get("check", {})
    return "" if chk.get("ok") else chk.get("reason", "not checked")


def points_table(study: Study, records: dict, tasks: list[Task]):
    """Every evaluated point as a DataFrame (one row per task, in plan order)."""
    import pandas as pd

    rows = []
    sweep = study.sweep
    for t in tasks:
        rec = records[t.key]
        d = rec.get("design", {})
        chk = rec.get("check", {})
        nlp = rec.get("nlp", {})
        row = {}
        if sweep is not None:
            row[f"sweep_{column(sweep.parameter)}"] = sweep.values[t.group]
        row.update(
            {
                "role": t.role,
                "index": t.index,
                "max_resolution_m": t.inputs["max_resolution"],
                **{column(k): d.get(k, math.nan) for k in DESIGN_VARIABLES},
                "omega_rad_s": chk.get("omega_max_rad_s", math.nan),
                "velocity_m_s": chk.get("speed_m_s", math.nan),
                "resolution_m": chk.get("resolution_m", math.nan),
                "step_m": chk.get("step_max_m", math.nan),
                "limited_by": chk.get("limited_by", ""),
                "nlp_velocity_m_s": nlp.get("velocity_m_s", math.nan),
                "nlp_resolution_m": nlp.get("resolution_m", math.nan),
                "status": rec.get("status"),
                "success": bool(rec.get("success")),
                "check_ok": bool(chk.get("ok", False)),
                "excluded": _reason(rec),
                "solve_time_s": rec.get("solve_time_s", math.nan),
                "iterations": rec.get("stats", {}).get("iterations", math.nan),
                "key": t.key,
            }
        )
        rows.append(row)
    df = pd.DataFrame(rows)
    for c in ("omega_rad_s", "step_m"):
        df[c] = pd.to_numeric(df[c], errors="coerce")
    return df


def front_table(study: Study, points):
    """The non-dominated, checked points of each sweep value, by increasing resolution."""
    import numpy as np
    import pandas as pd

    gcol = f"sweep_{column(study.sweep.parameter)}" if study.sweep else None
    ok = points[points["excluded"] == ""]
    parts = []
    for _, grp in ok.groupby(gcol, sort=False) if gcol else [(None, ok)]:
        idx = nondominated(grp["velocity_m_s"].to_numpy(), grp["resolution_m"].to_numpy())
        parts.append(grp.iloc[idx])
    front = pd.concat(parts) if parts else ok.iloc[:0]
    # no timings in front.csv: the same study gives the same file, byte for byte
    front = front.drop(columns=["excluded", "success", "solve_time_s"]).reset_index(drop=True)
    points["on_front"] = points["key"].isin(front["key"]) & np.asarray(points["excluded"] == "")
    return front


def hypervolumes(study: Study, front) -> dict:
    """Hypervolume of each front (per sweep value), with the reference point."""
    ref = study.front.reference
    out = {
        "reference_speed_m_s": ref.speed,
        "reference_resolution_m": ref.resolution,
        "scale": study.front.hypervolume,
        "unit": "decades*m/s" if study.front.hypervolume == "log" else "m*m/s",
    }
    if study.sweep:
        gcol = f"sweep_{column(study.sweep.parameter)}"
        got = {v: g for v, g in front.groupby(gcol, sort=False)}
        out["values"] = {
            f"{v:g}": hypervolume(
                got[v]["velocity_m_s"],
                got[v]["resolution_m"],
                ref.speed,
                ref.resolution,
                study.front.hypervolume,
            )
            if v in got
            else 0.0  # no feasible design: an empty front
            for v in study.sweep.values
        }
    else:
        out["value"] = hypervolume(
            front["velocity_m_s"],
            front["resolution_m"],
            ref.speed,
            ref.resolution,
            study.front.hypervolume,
        )
    return out


def versions() -> dict:
    """Versions of the software that computed a study."""
    import importlib.metadata as md

    out = {"python": platform.python_version()}
    for pkg in (
        "vibro-design",
        "numpy",
        "scipy",
        "casadi",
        "pandas",
        "pydantic",
        "matplotlib",
        "pyarrow",
        "dask",
        "distributed",
    ):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = None
    return out


# ------------------------------------------------------------------------------ outputs
def write_table(df, folder: Path, name: str, parquet: bool = True) -> None:
    """``name.csv`` (and ``name.parquet``), each written atomically."""
    _store.atomic_write_text(folder / f"{name}.csv", df.to_csv(index=False))
    if parquet:
        _store.atomic_save(folder / f"{name}.parquet", lambda p: df.to_parquet(p, index=False))


def write_json(obj: dict, path: Path) -> None:
    import json

    _store.atomic_write_text(path, json.dumps(_store._nan_to_none(obj), indent=2) + "\n")


def output_folder(study: Study, out: str | Path | None) -> Path:
    """The results folder: ``--out``, else ``[study] output``, else ``results/<name>``."""
    if out is not None:
        return Path(out)
    return Path(study.study.output or f"results/{study.study.name}")


def run(
    study: Study,
    study_path: str | Path | None,
    out: Path,
    executor,
    force: bool = False,
    solve=solve_point,
    progress=None,
    study_text: str = "",
    plots: bool = True,
) -> dict:
    """Run a study into ``out``; returns the summary written to ``study.json``."""
    t0 = time.perf_counter()
    out = Path(out)
    if study.study.kind == "front":  # bad input is reported before anything is written
        bounds, fixed = resolve_space(study, study_path)
        for g in range(len(study.sweep.values) if study.sweep else 1):
            _group_fixed(study, bounds, fixed, g)
    else:
        baseline_design(study, study_path)
    out.mkdir(parents=True, exist_ok=True)
    _store.clean_tmp(out)
    summary = {
        "study_file": str(study_path) if study_path else None,
        "study_text": study_text,
        "study": study.model_dump(mode="json"),
        "versions": versions(),
        "seed": study.study.seed,
        "executor": executor.describe(),
    }
    if study.study.kind == "baseline":
        summary.update(run_baseline(study, study_path, out, plots=plots))
        summary["timings"] = {"wall_s": time.perf_counter() - t0}
        write_json(summary, out / "study.json")
        return summary

    store = _store.PointStore(out)
    if force:
        store.clear()
    records, tasks, stats, (bounds, fixed) = run_front(
        study, study_path, executor, store, solve, progress
    )
    points = points_table(study, records, tasks)
    front = front_table(study, points)
    hv = hypervolumes(study, front)
    write_table(front, out, "front")
    write_table(points, out, "points", parquet=False)
    statuses: dict[str, int] = {}
    for rec in records.values():
        statuses[rec.get("status", "?")] = statuses.get(rec.get("status", "?"), 0) + 1
    summary.update(
        {
            "space": {"bounds": bounds, "fixed": fixed},
            "front_points": len(front),
            "evaluated_points": len(points),
            "excluded_points": int((points["excluded"] != "").sum()),
            "hypervolume": hv,
            "solver": {
                "statuses": statuses,
                "iterations": float(points["iterations"].sum(skipna=True)),
                "solve_time_s": float(points["solve_time_s"].sum(skipna=True)),
                "check_rtol": CHECK_RTOL,
            },
            "timings": {
                "computed_points": stats.computed,
                "reused_points": stats.reused,
                "solve_time_s_this_run": stats.solve_time_s,
                "batches": stats.batches,
            },
        }
    )
    if plots:
        from .plots import front_figure, save

        fig = front_figure(study, front, points, bounds)
        save(fig, out / "front")
    summary["timings"]["wall_s"] = time.perf_counter() - t0
    write_json(summary, out / "study.json")
    return summary


# ------------------------------------------------------------------------------ baseline
def baseline_design(study: Study, study_path):
    """The design of a baseline study (``"paper"`` or a design file)."""
    from ..design import load

    name = study.baseline.design if study.baseline else "paper"
    if name == "paper":
        return paper_design()
    p = Path(name)
    if not p.is_absolute() and study_path is not None:
        p = Path(study_path).parent / p
    return load(p)


def baseline_table(study: Study, d):
    """Step and velocity of design ``d`` against omega, and its operating range."""
    import numpy as np
    import pandas as pd

    from ..cycle import cycle
    from ..limits import operating_range

    b = study.baseline
    margin = study.model.margin
    rng = operating_range(d, "translation", margin)
    first = min(rng.limits.values())
    lo = b.omega_min if b and b.omega_min is not None else 0.9 * rng.omega_sl_min
    hi = b.omega_max if b and b.omega_max is not None else 1.05 * min(first, rng.omega_hop)
    if not 0 < lo < hi:
        raise InputError(f"baseline: omega_min ({lo}) must be below omega_max ({hi}) and > 0")
    omega = np.linspace(lo, hi, b.points if b else 301)
    c = cycle(d, omega, "translation")
    df = pd.DataFrame(
        {
            "omega_rad_s": omega,
            "omega_rpm": omega * 60.0 / (2.0 * math.pi),
            "step_m": c.step,
            "velocity_m_s": c.velocity,
            "pattern": c.pattern,
            "in_range": (omega >= rng.omega_onset) & (omega <= rng.omega_max),
        }
    )
    return df, rng


def run_baseline(study: Study, study_path, out: Path, plots: bool = True) -> dict:
    from ..metrics import performance

    d = baseline_design(study, study_path)
    df, rng = baseline_table(study, d)
    perf = performance(d, "translation", study.model.delta_omega, study.model.margin, rng)
    write_table(df, out, "baseline", parquet=False)
    limits = {
        "omega_sl_min_rad_s": rng.omega_sl_min,
        "omega_onset_rad_s": rng.omega_onset,
        "omega_tip_rad_s": rng.omega_tip,
        "omega_hop_rad_s": rng.omega_hop,
        "omega_max_rad_s": rng.omega_max,
        "limited_by": rng.limited_by,
    }
    if plots:
        from .plots import baseline_figure, save

        save(baseline_figure(df, rng, d), out / "baseline")
    return {
        "design": d.as_dict(),
        "limits": limits,
        "speed_m_s": perf.speed,
        "resolution_m": perf.resolution,
        "step_max_m": perf.step_max,
    }
