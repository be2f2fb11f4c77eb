"""The design NLP (CasADi nlpsol + IPOPT): building, solving, multistart.

Decision variables
    z_k = log(x_k) for the free positive design variables (r, m, M, l, h_o, mu), z_a = 6 a for
    the offset ratio (which may be 0); log(omega) and the cycle angles th1, th2, th3 at the
    operating point; for the resolution, log(omega_onset), the onset's th1 and a second cycle
    (th1, th2, th3) at omega_onset + delta_omega.
Constraints (see :mod:`vibro_design.optimise.model`)
    the cycle equations f1-f3 and the phase-pattern constraints at each cycle; tipping (every
    normal reaction >= 0 over the whole cycle, closed form) at omega / (1 - margin); lift-off;
    the motor limit; the slip-before-tip condition (13) in its derived form (the reactions stay
    positive at omega_sl_min / (1 - margin)); the size rule; the motors fit on the base; h_o
    above the motor radius plus clearance and above r; optional limits on speed, step and
    resolution.
Relaxations
    every inequality family c carries a relaxation parameter eps_c (0 in a normal solve), so
    that nlpsol's parameter multipliers lam_p give the sensitivity of the objective to a
    relative relaxation of that constraint. In the elastic problem (infeasibility diagnosis,
    :mod:`vibro_design.optimise.explain`) the eps_c are slack variables >= 0 and their sum is
    minimised.
Objective
    speed: -log(velocity at omega); step: -log(step at omega); resolution: log(step at
    omega_onset + delta_omega). The log makes every multiplier a relative sensitivity.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..design import DESIGN_VARIABLES, Design
from ..errors import InputError
from ..settings import DELTA_OMEGA, check_delta_omega, check_margin
from . import model as mdl
from .space import DesignSpace

OBJECTIVES = ("speed", "resolution", "step")
A_SCALE = 1.0 / 6.0  #: z_a = a / A_SCALE
N_PATH = 16  #: samples per slip phase for the first-crossing path constraints
LOG_OMEGA_BOUNDS = (math.log(1.0), math.log(1e5))  #: [log rad/s]
SIN120 = math.sin(2.0 * math.pi / 3.0)

#: inequality families: name -> description (for the active set and the diagnosis)
FAMILIES = {
    "tipping": "tipping (a normal reaction reaches zero) at omega_max",
    "lift-off": "lift-off at omega_max",
    "motor": "the motor's speed limit at omega_max",
    "slip_before_tip": "slip before tipping (eq. 13, derived form)",
    "pattern": "the forward-reverse phase pattern at omega_max",
    "tipping_res": "tipping at the resolution speed omega_onset + delta_omega",
    "lift-off_res": "lift-off at the resolution speed",
    "motor_res": "the motor limit at the resolution speed",
    "pattern_res": "the forward-reverse phase pattern at the resolution speed",
    "size_side": "the size rule: side l <= max_side",
    "size_area": "the size rule: base area <= max_area",
    "motors_on_base": "the motors rest on the base (tip radius + motor_length/2 <= H/3)",
    "motors_clear": "the motors clear each other at the centre (2aH sin120 >= motor_diameter)",
    "motor_height": "h_o >= motor radius + base_clearance",
    "imbalance_clearance": "the imbalance mass clears the ground (h_o >= r + ground_clearance)",
    "min_speed": "speed >= min_speed",
    "min_step": "step >= min_step",
    "max_resolution": "resolution <= max_resolution",
}

_P_NAMES = (
    *(f"fixed_{k}" for k in DESIGN_VARIABLES),
    "g",
    "omega_motor",
    "margin",
    "delta_omega",
    "rigid",
    "log_min_speed",
    "log_min_step",
    "log_max_resolution",
    "max_side",
    "max_area",
    "motor_length",
    "motor_diameter",
    "base_clearance",
    "ground_clearance",
)


@dataclass
class Built:
    """A built NLP: the solver and the layout of its variables, constraints and parameters."""

    solver: object
    elastic: bool
    free: tuple
    main: bool
    res: bool
    x_index: dict  #: variable name -> index in x
    g_slices: dict  #: family or equality name -> slice in g
    g_kind: dict  #: name -> "eq", "hard", or "family"
    lbg: np.ndarray
    ubg: np.ndarray
    p_index: dict  #: parameter name -> index in p
    eps_index: dict  #: family -> index in p (normal) or x (elastic)
    outputs: object  #: casadi Function (x, p) -> [omega, step, velocity, res, omega_res, ...]
    n_x: int
    n_p: int
    build_time_s: float


_CACHE: dict = {}


def build(free: tuple, main: bool, res: bool, elastic: bool = False) -> Built:
    """Build (or fetch from the cache) the NLP for a set of free variables."""
    key = (free, main, res, elastic)
    if key not in _CACHE:
        _CACHE[key] = _build(free, main, res, elastic)
    return _CACHE[key]


def _build(free, main, res, elastic) -> Built:
    import casadi as ca

    t0 = time.perf_counter()
    xs, x_index = [], {}

    def var(name):
        v = ca.SX.sym(name)
        x_index[name] = len(xs)
        xs.append(v)
        return v

    ps, p_index = [], {}

    def par(name):
        v = ca.SX.sym(name)
        p_index[name] = len(ps)
        ps.append(v)
        return v

    P = {name: par(name) for name in _P_NAMES}
    eps = {}
    for fam in FAMILIES:
        eps[fam] = var(f"eps_{fam}") if elastic else par(f"eps_{fam}")

    # design variables
    D = {}
    for k in DESIGN_VARIABLES:
        if k in free:
            z = var(k)
            D[k] = z * A_SCALE if k == "a" else ca.exp(z)
        else:
            D[k] = P[f"fixed_{k}"]
    r, m, M, l, h_o, a, mu = (D[k] for k in DESIGN_VARIABLES)
    g_acc = P["g"]
    W = (M + 3.0 * m) * g_acc
    mass = M + P["rigid"] * 3.0 * m
    mr = m * r
    margin = P["margin"]
    H = math.sqrt(3.0) / 2.0 * l
    rho = 2.0 * a * H

    gs, lb, ub, g_slices, g_kind = [], [], [], {}, {}

    def add(name, expr, lo, hi, kind):
        expr = ca.vec(ca.SX(expr)) if not isinstance(expr, ca.SX) else ca.vec(expr)
        n0 = sum(int(e.numel()) for e in gs)
        gs.append(expr)
        lb.extend([lo] * int(expr.numel()))
        ub.extend([hi] * int(expr.numel()))
        sl = slice(n0, n0 + int(expr.numel()))
        if name in g_slices:  # a family made of several parts
            prev = g_slices[name]
            g_slices[name] = list(prev) if isinstance(prev, list) else [prev]
            g_slices[name].append(sl)
        else:
            g_slices[name] = sl
        g_kind[name] = kind

    def within_range(lw, tag):
        """omega = exp(lw) inside the operating range: tipping, lift-off, motor."""
        w2t = ca.exp(2.0 * lw) / (1.0 - margin) ** 2
        mins = mdl.min_reactions(
            w2t * ca.exp(-2.0 * eps[f"tipping{tag}"]), m, M, r, l, h_o, a, g_acc
        )
        add(f"tipping{tag}", ca.vertcat(*mins) / W, 0.0, math.inf, "family")
        hop = 0.5 * (ca.log(W) - ca.log(mdl.NB * mr)) - (lw - ca.log(1.0 - margin))
        add(f"lift-off{tag}", hop + eps[f"lift-off{tag}"], 0.0, math.inf, "family")
        mot = ca.log((1.0 - margin) * P["omega_motor"]) - lw
        add(f"motor{tag}", mot + eps[f"motor{tag}"], 0.0, math.inf, "family")

    def cycle_at(lw, tag):
        q = W / (mr * ca.exp(2.0 * lw))
        t1, t2, t3 = var(f"th1{tag}"), var(f"th2{tag}"), var(f"th3{tag}")
        cons = mdl.cycle_constraints(mu, q, t1, t2, t3, N_PATH)
        for name in ("f1", "f2", "f3"):
            add(f"{name}{tag}", cons[name][0], 0.0, 0.0, "eq")
        add(f"beta{tag}", cons["beta"][0], 0.0, math.pi / 2.0, "hard")
        add(f"first_crossing{tag}", cons["first_crossing"][0], 0.0, math.inf, "hard")
        pat = ca.vertcat(
            *(cons[n][0] for n in ("reverse_start", "reverse_window", "reverse_end", "stick"))
        )
        add(f"pattern{tag}", pat + eps[f"pattern{tag}"], 0.0, math.inf, "family")
        return mdl.net_step_normalised(mu, q, t1, t2, t3) * mr / mass

    outs = {}
    if main:
        lw = var("log_omega")
        within_range(lw, "")
        step = cycle_at(lw, "")
        omega = ca.exp(lw)
        vel = step * omega / (2.0 * math.pi)
        outs.update(omega=omega, step=step, velocity=vel)
        add(
            "min_speed",
            ca.log(vel) - P["log_min_speed"] + eps["min_speed"],
            0.0,
            math.inf,
            "family",
        )
        add("min_step", ca.log(step) - P["log_min_step"] + eps["min_step"], 0.0, math.inf, "family")
    if res:
        lwo = var("log_omega_onset")
        t1o = var("th1_onset")
        qo = W / (mr * ca.exp(2.0 * lwo))
        for name, (expr, lo, hi) in mdl.onset_constraints(mu, qo, t1o).items():
            add(name, expr, lo, hi, "eq" if lo == hi else "hard")
        w_res = ca.exp(lwo) + P["delta_omega"]
        lwr = ca.log(w_res)
        within_range(lwr, "_res")
        res_step = cycle_at(lwr, "_res")
        outs.update(omega_onset=ca.exp(lwo), omega_res=w_res, resolution=res_step)
        add(
            "max_resolution",
            P["log_max_resolution"] - ca.log(res_step) + eps["max_resolution"],
            0.0,
            math.inf,
            "family",
        )

    # slip before tip, eq. (13) derived: reactions positive at omega_sl_min / (1 - margin)
    w2_sl = mu * W / (mr * ca.sqrt(mdl.KA**2 + (mu * mdl.NB) ** 2))
    mins = mdl.min_reactions(
        w2_sl / (1.0 - margin) ** 2 * ca.exp(-2.0 * eps["slip_before_tip"]),
        m,
        M,
        r,
        l,
        h_o,
        a,
        g_acc,
    )
    add("slip_before_tip", ca.vertcat(*mins) / W, 0.0, math.inf, "family")
    # geometry
    add("size_side", 1.0 + eps["size_side"] - l / P["max_side"], 0.0, math.inf, "family")
    area = math.sqrt(3.0) / 4.0 * l**2
    add("size_area", 1.0 + eps["size_area"] - area / P["max_area"], 0.0, math.inf, "family")
    add(
        "motors_on_base",
        1.0 + eps["motors_on_base"] - (rho + 0.5 * P["motor_length"]) / (H / 3.0),
        0.0,
        math.inf,
        "family",
    )
    add(
        "motors_clear",
        rho * SIN120 / P["motor_diameter"] - 1.0 + eps["motors_clear"],
        0.0,
        math.inf,
        "family",
    )
    add(
        "motor_height",
        h_o / (0.5 * P["motor_diameter"] + P["base_clearance"]) - 1.0 + eps["motor_height"],
        0.0,
        math.inf,
        "family",
    )
    add(
        "imbalance_clearance",
        h_o / (r + P["ground_clearance"]) - 1.0 + eps["imbalance_clearance"],
        0.0,
        math.inf,
        "family",
    )

    # objectives: one solver per objective would triple the cache; instead the objective is
    # a weighted sum selected by parameters w_speed, w_step, w_res (exactly one is 1). The
    # elastic problem minimises the sum of the slacks.
    wsp, wst, wre = par("w_speed"), par("w_step"), par("w_res")
    x = ca.vertcat(*xs)
    p = ca.vertcat(*ps)
    g = ca.vertcat(*gs)
    if elastic:
        f = sum(eps[fam] for fam in FAMILIES)
    else:
        f = 0
        if main:
            f = f - wsp * ca.log(outs["velocity"]) - wst * ca.log(outs["step"])
        if res:
            f = f + wre * ca.log(outs["resolution"])
    nlp = {"x": x, "p": p, "f": f, "g": g}
    opts = {
        "ipopt.print_level": 0,
        "print_time": False,
        "ipopt.sb": "yes",
        "ipopt.tol": 1e-10,
        "ipopt.constr_viol_tol": 1e-10,
        "ipopt.max_iter": 500,
        "ipopt.mu_strategy": "adaptive",
        "error_on_fail": False,
        "show_eval_warnings": False,
    }
    solver = ca.nlpsol("vibro_opt", "ipopt", nlp, opts)
    zero = ca.SX(0.0)
    names = ("omega", "step", "velocity", "omega_onset", "omega_res", "resolution")
    out_fun = ca.Function(
        "outputs",
        [x, p],
        [outs.get(n, zero) for n in names] + [W, mass],
        ["x", "p"],
        [*names, "W", "mass"],
    )
    eps_index = {fam: (x_index if elastic else p_index)[f"eps_{fam}"] for fam in FAMILIES}
    return Built(
        solver=solver,
        elastic=elastic,
        free=free,
        main=main,
        res=res,
        x_index=x_index,
        g_slices=g_slices,
        g_kind=g_kind,
        lbg=np.array(lb, float),
        ubg=np.array(ub, float),
        p_index=p_index,
        eps_index=eps_index,
        outputs=out_fun,
        n_x=int(x.numel()),
        n_p=int(p.numel()),
        build_time_s=time.perf_counter() - t0,
    )


# ------------------------------------------------------------------------------ settings
@dataclass(frozen=True)
class Settings:
    """The options of one optimisation (SI)."""

    objective: str = "speed"
    min_speed: float | None = None
    max_resolution: float | None = None
    min_step: float | None = None
    delta_omega: float = DELTA_OMEGA
    margin: float = 0.05
    size_rule: str = "side"

    def __post_init__(self):
        if self.objective not in OBJECTIVES:
            raise InputError(
                f"objective {self.objective!r}: must be one of {', '.join(OBJECTIVES)}",
                "objective",
            )
        for name in ("min_speed", "max_resolution", "min_step"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v > 0):
                raise InputError(f"{name}: must be > 0 (got {v!r})", name)
        check_delta_omega(self.delta_omega)
        check_margin(self.margin)
        if self.size_rule not in ("side", "area", "both"):
            raise InputError(
                f"size_rule {self.size_rule!r}: must be side, area or both", "size_rule"
            )

    @property
    def main(self) -> bool:
        return (
            self.objective in ("speed", "step")
            or self.min_speed is not None
            or (self.min_step is not None)
        )

    @property
    def res(self) -> bool:
        return self.objective == "resolution" or self.max_resolution is not None


def parameters(b: Built, space: DesignSpace, st: Settings, eps: dict | None = None) -> np.ndarray:
    """The parameter vector of a built NLP for a space and settings."""
    p = np.zeros(b.n_p)
    fx = space.fixed
    for k in DESIGN_VARIABLES:
        p[b.p_index[f"fixed_{k}"]] = float(fx[k]) if k in fx else 1.0
    probe = space.design(
        {k: v[0] if k == "a" else math.sqrt(v[0] * v[1]) for k, v in space.bounds.items()}
    )
    c = space.constraints
    vals = {
        "g": probe.g,
        "omega_motor": probe.omega_motor_max,
        "margin": st.margin,
        "delta_omega": st.delta_omega,
        "rigid": 1.0 if probe.mass_model == "rigid" else 0.0,
        "log_min_speed": math.log(st.min_speed) if st.min_speed else 0.0,
        "log_min_step": math.log(st.min_step) if st.min_step else 0.0,
        "log_max_resolution": math.log(st.max_resolution) if st.max_resolution else 0.0,
        "max_side": c["max_side"],
        "max_area": c["max_area"],
        "motor_length": c["motor_length"],
        "motor_diameter": c["motor_diameter"],
        "base_clearance": c["base_clearance"],
        "ground_clearance": c["ground_clearance"],
        "w_speed": 1.0 if st.objective == "speed" else 0.0,
        "w_step": 1.0 if st.objective == "step" else 0.0,
        "w_res": 1.0 if st.objective == "resolution" else 0.0,
    }
    for k, v in vals.items():
        p[b.p_index[k]] = v
    if not b.elastic:
        for fam, v in (eps or {}).items():
            p[b.eps_index[fam]] = v
    return p


def disabled_families(b: Built, st: Settings) -> set:
    """Families switched off by the settings (their rows get lbg = -inf)."""
    off = set()
    if st.min_speed is None:
        off.add("min_speed")
    if st.min_step is None:
        off.add("min_step")
    if st.max_resolution is None:
        off.add("max_resolution")
    if st.size_rule == "side":
        off.add("size_area")
    elif st.size_rule == "area":
        off.add("size_side")
    return {f for f in off if f in b.g_slices}


def _rows(sl) -> list:
    sls = sl if isinstance(sl, list) else [sl]
    return [i for s in sls for i in range(s.start, s.stop)]


def g_bounds(b: Built, st: Settings) -> tuple[np.ndarray, np.ndarray]:
    lbg, ubg = b.lbg.copy(), b.ubg.copy()
    for fam in disabled_families(b, st):
        lbg[_rows(b.g_slices[fam])] = -np.inf
    return lbg, ubg


def x_bounds(b: Built, space: DesignSpace, st: Settings) -> tuple[np.ndarray, np.ndarray]:
    lbx, ubx = np.full(b.n_x, -np.inf), np.full(b.n_x, np.inf)
    for k in b.free:
        lo, hi = space.bounds[k]
        i = b.x_index[k]
        if k == "a":
            lbx[i], ubx[i] = lo / A_SCALE, hi / A_SCALE
        else:
            lbx[i], ubx[i] = math.log(lo), math.log(hi)
    for name in ("log_omega", "log_omega_onset"):
        if name in b.x_index:
            lbx[b.x_index[name]], ubx[b.x_index[name]] = LOG_OMEGA_BOUNDS
    for tag in ("", "_res"):
        if f"th1{tag}" in b.x_index:
            lbx[b.x_index[f"th1{tag}"]], ubx[b.x_index[f"th1{tag}"]] = 0.0, math.pi
            lbx[b.x_index[f"th2{tag}"]], ubx[b.x_index[f"th2{tag}"]] = 0.0, 2.0 * math.pi
            lbx[b.x_index[f"th3{tag}"]], ubx[b.x_index[f"th3{tag}"]] = 0.0, 3.0 * math.pi
    if "th1_onset" in b.x_index:
        lbx[b.x_index["th1_onset"]], ubx[b.x_index["th1_onset"]] = 0.0, math.pi
    if b.elastic:
        for fam, i in b.eps_index.items():
            lbx[i] = 0.0
            if fam in disabled_families(b, st):
                ubx[i] = 0.0
    return lbx, ubx


# ------------------------------------------------------------------------ initial guesses
def design_to_x(b: Built, d: Design, space: DesignSpace, st: Settings) -> np.ndarray:
    """An initial point from a design: its variables, and its cycles from the numeric model."""
    from ..cycle import solve
    from ..limits import omega_onset as _onset
    from ..reduced import reduce

    x = np.zeros(b.n_x)
    for k in b.free:
        v = getattr(d, k)
        x[b.x_index[k]] = v / A_SCALE if k == "a" else math.log(v)
    red = reduce(d)
    w_sl = math.sqrt(red.mu * red.W / (red.mr * math.hypot(red.kA, red.mu * red.nB)))
    w_top = (1.0 - st.margin) * min(
        mdl.omega_tip_closed_form(d), math.sqrt(d.W / (mdl.NB * red.mr)), d.omega_motor_max
    )
    al = math.atan2(red.mu * red.nB, red.kA)

    def guess(omegas):
        """th1-th3 at the highest speed of `omegas` with the forward-reverse pattern."""
        c = solve(red, np.asarray(omegas, float))
        ok = np.nonzero(c.pattern == "forward-reverse")[0]
        if ok.size:
            j = ok[-1]
            return c.omega[j], c.theta1[j], c.theta2[j], c.theta3[j]
        w = float(omegas[-1])
        R = math.hypot(red.kA, red.mu * red.nB) * red.mr * w * w
        beta = math.asin(min(1.0, red.mu * red.W / R))
        th1 = al + beta
        return w, th1, th1 + math.pi - 2 * al + 0.3 * (math.pi - 2 * beta), th1 + 2 * math.pi - 0.1

    try:
        w_on = _onset(d)
    except Exception:  # noqa: BLE001 - an initial guess only
        w_on = 1.05 * w_sl
    if b.main:
        lo = max(w_on, w_sl) * 1.001
        hi = max(w_top, lo * 1.01)
        w, t1, t2, t3 = guess(np.linspace(lo, hi, 24) if hi > lo else [hi])
        x[b.x_index["log_omega"]] = math.log(w)
        x[b.x_index["th1"]], x[b.x_index["th2"]], x[b.x_index["th3"]] = t1, t2, t3
    if b.res:
        if not math.isfinite(w_on):
            w_on = 1.1 * w_sl
        R = math.hypot(red.kA, red.mu * red.nB) * red.mr * w_on * w_on
        x[b.x_index["log_omega_onset"]] = math.log(w_on)
        x[b.x_index["th1_onset"]] = al + math.asin(min(1.0, red.mu * red.W / R))
        w, t1, t2, t3 = guess([w_on + st.delta_omega])
        x[b.x_index["th1_res"]], x[b.x_index["th2_res"]], x[b.x_index["th3_res"]] = t1, t2, t3
    return x


def start_designs(
    space: DesignSpace, n: int, seed: int, warm: Design | None = None
) -> list[Design]:
    """Start points: the warm start (if any), the box centre, then log-uniform random points."""
    rng = np.random.default_rng(seed)
    out = []
    if warm is not None:
        out.append(
            space.design(
                {k: float(np.clip(getattr(warm, k), *space.bounds[k])) for k in space.bounds}
            )
        )
    centre = {
        k: (0.5 * (lo + hi) if k == "a" else math.sqrt(lo * hi))
        for k, (lo, hi) in space.bounds.items()
    }
    out.append(space.design(centre))
    while len(out) < max(n, 1):
        vals = {}
        for k, (lo, hi) in space.bounds.items():
            u = rng.uniform()
            vals[k] = (
                lo + u * (hi - lo) if k == "a" else math.exp(math.log(lo) + u * math.log(hi / lo))
            )
        out.append(space.design(vals))
    return out[: max(n, 1)]


# -------------------------------------------------------------------------------- solving
@dataclass
class Run:
    """One IPOPT run from one start."""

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
    x0: np.ndarray | None = None


def violation(b: Built, g, x, lbg, ubg, lbx, ubx) -> float:
    """Largest constraint or bound violation (constraints are scaled to O(1))."""
    v = np.maximum(lbg - g, 0.0)
    v = np.maximum(v, g - ubg)
    vx = np.maximum(np.maximum(lbx - x, 0.0), x - ubx)
    return float(max(np.max(v, initial=0.0), np.max(vx, initial=0.0)))


FEAS_TOL = 1e-7  #: a start counts as feasible below this violation (constraints are O(1))


def run(b: Built, x0, p, lbx, ubx, lbg, ubg, start: int = 0) -> Run:
    t0 = time.perf_counter()
    x0 = np.clip(x0, lbx, ubx)
    sol = b.solver(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
    st = b.solver.stats()
    x = np.array(sol["x"]).ravel()
    g = np.array(sol["g"]).ravel()
    viol = violation(b, g, x, lbg, ubg, lbx, ubx)
    f = float(sol["f"])
    status = str(st.get("return_status", "unknown"))
    converged = bool(st.get("success", False))
    feasible = viol <= FEAS_TOL and math.isfinite(f)
    return Run(
        x=x,
        f=f,
        lam_x=np.array(sol["lam_x"]).ravel(),
        lam_g=np.array(sol["lam_g"]).ravel(),
        lam_p=np.array(sol["lam_p"]).ravel(),
        g=g,
        status=status,
        converged=converged,
        feasible=feasible,
        violation=viol,
        iterations=int(st.get("iter_count", 0)),
        time_s=time.perf_counter() - t0,
        start=start,
        x0=x0,
    )


def rank(r: Run):
    """Feasible first, then converged, then best objective."""
    return (not r.feasible, not r.converged, r.f if math.isfinite(r.f) else math.inf)


def x_to_values(b: Built, x) -> dict[str, float]:
    vals = {}
    for k in b.free:
        z = float(x[b.x_index[k]])
        vals[k] = z * A_SCALE if k == "a" else math.exp(z)
    if "a" in vals:
        vals["a"] = min(max(vals["a"], 0.0), 1.0 / 3.0)
    return vals


def solve_space(
    space: DesignSpace, st: Settings, multistart: int = 8, seed: int = 0, warm: Design | None = None
):
    """Run the multistart; return (built, best run, all runs, p, bounds)."""
    b = build(space.free, st.main, st.res)
    p = parameters(b, space, st)
    lbx, ubx = x_bounds(b, space, st)
    lbg, ubg = g_bounds(b, st)
    runs = []
    for i, d0 in enumerate(start_designs(space, multistart, seed, warm)):
        x0 = design_to_x(b, d0, space, st)
        runs.append(run(b, x0, p, lbx, ubx, lbg, ubg, start=i))
    best = min(runs, key=rank)
    return b, best, runs, p, (lbx, ubx, lbg, ubg)
