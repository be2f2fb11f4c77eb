"""The speed-resolution front by pymoo's NSGA-II and by the study runner, side by side.

    python benchmarks/pareto.py [STUDY.toml] [--n-gen 60] [--seed 1] [--executor serial]

Both solve the same problem: the free variables and bounds of the study's design space,
maximise speed and minimise resolution (metrics.performance, the cycle model), under the same
constraints as the optimiser's NLP: a non-empty operating range, the paper's forward-reverse
phase pattern at omega_max and at the resolution speed, and the space's geometric rules
(size rule, motors on the base, motors clear, motor height, imbalance clearance).
NSGA-II runs with pymoo's default settings (population 100, SBX, PM) for --n-gen
generations from a fixed seed. Printed: the hypervolume of each front with the study's
reference point, the wall time of each, the ratios, and how many NSGA-II points the runner's
front dominates.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def constraints(d, space) -> list[float]:
    """Geometric rules of the design space as g <= 0 (relative), mirroring the NLP's."""
    c = space.constraints
    rho, H = d.rho, d.H
    g = []
    if c["size_rule"] in ("side", "both"):
        g.append(d.l / c["max_side"] - 1.0)
    if c["size_rule"] in ("area", "both"):
        g.append(d.area / c["max_area"] - 1.0)
    g.append((rho + 0.5 * c["motor_length"]) / (H / 3.0) - 1.0)
    g.append(1.0 - rho * math.sin(math.radians(120)) / c["motor_diameter"])
    g.append(1.0 - d.h_o / (0.5 * c["motor_diameter"] + c["base_clearance"]))
    g.append(1.0 - d.h_o / (d.r + c["ground_clearance"]))
    return g


N_G = 8  # 6 geometric rules at most, the operating range, the phase patterns


def evaluate(x, free, space, delta_omega, margin):
    """Objectives (-speed [m/s], log10 resolution [m]) and constraints (<= 0)."""
    from vibro_design.cycle import cycle
    from vibro_design.metrics import performance

    d = space.design(dict(zip(free, map(float, x), strict=True)))
    g = constraints(d, space)
    try:
        p = performance(d, "translation", delta_omega, margin)
        ok = math.isfinite(p.speed) and math.isfinite(p.resolution) and p.resolution > 0
    except Exception:  # the cycle model failed on this design: count it infeasible
        ok = False
    if ok:
        w = [p.range.omega_max, p.range.omega_onset + delta_omega]
        pat = cycle(d, np.array(w), "translation", check_limits=False).pattern
        bad_pattern = float(sum(pt != "forward-reverse" for pt in pat))
        g += [0.0, bad_pattern]
        f = [-p.speed, math.log10(p.resolution)]
    else:
        g += [1.0, 1.0]
        f = [0.0, 0.0]
    g += [0.0] * (N_G - len(g))
    return f, g


def nsga2(study, study_path, n_gen: int, seed: int):
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import ElementwiseProblem
    from pymoo.optimize import minimize

    from vibro_design.optimise import DesignSpace
    from vibro_design.study.runner import base_path, resolve_space

    bounds, fixed = resolve_space(study, study_path)
    base = base_path(study, study_path)
    space0 = DesignSpace.default() if base in ("default", "paper") else DesignSpace.from_toml(base)
    space = space0.replace(bounds=bounds, fixed=fixed)
    free = list(space.free)
    xl = np.array([space.bounds[k][0] for k in free])
    xu = np.array([space.bounds[k][1] for k in free])
    dw, margin = study.model.delta_omega, study.model.margin

    class Front(ElementwiseProblem):
        def __init__(self):
            super().__init__(n_var=len(free), n_obj=2, n_ieq_constr=N_G, xl=xl, xu=xu)

        def _evaluate(self, x, out, *args, **kwargs):
            out["F"], out["G"] = evaluate(x, free, space, dw, margin)

    t0 = time.perf_counter()
    c0 = time.process_time()
    res = minimize(Front(), NSGA2(), ("n_gen", n_gen), seed=seed, verbose=False)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    F = np.atleast_2d(res.F) if res.F is not None else np.zeros((0, 2))
    speed, resolution = -F[:, 0], 10.0 ** F[:, 1]
    return speed, resolution, wall, cpu, res.algorithm.evaluator.n_eval


def runner_front(study, study_path, executor: str, workers: int):
    import pandas as pd

    from vibro_design.study.executors import make_executor
    from vibro_design.study.runner import run

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        c0 = time.process_time()
        with make_executor(executor, workers) as ex:
            summary = run(study, study_path, Path(tmp), ex, force=True, plots=False)
        wall = time.perf_counter() - t0
        cpu = time.process_time() - c0  # this process only (serial executor: all of it)
        front = pd.read_csv(Path(tmp) / "front.csv")
    s, r = front["velocity_m_s"].to_numpy(), front["resolution_m"].to_numpy()
    return s, r, wall, cpu, summary


def dominated_by(s_front, r_front, s, r) -> np.ndarray:
    """True where (s, r) is weakly dominated by some point of the front."""
    return np.array(
        [bool(np.any((s_front >= a) & (r_front <= b))) for a, b in zip(s, r, strict=True)]
    )


