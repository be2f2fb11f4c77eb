"""Benchmark: the simulator's cycles per second of wall time against what a user writes.

Run: ``python benchmarks/simulate.py [--repeat 3] [--full] [--json]``

Issue 14's row. The paper preset translating at 2300 rpm; *marginal* cycles per second of
wall time (the cycles of a long run minus those of a short one, over the difference of
their wall times: start-up and imports do not count), medians over ``--repeat`` runs, all
measured in this run:

- the simulator (:func:`vibro_design.simulate.simulate`, ``record=False``): a 45 s run
  minus a 5 s run. Pure commands of ideal motors run in closed form (the kernel's phase
  integrals, :mod:`vibro_design.simulate.closedform`);
- the simulator's event-driven glide (``closed_form=False, repeat=False``: DOP853 on the
  glide's 1-DOF equation, every glide; what the closed form replaced), 10 s minus 2 s;
- the general 3-DOF path (``glide=False``: CVODES on the full equations; its start from
  rest and its reversal stepped over) as it runs by default, a stretch of motion from rest
  that repeats one integrated before re-used (:mod:`vibro_design.simulate.repeat`), 45 s
  minus 5 s;
- the same with every stretch integrated (``repeat=False``), 4 s minus 1 s; also its CVODES
  steps per cycle and the step-overs taken (untimed);
- the baseline a user would write: ``solve_ivp`` LSODA on the 1-DOF translation (the
  reduced model's coefficients, :func:`vibro_design.reduced.reduce`) with the friction
  smoothed by tanh(v / v_eps), v_eps = 3e-8 m/s, rtol 1e-6, atol 1e-9, 20 cycles per call
  (a restart every 20 cycles, as a user samples the steps), 400 cycles minus 40.

Each row gives the mean step of its steady cycles against the cycle model
(:func:`vibro_design.cycle.cycle`). Targets: the simulator >= 10x the baseline at its
exactness, the general path >= 1x (both of its rows). ``--full`` adds the old table: the
baseline's error and its creep below the slip threshold (1900 rpm, where the true motion is
none) for v_eps from 1e-5 to 1e-8 m/s. ``--json`` prints only issue 14's rows (the closed
form and the general path's two) as a JSON list: figure, project, baseline, ratio, target
(of the ratio: ``target_of``), unit, met (the ratio reaches the target and the error is
<= 1e-6), error (|mean step / cycle model - 1|). The machine is shared: quote medians and
ratios.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time

import numpy as np

from vibro_design.cycle import cycle
from vibro_design.design import paper_design
from vibro_design.reduced import reduce
from vibro_design.simulate import segment, simulate

RPM = math.pi / 30.0


def ours(d, w, duration, **kw):
    """(wall [s], cycles, mean steady step [m], |final position| [m])."""
    t0 = time.perf_counter()
    res = simulate(d, [segment(None, "translation", w, duration)], record=False, **kw)
    wall = time.perf_counter() - t0
    c = res.cycles
    return wall, len(c), float(c["step"].iloc[1:].mean()), math.hypot(*res.pose[:2])


def baseline(d, w, n_cycles, v_eps=3e-8, rtol=1e-6, atol=1e-9, per_call=20):
    """The 1-DOF translation with tanh friction, solve_ivp LSODA, ``per_call`` cycles per
    call. A user's model, written out here on purpose (it is the comparison)."""
    from scipy.integrate import solve_ivp

    red = reduce(d, "translation", 0)
    A = red.kA * red.mr * w * w
    muB = red.mu * red.nB * red.mr * w * w
    muW = red.mu * red.W
    mass = red.mass

    def rhs(t, y):
        th = w * t
        return [
            y[1],
            (A * math.sin(th) - (muW + muB * math.cos(th)) * math.tanh(y[1] / v_eps)) / mass,
        ]

    T = 2 * math.pi / w
    t0 = time.perf_counter()
    y, t, xs, done = [0.0, 0.0], 0.0, [0.0], 0
    while done < n_cycles:
        n = min(per_call, n_cycles - done)
        sol = solve_ivp(
            rhs, (t, t + n * T), y, method="LSODA", rtol=rtol, atol=atol,
            t_eval=t + np.arange(1, n + 1) * T,
        )  # fmt: skip
        xs += list(sol.y[0])
        y, t, done = list(sol.y[:, -1]), t + n * T, done + n
    wall = time.perf_counter() - t0
    steps = np.diff(xs)
    return wall, n_cycles, float(steps[1:].mean()), abs(xs[-1])


def general_steps(d, w, duration=1.0):
    """CVODES steps per cycle of the general path and its step-overs taken / declined (an
    untimed run: the count wraps each integration window)."""
    from vibro_design.simulate import slipode

    made, steps = [], [0]
    init, grid = slipode.CvodesSlip.__init__, slipode.CvodesSlip.grid

    def init2(self, *a, **k):
        init(self, *a, **k)
        made.append(self)

    def grid2(self, *a):
        out = grid(self, *a)
        steps[0] += int(self._grid_buf.stats()["nsteps"])
        return out

    slipode.CvodesSlip.__init__, slipode.CvodesSlip.grid = init2, grid2
    try:
        segs = [segment(None, "translation", w, duration)]
        res = simulate(d, segs, record=False, glide=False, repeat=False)
    finally:
        slipode.CvodesSlip.__init__, slipode.CvodesSlip.grid = init, grid
    over = getattr(made[-1], "_over", None)
    taken = (over.taken, over.declined) if over is not None else (0, 0)
    return steps[0] / len(res.cycles), taken


