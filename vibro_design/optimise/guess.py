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

from .. import kernel, limits, phases
from ..design import Design, Params
from ..limits import range_of
from ..reduced import reduce
from .families import LOG_U2_BOUNDS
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


def point_params(params: Params, designs, pt, factors) -> Params:
    """The kernel inputs of a batch of designs as a point sees them (its scenario applied
    through :func:`vibro_design.robust.uncertainty.scenario_params`)."""
    if pt.scenario is None or factors is None:
        return params
    from ..robust.uncertainty import SCENARIO_PARAMS, scenario_params

    f, o = factors.scenario(pt.scenario)
    f = {k: f.get(k, 1.0) for k in SCENARIO_PARAMS}
    o = {k: o.get(k, 0.0) for k in SCENARIO_PARAMS}
    plate = np.array([1.0 if d.I is None else 0.0 for d in designs])
    fixed = np.array([0.0 if d.I is None else float(d.I) for d in designs])
    return scenario_params(params, f, o, plate, fixed, factors.I_uncertain)


def initial_values(
    designs: list[Design], spec: Spec, margin: float, delta_omega: float, factors=None
):
    """Values of a spec's variables at start designs, and the branch of each point, from
    the cycle model (one vectorised call per point for all the designs).

    A ``max`` point with a speed of its own runs at the highest of 16 speeds from its onset
    up to its omega_max (or, without a range, midway between the onset and lift-off) at
    which it and every cycle that runs at its speed (omega f + o) move; a resolution point
    at its omega_onset + delta_omega. Each point sees its own mode and scenario
    (``factors``: :class:`~vibro_design.optimise.points.Factors`, None for the nominal
    design everywhere).

    Returns
    -------
    list of (dict, dict) or None
        Per design: variable name -> value and point tag -> branch; None when the design
        does not move at all (no drive, or no moving cycle below lift-off).
    """
    params = Params.of(designs)
    reds, ons = {}, {}
    for pt in spec.points:
        red = reduce(point_params(params, designs, pt, factors), pt.mode)
        reds[pt.tag] = red
        ons[pt.tag] = np.asarray(limits.omega_onset(red), float)
    speeds, cycles = {}, {}
    moving = np.ones(len(designs), bool)
    for pt in spec.points:
        if pt.kind == "resolution":
            ok = np.isfinite(ons[pt.tag])
            w = np.where(ok, ons[pt.tag] + delta_omega, 1.0)[None, :]
            cycles[pt.tag] = phases.solve(reds[pt.tag], w)
            speeds[pt.tag] = w[0]
            moving &= ok
        elif pt.speed_of is None:
            speeds[pt.tag], ok = _own_speed(spec, pt, reds, ons, margin, factors)
            moving &= ok
    for pt in spec.points:
        if pt.speed_of is not None:
            f, o = factors.speed(pt) if factors is not None else (1.0, 0.0)
            speeds[pt.tag] = speeds[pt.speed_of] * f + o
            if pt.kind == "max":
                cycles[pt.tag] = phases.solve(reds[pt.tag], speeds[pt.tag][None, :])
        if pt.kind == "max" and pt.speed_of is None:
            cycles[pt.tag] = phases.solve(reds[pt.tag], speeds[pt.tag][None, :])
    out = []
    for j, d in enumerate(designs):
        got = _one(spec, reds, ons, speeds, cycles, d, j) if moving[j] else None
        out.append(got)
    return out


