"""The design NLP, assembled from the families (CasADi nlpsol + IPOPT), built once and cached.

An NLP is described by a :class:`Spec`: the free design variables, and its operating points
(:class:`Point`), each with a command (translation or rotation), a kind (``max``: a speed
omega of its own, a decision variable, inside the operating range; ``resolution``: the speed
omega_onset + delta_omega of the design) and a slip-pattern branch. Every point shares the
one set of design variables, so several modes (or, with per-point parameters, uncertainty
scenarios) can live in one NLP; :func:`spec_for` gives the single-mode specs the optimiser
uses. The objective is selected by parameters (``w_speed``, ``w_step``, ``w_res``), so one
solver serves every objective and setting:

    speed: -log(velocity at the point ""); step: -log(step there);
    resolution: log(step at the point "_res").

The log makes every multiplier a relative sensitivity. In the elastic problem (the
infeasibility diagnosis) the relaxations of the families are slack variables and their sum
is minimised.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from ..geometry import Command
from ..reduced import reduce
from . import families as fam
from .variables import Registry, design_params

KINDS = ("max", "resolution")
#: the resolution speed is kept inside the range by this much (relative): the cycle model
#: defines the resolution only when omega_onset + delta_omega <= omega_max, a test that an
#: optimum on that boundary would pass or fail by rounding
RES_SAFETY = 1e-8


@dataclass(frozen=True)
class Point:
    """One operating point of the NLP: a command, a kind and a slip-pattern branch.

    ``tag`` suffixes the names of its variables and constraint families ("" for the
    operating point of the speed, "_res" for the resolution). For designs that must work at
    several points (the multi-mode and robust designs of the next issue):

    ``speed_of``
        the tag of an earlier ``max`` point whose speed this one runs at, times the
        parameter ``speed_factor{tag}`` (1 by default; a speed error: 1 +- e), instead of a
        speed of its own;
    ``scenario``
        a name: the point sees the design with r, m, M, h_o, mu and I multiplied by the
        parameters ``factor_{name}_{k}`` (1 by default; an uncertainty scenario).
    """

    tag: str
    kind: str = "max"
    mode: str = "translation"
    branch: str = "forward-reverse"
    speed_of: str | None = None
    scenario: str | None = None

    def __post_init__(self):
        if self.kind not in KINDS or self.branch not in fam.BRANCHES:
            raise ValueError(f"point {self!r}: kind in {KINDS}, branch in {fam.BRANCHES}")
        if self.speed_of is not None and self.kind != "max":
            raise ValueError(f"point {self!r}: only a max point runs at another's speed")


@dataclass(frozen=True)
class Spec:
    """What an NLP contains (its cache key)."""

    free: tuple[str, ...]
    points: tuple[Point, ...]
    elastic: bool = False
    warm: bool = False  #: IPOPT's warm-start options (the start carries multipliers)
    verbose: bool = False  #: IPOPT prints its log

    def point(self, tag: str) -> Point | None:
        return next((p for p in self.points if p.tag == tag), None)

    def with_branch(self, tag: str, branch: str) -> Spec:
        pts = tuple(
            dataclasses.replace(p, branch=branch) if p.tag == tag else p for p in self.points
        )
        return Spec(self.free, pts, self.elastic, self.warm, self.verbose)

    def variant(self, **kw) -> Spec:
        base = dict(free=self.free, points=self.points, elastic=self.elastic, warm=self.warm)
        return Spec(**{**base, "verbose": self.verbose, **kw})

    @property
    def key(self) -> str:
        """A stable text key (for warm starts carried between processes)."""
        pts = ",".join(
            f"{p.tag or 'main'}:{p.kind}:{p.mode}:{p.branch}:{p.speed_of}:{p.scenario}"
            for p in self.points
        )
        return f"{'+'.join(self.free)}|{pts}|{'elastic' if self.elastic else 'normal'}"


def spec_for(free, mode: str, main: bool, res: bool, branches=("forward-reverse",) * 2) -> Spec:
    """The spec of a single-mode optimisation: the operating point "" (when ``main``) and
    the resolution point "_res" (when ``res``), with their branches."""
    pts = []
    if main:
        pts.append(Point("", "max", mode, branches[0]))
    if res:
        pts.append(Point("_res", "resolution", mode, branches[1]))
    return Spec(tuple(free), tuple(pts))


@dataclass
class Built:
    """A built NLP: the solver and where its variables, parameters and constraints are."""

    spec: Spec
    solver: object
    x_names: list
    x_index: dict
    p_index: dict
    rows: dict  #: constraint name -> rows of g
    kind: dict  #: constraint name -> "eq", "hard", "family"
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    eps_index: dict  #: family -> index in p (normal) or x (elastic)
    outputs: object  #: casadi Function (x, p) -> the named outputs
    constraints: object  #: casadi Function (x, p) -> g
    n_x: int
    n_p: int
    build_time_s: float

    @property
    def families(self) -> list[str]:
        return [k for k, v in self.kind.items() if v == "family"]


_CACHE: dict[Spec, Built] = {}


def build(spec: Spec) -> Built:
    """The NLP of a spec, built on first use and cached for the process."""
    if spec not in _CACHE:
        _CACHE[spec] = _build(spec)
    return _CACHE[spec]


#: the design parameters an uncertainty scenario scales
SCENARIO_PARAMS = ("r", "m", "M", "h_o", "mu", "I")


def scenario_params(ctx, params, name: str):
    """The design as a scenario sees it: SCENARIO_PARAMS times the parameters
    ``factor_{name}_{k}``."""
    scaled = {k: getattr(params, k) * ctx.par(f"factor_{name}_{k}") for k in SCENARIO_PARAMS}
    return dataclasses.replace(params, **scaled)


def _points(ctx, params, spec: Spec) -> tuple[dict, dict]:
    """Every operating point's limits and cycle; returns (outputs, reduced models by
    (mode, scenario))."""
    ca = ctx.reg.ca
    reds: dict[tuple, object] = {}
    outs: dict[str, object] = {}
    log_w: dict[str, object] = {}
    for pt in spec.points:
        key = (pt.mode, pt.scenario)
        if key not in reds:
            p = params if pt.scenario is None else scenario_params(ctx, params, pt.scenario)
            reds[key] = reduce(p, Command(pt.mode))
        red = reds[key]
        if pt.kind == "max" and pt.speed_of is not None:
            lw = log_w[pt.speed_of] + ca.log(ctx.par(f"speed_factor{pt.tag}"))
        elif pt.kind == "max":
            lw = fam.speed_variable(ctx, pt.tag)
        else:
            w_on = fam.onset(ctx, red, pt.tag)
            outs[f"omega_onset{pt.tag}"] = w_on
            lw = ca.log(w_on + ctx.par("delta_omega"))
        safe = lw + math.log1p(RES_SAFETY) if pt.kind == "resolution" else lw
        fam.within_limits(ctx, red, safe, pt.tag)
        step = fam.cycle(ctx, red, lw, pt.tag, pt.branch)
        log_w[pt.tag] = lw
        outs[f"omega{pt.tag}"] = ca.exp(lw)
        outs[f"step{pt.tag}"] = step
        outs[f"velocity{pt.tag}"] = step * ca.exp(lw) / (2.0 * math.pi)
    return outs, reds


def _metrics(ctx, outs: dict):
    """Limits on the other metrics and the objective (weights selected by parameters)."""
    ca = ctx.reg.ca
    f = 0.0
    if "step" in outs:
        lv, ls = ca.log(outs["velocity"]), ca.log(outs["step"])
        ctx.family("min_speed", lv - ctx.par("log_min_speed"))
        ctx.family("min_step", ls - ctx.par("log_min_step"))
        f = f - ctx.par("w_speed") * lv - ctx.par("w_step") * ls
    if "step_res" in outs:
        lr = ca.log(outs["step_res"])
        ctx.family("max_resolution", ctx.par("log_max_resolution") - lr)
        f = f + ctx.par("w_res") * lr
    return f


def ipopt_options(spec: Spec) -> dict:
    """IPOPT's options: tight tolerances (the result is confirmed to 1e-6 by the cycle
    model); warm starts take the multipliers and start near the end of the barrier path."""
    opts = {
        "ipopt.print_level": 5 if spec.verbose else 0,
        "print_time": False,
        "ipopt.sb": "yes",
        "ipopt.tol": 1e-10,
        "ipopt.constr_viol_tol": 1e-10,
        "ipopt.max_iter": 300,
        "ipopt.mu_strategy": "adaptive",
        "error_on_fail": False,
        "show_eval_warnings": False,
    }
    if spec.warm:  # monotone: mu_init is ignored by the adaptive strategy
        opts.update(
            {
                "ipopt.warm_start_init_point": "yes",
                "ipopt.warm_start_bound_push": 1e-9,
                "ipopt.warm_start_slack_bound_push": 1e-9,
                "ipopt.warm_start_mult_bound_push": 1e-9,
                "ipopt.mu_strategy": "monotone",
                "ipopt.mu_init": 1e-6,
            }
        )
    return opts


def _build(spec: Spec) -> Built:
    import casadi as ca

    t0 = time.perf_counter()
    reg = Registry(ca)
    ctx = fam.Context(reg, spec.elastic)
    params = design_params(reg, spec.free)
    for name in ("margin", "delta_omega"):
        ctx.par(name)
    outs, reds = _points(ctx, params, spec)
    fam.slip_before_tip(ctx, reds[(spec.points[0].mode, spec.points[0].scenario)])
    fam.geometry(ctx, params)
    f = _metrics(ctx, outs)
    if spec.elastic:
        f = sum(ctx.eps.values())
    x, p, g = reg.vectors()
    solver = ca.nlpsol("vibro_opt", "ipopt", {"x": x, "p": p, "f": f, "g": g}, ipopt_options(spec))
    names = sorted(outs)
    out_fun = ca.Function("outputs", [x, p], [outs[n] for n in names], ["x", "p"], names)
    index = reg.x_index if spec.elastic else reg.p_index
    lbx, ubx, lbg, ubg = reg.bounds()
    return Built(
        spec=spec,
        solver=solver,
        x_names=list(reg.x_names),
        x_index=reg.x_index,
        p_index=reg.p_index,
        rows=dict(reg.rows),
        kind=dict(reg.kind),
        lbx=lbx,
        ubx=ubx,
        lbg=lbg,
        ubg=ubg,
        eps_index={k: index[f"eps_{k}"] for k in ctx.eps},
        outputs=out_fun,
        constraints=ca.Function("constraints", [x, p], [g], ["x", "p"], ["g"]),
        n_x=int(x.numel()),
        n_p=int(p.numel()),
        build_time_s=time.perf_counter() - t0,
    )
