"""Benchmark: `vibro-design optimise` against differential evolution over the cycle model.

The baseline is what a user would otherwise write: scipy's differential evolution (with its
polish, several seeds) over the free variables, calling the cycle model for every candidate
(``metrics.performance``, one design per call as scipy calls it; DE's best also comes from
long runs with the whole population in one call, popsize 15, 100 generations), the
geometric rules enforced by projection (l clipped to the size rule, a into the window where
the motors fit, h_o raised to its lower limits) and the limits on the other metrics by a
penalty. It searches the numeric model directly, so it also checks that the NLP's search
covers every slip pattern the model knows.

For each space of the suite it prints the NLP's objective (the command's result, confirmed
by the cycle model), DE's best over every run, the relative gap, the command's whole-process
time, and the cheapest DE budget (popsize x generations, median of the seeds) that reaches
the NLP's objective within 0.1 %, with its time and the time ratio. Then issue 14's row:
`optimise --objective speed` whole process against the `python -c "import numpy, casadi"`
floor (measured in the same run) and the median DE ratio over the suite, with the targets.

Then issue 12's rows (``--robust-only``): the multi-mode and robust commands against DE over
the same worst-case objective (target: within 0.5 %, under 3 s whole process), and `check`
with 1,000 samples (target: under 5 s).

    python benchmarks/optimise.py [--repeat 3] [--seeds 3] [--quick] [--robust-only] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from de_baseline import de_run, gap  # noqa: E402
from user_state import empty_cache_env, prepare  # noqa: E402

#: the suite: label, command-line arguments of `vibro-design optimise`
SUITE = [
    ("default space, speed", []),
    ("m freed 0.5-2 g", ["--bound", "m=0.5g:2g"]),
    ("mu 0.1-0.8 (continuous sliding)", ["--bound", "mu=0.1:0.8"]),
    ("mu 0.5, M 30 g (interior r)", ["--set", "mu=0.5", "--set", "M=30g"]),
    ("rotation, default space", ["--mode", "rotation"]),
    ("rotation, mu 0.1-0.8", ["--mode", "rotation", "--bound", "mu=0.1:0.8"]),
    ("resolution, default space", ["--objective", "resolution"]),
    ("step, default space", ["--objective", "step"]),
    ("speed, resolution <= 0.1 um", ["--max-resolution", "0.1um"]),
    ("resolution, speed >= 1 mm/s", ["--objective", "resolution", "--min-speed", "1mm/s"]),
    ("slow motor 1300 rpm, m 1.2 g", ["--set", "omega_motor_max=1300rpm", "--set", "m=1.2g"]),
    ("rigid mass model, mu 0.2-0.8", ["--set", "mass_model=rigid", "--bound", "mu=0.2:0.8"]),
    ("rotation, resolution", ["--mode", "rotation", "--objective", "resolution"]),
    ("5 cm^2 base, 6 mm motor (area rule)", ["--space", "AREA_SPACE"]),
]

#: issue 12: multi-mode and robust design (DE over the same worst-case objective, computed
#: independently over the corners of the box: tests/de_baseline.robust_metrics)
ROBUST_SUITE = [
    ("require rotation", ["--require", "rotation"]),
    ("rotation, require translation", ["--mode", "rotation", "--require", "translation"]),
    ("robust: mu +-20 %, speed +-2 %", ["--uncertain", "mu=20%", "--speed-error", "2%"]),
    ("robust, margin 0", ["--uncertain", "mu=20%", "--speed-error", "2%", "--margin", "0"]),
    ("robust + rotation, margin 0", ["--require", "rotation", "--uncertain", "mu=20%",
                                     "--speed-error", "2%", "--margin", "0"]),
    ("robust, speed +-30 rpm", ["--uncertain", "mu=20%", "--speed-error", "30rpm"]),
    ("robust, five tolerances", ["--uncertain", "mu=20%", "--uncertain", "M=2g", "--uncertain",
                                 "r=2%", "--uncertain", "m=2%", "--uncertain", "h_o=5%",
                                 "--speed-error", "2%"]),
]  # fmt: skip
ROBUST_GAP = 5e-3  #: the issue's target: the robust optimum within 0.5 % of DE's best

#: a space with the area rule and a smaller motor (l, a, mu free; the others fixed)
AREA_SPACE = """
[bounds]
l = ["3cm", "6cm"]
a = [0.0, 0.16666666666666666]
mu = [0.3, 0.8]
[fixed]
r = "3mm"
m = "1g"
M = "30g"
h_o = "4mm"
[constraints]
size_rule = "area"
motor_length = "6mm"
motor_diameter = "3mm"
"""

#: DE budgets, cheapest first: (popsize, generations)
LADDER = [
    (3, 2),
    (4, 3),
    (5, 5),
    (5, 10),
    (6, 10),
    (8, 15),
    (10, 20),
    (10, 40),
    (15, 60),
    (15, 100),
]
REACH_RTOL = 1e-3  #: "reaches the NLP's objective": within 0.1 %


def _problem(args: list[str]):
    """(space, settings) of a command line, parsed by the command's own helpers."""
    from vibro_design.cli.optimise_cmd import _limits, _space
    from vibro_design.optimise.solve import Settings
    from vibro_design.settings import MARGIN

    def opt(name, default=None):
        return args[args.index(name) + 1] if name in args else default

    sets = [args[i + 1] for i, a in enumerate(args) if a == "--set"]
    bounds = [args[i + 1] for i, a in enumerate(args) if a == "--bound"]
    space, _ = _space(opt("--space"), None, sets, bounds)
    mode = opt("--mode", "translation")
    lim = _limits(mode, opt("--min-speed"), opt("--max-resolution"), opt("--min-step"))
    unc = None
    if "--uncertain" in args or "--speed-error" in args:
        from vibro_design.robust import Uncertainty

        tols = [args[i + 1] for i, a in enumerate(args) if a == "--uncertain"]
        unc = Uncertainty.parse(tols, opt("--speed-error"))
    st = Settings(
        objective=opt("--objective", "speed"),
        min_speed=lim[0],
        max_resolution=lim[1],
        min_step=lim[2],
        size_rule=space.constraints["size_rule"],
        mode=mode,
        margin=float(opt("--margin", MARGIN)),
        require=tuple(args[i + 1] for i, a in enumerate(args) if a == "--require"),
        uncertainty=unc,
    )
    return space, st