def _own_speed(spec: Spec, pt, reds, ons, margin: float, factors):
    """The start speed of a point with a speed of its own (see :func:`initial_values`) and
    whether the designs have one."""
    red, on = reds[pt.tag], ons[pt.tag]
    rng = range_of(red, margin)
    hop = np.asarray(kernel.omega_hop(red.W, red.nB, red.mr), float)
    with np.errstate(invalid="ignore"):
        top = np.where(rng.feasible, rng.omega_max, on + 0.5 * (hop - on))
        lo = on * (1.0 + 1e-6)
        grid = np.linspace(lo, np.maximum(top, lo), 16)
    ok = np.isfinite(on)
    grid = np.where(ok, grid, 1.0)
    good = np.isin(phases.solve(red, grid).code, list(_BRANCH_OF))
    for q in spec.points:
        if q.speed_of == pt.tag and q.kind == "max":
            f, o = factors.speed(q) if factors is not None else (1.0, 0.0)
            good &= np.isin(phases.solve(reds[q.tag], grid * f + o).code, list(_BRANCH_OF))
    any_good = good.any(0)
    k = np.where(any_good, good.shape[0] - 1 - np.argmax(good[::-1], 0), good.shape[0] - 1)
    return grid[k, np.arange(grid.shape[1])], ok & any_good


def _one(spec: Spec, reds, ons, speeds, cycles, d: Design, j: int):
    vals = {k: to_z(k, getattr(d, k)) for k in spec.free}
    branches = {}
    logs = {}
    for pt in spec.points:
        red = reds[pt.tag]
        if pt.kind in ("resolution", "motion"):
            vals[f"beta_onset{pt.tag}"] = _beta(red, float(ons[pt.tag][j]), j)
        if pt.kind == "max" and pt.speed_of is None:
            vals[f"log_omega{pt.tag}"] = math.log(float(speeds[pt.tag][j]))
        if not pt.has_cycle:
            continue
        got = _cycle_values(red, cycles[pt.tag], j, pt.tag)
        if got is None:
            return None
        vals.update(got[0])
        branches[pt.tag] = got[1]
        if pt.kind == "resolution" and spec.near_onset:
            vals = near_onset(vals, pt.tag, float(np.asarray(red.alpha).ravel()[j]))
        c = cycles[pt.tag]
        logs[pt.tag] = (math.log(max(float(c.velocity[0, j]), 1e-300)),
                        math.log(max(float(c.step[0, j]), 1e-300)))  # fmt: skip
    for role, g in spec.groups().items():
        sfx = "" if role == "main" else "_req"
        if len(g["speed"]) > 1:
            vals[f"log_worst_speed{sfx}"] = min(logs[t][0] for t in g["speed"])
        if len(g["resolution"]) > 1:
            vals[f"log_worst_resolution{sfx}"] = max(logs[t][1] for t in g["resolution"])
    return vals, branches


def near_onset(vals: dict, tag: str, alpha: float) -> dict:
    """A cycle's variables in absolute angles (beta, t2) mapped onto those relative to the
    onset (dbeta = beta_onset - beta, log_u2 = log(t2 - the reverse window's start);
    :func:`~vibro_design.optimise.families.cycle`)."""
    out = dict(vals)
    beta = out.pop(f"beta{tag}")
    out[f"dbeta{tag}"] = out[f"beta_onset{tag}"] - beta
    if f"t2{tag}" in out:
        u2 = out.pop(f"t2{tag}") - float(kernel.reverse_window_start(alpha, beta))
        out[f"log_u2{tag}"] = math.log(max(u2, math.exp(LOG_U2_BOUNDS[0])))
    return out


def absolute(vals: dict, tag: str, alpha: float) -> dict:
    """The inverse of :func:`near_onset`."""
    out = dict(vals)
    beta = out[f"beta_onset{tag}"] - out.pop(f"dbeta{tag}")
    out[f"beta{tag}"] = beta
    if f"log_u2{tag}" in out:
        opens = float(kernel.reverse_window_start(alpha, beta))
        out[f"t2{tag}"] = opens + math.exp(out.pop(f"log_u2{tag}"))
    return out


def switch_values(vals: dict, tag: str, to: str, alpha: float) -> dict:
    """A cycle's variables mapped onto the other branch at their common edge (forward-reverse
    with t3 = theta1 + 2 pi is continuous with a = theta1, b = t2); a cycle near the onset
    stays in its variables relative to it."""
    if f"dbeta{tag}" in vals:
        got = switch_values(absolute(vals, tag, alpha), tag, to, alpha)
        return near_onset(got, tag, alpha)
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
