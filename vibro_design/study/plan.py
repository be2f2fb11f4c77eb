"""The plan of a front study: which points to solve, in which order, from which warm start.

1. Two anchors: the fastest design (objective speed, no constraint), whose resolution r_hi
   ends the front, and the finest one (objective resolution), whose resolution r_lo starts it.
2. ``points`` values of epsilon from r_lo (1 + 1e-3) to r_hi (log or linear spacing); at
   each: maximise speed subject to resolution <= epsilon. The last one is the speed anchor.
3. Warm starts by bisection: the ends are solved first (the first warm-started from the
   resolution anchor); then, level after level, the midpoint of each gap between solved
   points, warm-started from the nearer solved neighbour. Each point starts as soon as its
   warm start is solved (with workers, a level's points run in parallel, and a point runs
   beside the rest of its parent's level). Then ``refine`` rounds: each adds
   ``refine_points`` points at the middle of the gaps of the front that lose the most
   hypervolume, warm-started from the gap's finer end (a deterministic function of the
   results so far).
4. Each finished point is stored at once under a key hashing every input that determines it
   (the resolved space, the model's settings and version, the solver's options, the warm
   start's key): a study started again computes only the missing or changed points.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

from ..settings import MODEL_VERSION
from . import store as _store
from .front import nondominated
from .schema import Study, solves_total
from .solve import CHECK_RTOL, prepare, solve_point

#: epsilon of the first front point, relative to the minimum resolution: headroom so that the
#: constraint resolution <= epsilon stays feasible within IPOPT's tolerance
EPS_HEADROOM = 1e-3


@dataclass
class Task:
    """One point to solve: its stored key, its inputs, and the key of its warm start."""

    key: str
    role: str  # "anchor-speed", "anchor-resolution", "epsilon", "refine"
    group: int  # index of the sweep value (0 without a sweep)
    index: int  # index along the epsilon grid (-1 for anchors)
    inputs: dict
    parent: str | None = None


def eps_grid(r_lo: float, r_hi: float, n: int, spacing: str) -> list[float]:
    """The ``n`` epsilon values from r_lo (with headroom) to r_hi [m]."""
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


def front_tasks_total(study: Study) -> int:
    """Number of solves of a front study at most (see :func:`schema.solves_total`)."""
    return solves_total(study)


def usable(rec: dict) -> bool:
    """A record that may stand on the front: solved, confirmed optimal by the optimiser, and
    checked by the cycle model."""
    return (
        bool(rec.get("success"))
        and bool(rec.get("optimal", True))
        and bool(rec.get("check", {}).get("ok"))
    )


def refine_gaps(study: Study, tasks: list[Task], records: dict, k: int) -> list[tuple]:
    """The ``k`` gaps of the current front that lose the most hypervolume, as (epsilon at
    the gap's midpoint, key of the gap's finer end).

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


#: key prefix of the jobs done ahead (a task's key is 16 hex digits)
AHEAD = "ahead-"


def call(job: tuple):
    """Run one job of the executor: ``(function, task)``, both plain picklable data."""
    fn, task = job
    return fn(task)


@dataclass
class RunStats:
    """What a run computed and reused, and the wall time of each batch."""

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

    def run(self, tasks: list[Task], ahead=(), started=None) -> None:
        """Solve the tasks that are not stored yet, store each as it ends. A task whose warm
        start is another task of ``tasks`` starts when that one's result is in (not when a
        whole level is done): its record is the same whichever order they ran in.

        ``ahead``: (function, task) pairs queued behind the tasks when some are computed (a
        worker that is free early builds what later tasks need, :func:`.solve.prepare`);
        their results are dropped. ``started``: passed to the executor's ``imap``."""
        todo, waiting, computing = [], {}, set()
        for t in tasks:
            rec = self.store.get(t.key)
            if rec is not None:
                self.records[t.key] = rec
                self.stats.reused += 1
                self._advance()
            elif t.parent in computing:
                waiting.setdefault(t.parent, []).append(t)
                computing.add(t.key)
            else:
                todo.append((t.key, self._task(t)))
                computing.add(t.key)

        def then(key: str, rec: dict) -> list:
            if key.startswith(AHEAD):
                return []
            self.records[key] = {**rec, "key": key}
            return [(c.key, (self.solve, self._task(c))) for c in waiting.pop(key, [])]

        jobs = [(k, (self.solve, task)) for k, task in todo]
        if jobs:  # keys of their own in each batch (a Dask key names one computation)
            b = len(self.stats.batches)
            jobs += [(f"{AHEAD}{b}-{i}", job) for i, job in enumerate(ahead)]
        t0 = time.perf_counter()
        for key, rec in self.executor.imap(call, jobs, then, started):
            if key.startswith(AHEAD):
                continue
            self.store.put(key, rec)
            self.records[key] = {**rec, "key": key}
            self.stats.computed += 1
            self.stats.solve_time_s += float(rec.get("solve_time_s", 0.0))
            self._advance()
        self.stats.batches.append(
            {"tasks": len(tasks), "computed": len(computing), "wall_s": time.perf_counter() - t0}
        )

    def _task(self, t: Task) -> dict:
        """The inputs of a task's solve: its own and its warm start's record."""
        return {**t.inputs, "warm_start": self.records.get(t.parent) if t.parent else None}

    def _advance(self, k: int = 1) -> None:
        if self.progress is not None:
            self.progress(k)


