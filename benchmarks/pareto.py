"""The study runner against NSGA-II, and the study's own times (issue 14, the study rows).

    python benchmarks/pareto.py [STUDY.toml] [--n-gen 150] [--n-gen-each 300]
                                [--budget-each 120] [--seed 1] [--repeat 3]
                                [--points 65] [--no-parallel] [--json]

Rows printed (the project's figure, the baseline measured in the same run, the ratio, the
target):

- the default study (``vibro-design study studies/speed_vs_resolution.toml``), whole process,
  median of --repeat runs into fresh folders; target <= 1.5 s;
- the front against NSGA-II: NSGA-II's time to reach the runner's hypervolume (pymoo's
  defaults, population 100, vectorised over the population with the batched cycle model;
  its hypervolume recorded after every generation) against the runner's whole process;
  target >= 50x. When NSGA-II does not reach it in --n-gen generations, its time is a lower
  bound (">") and so is the ratio;
- the same with one design at a time (``performance(design)`` per candidate, as a user of
  pymoo's ElementwiseProblem writes it): it stops once it has reached the runner's
  hypervolume, else after --n-gen-each generations or --budget-each seconds (a lower bound
  then). With the same seed the two variants do not follow quite the same trajectory: the
  batched and the scalar cycle model agree to about 1e-12 (not to the bit), so the
  populations' F agree to that for the first generations (9 with seed 1), until a near-tie
  in NSGA-II's ranking falls the other way and the runs part; the run prints how long they
  agree. Each variant's time to the hypervolume is its own measurement;
- study workers: a front of --points points (the study with ``points`` set, no refinement),
  2 worker processes against serial, whole process, median; target >= 1.6x; beside it the
  most two perfect workers could give the serial run (``perfect_workers``).

Both methods solve the same problem: the free variables and bounds of the study's space,
maximise speed and minimise resolution (metrics.performance, the cycle model), under the
optimiser's constraints: a non-empty operating range, the paper's forward-reverse pattern at
omega_max and at the resolution speed, and the space's geometric rules. The machine may be
shared: quote the medians and the ratios.

``--json`` prints only a JSON list of the rows on stdout, each ``{"figure", "project",
"baseline", "ratio", "target", "unit", "met", "comparison", "target_of"}``
(:func:`rows_json`); with ``--repeat 1`` it
takes about 1 to 1.5 min on two shared cores, most of it the one-design-at-a-time NSGA-II
(with seed 1 it reaches the runner's hypervolume in its 152nd generation, 15,200
evaluations: 35 to 65 s as the machine is loaded).
"""

from __future__ import annotations

import argparse
import math
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


# ------------------------------------------------------------------------- NSGA-II
def constraints(d, c) -> np.ndarray:
    """Geometric rules of a design space (``c``: its constraints) as g <= 0 (relative), for
    a batch of designs (numpy arrays in ``d``), mirroring the NLP's."""
    H = np.sqrt(3.0) / 2.0 * d["l"]
    rho = 2.0 * d["a"] * H
    g = []
    if c["size_rule"] in ("side", "both"):
        g.append(d["l"] / c["max_side"] - 1.0)
    if c["size_rule"] in ("area", "both"):
        g.append(np.sqrt(3.0) / 4.0 * d["l"] ** 2 / c["max_area"] - 1.0)
    g.append((rho + 0.5 * c["motor_length"]) / (H / 3.0) - 1.0)
    g.append(1.0 - rho * math.sin(math.radians(120)) / c["motor_diameter"])
    g.append(1.0 - d["h_o"] / (0.5 * c["motor_diameter"] + c["base_clearance"]))
    g.append(1.0 - d["h_o"] / (d["r"] + c["ground_clearance"]))
    while len(g) < 6:
        g.append(np.zeros_like(d["r"]))
    return np.stack(g, axis=1)