# ------------------------------------------------------------------------- the command
def cli(args: list[str], repeat: int) -> tuple[float, float, dict]:
    """Median whole-process wall time of `vibro-design optimise ARGS --json`, the median of
    its in-process time (``solve_time_s``) and its output."""
    times, inner, out = [], [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-m", "vibro_design", "optimise", *args, "--json"],
            capture_output=True,
            text=True,
        )
        times.append(time.perf_counter() - t0)
        out = json.loads(proc.stdout) if proc.stdout.strip() else {}
        out["exit"] = proc.returncode
        inner.append(float(out.get("solve_time_s") or math.nan))
    return statistics.median(times), statistics.median(inner), out


def _wall(cmd: list[str], env=None) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, env=env)
    return time.perf_counter() - t0


def floor_ratios(repeat: int) -> dict:
    """`optimise --objective speed --json` against `python -c "import numpy, casadi"`, run
    in turn (A E B A E B ...): A with the run's NLP cache (filled by the warm-up), E with an
    empty one each time (a first run after an install or an edit: every graph built and
    stored). Returns, for "cache" and "empty": (median of the command, median of the
    floor, median of the pairwise ratios against the floor run beside it), and "A/E", the
    median of the pairwise ratios of the two."""
    a_cmd = [sys.executable, "-m", "vibro_design", "optimise", "--objective", "speed", "--json"]
    b_cmd = [sys.executable, "-c", "import numpy, casadi"]
    _wall(a_cmd), _wall(b_cmd)  # warm-up
    runs = [(_wall(a_cmd), _wall(a_cmd, empty_cache_env()), _wall(b_cmd)) for _ in range(repeat)]
    a, e, b = zip(*runs)
    med = statistics.median
    return {
        "cache": (med(a), med(b), med(x / z for x, _, z in runs)),
        "empty": (med(e), med(b), med(y / z for _, y, z in runs)),
        "A/E": med(x / y for x, y, _ in runs),
    }


