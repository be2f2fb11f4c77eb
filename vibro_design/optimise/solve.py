"""Solving the design NLP: settings, parameter and bound vectors, one IPOPT run, a start
with its branch walk, and the multistart.

Branch walk: a start solves the NLP in the slip-pattern branch that the cycle model finds at
its start design (per operating point). When the solution lies on the edge of its branch
(``pattern_edge`` active: the forward-reverse cycle's stick has shrunk to nothing, or the
continuous cycle's forward slip starts where the window opens) the optimum may lie beyond
it, so the other branch is solved from that point, where both describe the same cycle.
Every run is kept; :func:`rank` orders them, and the optimiser keeps the best one that the
cycle model confirms.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..geometry import Command
from ..interrupts import checkpoint, through
from ..reduced import reduce
from ..settings import DELTA_OMEGA, MARGIN, check_delta_omega, check_margin
from . import formulation as fm
from .guess import initial_values, switch_values
from .points import Factors, parameter_values, points
from .variables import fixed_values, from_z, to_z

OBJECTIVES = ("speed", "resolution", "step")
MODES = ("translation", "rotation")
SIZE_RULES = ("side", "area", "both")
FEAS_TOL = 1e-7  #: a run counts as feasible below this violation (constraints are O(1))
EDGE_TOL = 1e-6  #: a branch edge within this [rad] is active


@dataclass(frozen=True)
class Settings:
    """The options of one optimisation (SI; rotation: rad, rad/s)."""

    objective: str = "speed"
    min_speed: float | None = None
    max_resolution: float | None = None
    min_step: float | None = None
    delta_omega: float = DELTA_OMEGA
    margin: float = MARGIN
    size_rule: str = "side"
    mode: str = "translation"
    #: the other modes that must have an operating range (multi-mode design)
    require: tuple = ()
    #: limits on the required mode's speed and resolution (its units)
    req_min_speed: float | None = None
    req_max_resolution: float | None = None
    #: robust design: the uncertainty box and speed error (None: nominal)
    uncertainty: object = None
    #: robust design: the scenarios of the NLP (:class:`~.points.Scenario`)
    scenarios: tuple = ()

    def __post_init__(self):
        if self.objective not in OBJECTIVES:
            raise InputError(
                f"objective {self.objective!r}: must be one of {', '.join(OBJECTIVES)}",
                "objective",
            )
        if self.mode not in MODES:
            raise InputError(f"mode {self.mode!r}: must be one of {', '.join(MODES)}", "mode")
        req = tuple(dict.fromkeys(self.require))
        for m in req:
            if m not in MODES or m == self.mode:
                raise InputError(
                    f"require {m!r}: must be the other mode ("
                    f"{', '.join(x for x in MODES if x != self.mode)})",
                    "require",
                )
        object.__setattr__(self, "require", req)
        for name in ("min_speed", "max_resolution", "min_step", "req_min_speed",
                     "req_max_resolution"):  # fmt: skip
            v = getattr(self, name)
            if v is not None and not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise InputError(f"{name} {v!r}: must be a number > 0", name)
        check_delta_omega(self.delta_omega)
        check_margin(self.margin)
        if self.size_rule not in SIZE_RULES:
            raise InputError(
                f"size_rule {self.size_rule!r}: must be one of {', '.join(SIZE_RULES)}",
                "size_rule",
            )

    @property
    def main(self) -> bool:
        """The NLP has the operating point at omega_max."""
        return self.objective in ("speed", "step") or self.min_speed or self.min_step

    @property
    def res(self) -> bool:
        """The NLP has the resolution point at omega_onset + delta_omega."""
        return self.objective == "resolution" or self.max_resolution is not None

    @property
    def robust(self) -> bool:
        return self.uncertainty is not None

    @property
    def single(self) -> bool:
        """One mode, nominal: the original single-mode NLP."""
        return not self.require and not self.robust

    def spec(self, free) -> fm.Spec:
        """The NLP's spec; the resolution objective's has its cycles near the onset in
        variables relative to it (``families.cycle``; the speed's problems, warm-started
        along a front, are left in absolute angles)."""
        near = self.objective == "resolution"
        if self.single:
            return fm.spec_for(free, self.mode, bool(self.main), bool(self.res), near_onset=near)
        return fm.Spec(tuple(free), points(self), near_onset=near)


# ------------------------------------------------------------------------- vectors
def parameters(b: fm.Built, space, st: Settings) -> np.ndarray:
    """The parameter vector of a built NLP for a space and settings (relaxations 0)."""
    c = space.constraints
    vals = {
        **fixed_values(space),
        "margin": st.margin,
        "delta_omega": st.delta_omega,
        "log_min_speed": math.log(st.min_speed) if st.min_speed else 0.0,
        "log_min_step": math.log(st.min_step) if st.min_step else 0.0,
        "log_max_resolution": math.log(st.max_resolution) if st.max_resolution else 0.0,
        "log_min_speed_req": math.log(st.req_min_speed) if st.req_min_speed else 0.0,
        "log_max_resolution_req": (
            math.log(st.req_max_resolution) if st.req_max_resolution else 0.0
        ),
        **{k: c[k] for k in ("max_side", "max_area", "motor_length", "motor_diameter")},
        **{k: c[k] for k in ("base_clearance", "ground_clearance")},
        "w_speed": 1.0 if st.objective == "speed" else 0.0,
        "w_step": 1.0 if st.objective == "step" else 0.0,
        "w_res": 1.0 if st.objective == "resolution" else 0.0,
    }
    if not st.single:
        vals.update(parameter_values(b.spec, st))
    p = np.zeros(b.n_p)
    for k, i in b.p_index.items():
        if k in vals:
            p[i] = vals[k]
        elif k.startswith(("fixed_", "factor_", "speed_factor")):
            p[i] = 1.0  # a free variable's unused slot; a nominal scenario; the speed itself
    return p


def disabled_families(b: fm.Built, st: Settings) -> set:
    """Families switched off by the settings (their rows get lbg = -inf)."""
    limits = (
        ("min_speed", st.min_speed),
        ("min_step", st.min_step),
        ("max_resolution", st.max_resolution),
        ("min_speed_req", st.req_min_speed),
        ("max_resolution_req", st.req_max_resolution),
    )
    off = {name for name, v in limits if v is None}
    off.add({"side": "size_area", "area": "size_side", "both": ""}[st.size_rule])
    return {f for f in off if f in b.rows}


def bounds(b: fm.Built, space, st: Settings):
    """(lbx, ubx, lbg, ubg): the design variables' box from the space, the rest structural."""
    lbx, ubx = b.lbx.copy(), b.ubx.copy()
    for k in b.spec.free:
        lo, hi = space.bounds[k]
        i = b.x_index[k]
        lbx[i], ubx[i] = to_z(k, lo), to_z(k, hi)
    lbg, ubg = b.lbg.copy(), b.ubg.copy()
    off = disabled_families(b, st)
    for f in off:
        lbg[b.rows[f]] = -np.inf
    if b.spec.elastic:
        for f in off:
            ubx[b.eps_index[f]] = 0.0
    return lbx, ubx, lbg, ubg


