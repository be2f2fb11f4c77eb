"""Every row of the performance issue's table in one run.

    python benchmarks/performance.py [--quick] [--json]

Each row: the project's figure, the baseline measured in the same run, the ratio, the target
and whether it is met. The rows come from the benchmarks that own them, run here in turn:

- ``cycle.py``: the cycle model's (design, omega) evaluations/s and ``performance``'s
  designs/s, batched across designs, against one design per call;
- ``optimise.py``: ``optimise --objective speed`` against the numpy + casadi import floor,
  and the cheapest differential evolution reaching the NLP's objective over the space suite
  (``--quick``: its first three spaces, one run and one DE seed each);
- ``simulate.py``: the simulator's marginal cycles per second against ``solve_ivp`` LSODA on
  the 1-DOF translation (the closed-form path and the general 3-DOF path);
- ``pareto.py``: the default study's whole process, NSGA-II's time to the runner's
  hypervolume, the study workers' speed-up.

The machine is usually shared: the figures are medians, the ratios measured in this run.
A benchmark that fails is reported as such (its last line of stderr), and the others still
run; the exit status is 1 then.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))


def _script(name: str, *args: str) -> list[dict]:
    """The rows a benchmark script prints with ``--json``."""
    proc = subprocess.run(
        [sys.executable, str(HERE / name), "--json", *args], capture_output=True, text=True
    )
    if proc.returncode != 0:
        last = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"{name} failed (exit {proc.returncode}): {last}")
    return json.loads(proc.stdout)


def _cycle(quick: bool) -> list[dict]:
    import cycle

    return cycle.rows(500 if quick else 2000, 50)


def _optimise(quick: bool) -> list[dict]:
    import optimise

    if quick:
        return optimise.rows(quick=True, repeat=1, seeds=1, echo=lambda *a: None)
    return optimise.rows(quick=False, repeat=3, seeds=3, echo=lambda *a: None)


def _simulate(quick: bool) -> list[dict]:
    return _script("simulate.py", "--repeat", "1" if quick else "3")


def _pareto(quick: bool) -> list[dict]:
    return _script("pareto.py", "--repeat", "1" if quick else "3")


SOURCES = [
    ("cycle model", _cycle),
    ("optimiser", _optimise),
    ("simulator", _simulate),
    ("studies", _pareto),
]


def _num(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return f"{v:.3g}" if abs(v) >= 1e4 else f"{v:.4g}"


def target_of(r: dict) -> str:
    """What a row's target bounds: ``"ratio"`` or ``"project"`` (the row's ``target_of``,
    else the ratio where the row's unit is ``x``)."""
    return r.get("target_of") or ("ratio" if r.get("unit") == "x" else "project")


def table(results: list[tuple[str, list[dict] | str]]) -> str:
    """The rows as a Markdown table (the README's form)."""
    lines = ["| area | figure | project | baseline | ratio | target | met |",
             "| --- | --- | --- | --- | --- | --- | --- |"]  # fmt: skip
    for area, rows in results:
        if isinstance(rows, str):
            lines.append(f"| {area} | not measured: {rows} | | | | | no |")
            continue
        for r in rows:
            unit = "" if r.get("unit") in (None, "x") else f" {r['unit']}"
            proj, base = _num(r.get("project")), _num(r.get("baseline"))
            proj += unit if proj != "—" else ""
            base += unit if base != "—" else ""
            ratio = _num(r.get("ratio")) + ("x" if r.get("ratio") is not None else "")
            tunit = "x" if target_of(r) == "ratio" else unit
            target = f"{r.get('comparison', '>=')} {r['target']:g}{tunit}"
            met = "yes" if r["met"] else "**no**"
            lines.append(f"| {area} | {r['figure']} | {proj} | {base} | {ratio} | {target} | "
                         f"{met} |")  # fmt: skip
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller samples, one repeat")
    ap.add_argument("--json", action="store_true", help="the rows as JSON on stdout")
    args = ap.parse_args(argv)
    from user_state import prepare

    prepare()  # compiled, and the benchmarks it starts share this run's NLP cache
    results, failed = [], False
    t0 = time.perf_counter()
    for area, f in SOURCES:
        print(f"measuring: {area} ...", file=sys.stderr, flush=True)
        try:
            results.append((area, f(args.quick)))
        except Exception as exc:  # noqa: BLE001 (one benchmark's failure is a row, not the end)
            results.append((area, str(exc).replace("\n", " ")))
            failed = True
    if args.json:
        print(json.dumps({a: r for a, r in results}, indent=1))
    else:
        print(table(results))
        print(f"\n({time.perf_counter() - t0:.0f} s; python benchmarks/performance.py"
              f"{' --quick' if args.quick else ''})")  # fmt: skip
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
