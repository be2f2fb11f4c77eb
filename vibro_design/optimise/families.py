"""Constraint families of the design NLP, each from the physics kernel on CasADi symbols.

Every formula comes from :mod:`vibro_design.kernel` through the reduced model of the command
(:func:`vibro_design.reduced.reduce` on symbolic :class:`~vibro_design.design.Params`), so the
NLP restates nothing. A *family* is a group of inequality rows that carries one relaxation
eps (a parameter, 0 in a normal solve: its multiplier is the sensitivity of the objective to
relaxing the family; a slack variable >= 0 in the elastic problem of the diagnosis).

Operating points and cycles (the building blocks that several modes and scenarios can share)
    :func:`speed_variable` (log omega), :func:`within_limits` (tipping, lift-off, motor at
    omega / (1 - margin)), :func:`cycle` (the steady cycle at omega in one slip-pattern
    branch: its angles are variables, its equations equalities, its pattern inequalities;
    returns the net step), :func:`onset` (omega_onset as an expression, and its beta).
Design rules
    :func:`geometry` (size rule, motors on the base and clear of each other, axis height,
    imbalance clearance) and :func:`slip_before_tip` (eq. 13, derived form).

Slip-pattern branches (see :mod:`vibro_design.phases`); with the forces divided by the drive
amplitude R the angles depend on alpha = atan2(mu nB, kA) and beta = asin(mu W / R) only:

``forward-reverse`` (the paper's)
    forward slip theta1 = alpha + beta -> t2 (G+ = 0), t2 inside the reverse window
    [theta1 + pi - 2 alpha, 2 pi - alpha - beta] so that the reverse slip starts at once,
    reverse slip t2 -> t3 (G- = 0) ending after that window; the *edge*: a stick before the
    next cycle, t3 <= theta1 + 2 pi.
``continuous`` (no stick)
    forward a -> b, reverse b -> a + 2 pi (G+(a, b) = 0, G-(b, a + 2 pi) = 0), b in the
    reverse window, a before the forward window closes; the *edge*: a >= theta1 (a inside
    the forward window). On the common edge (a = theta1, t3 = theta1 + 2 pi) the two branches
    are the same cycle, so together they cover every moving pattern below lift-off.

The window bounds make each slip end at its first zero (G rises inside its window and falls
monotonically after it until the next window); :data:`N_PATH` samples of G > 0 inside each
slip guard the solver's iterates.
"""

from __future__ import annotations

import math

from .. import kernel
from ..kernel import PI, TWO_PI

BRANCHES = ("forward-reverse", "continuous")
N_PATH = 8  #: samples per slip for the first-crossing guards
LOG_OMEGA_BOUNDS = (math.log(1.0), math.log(1e5))  #: [log rad/s]
BETA_BOUNDS = (1e-6, PI / 2.0)  #: [rad]
#: a cycle near the onset (:func:`cycle`): beta_onset - beta [rad], log(t2 - the reverse
#: window's start) [log rad]. Wide: a bound near the start would have IPOPT push it off
DBETA_BOUNDS = (-PI / 2.0, PI / 2.0)
LOG_U2_BOUNDS = (math.log(1e-15), math.log(TWO_PI))
SIN120 = math.sin(2.0 * PI / 3.0)

#: the point families (tipping ... at a point's speed) and the design-wide ones
POINT_FAMILIES = {
    "tipping": "tipping (a normal reaction reaches zero) at {where}",
    "lift-off": "lift-off at {where}",
    "motor": "the motor's speed limit at {where}",
    "pattern": "the slip pattern's windows at {where}",
    "pattern_edge": "the edge of the slip-pattern branch at {where}",
    "motion": "net motion (above omega_onset) at {where}",
}
FAMILIES = {
    "slip_before_tip": "slip before tipping (eq. 13, derived form)",
    "size_side": "the size rule: side l <= max_side",
    "size_area": "the size rule: base area <= max_area",
    "motors_on_base": "the motors rest on the base (tip radius + motor_length/2 <= H/3)",
    "motors_clear": "the motors clear each other at the centre (2aH sin120 >= motor_diameter)",
    "motor_height": "h_o >= motor radius + base_clearance",
    "imbalance_clearance": "the imbalance mass clears the ground (h_o >= r + ground_clearance)",
    "min_speed": "speed >= min_speed",
    "min_step": "step >= min_step",
    "max_resolution": "resolution <= max_resolution",
    "min_speed_req": "the required mode's speed >= its min_speed",
    "max_resolution_req": "the required mode's resolution <= its max_resolution",
}