# ----------------------------------------------------------------------------- a run
@dataclass
class Run:
    """One IPOPT run from one start."""

    spec: fm.Spec
    x: np.ndarray
    f: float
    lam_x: np.ndarray
    lam_g: np.ndarray
    lam_p: np.ndarray
    g: np.ndarray
    status: str
    converged: bool
    feasible: bool
    violation: float
    iterations: int
    time_s: float
    start: int
    note: str = ""
    x0: np.ndarray | None = field(default=None, repr=False)

    @property
    def built(self) -> fm.Built:
        return fm.build(self.spec)

    def values(self) -> dict[str, float]:
        """Variable name -> value (scaled: log, a / A_SCALE, radians)."""
        return dict(zip(self.built.x_names, map(float, self.x)))

    def design_values(self) -> dict[str, float]:
        """The free design variables [SI]."""
        return {k: from_z(k, self.x[self.built.x_index[k]]) for k in self.spec.free}

    def slack(self, name: str) -> float:
        """Smallest slack of a constraint's rows (inf when it has none)."""
        b = self.built
        rows = b.rows.get(name)
        return float(np.min(self.g[rows] - b.lbg[rows])) if rows else math.inf


def violation(g, x, bnds) -> float:
    """Largest constraint or bound violation (constraints are scaled to O(1))."""
    lbx, ubx, lbg, ubg = bnds
    v = np.maximum(np.maximum(lbg - g, 0.0), g - ubg)
    vx = np.maximum(np.maximum(lbx - x, 0.0), x - ubx)
    return float(max(np.max(v, initial=0.0), np.max(vx, initial=0.0)))