def evaluate(X, free, space, delta_omega, margin):
    """Objectives (-speed [m/s], log10 resolution [m]) and constraints (<= 0) of a
    population (rows of X), through the batched cycle model."""
    from vibro_design.cycle import cycle
    from vibro_design.design import Params
    from vibro_design.metrics import performance

    designs = [space.design(dict(zip(free, map(float, x), strict=True))) for x in X]
    p = Params.of(designs)
    cols = {k: np.asarray(getattr(p, k), dtype=float) for k in ("r", "l", "h_o", "a")}
    g = constraints(cols, space.constraints)
    perf = performance(p, "translation", delta_omega, margin)
    speed, res = np.asarray(perf.speed), np.asarray(perf.resolution)
    ok = np.isfinite(speed) & np.isfinite(res) & (res > 0)
    w = np.stack([np.where(ok, perf.range.omega_max, 1.0),
                  np.where(ok, np.asarray(perf.range.omega_onset) + delta_omega, 1.0)])  # fmt: skip
    pattern = np.asarray(cycle(p, w, "translation", check_limits=False).pattern)
    bad = (pattern != "forward-reverse").sum(axis=0).astype(float)
    g_range = np.where(ok, 0.0, 1.0)
    F = np.stack([np.where(ok, -speed, 0.0), np.where(ok, np.log10(np.where(ok, res, 1.0)), 0.0)],
                 axis=1)  # fmt: skip
    G = np.concatenate([g, g_range[:, None], np.where(ok, bad, 1.0)[:, None]], axis=1)
    return F, G


def evaluate_each(X, free, space, delta_omega, margin):
    """The same, one design at a time (what a user writes with pymoo's ElementwiseProblem:
    ``performance(design)`` per candidate)."""
    from vibro_design.cycle import cycle
    from vibro_design.metrics import performance

    F, G = [], []
    for x in X:
        d = space.design(dict(zip(free, map(float, x), strict=True)))
        cols = {k: np.array([getattr(d, k)]) for k in ("r", "l", "h_o", "a")}
        g = list(constraints(cols, space.constraints)[0])
        p = performance(d, "translation", delta_omega, margin)
        if math.isfinite(p.speed) and math.isfinite(p.resolution) and p.resolution > 0:
            w = [p.range.omega_max, p.range.omega_onset + delta_omega]
            pat = cycle(d, np.array(w), "translation", check_limits=False).pattern
            G.append([*g, 0.0, float(sum(pt != "forward-reverse" for pt in pat))])
            F.append([-p.speed, math.log10(p.resolution)])
        else:
            G.append([*g, 1.0, 1.0])
            F.append([0.0, 0.0])
    return np.array(F), np.array(G)


def nsga2(space, study, n_gen: int, seed: int, ref, each: bool = False, until_hv=None,
          budget_s=None, history=None):  # fmt: skip
    """NSGA-II with pymoo's defaults (``each``: one design at a time, else vectorised over the
    population); the hypervolume of its feasible non-dominated set after each generation,
    with the wall time since the start: [(t, n_eval, hv)], and its last front.

    It stops after ``n_gen`` generations, or the generation after its hypervolume reaches
    ``until_hv``, or the first after ``budget_s`` seconds. ``history``: a list that receives
    the population's objectives F after each generation."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.callback import Callback
    from pymoo.core.problem import Problem
    from pymoo.core.termination import Termination
    from pymoo.optimize import minimize

    from vibro_design.study.front import hypervolume

    free = list(space.free)
    xl = np.array([space.bounds[k][0] for k in free])
    xu = np.array([space.bounds[k][1] for k in free])
    dw, margin = study.model.delta_omega, study.model.margin
    scale = study.front.hypervolume

    class Front(Problem):
        def __init__(self):
            super().__init__(n_var=len(free), n_obj=2, n_ieq_constr=8, xl=xl, xu=xu)

        def _evaluate(self, X, out, *args, **kwargs):
            out["F"], out["G"] = (evaluate_each if each else evaluate)(X, free, space, dw, margin)

    trace = []
    t0 = time.perf_counter()

    class Trace(Callback):
        def notify(self, algorithm):
            opt = algorithm.opt
            F = opt.get("F")
            feas = opt.get("feas")
            F = F[feas] if F is not None and feas is not None else np.zeros((0, 2))
            hv = hypervolume(-F[:, 0], 10.0 ** F[:, 1], ref.speed, ref.resolution, scale)
            trace.append((time.perf_counter() - t0, algorithm.evaluator.n_eval, hv))
            if history is not None:
                history.append(algorithm.pop.get("F").copy())

    class Budget(Termination):  # sees the trace up to the generation before
        def _update(self, algorithm):
            if trace and until_hv is not None and trace[-1][2] >= until_hv:
                return 1.0
            if trace and budget_s is not None and trace[-1][0] >= budget_s:
                return 1.0
            return algorithm.n_gen / n_gen if algorithm.n_gen else 0.0

    res = minimize(Front(), NSGA2(), Budget(), seed=seed, callback=Trace(), verbose=False)
    F = np.atleast_2d(res.F) if res.F is not None else np.zeros((0, 2))
    return trace, -F[:, 0], 10.0 ** F[:, 1]


def trajectories(h_a: list, h_b: list, tol: float = 1e-9) -> tuple[int, float]:
    """How long two NSGA-II runs agree: the number of leading generations whose populations'
    F agree within ``tol`` (absolute; F is -speed [m/s] and log10 resolution), and the
    largest difference over them."""
    n, worst = 0, 0.0
    for fa, fb in zip(h_a, h_b):
        d = float(np.max(np.abs(fa - fb))) if fa.shape == fb.shape else math.inf
        if not d <= tol:
            break
        n, worst = n + 1, max(worst, d)
    return n, worst


# ------------------------------------------------------------------------ the runner
def cli(args: list[str]) -> float:
    """Wall time of one whole ``vibro-design`` process [s] (it must succeed)."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "vibro_design", *args], check=True,
                   capture_output=True, text=True)  # fmt: skip
    return time.perf_counter() - t0