#: families relaxed in log form (a relaxation eps misses the limit by a factor e^eps)
LOG_FAMILIES = ("lift-off", "motor", "motion", "min_speed", "min_step", "max_resolution",
                "min_speed_req", "max_resolution_req")  # fmt: skip
_MODE_TAGS = {"_rot": "rotation", "_tr": "translation"}
_SCENARIO = {"s": "speed", "l": "limit", "o": "onset", "r": "resolution"}


def where(tag: str) -> str:
    """Which speed a point's tag stands for ("" -> omega_max, "_res" -> the resolution
    speed; "_rot..." the required rotation's; "_l0" the limit scenario l0's)."""
    mode = ""
    for t, m in _MODE_TAGS.items():
        if tag.startswith(t):
            mode, tag = f" of the required {m}", tag[len(t) :]
    if tag == "":
        return f"the operating speed{mode}" if mode else "omega_max"
    if tag == "_res":
        return f"omega_onset + delta_omega{mode}"
    q = _SCENARIO.get(tag[1:2])
    if q is None:
        return tag
    speed = {
        "speed": "omega (1 - e)",
        "limit": "omega (1 + e)",
        "onset": "(omega - delta_omega) (1 - e)",
        "resolution": "omega_onset + delta_omega",
    }[q]
    return f"{speed} in the {q} scenario {tag[1:]}{mode}"  # fmt: skip


def base_of(name: str) -> tuple[str, str]:
    """(family, point tag) of a constraint family's name."""
    if name in FAMILIES:
        return name, ""
    for base in sorted(POINT_FAMILIES, key=len, reverse=True):
        if name == base or name.startswith(base + "_"):
            return base, name[len(base) :]
    return name, ""


def describe(name: str) -> str:
    """Description of a family."""
    base, tag = base_of(name)
    if base in POINT_FAMILIES:
        return POINT_FAMILIES[base].format(where=where(tag))
    return FAMILIES.get(base, name)


class Context:
    """What the families share while one NLP is built: the registry, the parameters by
    name, and the relaxation of each family (a parameter, or a slack variable >= 0 in the
    elastic problem)."""

    def __init__(self, reg, elastic: bool):
        self.reg, self.elastic = reg, elastic
        self.P: dict = {}
        self.eps: dict = {}

    def par(self, name: str):
        """The parameter of that name (created on first use; also one that
        :func:`~vibro_design.optimise.variables.design_params` created)."""
        if name not in self.P:
            got = self.reg.p_index.get(name)
            self.P[name] = self.reg.p[got] if got is not None else self.reg.par(name)
        return self.P[name]

    def relax(self, family: str):
        if family not in self.eps:
            if self.elastic:
                self.eps[family] = self.reg.var(f"eps_{family}", 0.0, math.inf)
            else:
                self.eps[family] = self.reg.par(f"eps_{family}")
        return self.eps[family]

    def family(self, name: str, expr) -> None:
        """Rows expr + (relaxation) >= 0 of a family relaxed additively."""
        self.reg.add(name, expr + self.relax(name), 0.0, math.inf, "family")


# ------------------------------------------------------------------------ operating point
def speed_variable(ctx: Context, tag: str):
    """log(omega) of an operating point, a decision variable [log rad/s]."""
    return ctx.reg.var(f"log_omega{tag}", *LOG_OMEGA_BOUNDS)


def _reactions_ok(ctx: Context, red, w2, family: str) -> None:
    """Every support's smallest reaction over a cycle at omega^2 = w2, over W, is >= 0; the
    relaxation raises the tipping speed by the factor e^eps."""
    ca = ctx.reg.ca
    w2 = w2 * ca.exp(-2.0 * ctx.relax(family))
    rows = [
        kernel.min_reaction(c0, as_ + bs * w2, bc * w2) / red.W
        for c0, as_, bs, bc in zip(red.c0, red.as_, red.bs, red.bc)
    ]
    ctx.reg.add(family, ca.vertcat(*rows), 0.0, math.inf, "family")


def tips_as_lift_off(red) -> bool:
    """True when every support unloads together (rotation: by the threefold symmetry the
    three reactions are equal, so tipping *is* the lift-off and is not a family of its own;
    tests/test_optimise_formulation.py checks limits.omega_tip == omega_hop)."""
    return red.mode == "rotation"


