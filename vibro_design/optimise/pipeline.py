"""One optimisation, start to end: the multistart, the choice of the best confirmed run, the
infeasibility diagnosis, the lexicographic tie-break, and the result.

Outcomes (:data:`~vibro_design.optimise.confirm.OUTCOMES`): ``optimal`` (IPOPT succeeded and
the cycle model confirms the run: the best such run is reported), ``not_confirmed`` (IPOPT
succeeded, the cycle model disagrees: the best run is reported with the reasons),
``solver_failed`` (no start converged to a feasible point and the diagnosis proved nothing).
An infeasible space raises :class:`~vibro_design.optimise.explain.InfeasibleError`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from . import formulation as fm
from .assemble import make_result, objective_value, outputs, solution_data
from .confirm import Verdict, verdict
from .explain import InfeasibleError, diagnose
from .guess import start_designs
from .result import OptResult
from .solve import bounds, cold_starts, parameters, run, warm_runs

#: the tie-break keeps the first objective within this (relative) of its optimum
LEX_RTOL = 1e-6


@dataclass
class Options:
    multistart: int = 8
    seed: int = 0
    warm_start: object = None
    lexicographic: bool = False
    verbose: bool = False
    log: object = None
    round_design: bool = True


def _p_of(space, st):
    return lambda b: parameters(b, space, st)


def multistart(space, st, opts: Options) -> list:
    """Every run of the starts (each with its branch walk)."""
    p_of = _p_of(space, st)
    warm = opts.warm_start
    design = warm.design if isinstance(warm, OptResult) else warm
    runs = []
    if isinstance(warm, OptResult) and warm.solution:
        # the start is the result's design: its last run's variables may be fewer (a
        # tie-break solve holds r, m, M and mu fixed)
        sol = {**warm.solution, "design": {k: getattr(design, k) for k in space.bounds}}
        runs += warm_runs(space, st, sol, p_of, opts.log, opts.verbose)
    warm_ok = any(r.converged and r.feasible for r in runs)
    designs, first, drawn, guesses = moving_starts(
        space, st, opts.multistart, opts.seed, design, warm_ok
    )
    if not designs and not runs:
        raise InfeasibleError(no_start_message(space, st, drawn, opts.seed, design))
    skip = (0,) if warm_ok and first else ()  # the warm design, solved from its solution
    runs += cold_starts(space, st, designs, p_of, opts.log, opts.verbose, skip, guesses)
    return runs


#: start designs drawn per start asked for, at most, to find starts that move (their
#: cycles are one vectorised call of the cycle model: about a millisecond per design)
DRAWS_PER_START = 8
#: and at least this many in all
MIN_DRAWS = 64


def moving_starts(space, st, n: int, seed: int, design=None, solved: bool = False
                  ) -> tuple[list, bool, int, list]:  # fmt: skip
    """The first ``n`` start designs, in :func:`~.guess.start_designs` order (the warm
    design, the box centre, seeded log-uniform draws), that move: the cycle model has a
    steady moving cycle at every point of the NLP (robust design: at one commanded speed,
    in every scenario the NLP has, across the speed error). A start that does not move has
    no cycle to start IPOPT from; the next draw takes its place, up to
    max(:data:`MIN_DRAWS`, :data:`DRAWS_PER_START` n) designs drawn. ``solved``: the warm
    design was solved from its solution (it moves, and is not started cold: its initial
    values are not computed, its guess is None).

    Returns
    -------
    (list of Design, bool, int, list)
        The starts (fewer than ``n`` when the draws ran out, none when no design drawn
        moves), whether the first is the warm design, how many designs were drawn, and each
        start's initial values (:func:`~.guess.initial_values`, for :func:`.solve.cold_starts`).
    """
    from .guess import initial_values
    from .points import Factors

    base = st.spec(space.free)
    cap = max(MIN_DRAWS, DRAWS_PER_START * n) if space.bounds else 1 + (design is not None)
    out, guesses, first, done, total = [], [], False, 0, min(n, cap)
    if solved and design is not None and n > 0:  # the first drawn: the warm design, clipped
        out, guesses, first, done = start_designs(space, 1, seed, design)[:1], [None], True, 1
    if len(out) >= n:
        return out, first, done, guesses
    while True:
        drawn = start_designs(space, total, seed, design)  # seeded: a prefix is stable
        moves = initial_values(drawn[done:], base, st.margin, st.delta_omega, Factors(st))
        for i, got in enumerate(moves, done):
            if got is not None and len(out) < n:
                first = first or (i == 0 and design is not None)
                out.append(drawn[i])
                guesses.append(got)
        done = len(drawn)
        if len(out) >= n or done >= cap:
            return out, first, done, guesses
        total = min(cap, done + max(n, 16))


def no_start_message(space, st, drawn: int, seed: int, design=None) -> str:
    """Why there is nothing to solve: no start design drawn moves (see
    :func:`moving_starts`). Only a space without free variables is known to have no design
    that moves; otherwise the message says what was tried and what may help."""
    what = f"move in {st.mode} below lift-off"
    if st.robust:
        what += " in every scenario of the tolerances at one commanded speed"
    if not space.bounds:
        return f"the design (the space has no free variable) does not {what}"
    given = "the start design given, " if design is not None else ""
    tol = " or narrow the tolerances" if st.robust else ""
    return (
        f"none of the {drawn} start designs drawn ({given}the box centre and log-uniform "
        f"draws of seed {seed}) can {what}, so the solver has no steady cycle to start "
        f"from; widen the space{tol}, or draw other starts (another `seed`, a larger "
        "`multistart`)"
    )


def check(space, st, r) -> tuple[Verdict, dict]:
    """The cycle model's verdict on a run, and the run's outputs."""
    out = outputs(r, parameters(r.built, space, st))
    points = {
        pt.tag: (pt, out[f"omega{pt.tag}"], r.slack(f"pattern_edge{pt.tag}") <= 1e-6)
        for pt in r.spec.points
    }
    design = space.design(r.design_values())
    return verdict(design, st, objective_value(st, out), points, out), out


def pick(space, st, runs: list):
    """The best confirmed run (else the best converged one, else the best at all) and its
    verdict; raises InfeasibleError when the diagnosis proves the space infeasible."""
    good = sorted((r for r in runs if r.converged and r.feasible), key=lambda r: r.f)
    first = None
    for r in good:
        v, _ = check(space, st, r)
        if v.confirmed:
            return r, v
        first = first or (r, v)
    if first:
        return first
    err, er = diagnose(space, st, runs)
    if err is not None:
        raise err
    if er is not None and er.converged and er.feasible:  # a feasible point the starts missed
        b = fm.build(er.spec.variant(elastic=False))
        vals = dict(zip(er.built.x_names, er.x))
        x0 = np.array([vals[n] for n in b.x_names])
        r2 = run(b, x0, parameters(b, space, st), bounds(b, space, st), len(runs), note="elastic")
        runs.append(r2)
        if r2.converged and r2.feasible:
            return r2, check(space, st, r2)[0]
    if not runs:  # multistart raises first (no_start_message): kept for other callers
        raise InfeasibleError(f"no start to solve from in {st.mode}")
    best = min(runs, key=lambda r: (r.violation, r.f))
    return best, Verdict(False, [f"IPOPT did not converge from any start ({best.status})"])


#: the design variables the resolution depends on: alpha (mu), W, m r and the mass (r, m,
#: M, mu); l, h_o and a enter only through the limits, so designs that differ in them alone
#: tie exactly
RESOLUTION_VARS = ("r", "m", "M", "mu")


def tie_break(space, st, r, v, opts: Options):
    """The second, lexicographic solve. Resolution: the fastest design with the first
    optimum's r, m, M and mu (exact ties; the resolution kept within LEX_RTOL); speed: the
    finest design whose speed is within LEX_RTOL of the first optimum's. Returns
    (run, verdict, settings, space) or None."""
    value = objective_value(st, check(space, st, r)[1])
    sub = space
    if st.objective == "resolution":
        limit = value * (1.0 + LEX_RTOL)
        if st.max_resolution is not None:
            limit = min(limit, st.max_resolution)
        st2 = dataclasses.replace(st, objective="speed", max_resolution=limit)
        vals = r.design_values()
        fixed = {k: vals[k] for k in RESOLUTION_VARS if k in vals}
        if len(fixed) == len(space.bounds):
            return None  # nothing left to break the tie with
        sub = space.replace(fixed=fixed)
    elif st.objective == "speed":
        st2 = dataclasses.replace(st, objective="resolution", min_speed=value * (1.0 - LEX_RTOL))
    else:
        return None
    runs = warm_runs(sub, st2, solution_data(r), _p_of(sub, st2), opts.log, opts.verbose)
    good = sorted((x for x in runs if x.converged and x.feasible), key=lambda x: x.f)
    for x in good:
        v2, _ = check(sub, st2, x)
        v1, _ = check(sub, dataclasses.replace(st2, objective=st.objective), x)
        if v1.confirmed and v2.confirmed:
            return x, v1, st2, sub
    return None


#: robust design: the largest number of times the scenario set grows (exchange rounds)
MAX_EXCHANGE = 6


def exchange(space, st, opts: Options):
    """Robust design: solve with the scenarios located at a start design, then, while the
    cycle model finds worst cases over the box that the NLP's scenarios miss, add them and
    solve again from the last solution (an exchange method). Returns (runs, best run, its
    verdict, the final settings)."""
    from .points import add_scenarios, initial_scenarios

    start = start_designs(space, 1, opts.seed, _warm_design(opts.warm_start))[0]
    st = dataclasses.replace(st, scenarios=initial_scenarios(st, start))
    runs = multistart(space, st, opts)
    r, v = pick(space, st, runs)
    for _ in range(MAX_EXCHANGE):
        if v.confirmed or not v.missing or not (r.converged and r.feasible):
            break
        grown = add_scenarios(st.scenarios, v.missing)
        if grown == st.scenarios:
            break
        st = dataclasses.replace(st, scenarios=grown)
        more = warm_runs(space, st, solution_data(r), _p_of(space, st), opts.log, opts.verbose)
        if not any(x.converged and x.feasible for x in more):
            more += multistart(space, st, dataclasses.replace(opts, warm_start=None))
        runs += more
        r, v = pick(space, st, more)
    return runs, r, v, st


def _warm_design(warm):
    return warm.design if isinstance(warm, OptResult) else warm


def run_optimisation(space, st, opts: Options, t0: float) -> OptResult:
    """Run the multistart (robust design: the exchange), pick, break ties, and assemble the
    result."""
    if st.robust:
        runs, r, v, st = exchange(space, st, opts)
    else:
        runs = multistart(space, st, opts)
        r, v = pick(space, st, runs)
    lex = None
    final_st = st
    if opts.lexicographic and r.converged and r.feasible and v.confirmed:
        got = tie_break(space, st, r, v, opts)
        if got is None:
            lex = {"done": False, "note": "the tie-break solve was not confirmed"}
        else:
            first = objective_value(st, check(space, st, r)[1])
            r1 = r
            r, v, final_st, sub = got
            lex = {"done": True, "first_objective_value": first, "iterations": r.iterations}
            if sub is not space:
                lex["fixed"] = sorted(set(space.bounds) - set(sub.bounds))
            return make_result(
                space, st, r, v, runs, t0, opts, lex, final_st, active_from=r1, run_space=sub
            )
    return make_result(space, st, r, v, runs, t0, opts, lex, final_st)