class FrontPlan:
    """Makes the tasks of a front study: each keyed on everything that determines it."""

    def __init__(self, study: Study, spaces: list):
        from .. import __version__

        self.study = study
        self.spaces = spaces
        self.common = {
            "delta_omega": study.model.delta_omega,
            "margin": study.model.margin,
            "size_rule": study.solver.size_rule,
            "seed": study.study.seed,
            "model_version": MODEL_VERSION,
            "code": __version__,
            # a stored point's verdict is the check's at this tolerance (a stored 0.5 % verdict
            # is not one of 1e-6)
            "check_rtol": CHECK_RTOL,
        }

    def task(self, role: str, g: int, index: int, objective: str, eps, parent) -> Task:
        """One task of sweep group ``g``; ``parent`` is the key of its warm start."""
        solver = self.study.solver
        inputs = {
            **self.common,
            "objective": objective,
            "max_resolution": eps,
            "multistart": solver.multistart if parent is None else solver.multistart_warm,
            "space": self.spaces[g].as_dict(),
        }
        return Task(_store.key_of({**inputs, "parent": parent}), role, g, index, inputs, parent)


def _epsilon_levels(plan: FrontPlan, runner: Runner, anchors, n: int) -> list[Task]:
    """The epsilon grid of each group with a conflict between its anchors, by bisection."""
    study = plan.study
    grids: dict[int, list[float]] = {}
    keys: dict[int, dict[int, str]] = {}
    for g, (a_s, a_r) in enumerate(anchors):
        rs, rr = runner.records[a_s.key], runner.records[a_r.key]
        if not (rs.get("success") and rr.get("success")):
            continue
        r_hi, r_lo = rs["check"]["resolution_m"], rr["check"]["resolution_m"]
        if not r_lo * (1.0 + EPS_HEADROOM) < r_hi:
            continue  # speed and resolution do not conflict: the front is one point
        grids[g] = eps_grid(r_lo, r_hi, n, study.front.spacing)
        keys[g] = {n - 1: a_s.key, -1: a_r.key}
    tasks: list[Task] = []  # level after level; each point waits only for its warm start
    for level in bisection_levels(n):
        for g in grids:
            for idx, parent in level:
                t = plan.task("epsilon", g, idx, "speed", grids[g][idx], keys[g][parent])
                keys[g][idx] = t.key
                tasks.append(t)
    runner.run(tasks, _ahead(plan, runner.executor) if grids else ())
    return tasks


def _refinements(plan: FrontPlan, runner: Runner, tasks: list[Task], n: int) -> list[Task]:
    """The refinement rounds, in the gaps of each group's front that lose most."""
    f = plan.study.front
    groups = sorted({t.group for t in tasks if t.role == "epsilon"})
    group_tasks = {g: [t for t in tasks if t.group == g] for g in groups}
    new_tasks: list[Task] = []
    for rnd in range(f.refine):
        batch = []
        for g in groups:
            gaps = refine_gaps(plan.study, group_tasks[g], runner.records, f.refine_points)
            for j, (eps, parent) in enumerate(gaps):
                t = plan.task("refine", g, n + rnd * f.refine_points + j, "speed", eps, parent)
                batch.append(t)
                group_tasks[g].append(t)
        if not batch:
            break
        runner.run(batch)
        new_tasks += batch
    return new_tasks


def _ahead(plan: FrontPlan, executor) -> list:
    """Jobs for the workers a batch leaves free at first: build the epsilon points' NLPs
    (one job per worker but one; a worker that finds them built is done at once). Behind
    the anchors, the worker done with the speed anchor takes it; behind the first epsilon
    point (every other descends from it), the worker done with the resolution anchor.
    Serially nothing: each NLP is built when first solved, at the same cost."""
    if executor.kind == "serial" or plan.study.front.points < 2:
        return []
    inputs = plan.task("epsilon", 0, 0, "speed", None, None).inputs
    return [(prepare, inputs)] * max(1, int(executor.workers or 1) - 1)


def run_front(study: Study, spaces: list, executor, store, solve=solve_point, progress=None,
              started=None):  # fmt: skip
    """Run a front study over the resolved space of each sweep group; returns (records by
    key, tasks in plan order, run statistics). ``started``: called (no arguments) once the
    anchors are with the workers (see :meth:`.executors.Executor.imap`)."""
    plan = FrontPlan(study, spaces)
    runner = Runner(store, executor, solve, progress)
    anchors = [
        (
            plan.task("anchor-speed", g, -1, "speed", None, None),
            plan.task("anchor-resolution", g, -1, "resolution", None, None),
        )
        for g in range(len(spaces))
    ]
    tasks = [t for pair in anchors for t in pair]
    runner.run(tasks, _ahead(plan, executor), started)
    n = study.front.points
    tasks += _epsilon_levels(plan, runner, anchors, n)
    tasks += _refinements(plan, runner, tasks, n)
    # points that were never needed (anchors failed / no conflict) still count as done
    missing = front_tasks_total(study) - len(tasks)
    if missing > 0:
        runner._advance(missing)
    return runner.records, tasks, runner.stats
