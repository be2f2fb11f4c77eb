"""Benchmark: the event-driven simulator against a plain solve_ivp with smoothed friction.

Run: ``python benchmarks/simulate.py [--duration 1.0]``

Both integrate the same planar model of the paper's design (three supports, reactions from
statics, Coulomb friction at each support) with the same force routine
(:class:`vibro_design.simulate.dynamics.PlatformModel`), so the comparison is about the
integration alone. The baseline is what a user would write by hand: one solve_ivp over the
whole run, friction -mu N_k tanh(|c_k| / v_eps) c_k / |c_k| (smooth, no events), with a
stiff solver (LSODA; the smoothing makes the problem stiff: time constant m v_eps / (mu N)).

Printed per method: wall time, simulated cycles per wall-clock second, the step error
against the cycle model (mean of the steady cycles, translation at 2250 rpm), and the creep
below the slip threshold (net drift over the run at 1900 rpm, where the true motion is 0).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from vibro_design.cycle import cycle
from vibro_design.design import paper_design
from vibro_design.simulate import segment, simulate
from vibro_design.simulate.dynamics import PlatformModel

RPM = math.pi / 30.0


def ours(d, w, duration, general=False):
    t0 = time.perf_counter()
    res = simulate(d, [segment(None, "translation", w, duration)], record=False, glide=not general)
    wall = time.perf_counter() - t0
    c = res.cycles
    return wall, len(c), c["step"].iloc[1:].mean(), math.hypot(*res.pose[:2])


def baseline(d, w, duration, v_eps, rtol=1e-8, method="LSODA"):
    from scipy.integrate import solve_ivp

    P = PlatformModel(d)
    s = np.array([-1.0, 0.0, 1.0])
    om = s * w
    mu, mass, inertia = P.mu, P.mass, P.inertia
    rc = P.rc

    def rhs(t, y):
        th = om * t
        F, Mz, N = P.drive(th, om)
        N = np.maximum(N, 0.0)
        c, sn = math.cos(y[2]), math.sin(y[2])
        rx = c * rc[:, 0] - sn * rc[:, 1]
        ry = sn * rc[:, 0] + c * rc[:, 1]
        cx = y[3] - y[5] * ry
        cy = y[4] + y[5] * rx
        sp = np.hypot(cx, cy)
        k = -mu * N * np.tanh(sp / v_eps) / np.maximum(sp, 1e-300)
        fx, fy = k * cx, k * cy
        return np.array(
            [
                y[3],
                y[4],
                y[5],
                (c * F[0] - sn * F[1] + fx.sum()) / mass,
                (sn * F[0] + c * F[1] + fy.sum()) / mass,
                (Mz + (rx * fy - ry * fx).sum()) / inertia,
            ]
        )

    T = 2 * math.pi / w
    n = int(math.floor(duration / T + 1e-9))
    t_eval = np.arange(n + 1) * T
    t0 = time.perf_counter()
    sol = solve_ivp(
        rhs,
        (0.0, duration),
        np.zeros(6),
        method=method,
        rtol=rtol,
        atol=[1e-15, 1e-15, 1e-13, 1e-12, 1e-12, 1e-10],
        t_eval=t_eval,
    )
    wall = time.perf_counter() - t0
    x = sol.y[0]
    steps = np.diff(x)
    return wall, n, steps[1:].mean(), math.hypot(sol.y[0, -1], sol.y[1, -1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1.0, help="simulated time [s]")
    args = ap.parse_args()
    d = paper_design()
    w = 2250 * RPM
    w_low = 1900 * RPM
    ref = cycle(d, w).step[0]
    T = args.duration
    ours(d, w, 0.05)  # warm-up: imports and caches outside the timings
    baseline(d, w, 0.06, 1e-3)
    rows = []
    wall, n, step, _ = ours(d, w, T)
    _, _, _, creep = ours(d, w_low, T)
    rows.append(("event-driven (glide, exact)", wall, n, step, creep))
    wall, n, step, _ = ours(d, w, T, general=True)
    _, _, _, creep = ours(d, w_low, T, general=True)
    rows.append(("event-driven (general 3-DOF slip)", wall, n, step, creep))
    for v_eps in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8):
        wall, n, step, _ = baseline(d, w, T, v_eps)
        _, _, _, creep = baseline(d, w_low, T, v_eps)
        rows.append((f"solve_ivp LSODA, tanh(v/{v_eps:g} m/s)", wall, n, step, creep))
    print(
        f"paper design, translation at 2250 rpm, {T:g} s simulated; cycle model step "
        f"{ref * 1e6:.6f} um"
    )
    print(
        f"{'method':40s} {'wall [s]':>9s} {'cycles/s':>9s} {'step [um]':>11s} "
        f"{'step error':>11s} {'creep @1900rpm':>15s}"
    )
    base_wall = rows[0][1]
    for name, wall, n, step, creep in rows:
        err = step / ref - 1.0
        print(
            f"{name:40s} {wall:9.3f} {n / wall:9.1f} {step * 1e6:11.6f} {err:11.2e} "
            f"{creep * 1e9:12.3g} nm"
        )
    print()
    for name, wall, _n, step, _creep in rows[2:]:
        print(
            f"speed ratio, {name} / event-driven (glide): {wall / base_wall:.1f}x slower, "
            f"{abs(step / ref - 1) / max(abs(rows[0][3] / ref - 1), 1e-16):.1e}x the error"
        )


if __name__ == "__main__":
    main()
