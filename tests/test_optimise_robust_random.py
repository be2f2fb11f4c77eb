"""Honesty of multi-mode and robust design over random problems: a result called optimal
survives an independent Monte Carlo of its own tolerances.

40 seeded random problems (2 chunks, for pytest-xdist): the random spaces and objectives of
``test_optimise_random.py``, half of them requiring the other mode, most with random
tolerances (mu, M, r, h_o; a speed error, relative or absolute) and a random margin. For
every result called optimal: 400 samples per mode through the check (its own sampler: each
parameter uniform in its [lo, hi], the speed uniform in its band) at the result's commanded
speeds all move without tipping or lifting off, none is slower than the worst speed the
result claims, and every mode's nominal range exists in the cycle model. A quarter of the
problems at least must be solved, so that the test cannot pass by refusing everything.
"""

import math

import numpy as np
import pytest

from tests.test_optimise_random import random_problem
from vibro_design.errors import InputError
from vibro_design.metrics import performance
from vibro_design.optimise import InfeasibleError, optimise
from vibro_design.robust import Uncertainty
from vibro_design.robust.check import check

N, CHUNKS = 40, 2


def _tolerances(rng):
    items = []
    for name, lo, hi in (("mu", 5, 25), ("M", 1, 5), ("r", 1, 3), ("h_o", 2, 5)):
        if rng.uniform() < (0.9 if name == "mu" else 0.3):
            items.append(f"{name}={rng.uniform(lo, hi):.3g}%")
    e = rng.uniform(0, 3)
    speed = f"{e:.3g}%" if rng.uniform() < 0.7 else f"{10 * e:.3g}rpm"
    return Uncertainty.parse(items, speed)


def _problem(rng):
    got = random_problem(rng)
    if got is None:
        return None
    space, objective, kw = got
    kw = {**kw, "multistart": 2, "margin": float(rng.choice([0.0, 0.02, 0.05]))}
    if rng.uniform() < 0.5:
        kw["require"] = ["rotation" if kw["mode"] == "translation" else "translation"]
    if rng.uniform() < 0.8:
        kw["uncertainty"] = _tolerances(rng)
    return space, objective, kw


@pytest.mark.parametrize("chunk", range(CHUNKS))
def test_random_robust_results_survive_their_monte_carlo(chunk):
    rng = np.random.default_rng([2024, chunk])
    solved, bad = 0, []
    for i in range(N // CHUNKS):
        prob = _problem(rng)
        if prob is None:
            continue
        space, objective, kw = prob
        try:
            res = optimise(space, objective, **kw)
        except (InfeasibleError, InputError):
            continue
        if not res.optimal:
            continue
        solved += 1
        unc = kw.get("uncertainty") or Uncertainty()
        modes = tuple(res.operating)
        mc = check(res.design, unc, 400, seed=i, omega=dict(res.operating), modes=modes,
                   delta_omega=kw.get("delta_omega", res.settings["delta_omega_rad_s"]),
                   simulate=0)  # fmt: skip
        for mode in modes:
            perf = performance(res.design, mode, res.settings["delta_omega_rad_s"], kw["margin"])
            if not (perf.range.feasible and math.isfinite(float(perf.resolution))):
                bad.append((chunk, i, mode, "no nominal range with its resolution"))
            if mc[mode] is None or mc[mode].feasible_fraction != 1.0:
                frac = None if mc[mode] is None else mc[mode].feasible_fraction
                bad.append((chunk, i, mode, f"feasible fraction {frac}", kw))
        if "uncertainty" in kw and objective == "speed":
            fastest_claim = res.objective_value
            slowest = np.nanmin(mc[kw["mode"]].speed)
            # the claim agrees with the cycle model to 1e-6 (the confirmation's contract)
            if not slowest >= fastest_claim * (1 - 2e-6):
                bad.append((chunk, i, "a sample slower than the claim", slowest, fastest_claim))
    assert not bad, bad
    assert solved >= N // CHUNKS // 4, solved
