"""The design NLP against independent global searches over the numeric model, its
sensitivities against finite differences, and its infeasibility diagnosis."""

import math

import numpy as np
import pytest

from vibro_design.cycle import solve as cycle_solve
from vibro_design.limits import omega_hop, omega_onset, omega_tip
from vibro_design.metrics import performance
from vibro_design.optimise import DesignSpace, InfeasibleError, optimise
from vibro_design.reduced import reduce
from vibro_design.settings import DELTA_OMEGA

MARGIN = 0.05
SIN120 = math.sin(2 * math.pi / 3)


# ------------------------------------------------------- independent evaluation for the search
def repaired(space, names, x, size_rule):
    """A design from a search point, projected onto the geometric constraints (None when the
    projection leaves the box). The projection is a different route to the same feasible set:
    it acts on the raw values, the NLP on constraints."""
    vals = dict(space.fixed)
    vals.update(zip(names, map(float, x)))
    c = space.constraints
    l_max = c["max_side"] if size_rule == "side" else math.sqrt(4 * c["max_area"] / math.sqrt(3))
    vals["l"] = min(vals["l"], l_max)
    H = math.sqrt(3) / 2 * vals["l"]
    a_lo = c["motor_diameter"] / (2 * H * SIN120)  # motors clear at the centre
    a_hi = (H / 3 - c["motor_length"] / 2) / (2 * H)  # motors rest on the base
    if "a" in space.bounds:
        a_lo, a_hi = max(a_lo, space.bounds["a"][0]), min(a_hi, space.bounds["a"][1])
    if a_lo > a_hi:
        return None
    vals["a"] = min(max(vals["a"], a_lo), a_hi)
    h_lo = max(vals["r"] + c["ground_clearance"], c["motor_diameter"] / 2 + c["base_clearance"])
    h_o = max(vals["h_o"], h_lo)
    if "h_o" in space.bounds and h_o > space.bounds["h_o"][1] * (1 + 1e-12):
        return None
    if "h_o" not in space.bounds and h_o > vals["h_o"]:
        return None
    vals["h_o"] = h_o
    if "l" not in space.bounds and vals["l"] < space.fixed["l"]:
        return None
    return space.design({k: vals[k] for k in ("r", "m", "M", "l", "h_o", "a", "mu")})


def numeric_speed(d):
    """Velocity at omega_max from the event-driven cycle model and the core's limits
    (grid + golden-section tipping, not the NLP's closed form)."""
    w = (1 - MARGIN) * min(omega_tip(d).omega, omega_hop(d), d.omega_motor_max)
    c = cycle_solve(reduce(d), [w])
    step = float(c.step[0])
    if c.pattern[0] != "forward-reverse" or not step > 0:
        return 0.0
    return step * w / (2 * math.pi)


def numeric_resolution(d):
    """Net step at omega_onset + delta_omega (inf outside the operating range)."""
    w = omega_onset(d) + DELTA_OMEGA
    if w > (1 - MARGIN) * min(omega_tip(d).omega, omega_hop(d), d.omega_motor_max):
        return math.inf
    c = cycle_solve(reduce(d), [w])
    return float(c.step[0]) if c.pattern[0] == "forward-reverse" else math.inf


def global_search(space, objective, size_rule="side", popsize=6, maxiter=40):
    """scipy differential evolution (fixed seed) over the free variables, polished."""
    from scipy.optimize import differential_evolution

    names = space.free
    bounds = [space.bounds[k] for k in names]

    def f(x):
        d = repaired(space, names, x, size_rule)
        if d is None:
            return 1e3
        if objective == "speed":
            return -numeric_speed(d) * 1e3  # [mm/s]
        return numeric_resolution(d) * 1e9 if objective == "resolution" else 0.0  # [nm]

    res = differential_evolution(
        f, bounds, seed=3, popsize=popsize, maxiter=maxiter, tol=1e-10, polish=True
    )
    return res.fun, repaired(space, names, res.x, size_rule)


@pytest.fixture(scope="module")
def default_space():
    return DesignSpace.default()


@pytest.fixture(scope="module")
def speed_opt(default_space):
    return optimise(default_space, "speed", multistart=4)


# ------------------------------------------------------------------------------ agreement
def test_speed_optimum_matches_numeric_model(speed_opt):
    """The NLP's velocity equals metrics.performance(design).speed (the numeric model, with
    its own omega_max): IPOPT solves to 1e-10 and the core's tipping speed to 1e-13 rad, so
    1e-6 relative is loose."""
    r = speed_opt
    assert r.success and r.status == "Solve_Succeeded"
    p = performance(r.design, "translation", DELTA_OMEGA, MARGIN)
    assert r.velocity == pytest.approx(p.speed, rel=1e-6)
    assert r.speed == pytest.approx(p.speed, rel=1e-12)
    assert r.omega == pytest.approx(p.range.omega_max, rel=1e-6)
    assert r.checks["pattern_at_omega"] == "forward-reverse"
    assert DesignSpace.default().contains(r.design)