def run(b: fm.Built, x0, p, bnds, start: int = 0, lam=None, note: str = "") -> Run:
    """One IPOPT solve from x0 (and, for a warm start, the multipliers ``lam``)."""
    checkpoint()  # a Ctrl-C noted during the last start stops here, between solves
    t0 = time.perf_counter()
    lbx, ubx, lbg, ubg = bnds
    x0 = np.clip(np.asarray(x0, float), lbx, ubx)
    args = dict(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
    if lam is not None:
        args.update(lam_x0=lam[0], lam_g0=lam[1])
    sol = through(b.solver, **args)
    stats = b.solver.stats()
    x, g, f = np.array(sol["x"]).ravel(), np.array(sol["g"]).ravel(), float(sol["f"])
    viol = violation(g, x, bnds)
    # IPOPT relaxes the bounds (bound_relax_factor): a solution a hair past a bound is at it
    # (the cycle model's confirmation is of this design)
    x = np.clip(x, lbx, ubx)
    ok = np.all(np.isfinite(x)) and math.isfinite(f)
    return Run(
        spec=b.spec,
        x=x,
        f=f if ok else math.inf,
        lam_x=np.array(sol["lam_x"]).ravel(),
        lam_g=np.array(sol["lam_g"]).ravel(),
        lam_p=np.array(sol["lam_p"]).ravel(),
        g=g,
        status=str(stats.get("return_status", "unknown")),
        converged=bool(stats.get("success", False)) and ok,
        feasible=bool(ok and viol <= FEAS_TOL),
        violation=viol,
        iterations=int(stats.get("iter_count", 0)),
        time_s=time.perf_counter() - t0,
        start=start,
        note=note,
        x0=x0,
    )


def rank(r: Run):
    """Feasible and converged first, then the best objective."""
    return (not r.feasible, not r.converged, r.f if math.isfinite(r.f) else math.inf)


# --------------------------------------------------------------------------- starts
def x_from_values(b: fm.Built, vals: dict) -> np.ndarray | None:
    """The x vector of a built NLP from values by name (None when one is missing)."""
    if any(n not in vals for n in b.x_names):
        return None
    return np.array([vals[n] for n in b.x_names], float)


def _alpha(space, st: Settings, r: Run, pt) -> float:
    """alpha of a point's cycle at a run's design (its scenario applied)."""
    from ..design import Params
    from .guess import point_params

    d = space.design(r.design_values())
    p = point_params(Params.of([d]), [d], pt, Factors(st))
    return float(np.asarray(reduce(p, Command(pt.mode)).alpha).ravel()[0])


def walk(space, st: Settings, r: Run, p_of, log=None) -> list[Run]:
    """Runs in the other branch of every point whose branch edge is active at r."""
    out = []
    cur = r
    for pt in r.spec.points:
        if not (cur.converged and cur.feasible) or cur.slack(f"pattern_edge{pt.tag}") > EDGE_TOL:
            continue
        other = "continuous" if pt.branch == "forward-reverse" else "forward-reverse"
        spec = cur.spec.with_branch(pt.tag, other).variant(warm=False)
        vals = switch_values(cur.values(), pt.tag, other, _alpha(space, st, cur, pt))
        b = fm.build(spec)
        note = f"{pt.tag or 'operating point'} -> {other}"
        if log:
            log(f"start {r.start + 1}: the branch edge is active; solving {note}")
        nxt = run(b, x_from_values(b, vals), p_of(b), bounds(b, space, st), r.start, note=note)
        out.append(nxt)
        if nxt.converged and nxt.feasible and nxt.f <= cur.f + 1e-12:
            cur = nxt
    return out


def cold_starts(space, st: Settings, designs, p_of, log=None, verbose=False, skip=(),
                guesses=None):  # fmt: skip
    """Runs from start designs (their cycles from the cycle model in one call, unless
    ``guesses`` gives them: :func:`.guess.initial_values` of ``designs``), each with its
    walk; the starts numbered in ``skip`` are left out."""
    base = st.spec(space.free).variant(verbose=verbose)
    todo = [i for i in range(len(designs)) if i not in skip]
    if not todo:
        return []
    if guesses is not None:
        guesses = [guesses[i] for i in todo]
    else:
        guesses = initial_values(
            [designs[i] for i in todo], base, st.margin, st.delta_omega, Factors(st)
        )
    runs = []
    for i, got in zip(todo, guesses):
        if got is not None:
            runs += _cold(space, st, base, got, i, p_of, log)
    return runs


def _cold(space, st: Settings, base, got, start: int, p_of, log=None):
    """Runs from one start: its branches from the cycle model, then the walk."""
    vals, branches = got
    spec = base
    for tag, br in branches.items():
        spec = spec.with_branch(tag, br)
    b = fm.build(spec)
    if log:
        log(
            f"start {start + 1}: " + ", ".join(f"{t or 'omega'} {br}" for t, br in branches.items())
        )
    r = run(b, x_from_values(b, vals), p_of(b), bounds(b, space, st), start)
    return [r, *walk(space, st, r, p_of, log)]


def _spec(base: fm.Spec, branches: dict) -> fm.Spec:
    for tag, br in branches.items():
        base = base.with_branch(tag, br)
    return base


def warm_runs(space, st: Settings, solution: dict, p_of, log=None, verbose=False):
    """A start from a previous solution (its variables and multipliers, by name).

    The solution's design is clipped into this space's box; its branches are kept; variables
    it lacks (another kind of problem) come from the cycle model at its design. When the NLP
    is the same (same spec key) its multipliers are passed with IPOPT's warm-start options.
    Returns [] when the solution's design does not move.
    """
    sol_design = solution.get("design", {})
    vals_si = {k: min(max(sol_design.get(k, lo), lo), hi) for k, (lo, hi) in space.bounds.items()}
    base = st.spec(space.free).variant(verbose=verbose)
    branches = {t: b for t, b in solution.get("branches", {}).items() if base.point(t)}
    vals = {**solution.get("x", {}), **{k: to_z(k, v) for k, v in vals_si.items()}}
    lacks = len(branches) < len(base.points)
    if not lacks:
        lacks = x_from_values(fm.build(_spec(base, branches)), vals) is None
    if lacks:
        # another kind of problem: what the solution lacks comes from the cycle model
        design = space.design(vals_si)
        got = initial_values([design], base, st.margin, st.delta_omega, Factors(st))[0]
        if got is not None:
            vals = {**got[0], **vals}
            branches = {**got[1], **branches}
    if len(branches) < len(base.points):
        return []
    spec = _spec(base, branches)
    same = solution.get("spec") == spec.key and solution.get("lam_g") is not None
    b = fm.build(spec.variant(warm=same))
    x0 = x_from_values(b, vals)
    if x0 is None:
        return []
    lam = None
    if same and len(solution["lam_g"]) == b.lbg.size:
        lam_x = np.array([solution.get("lam_x", {}).get(n, 0.0) for n in b.x_names], float)
        lam = (lam_x, np.asarray(solution["lam_g"], float))
    if log:
        log(f"warm start ({'with multipliers' if lam is not None else 'values only'})")
    r = run(b, x0, p_of(b), bounds(b, space, st), 0, lam=lam, note="warm start")
    return [r, *walk(space, st, r, p_of, log)]
