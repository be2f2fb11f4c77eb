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
from ..design import Design, Params
from ..limits import range_of
from ..reduced import reduce
from .formulation import Spec
from .variables import to_z

_BRANCH_OF = {phases.FORWARD_REVERSE: "forward-reverse", phases.CONTINUOUS: "continuous"}


def start_designs(space, n: int, seed: int, warm: Design | None = None) -> list[Design]:
    """Start designs: the warm start's (clipped into the box, if any), the box centre, then
    log-uniform random points (uniform in a), seeded."""
    out = []
    if warm is not None:
        vals = {k: float(np.clip(getattr(warm, k), *space.bounds[k])) for k in space.bounds}
        out.append(space.design(vals))
    centre = {
        k: (0.5 * (lo + hi) if k == "a" else math.sqrt(lo * hi))
        for k, (lo, hi) in space.bounds.items()
    }
    out.append(space.design(centre))
    rng = np.random.default_rng(seed) if len(out) < n else None
    while len(out) < max(n, 1):
        vals = {}
        for k, (lo, hi) in space.bounds.items():
            u = rng.uniform()
            vals[k] = lo + u * (hi - lo) if k == "a" else math.exp(math.log(lo * (hi / lo) ** u))
        out.append(space.design(vals))
    return out[: max(n, 1)]


def _beta(red, omega, j: int) -> float:
    sb = kernel.sin_beta(red.kA, red.nB, red.mu, red.W, red.mr, omega)
    return math.asin(min(max(float(np.asarray(sb).ravel()[j]), 1e-9), 1.0))


def _cycle_values(red, c, j: int, tag: str) -> tuple[dict, str, float] | None:
    """Variables of design j's cycle (beta and the branch's angles), its branch and speed:
    the highest speed of ``c`` (speeds along axis 0) with a moving cycle."""
    code = c.code[:, j]
    ok = np.nonzero(np.isin(code, list(_BRANCH_OF)))[0]
    if not ok.size:
        return None
    k = int(ok[-1])
    w = float(c.omega[k, j])
    branch = _BRANCH_OF[int(code[k])]
    vals = {f"beta{tag}": _beta(red, c.omega[k], j)}
    if branch == "forward-reverse":
        vals[f"t2{tag}"], vals[f"t3{tag}"] = float(c.theta2[k, j]), float(c.theta3[k, j])
    else:
        vals[f"ta{tag}"], vals[f"tb{tag}"] = float(c.theta1[k, j]), float(c.theta2[k, j])
    return vals, branch, w


def initial_values(designs: list[Design], spec: Spec, margin: float, delta_omega: float):
    """Values of a spec's variables at start designs, and the branch of each point, from
    the cycle model (one vectorised call for all the designs).

    The speed of a ``max`` point is the highest of 16 speeds from the onset up to omega_max
    (or, without a range, midway between the onset and lift-off) with a moving cycle; the
    resolution point is at omega_onset + delta_omega. Each point's mode has its own reduced
    model; a scenario point is guessed at the nominal design and a point at another's speed
    at its own (the scenarios and speed factors of the next issue start from there).

    Returns
    -------
    list of (dict, dict) or None
        Per design: variable name -> value and point tag -> branch; None when the design
        does not move at all (no drive, or no moving cycle below lift-off).
    """
    params = Params.of(designs)
    modes = {}
    for mode in dict.fromkeys(pt.mode for pt in spec.points):
        red = reduce(params, mode)
        rng = range_of(red, margin)
        on = np.asarray(rng.omega_onset, float)
        hop = np.asarray(kernel.omega_hop(red.W, red.nB, red.mr), float)
        with np.errstate(invalid="ignore"):
            top = np.where(rng.feasible, rng.omega_max, on + 0.5 * (hop - on))
            lo = on * (1.0 + 1e-6)
            grid = np.linspace(lo, np.maximum(top, lo), 16)
        ok = np.isfinite(on)
        modes[mode] = (red, np.where(ok, grid, 1.0), on, ok)
    cycles = {}
    for pt in spec.points:
        red, grid, on, ok = modes[pt.mode]
        w = grid if pt.kind == "max" else np.where(ok, on + delta_omega, 1.0)[None, :]
        cycles[pt.tag] = phases.solve(red, w)
    moving = np.logical_and.reduce([m[3] for m in modes.values()])
    return [_one(modes, cycles, spec, d, j) if moving[j] else None for j, d in enumerate(designs)]


def _one(modes: dict, cycles, spec: Spec, d: Design, j: int):
    vals = {k: to_z(k, getattr(d, k)) for k in spec.free}
    branches = {}
    for pt in spec.points:
        red, _, on, _ = modes[pt.mode]
        got = _cycle_values(red, cycles[pt.tag], j, pt.tag)
        if got is None:
            return None
        vals.update(got[0])
        branches[pt.tag] = got[1]
        if pt.kind == "max" and pt.speed_of is None:
            vals[f"log_omega{pt.tag}"] = math.log(got[2])
        elif pt.kind == "resolution":
            vals[f"beta_onset{pt.tag}"] = _beta(red, float(on[j]), j)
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
