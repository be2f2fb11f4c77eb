"""Honesty over many random design spaces: no run is called optimal (the command's exit 0)
unless the cycle model, asked again here, confirms it.

1,000 seeded random spaces (10 chunks of 100, so that pytest-xdist spreads them): random free
sets and bounds, random fixed values, translation and rotation, the three objectives,
sometimes a resolution limit; one start each (the hardest case for the solver). For every
result called optimal the test re-evaluates, independently of the optimiser's own verdict:
the cycle model's objective (metrics.performance) against the NLP's value (1e-6 relative, the
documented tolerance), the steady cycle at the NLP's speed (cycle.cycle: a moving pattern,
the NLP's velocity to 1e-6), the bounds and the limit. A chunk must also call at least a
third of its spaces optimal, so that it cannot pass by refusing everything.
"""

import math

import numpy as np
import pytest

from vibro_design.cycle import cycle
from vibro_design.errors import InputError
from vibro_design.metrics import performance
from vibro_design.optimise import DesignSpace, InfeasibleError, optimise

N_SPACES, CHUNKS = 1000, 10
RTOL = 1e-6  #: the confirmation tolerance the optimiser documents
#: the box every variable is drawn from [SI] (wider than the default space's on every side)
BOX = {"r": (1.5e-3, 4.5e-3), "m": (5e-4, 2e-3), "M": (0.015, 0.08), "l": (0.035, 0.05),
       "h_o": (4e-3, 9e-3), "a": (0.04, 0.11), "mu": (0.08, 0.9)}  # fmt: skip
FREE_SETS = (
    ("r", "M", "l", "h_o", "a", "mu"),
    ("r", "M", "mu"),
    ("mu",),
    ("r", "m", "mu"),
    ("l", "a", "mu"),
    ("r", "M", "h_o", "mu"),
)
SMALL_MOTOR = {"motor_length": 0.006, "motor_diameter": 0.003}


def _draw(rng, k):
    lo, hi = BOX[k]
    if k == "a":
        return lo + rng.uniform() * (hi - lo)
    return math.exp(math.log(lo) + rng.uniform() * math.log(hi / lo))


def random_problem(rng):
    """A random space and optimisation settings (None when the space itself is invalid)."""
    free = FREE_SETS[rng.integers(len(FREE_SETS))]
    bounds = {k: tuple(sorted((_draw(rng, k), _draw(rng, k)))) for k in free}
    fixed = {k: _draw(rng, k) for k in BOX if k not in free}
    cons = SMALL_MOTOR if rng.uniform() < 0.85 else {}
    mode = "rotation" if rng.uniform() < 0.3 else "translation"
    objective = ("speed", "speed", "resolution", "step")[rng.integers(4)]
    kw = {"mode": mode, "multistart": 1, "lexicographic": False, "seed": int(rng.integers(99))}
    if objective == "speed" and rng.uniform() < 0.3:
        kw["max_resolution"] = (1e-7 if mode == "translation" else 1e-6) * rng.uniform(0.3, 3)
    try:
        space = DesignSpace(bounds=bounds, fixed=fixed, constraints=cons, name="random")
    except InputError:
        return None
    return space, objective, kw


def recheck(space, objective, kw, res):
    """The cycle model's own numbers for a result called optimal (independent of the
    optimiser's verdict); returns a list of disagreements."""
    mode = kw["mode"]
    bad = []
    p = performance(res.design, mode)
    ref = {"speed": p.speed, "step": p.step_max, "resolution": p.resolution}[objective]
    if not (math.isfinite(ref) and abs(res.objective_value / ref - 1.0) <= RTOL):
        bad.append(f"objective {res.objective_value!r} vs the cycle model's {ref!r}")
    c = cycle(res.design, res.omega, mode)
    if str(c.pattern[0]) not in ("forward-reverse", "continuous"):
        bad.append(f"pattern {c.pattern[0]} at the NLP's omega")
    elif not abs(float(c.velocity[0]) / res.velocity - 1.0) <= RTOL:
        bad.append(f"velocity {res.velocity!r} vs the cycle model's {float(c.velocity[0])!r}")
    if not space.contains(res.design, rtol=1e-9):
        bad.append("outside the bounds")
    lim = kw.get("max_resolution")
    if lim is not None and not p.resolution <= lim * (1 + RTOL):
        bad.append(f"resolution {p.resolution!r} above the limit {lim!r}")
    return bad


@pytest.mark.parametrize("chunk", range(CHUNKS))
def test_no_unconfirmed_result_is_called_optimal(chunk):
    rng = np.random.default_rng([20261215, chunk])
    counts = {"optimal": 0, "not optimal": 0, "infeasible": 0, "invalid space": 0}
    failures = []
    for i in range(N_SPACES // CHUNKS):
        prob = random_problem(rng)
        if prob is None:
            counts["invalid space"] += 1
            continue
        space, objective, kw = prob
        try:
            res = optimise(space, objective, **kw)
        except InfeasibleError:
            counts["infeasible"] += 1
            continue
        if not res.optimal:
            counts["not optimal"] += 1
            continue
        counts["optimal"] += 1
        bad = recheck(space, objective, kw, res)
        if bad:
            failures.append((i, objective, kw, space.bounds, bad))
    assert not failures, failures[:3]
    n = N_SPACES // CHUNKS - counts["invalid space"]
    assert counts["optimal"] >= n / 3, counts


def test_spaces_called_infeasible_have_no_feasible_design():
    """The other side of honesty: of the first 100 random spaces, those the optimiser calls
    infeasible (exit 2, from its elastic problem, a local proof) get a global search, DE over
    the cycle model (tests/de_baseline.py), which must find no design meeting every rule and
    limit either."""
    from de_baseline import de_run

    from vibro_design.optimise.solve import Settings

    rng = np.random.default_rng([20261215, 0])
    checked = 0
    for _ in range(N_SPACES // CHUNKS):
        prob = random_problem(rng)
        if prob is None:
            continue
        space, objective, kw = prob
        try:
            optimise(space, objective, **kw)
            continue
        except InfeasibleError:
            checked += 1
        st = Settings(objective=objective, mode=kw["mode"], max_resolution=kw.get("max_resolution"),
                      size_rule=space.constraints["size_rule"])  # fmt: skip
        value, _, _ = de_run(space, st, 6, 10, 1, batched=True)
        assert not (math.isfinite(value) and value > 0), (space, objective, kw, value)
    assert checked >= 10
