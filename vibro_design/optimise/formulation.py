"""The design NLP, assembled from the families (CasADi nlpsol + IPOPT), built once and cached.

An NLP is described by a :class:`Spec`: the free design variables, and its operating points
(:class:`Point`), each with a command (translation or rotation), a kind and a slip-pattern
branch:

``max``
    a speed omega of its own (a decision variable, or another point's speed times a factor
    plus an offset: a speed error), inside the operating range, with its steady cycle;
``resolution``
    the speed omega_onset + delta_omega of the design, inside the range, with its cycle;
``limits``
    another point's speed times a factor plus an offset, inside the range (no cycle);
``motion``
    another point's speed times a factor plus an offset, above the net-motion onset.

Every point shares the one set of design variables; a point with a ``scenario`` sees the
design moved by that scenario's factors and offsets (parameters), so several modes and
uncertainty scenarios live in one NLP (multi-mode and robust design,
:mod:`~vibro_design.optimise.points`). A point's ``metric`` puts its velocity (``speed``) or
its step (``resolution``) into a group of its ``role`` (``main``: the objective's mode,
``req``: a required mode): a group's value is its worst member, by an epigraph variable when
it has several (the smallest velocity, the largest step). The objective is selected by
parameters (``w_speed``, ``w_step``, ``w_res``), so one solver serves every objective and
setting:

    speed: -log(speed of the main group); step: -log(its step);
    resolution: log(the main resolution group's step).

Without metrics (the single-mode specs of :func:`spec_for`), the point "" is the speed and
"_res" the resolution. The log makes every multiplier a relative sensitivity. In the elastic
problem (the infeasibility diagnosis) the relaxations of the families are slack variables
and their sum is minimised.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..geometry import Command
from ..reduced import reduce
from . import families as fam
from . import graph_cache  # hashes the package's source now, beside the kernel's import
from .variables import Registry, design_params

KINDS = ("max", "resolution", "limits", "motion")
METRICS = (None, "speed", "resolution")
ROLES = ("main", "req")
#: the resolution speed is kept inside the range by this much (relative): the cycle model
#: defines the resolution only when omega_onset + delta_omega <= omega_max, a test that an
#: optimum on that boundary would pass or fail by rounding
RES_SAFETY = 1e-8


@dataclass(frozen=True)
class Point:
    """One operating point of the NLP: a command, a kind and a slip-pattern branch.

    ``tag`` suffixes the names of its variables and constraint families ("" for the
    operating point of the speed, "_res" for the resolution).

    ``speed_of``
        the tag of an earlier ``max`` point whose speed omega this one runs at, as omega f +
        o with the parameters ``speed_factor{tag}`` (1 by default) and ``speed_offset{tag}``
        (0): a speed error, relative or absolute; required by ``limits`` and ``motion``;
    ``scenario``
        a name: the point sees the design moved by the parameters ``factor_{name}_{k}`` (1)
        and ``offset_{name}_{k}`` (0) (:func:`vibro_design.robust.uncertainty.
        scenario_params`: an uncertainty scenario);
    ``metric``, ``role``
        the group (``speed`` or ``resolution``) of a mode (``main`` or ``req``) whose worst
        member is the metric (see module docstring).
    """

    tag: str
    kind: str = "max"
    mode: str = "translation"
    branch: str = "forward-reverse"
    speed_of: str | None = None
    scenario: str | None = None
    metric: str | None = None
    role: str = "main"

    def __post_init__(self):
        ok = self.kind in KINDS and self.branch in fam.BRANCHES and self.metric in METRICS
        if not ok or self.role not in ROLES:
            raise ValueError(
                f"point {self!r}: kind in {KINDS}, branch in {fam.BRANCHES}, metric in "
                f"{METRICS}, role in {ROLES}"
            )
        if self.speed_of is not None and self.kind == "resolution":
            raise ValueError(f"point {self!r}: a resolution point runs at its onset")
        if self.speed_of is None and self.kind in ("limits", "motion"):
            raise ValueError(f"point {self!r}: a {self.kind} point runs at another's speed")

    @property
    def has_cycle(self) -> bool:
        """The point carries a steady cycle (its angles, its branch)."""
        return self.kind in ("max", "resolution")


@dataclass(frozen=True)
class Spec:
    """What an NLP contains (its cache key)."""

    free: tuple[str, ...]
    points: tuple[Point, ...]
    elastic: bool = False
    warm: bool = False  #: IPOPT's warm-start options (the start carries multipliers)
    verbose: bool = False  #: IPOPT prints its log
    #: the resolution points' cycles in variables relative to the onset (``families.cycle``)
    near_onset: bool = False

    def point(self, tag: str) -> Point | None:
        return next((p for p in self.points if p.tag == tag), None)

    def groups(self) -> dict:
        """role -> {"speed": [tags], "resolution": [tags]}: the points whose worst member
        is each metric (without metrics: "" is the main speed, "_res" the resolution)."""
        out = {r: {"speed": [], "resolution": []} for r in ROLES}
        if any(p.metric for p in self.points):
            for p in self.points:
                if p.metric:
                    out[p.role][p.metric].append(p.tag)
        else:
            for tag, metric in (("", "speed"), ("_res", "resolution")):
                if self.point(tag) is not None:
                    out["main"][metric].append(tag)
        return out

    def with_branch(self, tag: str, branch: str) -> Spec:
        pts = tuple(
            dataclasses.replace(p, branch=branch) if p.tag == tag else p for p in self.points
        )
        return dataclasses.replace(self, points=pts)

    def variant(self, **kw) -> Spec:
        return dataclasses.replace(self, **kw)

    @property
    def key(self) -> str:
        """A stable text key (for warm starts carried between processes)."""
        pts = ",".join(
            f"{p.tag or 'main'}:{p.kind}:{p.mode}:{p.branch}:{p.speed_of}:{p.scenario}"
            for p in self.points
        )
        kind = ("elastic" if self.elastic else "normal") + (
            "|near-onset" if self.near_onset else ""
        )
        return f"{'+'.join(self.free)}|{pts}|{kind}"


def spec_for(
    free, mode: str, main: bool, res: bool, branches=("forward-reverse",) * 2, near_onset=False
) -> Spec:
    """The spec of a single-mode optimisation: the operating point "" (when ``main``) and
    the resolution point "_res" (when ``res``), with their branches."""
    pts = []
    if main:
        pts.append(Point("", "max", mode, branches[0]))
    if res:
        pts.append(Point("_res", "resolution", mode, branches[1]))
    return Spec(tuple(free), tuple(pts), near_onset=near_onset)


@dataclass
class Graph:
    """An NLP's functions and where its variables, parameters and constraints are: what the
    kernel on CasADi symbols gives, before IPOPT (the part kept on disk,
    :mod:`.graph_cache`)."""

    nlp: object  #: casadi Function (x, p) -> (f, g)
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

    _FUNCTIONS: ClassVar[tuple] = ("nlp", "outputs", "constraints")
    _ARRAYS: ClassVar[tuple] = ("lbx", "ubx", "lbg", "ubg")

    def to_data(self) -> dict:
        """The graph's fields as JSON data (the functions serialised by CasADi)."""
        out = {}
        for f in dataclasses.fields(Graph):
            v = getattr(self, f.name)
            if f.name in Graph._FUNCTIONS:
                v = v.serialize()
            elif f.name in Graph._ARRAYS:
                v = v.tolist()
            out[f.name] = v
        return out

    @staticmethod
    def from_data(data: dict) -> Graph:
        """The graph of :meth:`to_data`'s data; ValueError when its parts disagree in size."""
        import casadi as ca

        kw = {}
        for f in dataclasses.fields(Graph):
            v = data[f.name]
            if f.name in Graph._FUNCTIONS:
                v = ca.Function.deserialize(v)
            elif f.name in Graph._ARRAYS:
                v = np.array(v, float)
            kw[f.name] = v
        g = Graph(**kw)
        n_g = g.nlp.size1_out(1)
        sizes = (len(g.lbx), len(g.ubx), len(g.x_names), g.nlp.size1_in(0), g.n_x,
                 len(g.lbg), len(g.ubg), g.constraints.size1_out(0), g.nlp.size1_in(1),
                 g.outputs.size1_in(1), g.constraints.size1_in(1))  # fmt: skip
        if sizes != (g.n_x,) * 5 + (n_g,) * 3 + (g.n_p,) * 3:
            raise ValueError(f"the graph's parts disagree in size: {sizes}")
        return g