def within_limits(ctx: Context, red, log_omega, tag: str) -> None:
    """omega inside the operating range: tipping, lift-off and the motor's limit, each at
    omega / (1 - margin)."""
    ca = ctx.reg.ca
    log_top = log_omega - ca.log(1.0 - ctx.par("margin"))
    if not tips_as_lift_off(red):
        _reactions_ok(ctx, red, ca.exp(2.0 * log_top), f"tipping{tag}")
    hop = ca.log(kernel.omega_hop(red.W, red.nB, red.mr))
    ctx.family(f"lift-off{tag}", hop - log_top)
    ctx.family(f"motor{tag}", ca.log(red.omega_motor) - log_top)


# ---------------------------------------------------------------------------------- cycle
def _beta(ctx: Context, red, log_omega, tag: str, beta_onset=None):
    """beta of a cycle, tied to omega by sin(beta) = mu W / R(omega) (an equality in logs): a
    variable, or near the onset beta_onset - dbeta{tag} (see :func:`cycle`)."""
    ca = ctx.reg.ca
    if beta_onset is None:
        beta = ctx.reg.var(f"beta{tag}", *BETA_BOUNDS)
    else:
        beta = beta_onset - ctx.reg.var(f"dbeta{tag}", *DBETA_BOUNDS)
    rhs = ca.log(kernel.sin_beta(red.kA, red.nB, red.mu, red.W, red.mr, ca.exp(log_omega)))
    ctx.reg.add(f"speed{tag}", ca.log(ca.sin(beta)) - rhs, 0.0, 0.0, "eq")
    return beta


def _guards(ctx: Context, name: str, parts) -> None:
    """G > 0 at N_PATH interior points of each slip (s, start, end)."""
    ca = ctx.reg.ca
    taus = [(k + 1) / (N_PATH + 1.0) for k in range(N_PATH)]
    rows = [
        kernel.G(s, t0, t0 + (t1 - t0) * tau, *forces)
        for s, t0, t1, forces in parts
        for tau in taus
    ]
    ctx.reg.add(name, ca.vertcat(*rows), 0.0, math.inf, "hard")


def cycle(ctx: Context, red, log_omega, tag: str, branch: str, beta_onset=None):
    """The steady cycle at omega in one pattern branch; returns the net step [m] (rotation:
    [rad]) as an expression.

    Adds the variables beta{tag} and the branch's two angles, the equalities (the speed and
    the two slip ends), the families ``pattern{tag}`` and ``pattern_edge{tag}`` and the
    first-crossing guards.

    ``beta_onset`` (a cycle just above the net-motion onset, whose beta is that): the
    variables are taken relative to the onset, where the net step is small, the difference of
    a forward and a reverse slip that nearly cancel. Its beta is beta_onset - dbeta{tag}, and
    a forward-reverse cycle's t2 is the reverse window's start plus exp(log_u2{tag}). In
    absolute angles a step the size of t2 minus the window's start already changes the net
    step by its own size, and IPOPT's line search cut the steps to that size.
    """
    ca = ctx.reg.ca
    al = kernel.alpha(red.kA, red.nB, red.mu)
    beta = _beta(ctx, red, log_omega, tag, beta_onset)
    forces = kernel.normalised(al, beta)
    th1 = kernel.theta1(al, beta)
    opens = kernel.reverse_window_start(al, beta)
    closes = kernel.reverse_window_end(al, beta)
    reg = ctx.reg
    if branch == "forward-reverse":
        if beta_onset is None:
            t2 = reg.var(f"t2{tag}", 0.0, TWO_PI)
        else:
            t2 = opens + ca.exp(reg.var(f"log_u2{tag}", *LOG_U2_BOUNDS))
        t3 = reg.var(f"t3{tag}", 0.0, 1.5 * TWO_PI)
        ends = ca.vertcat(kernel.G(1.0, th1, t2, *forces), kernel.G(-1.0, t2, t3, *forces))
        reg.add(f"slip_ends{tag}", ends, 0.0, 0.0, "eq")
        ctx.family(f"pattern{tag}", ca.vertcat(t2 - opens, closes - t2, t3 - closes))
        ctx.family(f"pattern_edge{tag}", th1 + TWO_PI - t3)
        _guards(ctx, f"first_crossing{tag}", ((1.0, th1, t2, forces), (-1.0, t2, t3, forces)))
        net = kernel.X(1.0, th1, t2, *forces) - kernel.X(-1.0, t2, t3, *forces)
    elif branch == "continuous":
        a = reg.var(f"ta{tag}", 0.0, PI)
        b = reg.var(f"tb{tag}", 0.0, TWO_PI)
        ends = ca.vertcat(kernel.G(1.0, a, b, *forces), kernel.G(-1.0, b, a + TWO_PI, *forces))
        reg.add(f"slip_ends{tag}", ends, 0.0, 0.0, "eq")
        fwd_closes = al + PI - beta
        ctx.family(f"pattern{tag}", ca.vertcat(b - opens, closes - b, fwd_closes - a))
        ctx.family(f"pattern_edge{tag}", a - th1)
        _guards(ctx, f"first_crossing{tag}", ((1.0, a, b, forces), (-1.0, b, a + TWO_PI, forces)))
        net = kernel.X(1.0, a, b, *forces) - kernel.X(-1.0, b, a + TWO_PI, *forces)
    else:
        raise ValueError(f"branch {branch!r}: one of {BRANCHES}")
    return net * kernel.step_scale(red.kA, red.nB, red.mu, red.mr, red.mass) / red.L


