"""Benchmark: the resolution objective's NLP with its cycle near the onset in variables
relative to it (``Spec.near_onset``, ``families.cycle``) against the same NLP in absolute
angles (beta, t2), from the same cold starts.

Five spaces (the default one, Table 2's mu and M fixed, mu from 0.1, r up to 4 mm, h_o
fixed), ``--starts`` starts each (seed 1, no tie-break, in-process). It prints, for each
formulation, the IPOPT iterations of every run (starts and branch walks) added up, the runs
that ended ``Solve_Succeeded``, IPOPT's own time, and the worst relative difference of the
two formulations' optima (both are confirmed by the cycle model).

    python benchmarks/near_onset.py [--starts 12]
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from user_state import prepare  # noqa: E402


def spaces() -> dict:
    from vibro_design.optimise import DesignSpace

    d = DesignSpace.default()
    b = dict(d.bounds)
    return {
        "default": d,
        "mu 0.5, M 30 g": d.replace(fixed={"mu": 0.5, "M": 0.03}),
        "mu 0.1-0.8": d.replace(bounds={**b, "mu": (0.1, 0.8)}),
        "r 1-4 mm": d.replace(bounds={**b, "r": (0.001, 0.004)}),
        "h_o 4 mm": d.replace(fixed={"h_o": 0.004}),
    }


@contextlib.contextmanager
def counted(absolute: bool):
    """Every IPOPT run's (iterations, status) while inside, the NLP in absolute angles when
    ``absolute`` (``Settings.spec`` with ``near_onset=False``)."""
    from vibro_design.optimise import solve

    runs, run, spec = [], solve.run, solve.Settings.spec

    def counting(*a, **k):
        r = run(*a, **k)
        runs.append((r.iterations, r.status))
        return r

    solve.run = counting
    if absolute:
        solve.Settings.spec = lambda st, free: dataclasses.replace(spec(st, free), near_onset=False)
    try:
        yield runs
    finally:
        solve.run, solve.Settings.spec = run, spec


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts", type=int, default=12, help="cold starts per space")
    args = ap.parse_args(argv)
    prepare()
    from vibro_design.optimise import optimise

    best = {}
    print(f"resolution objective, {args.starts} cold starts on each of {len(spaces())} spaces")
    for label, absolute in (("absolute angles", True), ("near the onset", False)):
        ipopt_s = 0.0
        with counted(absolute) as runs:
            for name, space in spaces().items():
                r = optimise(space, "resolution", multistart=args.starts, seed=1,
                             lexicographic=False, round_design=False)  # fmt: skip
                ipopt_s += r.stats["ipopt_time_s"]
                best.setdefault(name, []).append(r.objective_value if r.optimal else None)
        ok = sum(s == "Solve_Succeeded" for _, s in runs)
        its = sum(i for i, _ in runs)
        print(f"  {label:<16} {its:>6} IPOPT iterations in {len(runs)} runs, {ok} "
              f"Solve_Succeeded, IPOPT {ipopt_s:.2f} s")  # fmt: skip
    worst = max(
        abs(a - b) / abs(b) if a is not None and b is not None else float("inf")
        for a, b in best.values()
    )
    print(f"  worst relative difference of the two optima: {worst:.1e}")


if __name__ == "__main__":
    main()