def test_speed_optimum_agrees_with_global_search_default_space(default_space, speed_opt):
    """Differential evolution over the numeric model (6 free variables) finds no better
    design: within 0.5 % (the acceptance criterion; DE's polish reaches ~1e-4)."""
    fun, d = global_search(default_space, "speed", popsize=6, maxiter=30)
    de_speed = -fun * 1e-3
    assert de_speed > 0
    assert speed_opt.velocity == pytest.approx(de_speed, rel=5e-3)
    assert speed_opt.velocity >= de_speed * (1 - 1e-6)


def test_speed_optimum_agrees_with_global_search_area_rule():
    """Second space: the 5 cm^2 size rule with a smaller motor, free l, a, mu (r, M, h_o
    fixed at 3 mm, 30 g, 4 mm)."""
    space = DesignSpace(
        bounds={"l": (0.03, 0.06), "a": (0.0, 1 / 6), "mu": (0.3, 0.8)},
        fixed={"r": 0.003, "m": 0.001, "M": 0.03, "h_o": 0.004},
        # the SE-S4E (14.4 mm long) cannot rest on a 5 cm^2 base (see the infeasibility test):
        # a smaller motor, 6 mm x 3 mm
        constraints={"size_rule": "area", "motor_length": 0.006, "motor_diameter": 0.003},
        name="area rule",
    )
    r = optimise(space, "speed", multistart=4)
    assert r.success
    assert r.design.area == pytest.approx(5e-4, rel=1e-8)
    fun, _ = global_search(space, "speed", size_rule="area", popsize=6, maxiter=30)
    assert r.velocity == pytest.approx(-fun * 1e-3, rel=5e-3)
    assert r.velocity >= -fun * 1e-3 * (1 - 1e-6)
    assert r.velocity == pytest.approx(performance(r.design).speed, rel=1e-6)


def test_resolution_optimum_agrees_with_global_search():
    """Third space, objective resolution: an interior optimum in mu (the step just above the
    onset is smallest near mu ~ 0.5) and r at its bound."""
    space = DesignSpace(
        bounds={"mu": (0.2, 0.9), "r": (0.002, 0.004)},
        fixed={"m": 0.001, "M": 0.03, "l": 0.05, "h_o": 0.004, "a": 0.078},
        name="resolution",
    )
    r = optimise(space, "resolution", multistart=3)
    assert r.success
    lo, hi = space.bounds["mu"]
    assert lo * 1.01 < r.design.mu < hi * 0.99  # interior
    # the NLP's onset and resolution against the numeric model (brentq onset, event-driven
    # cycle at onset + 5 rpm), 1e-6 relative
    assert r.checks["nlp_omega_onset_rad_s"] == pytest.approx(omega_onset(r.design), rel=1e-6)
    assert r.objective_value == pytest.approx(performance(r.design).resolution, rel=1e-6)
    fun, _ = global_search(space, "resolution", popsize=4, maxiter=12)
    de_res = fun * 1e-9
    assert r.objective_value == pytest.approx(de_res, rel=5e-3)
    assert r.objective_value <= de_res * (1 + 1e-6)


# --------------------------------------------------------------------------- sensitivities
def _sens(r, name):
    return next(a for a in r.active if a["name"] == name)["sensitivity"]


def test_sensitivities_match_finite_differences(default_space, speed_opt):
    """Relative gain per relative relaxation from the multipliers against re-solves with the
    bound / constraint relaxed by 0.1 % (first order: agreement to a few 1e-3 relative)."""
    r0 = speed_opt
    h = 1e-3
    lo, hi = default_space.bounds["r"]
    r1 = optimise(
        default_space.replace(bounds={"r": (lo, hi * (1 + h))}), multistart=1, warm_start=r0
    )
    fd = math.log(r1.velocity / r0.velocity) / math.log(1 + h)
    assert _sens(r0, "r") == pytest.approx(fd, rel=5e-3)
    # the margin scales every speed limit: relaxing it relaxes the (active) tipping limit
    r2 = optimise(default_space, margin=1 - (1 - MARGIN) * (1 + h), multistart=1, warm_start=r0)
    fd = math.log(r2.velocity / r0.velocity) / math.log(1 + h)
    assert _sens(r0, "tipping") == pytest.approx(fd, rel=5e-3)
    side = default_space.constraints["max_side"]
    r3 = optimise(
        default_space.replace(constraints={"max_side": side * (1 + h)}), multistart=1, warm_start=r0
    )
    fd = math.log(r3.velocity / r0.velocity) / math.log(1 + h)
    assert _sens(r0, "size_side") == pytest.approx(fd, rel=5e-3)