def study_times(study_path: str, repeat: int, tmp: Path) -> tuple[list[float], Path]:
    """Whole-process times of the study as a user runs it, each into a fresh folder."""
    times = []
    for i in range(repeat + 1):  # the first run warms the disk cache: not counted
        out = tmp / f"default-{i}"
        t = cli(["study", study_path, "--out", str(out), "--quiet"])
        if i:
            times.append(t)
    return times, out


def parallel_times(study_path: str, points: int, repeat: int, tmp: Path):
    """Whole-process times of a ``points``-point front, serial and with 2 workers (runs
    alternate, so that a drift of the machine's speed hits both)."""
    text = Path(study_path).read_text()
    lines = []
    section = ""
    for ln in text.splitlines():
        s = ln.strip()
        if s.startswith("["):
            section = s
        if section == "[front]" and s.split("=")[0].strip() in ("points", "refine"):
            key = s.split("=")[0].strip()
            ln = f"{key} = {points if key == 'points' else 0}"
        lines.append(ln)
    f = tmp / "wide.toml"
    f.write_text("\n".join(lines) + "\n")
    common = ["study", str(f), "--figure", "none", "--quiet", "--force"]
    serial, procs, phase, bound = [], [], [], []
    for i in range(repeat + 1):
        s = cli([*common, "--out", str(tmp / "wide-s"), "--executor", "serial"])
        s_solve = solve_phase(tmp / "wide-s")
        s_bound = perfect_workers(tmp / "wide-s", s)
        p = cli([*common, "--out", str(tmp / "wide-p"), "--executor", "processes",
                 "--workers", "2"])  # fmt: skip
        if i:
            serial.append(s)
            procs.append(p)
            phase.append(s_solve / solve_phase(tmp / "wide-p"))
            bound.append(s_bound)
    bound = tuple(statistics.median(b[k] for b in bound) for k in range(2))
    return serial, procs, tmp / "wide-s", statistics.median(phase), bound


def perfect_workers(out: Path, whole: float) -> tuple[float, float]:
    """The speed-up two perfect workers could give a serial run (its folder ``out``, its
    whole-process time ``whole`` [s]): (whole process, the solves alone).

    Perfect workers overlap everything but what a study must do in order: the process's
    start and end and the writing of the outputs (the run's time outside its batches), the
    longer anchor (the two anchors side by side), and the first epsilon point, which every
    other descends from; the rest of the solves they halve, waiting for no warm start. So
    the bound is optimistic: the measured speed-ups lie below it.
    """
    import csv
    import json

    timings = json.loads((out / "study.json").read_text())["timings"]
    lines = (ln for ln in (out / "points.csv").read_text().splitlines() if not ln.startswith("#"))
    solve = {}
    for rec in csv.DictReader(lines):
        solve[(rec["role"], int(rec["index"]))] = float(rec["solve_time_s"])
    anchors_batch = timings["batches"][0]["wall_s"]
    total = solve_phase(out)  # every batch
    anchors = [t for (role, _), t in solve.items() if role.startswith("anchor")]
    first = solve.get(("epsilon", 0), 0.0)
    in_order = anchors_batch - sum(anchors) + max(anchors) + first  # with the batch's overhead
    solves = in_order + (total - anchors_batch - first) / 2.0
    rest = whole - total  # start, end and outputs
    return whole / (rest + solves), total / solves


def solve_phase(out: Path) -> float:
    """The wall time of a run's solves [s] (its batches, from study.json)."""
    import json

    data = json.loads((out / "study.json").read_text())
    return sum(b["wall_s"] for b in data["timings"]["batches"])