def cheapest(space, st, nlp: float, seeds: int, ladder) -> tuple:
    """The cheapest DE budget whose median over the seeds reaches the NLP's objective within
    REACH_RTOL: (budget, median time, values of every run)."""
    runs = []
    for pop, gens in ladder:
        got = [de_run(space, st, pop, gens, seed) for seed in range(seeds)]
        runs += [v for v, _, _ in got]
        vals = [v if math.isfinite(v) else (math.inf if st.objective == "resolution" else 0.0)
                for v, _, _ in got]  # fmt: skip
        med = statistics.median(vals)
        if math.isfinite(med) and med > 0 and gap(nlp, med, st.objective) >= -REACH_RTOL:
            return (pop, gens), statistics.median(t for _, t, _ in got), runs
    return None, statistics.median(t for _, t, _ in got), runs


def warm_starts(n: int = 20) -> None:
    """An epsilon sweep of the default space as the study runner orders it (bisection, each
    point warm-started from its nearer solved neighbour), one start per point: cold, warm
    from the neighbour's design (values), warm from its OptResult read back from its
    serialisation (values and multipliers, IPOPT's warm-start options)."""
    from vibro_design.optimise import DesignSpace, OptResult, optimise
    from vibro_design.study.plan import bisection_levels

    space = DesignSpace.default()
    ends = optimise(space, "resolution", multistart=4), optimise(space, "speed", multistart=4)
    lo, hi = ends[0].resolution * (1 + 1e-3), ends[1].resolution
    eps = [lo * (hi / lo) ** (k / (n - 1)) for k in range(n)]
    print(f"\nwarm starts: {n - 1} epsilon points of the default space, one start each")
    for how in ("cold", "design", "result"):
        solved, iters, bad = {-1: ends[0], n - 1: ends[1]}, 0, 0
        t0 = time.perf_counter()
        for level in bisection_levels(n):
            for i, parent in level:
                w = solved[parent]
                warm = None if how == "cold" else w.design if how == "design" else w
                if how == "result":
                    warm = OptResult.from_dict(w.to_dict())
                r = optimise(space, "speed", max_resolution=eps[i], multistart=1,
                             warm_start=warm, round_design=False)  # fmt: skip
                solved[i] = r
                iters += r.stats["iterations"]
                bad += not r.optimal
        print(f"  {how:<7} {iters:>5} IPOPT iterations, {bad} not optimal, "
              f"{time.perf_counter() - t0:.2f} s")  # fmt: skip