def test_active_set_of_the_default_speed_optimum(speed_opt):
    names = {a["name"] for a in speed_opt.active}
    assert {"tipping", "size_side", "r", "M", "mu"} <= names
    assert all(a["sensitivity"] is None or a["sensitivity"] > 0 for a in speed_opt.active)
    assert speed_opt.limited_by == "tipping"


# ------------------------------------------------------------------------ limits on metrics
def test_resolution_with_min_speed(default_space):
    r = optimise(default_space, "resolution", min_speed=1e-3, multistart=3)
    assert r.success
    # min_speed is met by the numeric model's speed of the design (to the NLP's tolerance)
    assert r.speed >= 1e-3 * (1 - 1e-6)
    assert "min_speed" in {a["name"] for a in r.active}
    assert r.objective_value == pytest.approx(r.resolution, rel=1e-6)


def test_speed_with_max_resolution(default_space, speed_opt):
    r = optimise(default_space, "speed", max_resolution=1e-7, multistart=3)
    assert r.success
    assert r.resolution <= 1e-7 * (1 + 1e-6)
    assert r.velocity < speed_opt.velocity  # the limit costs speed (it is active)
    assert "max_resolution" in {a["name"] for a in r.active}


def test_step_objective(default_space, speed_opt):
    r = optimise(default_space, "step", multistart=3)
    assert r.success
    p = performance(r.design)
    assert r.objective_value == pytest.approx(p.step_max, rel=1e-6)
    assert r.objective_value >= speed_opt.step * (1 - 1e-9)


def test_warm_start_is_reproducible(default_space, speed_opt):
    r = optimise(default_space, "speed", multistart=1, warm_start=speed_opt)
    assert r.velocity == pytest.approx(speed_opt.velocity, rel=1e-9)
    assert r.stats["starts"] == 1


# ------------------------------------------------------------------------------ infeasible
def test_infeasible_mu_names_slip_before_tip(default_space):
    """mu = 3: slip needs a higher speed than tipping allows, (13) cannot hold."""
    with pytest.raises(InfeasibleError) as exc:
        optimise(default_space.replace(fixed={"mu": 3.0}), multistart=2)
    msg = str(exc.value)
    assert "slip before tipping" in msg and "tipping" in msg
    assert "slip_before_tip" in exc.value.conflicts


def test_area_rule_with_table1_motor_is_infeasible(default_space):
    """A 5 cm^2 base (l <= 3.4 cm) cannot carry the 14.4 mm motors clear of each other."""
    with pytest.raises(InfeasibleError) as exc:
        optimise(default_space, size_rule="area", multistart=2)
    msg = str(exc.value)
    assert "motors rest on the base" in msg and "area" in msg


def test_infeasible_min_speed(default_space):
    with pytest.raises(InfeasibleError) as exc:
        optimise(default_space, min_speed=1.0, multistart=2)
    assert "speed >= min_speed" in str(exc.value)


def test_bad_settings(default_space):
    from vibro_design.errors import InputError

    with pytest.raises(InputError, match="objective"):
        optimise(default_space, "fast")
    with pytest.raises(InputError, match="margin"):
        optimise(default_space, margin=1.5)
    with pytest.raises(InputError, match="multistart"):
        optimise(default_space, multistart=0)
    with pytest.raises(InputError, match="min_speed"):
        optimise(default_space, min_speed=-1.0)


def test_to_json_keys(speed_opt):
    j = speed_opt.to_json()
    for k in (
        "status",
        "objective",
        "design",
        "omega_rad_s",
        "step_m",
        "velocity_m_s",
        "resolution_m",
        "bounds",
        "active",
        "solve_time_s",
    ):
        assert k in j
    assert set(j["design"]) == {"r", "m", "M", "l", "h_o", "a", "mu"}
    assert np.isfinite(j["solve_time_s"])


# --------------------------------------------------------------------------- the simulator
def test_optimum_through_the_time_domain_simulator(speed_opt):
    """The optimal design, simulated in the time domain (3-DOF platform, per-support
    Coulomb stick-slip, reactions from the statics) at the optimum's omega, reaches the
    claimed velocity within 1 % and neither tips nor lifts off (no event over 6 cycles, the
    first one being the start-up transient)."""
    from vibro_design.simulate import segment, simulate

    r = speed_opt
    d = r.design
    n = 6
    res = simulate(d, [segment(d, "translation", r.omega, n * 2 * math.pi / r.omega)], record=False)
    assert not res.events and not res.stopped
    s = res.summary(skip=1)
    assert s["cycles"] == n
    assert s["mean_step"] == pytest.approx(r.step, rel=1e-2)
    assert s["mean_rate"] == pytest.approx(r.velocity, rel=1e-2)
    assert abs(s["mean_dy_m"]) < 1e-6 * r.step  # straight along +x