@dataclass
class Built(Graph):
    """A built NLP: its graph and IPOPT's solver of it."""

    spec: Spec = None
    solver: object = None
    build_time_s: float = 0.0

    @property
    def families(self) -> list[str]:
        return [k for k, v in self.kind.items() if v == "family"]


_CACHE: dict[Spec, Built] = {}
_GRAPHS: dict[Spec, Graph] = {}


def build(spec: Spec) -> Built:
    """The NLP of a spec, built on first use and cached for the process."""
    if spec not in _CACHE:
        from ..interrupts import through

        _CACHE[spec] = through(_build, spec)
    return _CACHE[spec]


def graph(spec: Spec) -> Graph:
    """The graph of a spec (shared by its warm and cold, quiet and verbose solvers): from
    this process's cache, else from the disk's (:mod:`.graph_cache`), else built."""
    key = spec.variant(warm=False, verbose=False)
    if key not in _GRAPHS:
        gr = graph_cache.load(key, Graph.from_data)
        if gr is None:
            gr = _graph(key)
            graph_cache.save(key, gr.to_data)
        _GRAPHS[key] = gr
    return _GRAPHS[key]


def scenario_params(ctx, params, name: str):
    """The design as a scenario sees it: every parameter moved to x f + o by the
    parameters ``factor_{name}_{k}`` and ``offset_{name}_{k}``, through the one mapping of
    :func:`vibro_design.robust.uncertainty.scenario_params`."""
    from ..robust.uncertainty import SCENARIO_PARAMS
    from ..robust.uncertainty import scenario_params as move

    f = {k: ctx.par(f"factor_{name}_{k}") for k in SCENARIO_PARAMS}
    o = {k: ctx.par(f"offset_{name}_{k}") for k in SCENARIO_PARAMS}
    return move(params, f, o, ctx.par("I_plate"), ctx.par("I_fixed"), ctx.par("I_uncertain"))