def marginal(fn, short, long, repeat):
    """Median marginal cycles per second and the long run's step."""
    rates, step = [], None
    for _ in range(repeat):
        w0, n0, _, _ = fn(short)
        w1, n1, step, _ = fn(long)
        rates.append((n1 - n0) / max(w1 - w0, 1e-9))
    return statistics.median(rates), step


def measure(repeat: int):
    """The rows (name, cycles/s, mean steady step [m]) and the cycle model's step [m]."""
    d = paper_design()
    w = 2300 * RPM
    ref = float(cycle(d, w).step[0])
    ours(d, w, 0.2)  # warm-up: imports and caches outside the timings
    ours(d, w, 0.1, glide=False)
    ours(d, w, 0.1, glide=False, repeat=False)
    baseline(d, w, 4)
    rows = []
    r, s = marginal(lambda T: ours(d, w, T), 5.0, 45.0, repeat)
    rows.append(("simulator (closed form, glide path)", r, s))
    r, s = marginal(lambda T: ours(d, w, T, closed_form=False, repeat=False), 2.0, 10.0, repeat)
    rows.append(("simulator, event-driven glide (DOP853)", r, s))
    r, s = marginal(lambda T: ours(d, w, T, glide=False), 5.0, 45.0, repeat)
    rows.append(("simulator, general 3-DOF path (glide=False)", r, s))
    r, s = marginal(lambda T: ours(d, w, T, glide=False, repeat=False), 1.0, 4.0, repeat)
    rows.append(("general path, every stretch integrated", r, s))
    r, s = marginal(lambda n: baseline(d, w, n), 40, 400, repeat)
    rows.append(("baseline: solve_ivp LSODA 1-DOF tanh 3e-8", r, s))
    return rows, ref


def json_rows(rows, ref):
    """Issue 14's simulator rows as dicts (the aggregator's format)."""
    base = rows[-1][1]
    out = []
    for (name, rate, step), target in ((rows[0], 10.0), (rows[2], 1.0), (rows[3], 1.0)):
        error = abs(step / ref - 1.0)
        out.append(
            {
                "figure": name,
                "project": rate,
                "baseline": base,
                "ratio": rate / base,
                "target": target,
                "target_of": "ratio",  # the target bounds the ratio, not the cycles/s
                "unit": "cycles/s",
                "met": bool(rate / base >= target and error <= 1e-6),
                "error": error,
            }
        )
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs per figure (median)")
    ap.add_argument("--full", action="store_true", help="also the v_eps table and the creep")
    ap.add_argument("--json", action="store_true", help="print the two issue rows as JSON only")
    args = ap.parse_args()
    rows, ref = measure(max(1, args.repeat))
    if args.json:
        print(json.dumps(json_rows(rows, ref), indent=1))
        return
    d = paper_design()
    w = 2300 * RPM
    base = rows[-1][1]
    print(
        f"paper preset, translation at 2300 rpm; cycle model step {ref * 1e6:.9f} µm; "
        "marginal cycles per second of wall time (medians)"
    )
    print(f"{'method':44s} {'cycles/s':>10s} {'step error':>11s} {'vs baseline':>12s}")
    for name, rate, step in rows:
        print(f"{name:44s} {rate:10.0f} {step / ref - 1:11.1e} {rate / base:11.2f}x")
    print()
    print(f"{'figure':44s} {'project':>10s} {'baseline':>10s} {'ratio':>8s} {'target':>8s}")
    for row in json_rows(rows, ref):
        print(
            f"{row['figure']:44s} {row['project']:10.0f} {row['baseline']:10.0f} "
            f"{row['ratio']:7.2f}x {row['target']:7.0f}x"
        )
    n, (taken, declined) = general_steps(d, w)
    print(
        f"\ngeneral path: {n:.0f} CVODES steps per cycle; step-overs taken {taken}, "
        f"declined {declined} (1 s)"
    )
    if args.full:
        w_low = 1900 * RPM
        print("\nbaseline's error and creep (1 s simulated; creep at 1900 rpm, true: 0)")
        for v_eps in (1e-5, 1e-6, 1e-7, 1e-8, 3e-8):
            _, n, step, _ = baseline(d, w, 38, v_eps=v_eps)
            _, _, _, creep = baseline(d, w_low, 32, v_eps=v_eps)
            print(
                f"  v_eps {v_eps:7.0e} m/s: step error {step / ref - 1:9.1e}, "
                f"creep {creep * 1e9:.3g} nm"
            )
        _, _, _, creep = ours(d, w_low, 1.0)
        print(f"  simulator: creep {creep * 1e9:.3g} nm")


if __name__ == "__main__":
    main()
