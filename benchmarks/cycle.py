"""Throughput of the cycle model: (design, omega) evaluations and performance per second.

    python benchmarks/cycle.py [--designs 2000] [--speeds 50]

Random designs from the default design space (seeded). Printed per figure: the project's
batched figure, the baseline measured in the same run (the same model called one design at
a time, as a script looping over designs would), their ratio, and the target of the
performance issue (3e5 cycle evaluations/s batched across designs and speeds; 5,000
designs/s for ``performance``).
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def designs(n: int, seed: int = 1):
    from vibro_design.optimise import DesignSpace

    space = DesignSpace.default()
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        vals = {}
        for k, (lo, hi) in space.bounds.items():
            u = rng.uniform()
            vals[k] = lo + u * (hi - lo) if k == "a" else lo * (hi / lo) ** u
        out.append(space.design(vals))
    return out


def best_of(f, repeat: int = 3) -> float:
    t = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        t.append(time.perf_counter() - t0)
    return min(t)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=2000)
    ap.add_argument("--speeds", type=int, default=50)
    args = ap.parse_args()

    from vibro_design.cycle import cycle
    from vibro_design.design import Params
    from vibro_design.limits import omega_onset, omega_tip
    from vibro_design.metrics import performance

    ds = designs(args.designs)
    p = Params.of(ds)
    lo, hi = np.asarray(omega_onset(p)), np.asarray(omega_tip(p).omega)
    frac = np.linspace(0.0, 1.0, args.speeds)[:, None]
    w = lo + (hi - lo) * (0.02 + 0.96 * frac)  # (speeds, designs) inside the range
    n_eval = w.size
    t_batch = best_of(lambda: cycle(p, w, check_limits=False))
    k = min(50, args.designs)
    t_loop = best_of(lambda: [cycle(d, w[:, j], check_limits=False) for j, d in
                              enumerate(ds[:k])], repeat=1)  # fmt: skip
    rate_b, rate_l = n_eval / t_batch, k * args.speeds / t_loop
    print(f"cycle model: {n_eval} (design, omega) evaluations")
    print(f"{'figure':44s} {'project':>12s} {'baseline':>12s} {'ratio':>8s} {'target':>10s}")
    print(f"{'cycle evaluations/s (batched vs per design)':44s} {rate_b:12.3g} {rate_l:12.3g} "
          f"{rate_b / rate_l:8.1f} {'>= 3e5':>10s}")  # fmt: skip
    t_perf = best_of(lambda: performance(p))
    t_perf1 = best_of(lambda: [performance(d) for d in ds[:k]], repeat=1)
    rate_p, rate_p1 = args.designs / t_perf, k / t_perf1
    print(f"{'performance designs/s (batched vs per design)':44s} {rate_p:12.4g} {rate_p1:12.4g} "
          f"{rate_p / rate_p1:8.1f} {'>= 5000':>10s}")  # fmt: skip
    # the batch and the per-design calls are the same model: they must agree
    one = performance(ds[0])
    batch = performance(p)
    assert abs(float(batch.speed[0]) - one.speed) <= 1e-12 * abs(one.speed)


if __name__ == "__main__":
    main()