def _speed_of(ctx, log_w: dict, pt: Point):
    """log omega of a point that runs at another's speed: log(omega_ref f + o)."""
    ca = ctx.reg.ca
    w = ca.exp(log_w[pt.speed_of]) * ctx.par(f"speed_factor{pt.tag}")
    return ca.log(w + ctx.par(f"speed_offset{pt.tag}"))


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
        if pt.kind == "resolution":
            w_on, b_on = fam.onset(ctx, red, pt.tag)
            outs[f"omega_onset{pt.tag}"] = w_on
            lw = ca.log(w_on + ctx.par("delta_omega"))
        elif pt.speed_of is not None:
            lw = _speed_of(ctx, log_w, pt)
        else:
            lw = fam.speed_variable(ctx, pt.tag)
        log_w[pt.tag] = lw
        outs[f"omega{pt.tag}"] = ca.exp(lw)
        if pt.kind == "motion":
            w_on, _ = fam.onset(ctx, red, pt.tag)
            outs[f"omega_onset{pt.tag}"] = w_on
            ctx.family(f"motion{pt.tag}", lw - ca.log(w_on))
            continue
        safe = lw + math.log1p(RES_SAFETY) if pt.kind == "resolution" else lw
        fam.within_limits(ctx, red, safe, pt.tag)
        if pt.kind == "limits":
            continue
        near = b_on if pt.kind == "resolution" and spec.near_onset else None
        step = fam.cycle(ctx, red, lw, pt.tag, pt.branch, near)
        outs[f"step{pt.tag}"] = step
        outs[f"velocity{pt.tag}"] = step * ca.exp(lw) / (2.0 * math.pi)
    return outs, reds


