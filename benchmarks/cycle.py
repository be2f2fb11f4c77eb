"""Throughput of the cycle model: (design, omega) evaluations and performance per second.

    python benchmarks/cycle.py [--designs 2000] [--speeds 50] [--json]

Random designs from the default design space (seeded). Printed per figure: the project's
batched figure, the baseline measured in the same run (the same model called one design at
a time, as a script looping over designs would), their ratio, and the target of the
performance issue (3e5 cycle evaluations/s batched across designs and speeds; 5,000
designs/s for ``performance``).
"""

from __future__ import annotations

import argparse
import json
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


def rows(n_designs: int = 2000, n_speeds: int = 50) -> list[dict]:
    """The two rows of the performance issue, measured now: each a dict with ``figure``,
    ``project`` (batched), ``baseline`` (one design per call), ``ratio``, ``target``,
    ``unit`` and ``met``."""
    from vibro_design.cycle import cycle
    from vibro_design.design import Params
    from vibro_design.limits import omega_onset, omega_tip
    from vibro_design.metrics import performance

    ds = designs(n_designs)
    p = Params.of(ds)
    lo, hi = np.asarray(omega_onset(p)), np.asarray(omega_tip(p).omega)
    frac = np.linspace(0.0, 1.0, n_speeds)[:, None]
    w = lo + (hi - lo) * (0.02 + 0.96 * frac)  # (speeds, designs) inside the range
    t_batch = best_of(lambda: cycle(p, w, check_limits=False))
    k = min(50, n_designs)
    t_loop = best_of(lambda: [cycle(d, w[:, j], check_limits=False) for j, d in
                              enumerate(ds[:k])], repeat=1)  # fmt: skip
    rate_b, rate_l = w.size / t_batch, k * n_speeds / t_loop
    t_perf = best_of(lambda: performance(p))
    t_perf1 = best_of(lambda: [performance(d) for d in ds[:k]], repeat=1)
    rate_p, rate_p1 = n_designs / t_perf, k / t_perf1
    # the batch and the per-design calls are the same model: they must agree
    one, batch = performance(ds[0]), performance(p)
    assert abs(float(batch.speed[0]) - one.speed) <= 1e-12 * abs(one.speed)
    return [
        {"figure": f"cycle model, (design, omega) evaluations/s ({n_designs} designs x "
         f"{n_speeds} speeds in one call vs one design per call)", "project": rate_b,
         "baseline": rate_l, "ratio": rate_b / rate_l, "target": 3e5, "unit": "1/s",
         "met": rate_b >= 3e5},
        {"figure": f"performance, designs/s ({n_designs} in one call vs one per call)",
         "project": rate_p, "baseline": rate_p1, "ratio": rate_p / rate_p1, "target": 5000.0,
         "unit": "1/s", "met": rate_p >= 5000},
    ]  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=2000)
    ap.add_argument("--speeds", type=int, default=50)
    ap.add_argument("--json", action="store_true", help="the rows as JSON on stdout")
    args = ap.parse_args()
    out = rows(args.designs, args.speeds)
    if args.json:
        print(json.dumps(out, indent=1))
        return
    print(f"{'figure':44s} {'project':>12s} {'baseline':>12s} {'ratio':>8s} {'target':>10s}")
    for r, name in zip(out, ("cycle evaluations/s", "performance designs/s"), strict=True):
        print(f"{name:44s} {r['project']:12.4g} {r['baseline']:12.4g} {r['ratio']:8.1f} "
              f"{'>= ' + format(r['target'], 'g'):>10s}")  # fmt: skip


if __name__ == "__main__":
    main()