def _burn(n: int) -> int:
    s = 0
    for i in range(n):
        s += i * i
    return s


def machine_parallelism(n: int = 3_000_000) -> float:
    """The speed-up two processes get on this machine right now: two pure-Python loops, one
    after the other against side by side (a shared machine gives less than 2)."""
    import multiprocessing as mp

    t0 = time.perf_counter()
    _burn(n), _burn(n)
    serial = time.perf_counter() - t0
    with mp.get_context("spawn").Pool(2) as pool:
        pool.map(_burn, [10, 10])
        t0 = time.perf_counter()
        pool.map(_burn, [n, n])
        return serial / (time.perf_counter() - t0)


# ------------------------------------------------------------------------------ main
def row(name, project, baseline, ratio, target):
    print(f"{name:52s} {project:>8s} {baseline:>24s} {ratio:>8s} {target:>8s}")


def rows_json(study, med, hv_run, traces, par, room, repeat: int) -> list[dict]:
    """The rows as data: ``project`` and ``baseline`` in ``unit``; ``target`` bounds what
    ``target_of`` names (the ratio baseline / project, or ``project``) as ``comparison``
    says; ``met`` says whether it holds (a lower bound that holds counts). ``traces``:
    (label, NSGA-II trace, generations) per variant; ``par``: (serial times, 2-worker
    times, front points, the solves' own speed-up, :func:`perfect_workers`' bounds)."""
    out = [
        {
            "figure": f"default study ({study.study.name}), whole process, median of "
            f"{repeat} run(s) into fresh folders",
            "project": med,
            "baseline": None,
            "ratio": None,
            "target": 1.5,
            "unit": "s",
            "met": med <= 1.5,
            "comparison": "<=",
            "target_of": "project",
        }
    ]
    for label, tr, n_gen in traces:
        reach = next(((t, n) for t, n, hv in tr if hv >= hv_run), None)
        base = reach[0] if reach is not None else tr[-1][0]
        text = (
            f"NSGA-II ({label}, pymoo defaults, population 100) time to the runner's "
            "hypervolume against the default study's whole process"
        )
        if reach is None:
            text += f" (not reached in {n_gen} generations: baseline and ratio lower bounds)"
        out.append(
            {
                "figure": text,
                "project": med,
                "baseline": base,
                "ratio": base / med,
                "target": 50.0,
                "unit": "s",
                "met": base / med >= 50.0,
                "comparison": ">=",
                "target_of": "ratio",
            }
        )
    if par is not None:
        serial, procs, n_wide, phase, bound = par
        ms, mp = statistics.median(serial), statistics.median(procs)
        out.append(
            {
                "figure": f"study workers: {n_wide}-point front, 2 worker processes against "
                f"serial, whole process, median of {repeat} (the solves alone: "
                f"{phase:.2f}x; the machine's own 2-process speed-up then: {room:.2f}x; "
                f"perfect workers at most {bound[0]:.2f}x, the solves alone {bound[1]:.2f}x)",
                "project": mp,
                "baseline": ms,
                "ratio": ms / mp,
                "target": 1.6,
                "unit": "s",
                "met": ms / mp >= 1.6,
                "comparison": ">=",
                "target_of": "ratio",
            }
        )
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study", nargs="?", default=str(ROOT / "studies" / "speed_vs_resolution.toml"))
    ap.add_argument("--n-gen", type=int, default=150, help="NSGA-II generations (population 100)")
    ap.add_argument(
        "--n-gen-each",
        type=int,
        default=300,
        help="most generations of the one-at-a-time NSGA-II (it stops at the runner's HV)",
    )
    ap.add_argument("--budget-each", type=float, default=120.0, help="its wall-time budget [s]")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--points", type=int, default=65, help="points of the parallel front")
    ap.add_argument("--no-parallel", action="store_true", help="skip the workers' row")
    ap.add_argument("--json", action="store_true", help="print the rows as a JSON list only")
    a = ap.parse_args(argv)
    from user_state import prepare

    prepare()
    import pandas as pd

    from vibro_design.study.front import hypervolume, nondominated
    from vibro_design.study.schema import load_study
    from vibro_design.study.space import resolve_space

    study = load_study(a.study)
    if study.sweep is not None:
        print("benchmarks/pareto.py: give a study without [sweep]", file=sys.stderr)
        return 2
    ref, scale = study.front.reference, study.front.hypervolume
    room = math.nan
    with tempfile.TemporaryDirectory() as tmp_s:
        tmp = Path(tmp_s)
        t_study, out = study_times(a.study, a.repeat, tmp)
        front = pd.read_csv(out / "front.csv", comment="#")
        s_run, r_run = front["velocity_m_s"].to_numpy(), front["resolution_m"].to_numpy()
        hv_run = hypervolume(s_run, r_run, ref.speed, ref.resolution, scale)
        space = resolve_space(study, a.study)
        h_vec, h_each = [], []
        trace, s_ga, r_ga = nsga2(space, study, a.n_gen, a.seed, ref, history=h_vec)
        each = nsga2(space, study, a.n_gen_each, a.seed, ref, each=True, until_hv=hv_run,
                     budget_s=a.budget_each, history=h_each)[0]  # fmt: skip
        agree = trajectories(h_vec, h_each)
        par = None if a.no_parallel else parallel_times(a.study, a.points, a.repeat, tmp)
        if par is not None:
            par = (*par[:2], len(pd.read_csv(par[2] / "front.csv", comment="#")), *par[3:])
            room = machine_parallelism()

    med = statistics.median(t_study)
    if a.json:
        import json

        traces = [("one design at a time", each, len(each)), ("vectorised", trace, a.n_gen)]
        print(json.dumps(rows_json(study, med, hv_run, traces, par, room, a.repeat), indent=2))
        return 0
    k = 1e3 if scale == "log" else 1e12
    unit = "decades*mm/s" if scale == "log" else "nm*mm/s"
    print(f"study {study.study.name}: {len(s_run)} front points, hypervolume "
          f"{hv_run * k:.6g} {unit} (reference {ref.speed * 1e3:g} mm/s, "
          f"{ref.resolution * 1e9:g} nm); whole-process runs: "
          f"{', '.join(f'{t:.2f}' for t in t_study)} s")  # fmt: skip
    for label, tr in (("vectorised", trace), ("one design at a time", each)):
        t, n, hv = tr[-1]
        print(f"NSGA-II, {label} (pymoo defaults, population 100, seed {a.seed}): "
              f"{len(tr)} generations, {n} evaluations, {t:.1f} s; last hypervolume "
              f"{hv * k:.6g} {unit} ({hv / hv_run:.2%} of the runner's)")  # fmt: skip
    print(f"the two NSGA-II runs' populations: F within {agree[1]:.1e} for the first "
          f"{agree[0]} generations, then apart")  # fmt: skip
    print()
    row("figure", "project", "baseline", "ratio", "target")
    row("default study, whole process [s]", f"{med:.2f}", "—", "—", "<= 1.5")
    for label, tr in (("one at a time", each), ("vectorised", trace)):
        reach = next(((t, n) for t, n, hv in tr if hv >= hv_run), None)
        name = f"NSGA-II ({label}) time to the runner's HV [s]"
        if reach is not None:
            row(name, f"{med:.2f}", f"{reach[0]:.2f} ({reach[1]} ev.)",
                f"{reach[0] / med:.1f}x", ">= 50x")  # fmt: skip
        else:
            row(name, f"{med:.2f}", f"> {tr[-1][0]:.2f} (not reached)",
                f"> {tr[-1][0] / med:.1f}x", ">= 50x")  # fmt: skip
    if par is not None:
        serial, procs, n_wide, phase, bound = par
        ms, mp = statistics.median(serial), statistics.median(procs)
        row(f"workers: {n_wide}-point front, 2 workers vs serial [s]", f"{mp:.2f}",
            f"{ms:.2f}", f"{ms / mp:.2f}x", ">= 1.6x")  # fmt: skip
        row("  (the solves alone, from study.json)", "", "", f"{phase:.2f}x", "")
        row("  (perfect workers at most: whole process; solves)", "", "",
            f"{bound[0]:.2f}x; {bound[1]:.2f}x", "")  # fmt: skip
        row("  (this machine now: 2 processes of a pure-Python loop)", "", "", f"{room:.2f}x",
            "2x")  # fmt: skip
    print()
    keep = nondominated(s_ga, r_ga)
    s_ga, r_ga = s_ga[keep], r_ga[keep]
    dom = np.array([bool(np.any((s_run >= s) & (r_run <= r))) for s, r in zip(s_ga, r_ga)])
    print(f"NSGA-II's last front: {len(s_ga)} points, {dom.sum()} weakly dominated by the "
          f"runner's front")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