def robust_rows(repeat: int, seeds: int) -> None:
    """Issue 12's rows: each multi-mode or robust command (whole process, median of
    ``repeat``) against DE's best over the same worst-case objective (population 15 x 100
    generations, the whole population per call, ``seeds`` seeds); then `check` with 1,000
    samples on the robust optimum's file, whole process."""
    cols = (("NLP", 12), ("DE best", 12), ("gap", 8), ("NLP s", 6), ("in-proc", 7),
            ("DE s", 6))  # fmt: skip
    head = f"{'multi-mode / robust':<36} " + " ".join(f"{c:>{w}}" for c, w in cols)
    print("\n" + head + "\n" + "-" * len(head))
    worst, slowest = -math.inf, 0.0
    for label, cargs in ROBUST_SUITE:
        space, st = _problem(cargs)
        t_nlp, t_in, out = cli(cargs, repeat)
        nlp = float(out.get("objective_value") or math.nan) if out.get("optimal") else math.nan
        t0 = time.perf_counter()
        vals = [de_run(space, st, 15, 100, seed, True)[0] for seed in range(seeds)]
        t_de = (time.perf_counter() - t0) / seeds
        feas = [v for v in vals if math.isfinite(v) and v > 0]
        best = max(feas) if feas else math.nan
        g = gap(nlp, best, st.objective)
        worst, slowest = max(worst, g), max(slowest, t_nlp)
        print(f"{label:<36} {nlp:>12.6g} {best:>12.6g} {100 * g:>7.3f}% {t_nlp:>6.2f} "
              f"{t_in:>7.3f} {t_de:>6.2f}  [{out.get('objective_unit', '')}] exit "
              f"{out['exit']}")  # fmt: skip
    print(
        f"worst gap (DE better by): {100 * worst:.4f} % (target: within "
        f"{100 * ROBUST_GAP:.1f} %); slowest whole process {slowest:.2f} s (target < 3 s)"
    )
    tmp = Path(tempfile.mkdtemp())
    f = tmp / "robust.toml"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "vibro_design",
            "optimise",
            "--uncertain",
            "mu=20%",
            "--speed-error",
            "2%",
            "--out",
            str(f),
        ],
        check=True,
        capture_output=True,
    )
    for sim in ("4", "0"):
        cmd = [sys.executable, "-m", "vibro_design", "check", "--design", str(f), "--samples",
               "1000", "--simulate", sim, "--json"]  # fmt: skip
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            proc = subprocess.run(cmd, check=True, capture_output=True, text=True)
            times.append(time.perf_counter() - t0)
        frac = json.loads(proc.stdout)["feasible_fraction"]
        print(f"`check --design robust.toml --samples 1000 --simulate {sim}` (its [operating] "
              f"and [uncertainty]): {statistics.median(times):.2f} s whole process (target < "
              f"5 s), feasible_fraction {frac}")  # fmt: skip


def _suite(quick: bool) -> list:
    """The suite (its first three spaces when ``quick``), the area space written out."""
    tmp = Path(tempfile.mkdtemp())
    (tmp / "area.toml").write_text(AREA_SPACE)
    suite = SUITE[:3] if quick else SUITE
    return [
        (lab, [str(tmp / "area.toml") if a == "AREA_SPACE" else a for a in c]) for lab, c in suite
    ]


def run_suite(suite, repeat: int, seeds: int, echo=print) -> tuple[list, list, float]:
    """Each space against DE (one table row each, through ``echo``): (whole-process ratios,
    in-process ratios, worst gap)."""
    cols = (("NLP", 12), ("DE best", 12), ("gap", 8), ("NLP s", 6), ("in-proc", 7),
            ("DE budget", 9), ("DE s", 6), ("ratio", 6), ("in-proc", 7))  # fmt: skip
    head = f"{'space':<36} " + " ".join(f"{c:>{w}}" for c, w in cols)
    echo(head + "\n" + "-" * len(head))
    ratios, inner_ratios, worst = [], [], 0.0
    for label, cargs in suite:
        space, st = _problem(cargs)
        t_nlp, t_in, out = cli(cargs, repeat)
        nlp = float(out.get("objective_value") or math.nan) if out.get("optimal") else math.nan
        budget, t_de, values = cheapest(space, st, nlp, seeds, LADDER)
        extra = [de_run(space, st, 15, 100, 100 + s, True)[0] for s in range(seeds)]
        feas = [v for v in values + extra if math.isfinite(v) and v > 0]
        best = (min if st.objective == "resolution" else max)(feas) if feas else math.nan
        g = gap(nlp, best, st.objective)
        worst = max(worst, g) if math.isfinite(g) else math.inf
        ratios.append(t_de / t_nlp)
        inner_ratios.append(t_de / t_in)
        bud = f"{budget[0]}x{budget[1]}" if budget else "none"
        echo(f"{label:<36} {nlp:>12.6g} {best:>12.6g} {100 * g:>7.3f}% {t_nlp:>6.2f} "
             f"{t_in:>7.3f} {bud:>9} {t_de:>6.2f} {ratios[-1]:>6.1f} {inner_ratios[-1]:>7.1f}"
             f"  [{out.get('objective_unit', '')}] exit {out['exit']}")  # fmt: skip
    return ratios, inner_ratios, worst