def test_pattern_edge_binds_at_low_friction(default_space):
    """With mu allowed down to 0.1 the speed optimum sits where the paper's forward-reverse
    pattern ends (the reverse slip reaches the next cycle: no stick); the pattern constraint
    is reported active and the numeric model confirms the speed there (1e-6)."""
    r = optimise(default_space.replace(bounds={"mu": (0.1, 0.8)}), multistart=2)
    assert r.success
    assert "pattern" in {a["name"] for a in r.active}
    assert 0.1 < r.design.mu < 0.3
    assert r.velocity == pytest.approx(performance(r.design).speed, rel=1e-6)


def test_size_rule_both_is_the_tighter_rule():
    space = DesignSpace(
        bounds={"l": (0.03, 0.06), "mu": (0.3, 0.8)},
        fixed={"r": 0.003, "M": 0.03, "h_o": 0.004, "a": 0.07},
        constraints={"motor_length": 0.006, "motor_diameter": 0.003},
    )
    both = optimise(space, size_rule="both", multistart=2)
    area = optimise(space, size_rule="area", multistart=2)
    side = optimise(space, size_rule="side", multistart=2)
    assert both.design.l == pytest.approx(area.design.l, rel=1e-8)
    assert both.design.area == pytest.approx(5e-4, rel=1e-8)
    assert side.design.l == pytest.approx(0.05, rel=1e-8)
    assert side.velocity > both.velocity


def test_rigid_mass_model(default_space, speed_opt):
    """mass_model = rigid (M + 3m accelerates): the phase angles do not change, so the same
    design is optimal and the speed scales by M / (M + 3m)."""
    r = optimise(default_space.replace(fixed={"mass_model": "rigid"}), multistart=2)
    assert r.design.mass_model == "rigid"
    d = speed_opt.design
    assert r.velocity == pytest.approx(speed_opt.velocity * d.M / (d.M + 3 * d.m), rel=1e-6)
    assert r.velocity == pytest.approx(performance(r.design).speed, rel=1e-6)


def test_fixed_designs_reproduce_the_numeric_model():
    """With every variable fixed the NLP only finds omega_max and the cycle: over random
    designs of the default box it reproduces metrics.performance (1e-6) where the paper's
    pattern holds at omega_max, and reports tipping where the design has no operating range."""
    from vibro_design.cycle import cycle

    base = DesignSpace.default()
    rng = np.random.default_rng(5)
    lenient = {"motor_length": 1e-3, "motor_diameter": 1e-3, "base_clearance": 0.0}
    seen = {"agree": 0, "no range": 0}
    for _ in range(8):
        vals = {k: lo + rng.uniform() * (hi - lo) for k, (lo, hi) in base.bounds.items()}
        vals["l"] = min(vals["l"], 0.05)
        vals["h_o"] = max(vals["h_o"], vals["r"])
        vals["a"] = min(max(vals["a"], 0.03), 0.15)  # the motors (1 mm) fit
        space = DesignSpace(bounds={}, fixed={**base.fixed, **vals}, constraints=lenient)
        d = space.design()
        p = performance(d)
        if not p.range.feasible:
            with pytest.raises(InfeasibleError, match="tipping"):
                optimise(space, multistart=1)
            seen["no range"] += 1
            continue
        if cycle(d, p.range.omega_max, check_limits=False).pattern[0] != "forward-reverse":
            continue
        r = optimise(space, multistart=1)
        assert r.velocity == pytest.approx(p.speed, rel=1e-6)
        assert r.omega == pytest.approx(p.range.omega_max, rel=1e-6)
        seen["agree"] += 1
    assert seen["agree"] >= 3 and seen["no range"] >= 1


def test_resolution_sensitivity_matches_finite_difference(default_space):
    """The resolution optimum's r lower bound: multiplier against a 0.1 % relaxed re-solve."""
    r0 = optimise(default_space, "resolution", multistart=2)
    lo, hi = default_space.bounds["r"]
    h = 1e-3
    r1 = optimise(
        default_space.replace(bounds={"r": (lo / (1 + h), hi)}),
        "resolution",
        multistart=1,
        warm_start=r0,
    )
    fd = -math.log(r1.objective_value / r0.objective_value) / math.log(1 + h)
    assert _sens(r0, "r") == pytest.approx(fd, rel=5e-3)