def onset(ctx: Context, red, tag: str):
    """omega_onset as an expression [rad/s] and beta_on, the root in (alpha, pi/2) of the
    onset gap (the forward slip ends exactly where the reverse window opens), a variable."""
    ca = ctx.reg.ca
    al = kernel.alpha(red.kA, red.nB, red.mu)
    b_on = ctx.reg.var(f"beta_onset{tag}", *BETA_BOUNDS)
    ctx.reg.add(f"onset{tag}", kernel.onset_gap(al, b_on), 0.0, 0.0, "eq")
    ctx.reg.add(f"onset_branch{tag}", b_on - al, 0.0, math.inf, "hard")
    R1 = kernel.drive_amplitude(red.kA, red.nB, red.mu, red.mr, 1.0)  # per omega^2
    return ca.sqrt(red.mu * red.W / (R1 * ca.sin(b_on))), b_on


# ---------------------------------------------------------------------------- design rules
def slip_before_tip(ctx: Context, red) -> None:
    """Eq. (13), derived: the platform slips before it tips, i.e. the reactions stay
    positive at omega_sl_min / (1 - margin) (for rotation: below lift-off)."""
    ca = ctx.reg.ca
    w_sl = kernel.omega_sl_min(red.kA, red.nB, red.mu, red.W, red.mr)
    w_top = w_sl / (1.0 - ctx.par("margin"))
    if tips_as_lift_off(red):
        hop = kernel.omega_hop(red.W, red.nB, red.mr)
        ctx.family("slip_before_tip", ca.log(hop) - ca.log(w_top))
    else:
        _reactions_ok(ctx, red, w_top**2, "slip_before_tip")


def geometry_terms(p, c) -> dict:
    """The geometric rules as name -> expression >= 0 (relative, O(1)) on the design ``p``
    (numbers, arrays or symbols) and the constraint settings ``c`` (a mapping: max_side,
    max_area, motor_length, motor_diameter, base_clearance, ground_clearance)."""
    H = kernel.height(p.l)
    rho = kernel.tip_radius(p.a, p.l)
    return {
        "size_side": 1.0 - p.l / c["max_side"],
        "size_area": 1.0 - kernel.area(p.l) / c["max_area"],
        "motors_on_base": 1.0 - (rho + 0.5 * c["motor_length"]) / (H / 3.0),
        "motors_clear": rho * SIN120 / c["motor_diameter"] - 1.0,
        "motor_height": p.h_o / (0.5 * c["motor_diameter"] + c["base_clearance"]) - 1.0,
        "imbalance_clearance": p.h_o / (p.r + c["ground_clearance"]) - 1.0,
    }


def geometry(ctx: Context, p) -> None:
    """Size rule, motors on the base and clear of each other, axis height, imbalance
    clearance: the families of :func:`geometry_terms`, with the settings as parameters."""
    names = ("max_side", "max_area", "motor_length", "motor_diameter")
    c = {k: ctx.par(k) for k in (*names, "base_clearance", "ground_clearance")}
    for name, expr in geometry_terms(p, c).items():
        ctx.family(name, expr)


#: the geometric rules and the only design variables they involve
GEOMETRY_VARS = {
    "size_side": ("l",),
    "size_area": ("l",),
    "motors_on_base": ("a", "l"),
    "motors_clear": ("a", "l"),
    "motor_height": ("h_o",),
    "imbalance_clearance": ("h_o", "r"),
}