def rows(quick: bool = False, repeat: int = 3, seeds: int = 3, echo=print) -> list[dict]:
    """The performance issue's optimiser rows, measured now (dicts with ``figure``,
    ``project``, ``baseline``, ``ratio``, ``target``, ``unit``, ``met``)."""
    ratios, inner, worst = run_suite(_suite(quick), repeat, seeds, echo)
    fl = floor_ratios(max(repeat, 7))
    (t_a, t_b, ratio), (e_a, e_b, e_ratio) = fl["cache"], fl["empty"]
    n = len(ratios)
    med, med_in = statistics.median(ratios), statistics.median(inner)
    return [
        {"figure": "`optimise --objective speed --json` whole process against the floor "
         "`python -c \"import numpy, casadi\"` (medians, run in turn)", "project": t_a,
         "baseline": t_b, "ratio": ratio, "target": 3.0, "unit": "s", "met": ratio <= 3.0,
         "comparison": "<=", "target_of": "ratio"},
        {"figure": "the same, each run with an empty NLP cache (a first run after an install "
         f"or an edit; the cached run takes {fl['A/E']:.2f} of it)", "project": e_a,
         "baseline": e_b, "ratio": e_ratio, "target": 3.0,
         "unit": "s", "met": e_ratio <= 3.0, "comparison": "<=", "target_of": "ratio"},
        {"figure": f"cheapest DE reaching the NLP's objective within 0.1 %, median over {n} "
         "spaces: DE's time over the command's whole process", "project": None,
         "baseline": None, "ratio": med, "target": 20.0, "unit": "x", "met": med >= 20.0},
        {"figure": "the same over the command's in-process solve time", "project": None,
         "baseline": None, "ratio": med_in, "target": 20.0, "unit": "x", "met": med_in >= 20.0},
        {"figure": f"worst gap over {n} spaces, DE better by", "project": 100 * worst,
         "baseline": None, "ratio": None, "target": 0.1, "unit": "%", "met": worst <= 1e-3,
         "comparison": "<="},
    ]  # fmt: skip


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs of each command (median)")
    ap.add_argument("--seeds", type=int, default=3, help="DE seeds per budget")
    ap.add_argument("--quick", action="store_true", help="the first three spaces only")
    ap.add_argument("--warm-only", action="store_true", help="the warm-start sweep only")
    ap.add_argument("--robust-only", action="store_true",
                    help="the multi-mode and robust rows only (issue 12)")  # fmt: skip
    ap.add_argument("--json", action="store_true",
                    help="the performance issue's rows only, as JSON on stdout")  # fmt: skip
    args = ap.parse_args(argv)
    prepare()
    if args.warm_only:
        return warm_starts()
    if args.robust_only:
        return robust_rows(args.repeat, args.seeds)
    if args.json:
        out = rows(args.quick, args.repeat, args.seeds, echo=lambda *a: None)
        print(json.dumps(out, indent=1))
        return None
    r = rows(args.quick, args.repeat, args.seeds)
    print()
    print(f"worst gap (DE better by): {r[4]['project']:.4f} % (target: NLP within 0.1 % or "
          "better)")  # fmt: skip
    print(f"`optimise --objective speed --json` whole process {r[0]['project']:.3f} s against "
          f'the floor `python -c "import numpy, casadi"` {r[0]["baseline"]:.3f} s (medians, run '
          f"in turn): {r[0]['ratio']:.2f}x (target <= 3x); with an empty NLP cache "
          f"{r[1]['project']:.3f} s, {r[1]['ratio']:.2f}x")  # fmt: skip
    print(f"cheapest DE reaching the NLP's objective (one design per model call), median over "
          f"the suite: {r[2]['ratio']:.1f}x the NLP's whole process, {r[3]['ratio']:.1f}x its "
          "in-process time (target >= 20x)")  # fmt: skip
    warm_starts()
    robust_rows(args.repeat, args.seeds)
    return None


if __name__ == "__main__":
    main()