def _worst(ctx, logs: list, name: str, sense: float):
    """The worst of several logs: itself for one, else an epigraph variable t with
    sense (log_i - t) >= 0 (sense +1: t is the smallest, -1: the largest)."""
    if len(logs) == 1:
        return logs[0]
    ca = ctx.reg.ca
    t = ctx.reg.var(name)
    ctx.reg.add(name, ca.vertcat(*[sense * (v - t) for v in logs]), 0.0, math.inf, "hard")
    return t


def _metrics(ctx, outs: dict, spec: Spec):
    """The groups' metrics (outputs ``metric_*``), the limits on them and the objective
    (weights selected by parameters)."""
    ca = ctx.reg.ca
    f = 0.0
    for role, g in spec.groups().items():
        sfx = "" if role == "main" else "_req"
        if g["speed"]:
            lv = _worst(ctx, [ca.log(outs[f"velocity{t}"]) for t in g["speed"]],
                        f"log_worst_speed{sfx}", 1.0)  # fmt: skip
            ctx.family(f"min_speed{sfx}", lv - ctx.par(f"log_min_speed{sfx}"))
            outs[f"metric_speed{sfx}"] = ca.exp(lv)
            if role == "main":
                # the group shares one speed: step = velocity 2 pi / omega
                ls = lv - ca.log(outs[f"omega{g['speed'][0]}"]) + math.log(2.0 * math.pi)
                ctx.family("min_step", ls - ctx.par("log_min_step"))
                outs["metric_step"] = ca.exp(ls)
                f = f - ctx.par("w_speed") * lv - ctx.par("w_step") * ls
        if g["resolution"]:
            lr = _worst(ctx, [ca.log(outs[f"step{t}"]) for t in g["resolution"]],
                        f"log_worst_resolution{sfx}", -1.0)  # fmt: skip
            ctx.family(f"max_resolution{sfx}", ctx.par(f"log_max_resolution{sfx}") - lr)
            outs[f"metric_resolution{sfx}"] = ca.exp(lr)
            if role == "main":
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


def _graph(spec: Spec) -> Graph:
    import casadi as ca

    reg = Registry(ca)
    ctx = fam.Context(reg, spec.elastic)
    params = design_params(reg, spec.free)
    for name in ("margin", "delta_omega"):
        ctx.par(name)
    outs, reds = _points(ctx, params, spec)
    fam.slip_before_tip(ctx, reds[(spec.points[0].mode, spec.points[0].scenario)])
    fam.geometry(ctx, params)
    f = _metrics(ctx, outs, spec)
    if spec.elastic:
        f = sum(ctx.eps.values())
    x, p, g = reg.vectors()
    nlp = ca.Function("nlp", [x, p], [f, g], ["x", "p"], ["f", "g"])
    names = sorted(outs)
    index = reg.x_index if spec.elastic else reg.p_index
    lbx, ubx, lbg, ubg = reg.bounds()
    return Graph(
        nlp=nlp,
        x_names=list(reg.x_names),
        x_index=dict(reg.x_index),
        p_index=dict(reg.p_index),
        rows=dict(reg.rows),
        kind=dict(reg.kind),
        lbx=lbx,
        ubx=ubx,
        lbg=lbg,
        ubg=ubg,
        eps_index={k: index[f"eps_{k}"] for k in ctx.eps},
        outputs=ca.Function("outputs", [x, p], [outs[n] for n in names], ["x", "p"], names),
        constraints=ca.Function("constraints", [x, p], [g], ["x", "p"], ["g"]),
        n_x=int(x.numel()),
        n_p=int(p.numel()),
    )


def _build(spec: Spec) -> Built:
    import casadi as ca

    t0 = time.perf_counter()
    gr = graph(spec)
    solver = ca.nlpsol("vibro_opt", "ipopt", gr.nlp, ipopt_options(spec))
    fields = {f.name: getattr(gr, f.name) for f in dataclasses.fields(Graph)}
    return Built(**fields, spec=spec, solver=solver, build_time_s=time.perf_counter() - t0)