def excess_over_front(s_front, r_front, s, r) -> float:
    """Largest relative speed excess of points (s, r) over the front's chord, interpolated
    linearly in log10 resolution between front points (points outside its range ignored)."""
    o = np.argsort(r_front)
    x, y = np.log10(r_front[o]), s_front[o]
    inside = (r >= r_front.min()) & (r <= r_front.max())
    if not inside.any():
        return -math.inf, None
    yi = np.interp(np.log10(r[inside]), x, y)
    ex = s[inside] / yi - 1.0
    k = int(np.argmax(ex))
    return float(ex[k]), int(np.flatnonzero(inside)[k])


def epsilon_solve(study, study_path, eps: float) -> float:
    """The runner's epsilon-constraint solve at one resolution, cold: the best speed [m/s]."""
    from vibro_design.study.runner import base_path, resolve_space, solve_point

    bounds, fixed = resolve_space(study, study_path)
    task = {
        "objective": "speed",
        "max_resolution": float(eps),
        "bounds": bounds,
        "fixed": fixed,
        "delta_omega": study.model.delta_omega,
        "margin": study.model.margin,
        "multistart": study.solver.multistart,
        "size_rule": study.solver.size_rule,
        "seed": study.study.seed,
        "base": base_path(study, study_path),
        "warm_start": None,
    }
    rec = solve_point(task)
    return rec["check"]["speed_m_s"] if rec.get("check", {}).get("ok") else math.nan


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study", nargs="?", default=str(ROOT / "studies" / "speed_vs_resolution.toml"))
    ap.add_argument("--n-gen", type=int, default=60, help="NSGA-II generations (population 100)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--executor", default="serial", choices=["serial", "processes"])
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)

    from vibro_design.study.front import hypervolume, nondominated
    from vibro_design.study.schema import load_study

    study = load_study(a.study)
    if study.sweep is not None:
        print("benchmarks/pareto.py: give a study without [sweep]", file=sys.stderr)
        return 2
    ref = study.front.reference
    scale = study.front.hypervolume

    s_run, r_run, t_run, c_run, summary = runner_front(study, a.study, a.executor, a.workers)
    s_ga, r_ga, t_ga, c_ga, n_eval = nsga2(study, a.study, a.n_gen, a.seed)
    keep = nondominated(s_ga, r_ga)
    s_ga, r_ga = s_ga[keep], r_ga[keep]
    hv_run = hypervolume(s_run, r_run, ref.speed, ref.resolution, scale)
    hv_ga = hypervolume(s_ga, r_ga, ref.speed, ref.resolution, scale)
    dom = dominated_by(s_run, r_run, s_ga, r_ga)

    unit = "decades*mm/s" if scale == "log" else "nm*mm/s"
    k = 1e3 if scale == "log" else 1e12
    print(
        f"study {study.study.name}: hypervolume reference speed {ref.speed * 1e3:g} mm/s, "
        f"resolution {ref.resolution * 1e9:g} nm, {scale} resolution axis"
    )
    print(
        f"{'method':<38}{'points':>7}{'HV [' + unit + ']':>24}{'wall [s]':>10}"
        f"{'CPU [s]':>9}{'solves/evals':>14}"
    )
    print(
        f"{'runner (epsilon-constraint, ' + a.executor + ')':<38}{len(s_run):>7}"
        f"{hv_run * k:>24.6g}{t_run:>10.1f}{c_run:>9.1f}{summary['evaluated_points']:>14}"
    )
    print(
        f"{'NSGA-II (pymoo defaults, seed ' + str(a.seed) + ')':<38}{len(s_ga):>7}"
        f"{hv_ga * k:>24.6g}{t_ga:>10.1f}{c_ga:>9.1f}{n_eval:>14}"
    )
    print(
        f"ratios: HV runner / NSGA-II = {hv_run / hv_ga if hv_ga else math.inf:.4f}; "
        f"wall time NSGA-II / runner = {t_ga / t_run:.2f}; CPU time NSGA-II / runner = "
        f"{c_ga / c_run:.2f}"
    )
    print(f"NSGA-II front points weakly dominated by the runner's front: {dom.sum()} / {len(dom)}")
    above, i_above = excess_over_front(s_run, r_run, s_ga, r_ga)
    print(
        f"largest speed of an NSGA-II point above the runner's front (log-linear between its "
        f"points): {above * 100:+.2f} % (negative: every NSGA-II point lies below it)"
    )
    if i_above is not None:
        s_eps = epsilon_solve(study, a.study, r_ga[i_above])
        print(
            f"  that point: {r_ga[i_above] * 1e9:.3f} nm, {s_ga[i_above] * 1e3:.4f} mm/s; the "
            f"runner's epsilon solve at its resolution: {s_eps * 1e3:.4f} mm/s "
            f"({(s_eps / s_ga[i_above] - 1) * 100:+.2f} %)"
        )
    print(
        f"speed range: runner {s_run.min() * 1e3:.4f}-{s_run.max() * 1e3:.4f} mm/s, NSGA-II "
        f"{s_ga.min() * 1e3:.4f}-{s_ga.max() * 1e3:.4f} mm/s"
    )
    print(
        f"resolution range: runner {r_run.min() * 1e9:.3f}-{r_run.max() * 1e9:.3f} nm, NSGA-II "
        f"{r_ga.min() * 1e9:.3f}-{r_ga.max() * 1e9:.3f} nm"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
