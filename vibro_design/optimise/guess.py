"""Start points of the design NLP: designs to start from, and their cycles from the numeric
model, so that every start is a valid steady cycle (no NaN at IPOPT's first iterate).

For a start design the cycle model (:mod:`vibro_design.phases`) gives, at each operating
point's speed (omega_max, or a speed between the onset and lift-off when the design has no
range; omega_onset + delta_omega for the resolution), the pattern and its angles: the pattern
picks the branch of the point, the angles its variables.
"""

from __future__ import annotations

import math

import numpy as np

from .. import kernel, phases
from ..design import Design
from ..limits import range_of
from ..reduced import reduce
from .formulation import Spec
from .variables import to_z

_BRANCH_OF = {phases.FORWARD_REVERSE: "forward-reverse", phases.CONTINUOUS: "continuous"}


def start_designs(space, n: int, seed: int, warm: Design | None = None) -> list[Design]:
    """Start designs: the warm start's (clipped into the box, if any), the box centre, then
    log-uniform random points (uniform in a), seeded."""
    rng = np.random.default_rng(seed)
    out = []
    if warm is not None:
        vals = {k: float(np.clip(getattr(warm, k), *space.bounds[k])) for k in space.bounds}
        out.append(space.design(vals))
    centre = {
        k: (0.5 * (lo + hi) if k == "a" else math.sqrt(lo * hi))
        for k, (lo, hi) in space.bounds.items()
    }
    out.append(space.design(centre))
    while len(out) < max(n, 1):
        vals = {}
        for k, (lo, hi) in space.bounds.items():
            u = rng.uniform()
            vals[k] = lo + u * (hi - lo) if k == "a" else math.exp(math.log(lo * (hi / lo) ** u))
        out.append(space.design(vals))
    return out[: max(n, 1)]


def _beta(red, omega: float) -> float:
    sb = float(kernel.sin_beta(red.kA, red.nB, red.mu, red.W, red.mr, omega))
    return math.asin(min(max(sb, 1e-9), 1.0))


def _moving_cycle(red, omegas) -> tuple[float, phases.Cycle, int] | None:
    """The highest of ``omegas`` with a moving steady cycle (forward-reverse or continuous)."""
    c = phases.solve(red, np.asarray(omegas, float))
    ok = np.nonzero(np.isin(c.code, list(_BRANCH_OF)))[0]
    if not ok.size:
        return None
    return float(c.omega.ravel()[ok[-1]]), c, int(ok[-1])


def _cycle_values(red, omegas, tag: str) -> tuple[dict, str, float] | None:
    """Variables of a cycle (beta and the branch's angles), its branch and its speed."""
    found = _moving_cycle(red, omegas)
    if found is None:
        return None
    w, c, j = found
    branch = _BRANCH_OF[int(c.code[j])]
    vals = {f"beta{tag}": _beta(red, w)}
    if branch == "forward-reverse":
        vals[f"t2{tag}"], vals[f"t3{tag}"] = float(c.theta2[j]), float(c.theta3[j])
    else:
        vals[f"ta{tag}"], vals[f"tb{tag}"] = float(c.theta1[j]), float(c.theta2[j])
    return vals, branch, w


def _speeds(rng, red) -> np.ndarray:
    """Candidate speeds of an operating point, highest last: omega_max when the design has a
    range, else up to midway between the onset and lift-off."""
    on = float(rng.omega_onset)
    hop = float(kernel.omega_hop(red.W, red.nB, red.mr))
    top = float(rng.omega_max) if rng.feasible else on + 0.5 * (hop - on)
    lo = on * (1.0 + 1e-6)
    return np.linspace(lo, max(top, lo), 16)


def initial_values(d: Design, spec: Spec, margin: float, delta_omega: float):
    """Values of a spec's variables at a start design, and the branch of each point.

    Returns
    -------
    (dict, dict) or None
        variable name -> value; point tag -> branch. None when the design does not move at
        all (no drive, or no moving cycle below lift-off).
    """
    mode = spec.points[0].mode
    red = reduce(d, mode)
    rng = range_of(red, margin)
    if not math.isfinite(float(rng.omega_onset)):
        return None
    vals = {k: to_z(k, getattr(d, k)) for k in spec.free}
    branches = {}
    for pt in spec.points:
        if pt.kind == "max":
            got = _cycle_values(red, _speeds(rng, red), pt.tag)
            if got is not None:
                vals[f"log_omega{pt.tag}"] = math.log(got[2])
        else:
            w_on = float(rng.omega_onset)
            vals[f"beta_onset{pt.tag}"] = _beta(red, w_on)
            got = _cycle_values(red, [w_on + delta_omega], pt.tag)
        if got is None:
            return None
        vals.update(got[0])
        branches[pt.tag] = got[1]
    return vals, branches


def switch_values(vals: dict, tag: str, to: str, alpha: float) -> dict:
    """A cycle's variables mapped onto the other branch at their common edge (forward-reverse
    with t3 = theta1 + 2 pi is continuous with a = theta1, b = t2)."""
    out = dict(vals)
    beta = out[f"beta{tag}"]
    if to == "continuous":
        out[f"ta{tag}"] = alpha + beta
        out[f"tb{tag}"] = out.pop(f"t2{tag}")
        out.pop(f"t3{tag}", None)
    else:
        out[f"t2{tag}"] = out.pop(f"tb{tag}")
        out[f"t3{tag}"] = out.pop(f"ta{tag}") + 2.0 * math.pi
    return out
