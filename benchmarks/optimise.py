"""Benchmark: `vibro-design optimise --objective speed` against a simulation-in-the-loop search.

The baseline is what a user would otherwise write: scipy differential evolution over the free
variables of the default design space, calling the numeric model (metrics.performance: the
operating range, then the event-driven cycle at omega_max) for every candidate, with the
geometric constraints enforced by projection.

Prints the whole-process time of the command (median of --repeat runs; target under 2 s), the
baseline's time and number of model evaluations, both objective values and the time ratio.

    python benchmarks/optimise.py [--repeat 3] [--popsize 6] [--maxiter 30]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import subprocess
import sys
import time


def cli_time(repeat: int) -> tuple[float, float, dict]:
    """Median wall and CPU (user + sys) time of the whole process, and its JSON output."""
    import resource

    times, cpus, out = [], [], None
    for _ in range(repeat):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-m", "vibro_design", "optimise", "--objective", "speed", "--json"],
            capture_output=True,
            text=True,
            check=True,
        )
        times.append(time.perf_counter() - t0)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
        out = json.loads(proc.stdout)
    return statistics.median(times), statistics.median(cpus), out


def projected(space, x):
    """A candidate design with the geometric constraints enforced by projection (clip l to
    the size rule, a into the window where the motors fit, h_o above its lower limits); None
    when the projection leaves the box. (A plain penalty rejects almost every random point:
    the window of a is narrow.)"""
    vals = dict(space.fixed)
    vals.update(zip(space.free, map(float, x)))
    c = space.constraints
    l_max = c["max_side"] if c["size_rule"] == "side" else math.sqrt(4 * c["max_area"] / 3**0.5)
    vals["l"] = min(vals["l"], l_max)
    H = math.sqrt(3) / 2 * vals["l"]
    a_lo = c["motor_diameter"] / (2 * H * math.sin(2 * math.pi / 3))
    a_hi = (H / 3 - c["motor_length"] / 2) / (2 * H)
    if a_lo > a_hi:
        return None
    vals["a"] = min(max(vals["a"], a_lo), a_hi)
    h_lo = max(vals["r"] + c["ground_clearance"], c["motor_diameter"] / 2 + c["base_clearance"])
    vals["h_o"] = max(vals["h_o"], h_lo)
    if vals["h_o"] > space.bounds.get("h_o", (0, math.inf))[1]:
        return None
    return space.design({k: vals[k] for k in ("r", "m", "M", "l", "h_o", "a", "mu")})


def baseline(popsize: int, maxiter: int, seed: int = 0):
    """Differential evolution calling the numeric model; returns (speed, time, evaluations)."""
    from scipy.optimize import differential_evolution

    from vibro_design.metrics import performance
    from vibro_design.optimise import DesignSpace

    space = DesignSpace.default()
    names = space.free
    n_eval = [0]

    def f(x):
        n_eval[0] += 1
        d = projected(space, x)
        if d is None:
            return 0.0
        p = performance(d)
        return -p.speed * 1e3 if math.isfinite(p.speed) else 0.0

    t0 = time.perf_counter()
    res = differential_evolution(
        f,
        [space.bounds[k] for k in names],
        seed=seed,
        popsize=popsize,
        maxiter=maxiter,
        polish=False,
        tol=1e-8,
    )
    return -res.fun * 1e-3, time.perf_counter() - t0, n_eval[0]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--popsize", type=int, default=6)
    ap.add_argument("--maxiter", type=int, default=30)
    args = ap.parse_args(argv)

    t_cli, cpu_cli, out = cli_time(args.repeat)
    v_nlp = out["velocity_m_s"]
    print(
        f"vibro-design optimise --objective speed: {t_cli:.3f} s wall, {cpu_cli:.3f} s CPU, "
        f"whole process (median of {args.repeat}; target < 2 s); in-process "
        f"{out['solve_time_s']:.3f} s; status {out['status']}"
    )
    print(f"  NLP optimum: {v_nlp * 1e3:.5f} mm/s at {out['omega_rpm']:.1f} rpm")
    v_de, t_de, n = baseline(args.popsize, args.maxiter)
    print(
        f"differential evolution over metrics.performance (popsize {args.popsize}, "
        f"maxiter {args.maxiter}): {t_de:.2f} s, {n} model evaluations "
        f"({t_de / n * 1e3:.1f} ms each)"
    )
    print(f"  DE best: {v_de * 1e3:.5f} mm/s ({100 * (v_de / v_nlp - 1):+.2f} % vs the NLP)")
    print(f"time ratio (DE / NLP whole process, wall): {t_de / t_cli:.1f}x")


if __name__ == "__main__":
    main()
