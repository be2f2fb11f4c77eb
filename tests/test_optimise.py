"""The design NLP against independent methods: differential evolution over the cycle model
(tests/de_baseline.py), the time-domain simulator, finite-difference re-solves for the
sensitivities; its infeasibility diagnosis; and the honesty of its verdict."""

import math

import pytest
from de_baseline import de_run

from vibro_design.errors import InputError
from vibro_design.metrics import performance
from vibro_design.optimise import DesignSpace, InfeasibleError, OptResult, optimise
from vibro_design.optimise.solve import Settings

MARGIN = 0.05
#: the NLP's optimum against DE's best: within 0.1 % (the acceptance), and never worse than
#: DE's by more than the confirmation tolerance (DE's polish lands on the same vertex)
GAP = 1e-3


@pytest.fixture(scope="module")
def default_space():
    return DesignSpace.default()


@pytest.fixture(scope="module")
def speed_opt(default_space):
    return optimise(default_space, "speed", multistart=4)


def _agrees_with_de(res, space, st, popsize=8, maxiter=25, seed=3):
    de, _, _ = de_run(space, st, popsize, maxiter, seed, batched=True)
    assert math.isfinite(de)
    if st.objective == "resolution":
        assert res.objective_value <= de * (1 + 1e-6)
        assert res.objective_value == pytest.approx(de, rel=GAP)
    else:
        assert res.objective_value >= de * (1 - 1e-6)
        assert res.objective_value == pytest.approx(de, rel=GAP)


# ------------------------------------------------------------------------------ agreement
def test_default_speed_optimum_agrees_with_global_search(default_space, speed_opt):
    """DE over the cycle model (6 free variables) finds no better design."""
    r = speed_opt
    assert r.optimal and r.status == "Solve_Succeeded" and r.confirmed
    assert r.pattern == "forward-reverse" and r.limited_by == "tipping"
    assert default_space.contains(r.design)
    _agrees_with_de(r, default_space, Settings())


def test_low_friction_optimum_is_continuous_sliding(default_space):
    """mu down to 0.1: the optimum lies beyond the forward-reverse pattern, in continuous
    sliding (no stick) at mu's lower bound; DE over the cycle model agrees (the issue's
    26.10 mm/s, which the forward-reverse-only NLP missed by 27 %)."""
    space = default_space.replace(bounds={"mu": (0.1, 0.8)})
    r = optimise(space, "speed", multistart=2)
    assert r.optimal and r.pattern == "continuous"
    assert r.checks["pattern_at_omega"] == "continuous"
    assert r.design.mu == pytest.approx(0.1, rel=1e-8)
    assert any("continuous" in n for n in r.stats["notes"])  # reached by the branch walk
    _agrees_with_de(r, space, Settings())


def test_interior_optimum_with_table2_friction_and_mass(default_space):
    """mu = 0.5, M = 30 g: r is interior (a larger r needs a higher h_o, which lowers the
    tipping speed): the paper's "up to 1.5 mm/s"; DE agrees."""
    space = default_space.replace(fixed={"mu": 0.5, "M": 0.03})
    r = optimise(space, "speed", multistart=3)
    assert r.optimal
    lo, hi = space.bounds["r"]
    assert lo * 1.01 < r.design.r < hi * 0.99
    _agrees_with_de(r, space, Settings())


def test_rotation_speed_optimum(default_space):
    """--mode rotation: the angular velocity at the rotation's omega_max [rad/s]; DE over
    the cycle model's rotation agrees."""
    r = optimise(default_space, "speed", mode="rotation", multistart=3)
    assert r.optimal and r.mode == "rotation"
    assert r.limited_by == "lift-off"  # rotation tips on all three supports at once
    _agrees_with_de(r, default_space, Settings(mode="rotation"))
    j = r.to_dict()
    assert j["objective_unit"] == "rad/s" and "speed_rad_s" in j and "speed_m_s" not in j


def test_speed_optimum_matches_the_cycle_model(speed_opt):
    """The NLP's speed, its omega and its active set against the cycle model at its design
    (metrics.performance, with its own omega_max): IPOPT solves to 1e-10 and the kernel's
    tipping speed is a closed-form root, so 1e-6 relative is loose. The default optimum is
    held by tipping, the side rule and the bounds on r, M and mu, each multiplier a gain."""
    r = speed_opt
    p = performance(r.design, "translation", Settings().delta_omega, MARGIN)
    assert r.objective_value == pytest.approx(p.speed, rel=1e-6)
    assert r.omega == pytest.approx(p.range.omega_max, rel=1e-6)
    names = {a["name"] for a in r.active}
    assert {"tipping", "size_side", "r", "M", "mu"} <= names
    assert all(a["sensitivity"] is None or a["sensitivity"] > 0 for a in r.active)


def test_resolution_optimum_agrees_with_global_search(default_space):
    """The finest resolution over the whole default space: DE over the cycle model's
    resolution (6 free variables) finds no finer design."""
    r = optimise(default_space, "resolution", multistart=2)
    assert r.optimal and r.confirmed
    _agrees_with_de(r, default_space, Settings(objective="resolution"))


def test_area_rule_optimum_agrees_with_global_search():
    """The area size rule (a 5 cm^2 base: l <= 3.4 cm) with a 6 mm motor, l, a and mu free:
    the NLP's side bound comes from the area, DE's projection clips l to the same bound by
    another route (tests/de_baseline.project), and finds no faster design."""
    space = DesignSpace.from_dict(
        {
            "bounds": {"l": ["3cm", "6cm"], "a": [0.0, 1 / 6], "mu": [0.3, 0.8]},
            "fixed": {"r": "3mm", "m": "1g", "M": "30g", "h_o": "4mm"},
            "constraints": {"size_rule": "area", "motor_length": "6mm", "motor_diameter": "3mm"},
        }
    )
    r = optimise(space, "speed", multistart=2)
    assert r.optimal and r.confirmed
    area = math.sqrt(3) / 4 * r.design.l**2
    assert area <= space.constraints["max_area"] * (1 + 1e-9)
    _agrees_with_de(r, space, Settings(size_rule="area"))


def test_resolution_ties_broken_by_speed(default_space):
    """The finest resolution is flat in l, h_o and a (they do not enter it): the
    lexicographic solve returns the fastest of the finest designs. Independently: with r, M,
    mu (which set the resolution) fixed at the optimum, DE over l, h_o, a finds no faster
    design; the untied solve is no faster; and the resolution is the same."""
    r = optimise(default_space, "resolution", multistart=2)
    plain = optimise(default_space, "resolution", multistart=2, lexicographic=False)
    assert r.optimal and plain.optimal and r.stats["lexicographic"]["done"]
    assert r.resolution == pytest.approx(plain.resolution, rel=2e-6)
    assert r.speed >= plain.speed * (1 - 1e-9)
    fixed = {k: getattr(r.design, k) for k in ("r", "M", "mu")}
    sub = default_space.replace(fixed=fixed)
    de, _, _ = de_run(sub, Settings(), 8, 25, 5, batched=True)
    assert r.speed >= de * (1 - 1e-6)
    assert r.speed == pytest.approx(de, rel=GAP)


def test_speed_optimum_through_the_time_domain_simulator(speed_opt):
    """The optimal design, simulated in the time domain (3-DOF platform, per-support Coulomb
    stick-slip, reactions from the statics, event-driven) at the optimum's omega: no tipping
    or lift-off, and after the start-up cycle (the stick resets the state) the steps are the
    NLP's to 1e-6 (the simulator's error against the cycle model is ~1e-9)."""
    _simulated(speed_opt, n=4, skip=1)


def test_continuous_optimum_through_the_simulator(default_space):
    """The continuous-sliding optimum (no stick) simulated in the time domain: without a
    stick the start-up transient decays geometrically (by ~0.3 per cycle), so the steps of
    cycles 13-16 are compared, to 1e-6."""
    r = optimise(default_space.replace(bounds={"mu": (0.1, 0.8)}), "speed", multistart=2)
    _simulated(r, n=16, skip=12)


def _simulated(r, n, skip, mode="translation"):
    from vibro_design.simulate import segment, simulate

    d = r.design
    res = simulate(d, [segment(d, mode, r.omega, n * 2 * math.pi / r.omega)], record=False)
    assert not res.events and not res.stopped
    s = res.summary(skip=skip)
    assert s["cycles"] == n
    assert s["mean_step"] == pytest.approx(r.step, rel=1e-6)
    assert s["mean_rate"] == pytest.approx(r.velocity, rel=1e-6)
    if mode == "translation":  # straight along the command's axis (+x): no drift across it
        assert abs(s["mean_dy_m"]) < 1e-6 * abs(r.step)


# --------------------------------------------------------------------------- sensitivities
def _sens(r, name):
    return next(a for a in r.active if a["name"] == name)["sensitivity"]


def test_sensitivities_match_finite_differences(default_space, speed_opt):
    """Relative gain per relative relaxation from the multipliers against re-solves with the
    bound / constraint relaxed by 0.1 % (first order: agreement to a few 1e-3 relative)."""
    r0, h = speed_opt, 1e-3
    lo, hi = default_space.bounds["r"]
    r1 = optimise(
        default_space.replace(bounds={"r": (lo, hi * (1 + h))}), multistart=1, warm_start=r0
    )
    assert _sens(r0, "r") == pytest.approx(math.log(r1.speed / r0.speed) / math.log(1 + h), 5e-3)
    # the margin scales every speed limit: relaxing it relaxes the (active) tipping limit
    r2 = optimise(default_space, margin=1 - (1 - MARGIN) * (1 + h), multistart=1, warm_start=r0)
    fd = math.log(r2.speed / r0.speed) / math.log(1 + h)
    assert _sens(r0, "tipping") == pytest.approx(fd, rel=5e-3)
    side = default_space.constraints["max_side"]
    r3 = optimise(
        default_space.replace(constraints={"max_side": side * (1 + h)}), multistart=1, warm_start=r0
    )
    fd = math.log(r3.speed / r0.speed) / math.log(1 + h)
    assert _sens(r0, "size_side") == pytest.approx(fd, rel=5e-3)


def test_every_active_row_s_sensitivity_matches_a_re_solve(default_space, speed_opt):
    """The rows the first test leaves (the speed optimum prints seven): the lower bounds of
    M and mu (relaxed to lo / (1 + h)), the motors' clearance (motor_diameter (1 - h)) and
    the imbalance mass's ground clearance (h_o >= (r + c)(1 - h): c lowered by h (r + c),
    from c = 0.5 mm, where the rule is active too). Each multiplier against the re-solve's
    gain, as in the first test (first order in h = 1e-3: a few 1e-3 relative)."""
    r0, h = speed_opt, 1e-3
    names = {a["name"] for a in r0.active}
    assert {"r", "M", "mu", "tipping", "size_side", "motors_clear", "imbalance_clearance"} <= names
    for k in ("M", "mu"):
        lo, hi = default_space.bounds[k]
        r1 = optimise(default_space.replace(bounds={k: (lo / (1 + h), hi)}), multistart=1,
                      warm_start=r0)  # fmt: skip
        fd = math.log(r1.speed / r0.speed) / math.log(1 + h)
        assert _sens(r0, k) == pytest.approx(fd, rel=5e-3), k
    dia = default_space.constraints["motor_diameter"]
    r1 = optimise(default_space.replace(constraints={"motor_diameter": dia * (1 - h)}),
                  multistart=1, warm_start=r0)  # fmt: skip
    assert _sens(r0, "motors_clear") == pytest.approx(math.log(r1.speed / r0.speed) / h, 5e-3)
    c = 5e-4
    space = default_space.replace(constraints={"ground_clearance": c})
    rc = optimise(space, multistart=1, warm_start=r0)
    assert "imbalance_clearance" in {a["name"] for a in rc.active}
    c1 = c - h * (rc.design.r + c)
    r1 = optimise(space.replace(constraints={"ground_clearance": c1}), multistart=1, warm_start=rc)
    fd = math.log(r1.speed / rc.speed) / h
    assert _sens(rc, "imbalance_clearance") == pytest.approx(fd, rel=5e-3)


def test_rotation_sensitivities_match_re_solves(default_space):
    """The rotation speed optimum's active rows (bounds of r, M, mu; lift-off, the size rule,
    the motors on the base) against re-solves relaxed and tightened by h = 1e-4: central
    differences, whose error is second order (lift-off's sensitivity, 72, curves enough that
    a one-sided 1e-3 is 2 % off). Lift-off is the active speed limit, which the margin
    relaxes; motors_on_base, (rho + motor_length / 2) / (H / 3) <= 1, is relaxed by h by
    shortening the motor by 2 h H / 3 (l, hence H, sits on its size bound). Agreement to
    1e-3 relative (central differences at 1e-4 agree with the multipliers to ~1e-5)."""
    import math as m

    from vibro_design.kernel import height

    h = 1e-4
    r0 = optimise(default_space, "speed", mode="rotation", multistart=4)
    assert r0.optimal
    sens = {a["name"]: a["sensitivity"] for a in r0.active}
    assert {"r", "M", "mu", "lift-off", "size_side", "motors_on_base"} <= set(sens)
    c, b = default_space.constraints, default_space.bounds
    H = float(height(r0.design.l))

    def relaxed(f):
        """The central difference of log(objective) over relaxations f(+h) and f(-h)."""
        v = []
        for s in (h, -h):
            space, kw = f(s)
            r = optimise(space, "speed", mode="rotation", multistart=1, warm_start=r0, **kw)
            v.append(m.log(r.objective_value))
        return (v[0] - v[1]) / (2.0 * m.log1p(h))

    sp = default_space.replace
    cases = {
        "r": lambda s: (sp(bounds={"r": (b["r"][0], b["r"][1] * (1 + s))}), {}),
        "M": lambda s: (sp(bounds={"M": (b["M"][0] / (1 + s), b["M"][1])}), {}),
        "mu": lambda s: (sp(bounds={"mu": (b["mu"][0] / (1 + s), b["mu"][1])}), {}),
        "lift-off": lambda s: (default_space, {"margin": 1 - (1 - MARGIN) * (1 + s)}),
        "size_side": lambda s: (sp(constraints={"max_side": c["max_side"] * (1 + s)}), {}),
        "motors_on_base": lambda s: (
            sp(constraints={"motor_length": c["motor_length"] - 2 * s * H / 3}), {}
        ),
    }  # fmt: skip
    for name, f in cases.items():
        assert sens[name] == pytest.approx(relaxed(f), rel=1e-3), name


def test_resolution_sensitivity_matches_finite_difference(default_space):
    r0 = optimise(default_space, "resolution", multistart=2)
    lo, hi = default_space.bounds["r"]
    h = 1e-3
    space = default_space.replace(bounds={"r": (lo / (1 + h), hi)})
    r1 = optimise(space, "resolution", multistart=1, warm_start=r0)
    fd = -math.log(r1.objective_value / r0.objective_value) / math.log(1 + h)
    assert _sens(r0, "r") == pytest.approx(fd, rel=5e-3)


# ------------------------------------------------------------------------ limits on metrics
def test_resolution_with_min_speed(default_space):
    r = optimise(default_space, "resolution", min_speed=1e-3, multistart=3)
    assert r.optimal
    assert r.speed >= 1e-3 * (1 - 1e-6)  # the cycle model's speed meets the limit
    assert "min_speed" in {a["name"] for a in r.active}


def test_speed_with_max_resolution(default_space, speed_opt):
    r = optimise(default_space, "speed", max_resolution=1e-7, multistart=3)
    assert r.optimal
    assert r.resolution <= 1e-7 * (1 + 1e-6)
    assert r.speed < speed_opt.speed  # the limit costs speed (it is active)
    assert "max_resolution" in {a["name"] for a in r.active}
    # DE meets the limit by a penalty and falls short of the boundary (by ~1.5 % at this
    # budget, 0.014 % at popsize 15 x 100 generations in the benchmark): no better design
    de, _, _ = de_run(default_space, Settings(max_resolution=1e-7), 8, 25, 3, batched=True)
    assert r.objective_value >= de * (1 - 1e-6)


def test_step_objective(default_space, speed_opt):
    r = optimise(default_space, "step", multistart=3)
    assert r.optimal
    assert r.objective_value >= speed_opt.step * (1 - 1e-9)  # the step optimum's step
    # and DE over the cycle model finds no larger step (it was checked in the benchmark only)
    _agrees_with_de(r, default_space, Settings(objective="step"))


def test_resolution_with_min_speed_and_multi_mode_against_global_search(default_space):
    """Two of the printed optima that DE checked in the benchmark only: the finest design
    that keeps 1 mm/s (a penalty on DE's side), and the fastest design with a rotation
    range too (``--require rotation``: DE keeps the designs whose rotation has a range)."""
    r = optimise(default_space, "resolution", min_speed=1e-3, multistart=3)
    assert r.optimal
    # DE meets the limit by a penalty and stops short of the boundary (1.6 % at this budget,
    # as for max_resolution): no finer design, one-sided
    st = Settings(objective="resolution", min_speed=1e-3)
    de, _, _ = de_run(default_space, st, 8, 25, 3, batched=True)
    assert math.isfinite(de) and r.objective_value <= de * (1 + 1e-6)
    r = optimise(default_space, "speed", require=("rotation",), multistart=3)
    assert r.optimal
    # the rotation range is a narrow feasible set for DE: 8 x 25 stops 8 % short, 20 x 100
    # reaches the NLP's speed within 1.2e-4 (about 5 s)
    _agrees_with_de(r, default_space, Settings(require=("rotation",)), popsize=20, maxiter=100)


# ------------------------------------------------------------------------------ warm starts
def test_warm_start_carries_the_multipliers(default_space, speed_opt):
    """A warm start from an OptResult of the same problem takes its variables and
    multipliers (IPOPT's warm-start options) and converges at once to the same optimum."""
    r = optimise(default_space, "speed", multistart=1, warm_start=speed_opt)
    assert r.optimal and r.stats["notes"][0] == "warm start"
    assert r.stats["iterations"] <= 3
    assert r.speed == pytest.approx(speed_opt.speed, rel=1e-9)


def test_warm_start_across_epsilon_points(default_space):
    """The study's use: an epsilon point (max speed at resolution <= eps) warm-started from
    its neighbour's result (a serialised record) converges to the cold solve's optimum in
    fewer iterations."""
    a = optimise(default_space, "speed", max_resolution=1.0e-7, multistart=2)
    rec = OptResult.from_dict(a.to_dict())
    cold = optimise(default_space, "speed", max_resolution=1.3e-7, multistart=1)
    warm = optimise(default_space, "speed", max_resolution=1.3e-7, multistart=1, warm_start=rec)
    assert cold.optimal and warm.optimal and warm.stats["notes"][0] == "warm start"
    assert warm.speed == pytest.approx(cold.speed, rel=1e-7)
    assert warm.stats["iterations"] < cold.stats["iterations"]


def test_warm_start_from_a_tie_broken_optimum_starts_at_its_design(default_space, monkeypatch):
    """The study's first epsilon point starts from the resolution anchor, whose last solve
    (the tie-break) held r, M and mu fixed, so its solution names only l, h_o and a. The
    warm start begins at the anchor's whole design, read back from its record, and is
    feasible there to 1e-6 (the slip ends and onset of the anchor's cycle hold), not at the
    lower bounds of the held variables."""
    import numpy as np

    from vibro_design.optimise import pipeline, solve
    from vibro_design.optimise.variables import from_z

    anchor = optimise(default_space, "resolution", multistart=2, round_design=False)
    assert set(anchor.stats["lexicographic"]["fixed"]) == {"r", "M", "mu"}
    rec = OptResult.from_dict(anchor.to_dict())
    assert set(rec.solution["design"]) == {"l", "h_o", "a"}
    held = {k: getattr(anchor.design, k) for k in default_space.bounds}

    starts = []

    def spy(b, x0, p, bnds, *args, **kw):
        x = np.clip(x0, bnds[0], bnds[1])
        g = np.array(b.constraints(x=x, p=p)["g"]).ravel()
        starts.append(({k: from_z(k, x[b.x_index[k]]) for k in held}, solve.violation(g, x, bnds)))
        return real(b, x0, p, bnds, *args, **kw)

    real = solve.run
    monkeypatch.setattr(solve, "run", spy)
    monkeypatch.setattr(pipeline, "run", spy)
    warm = optimise(default_space, "speed", max_resolution=anchor.resolution * 1.01,
                    multistart=1, warm_start=rec, round_design=False)  # fmt: skip
    assert warm.optimal and warm.stats["notes"][0] == "warm start"
    start, viol = starts[0]
    assert start == pytest.approx(held, rel=1e-12)
    assert viol <= 1e-6


def test_to_dict_from_dict_round_trip(speed_opt):
    """One serialisation: to_dict -> from_dict -> to_dict is the identity, and the design
    read back is the design (name included)."""
    d = speed_opt.to_dict()
    back = OptResult.from_dict(d)
    assert back.to_dict() == d
    assert back.design == speed_opt.design and back.design.name == speed_opt.design.name
    assert back.rounded_design == speed_opt.rounded_design
    assert back.optimal


# ------------------------------------------------------------------------------- honesty
def test_verdict_rejects_what_the_cycle_model_does_not_confirm(speed_opt):
    """The confirmation can fail: a value 1e-5 off, or the wrong pattern, is not confirmed."""
    from vibro_design.optimise.confirm import verdict

    d, st, w = speed_opt.design, Settings(), speed_opt.omega
    ok = verdict(d, st, speed_opt.objective_value, {"": (w, "forward-reverse", False)})
    assert ok.confirmed
    off = verdict(d, st, speed_opt.objective_value * (1 + 1e-5), {"": (w, "forward-reverse", 0)})
    assert not off.confirmed and "differs" in off.reason
    pat = verdict(d, st, speed_opt.objective_value, {"": (w, "continuous", False)})
    assert not pat.confirmed and "forward-reverse" in pat.reason


def test_no_optimum_for_a_design_without_resolution(default_space):
    """r down to 1 um: the finest 'design' has no operating range at onset + delta_omega; the
    result is never called optimal with a NaN resolution."""
    space = default_space.replace(bounds={"r": (1e-6, 0.004)})
    r = optimise(space, "resolution", multistart=1)
    assert (not r.optimal) or (math.isfinite(r.resolution) and r.resolution > 0)
    if r.optimal:
        assert performance(r.design).resolution == pytest.approx(r.objective_value, rel=1e-6)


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
    for kw, word in (
        ({"objective": "fast"}, "objective"),
        ({"margin": 1.5}, "margin"),
        ({"multistart": 0}, "multistart"),
        ({"min_speed": -1.0}, "min_speed"),
        ({"mode": "hover"}, "mode"),
    ):
        with pytest.raises(InputError) as exc:
            optimise(default_space, **kw)
        assert str(exc.value).startswith(word) and exc.value.param == word


# --------------------------------------------------------------------------- variations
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
    assert side.speed > both.speed


def test_rigid_mass_model(default_space, speed_opt):
    """mass_model = rigid (M + 3m accelerates): the phase angles do not change, so the same
    design is optimal and the speed scales by M / (M + 3m)."""
    r = optimise(default_space.replace(fixed={"mass_model": "rigid"}), multistart=2)
    assert r.optimal and r.design.mass_model == "rigid"
    d = speed_opt.design
    assert r.speed == pytest.approx(speed_opt.speed * d.M / (d.M + 3 * d.m), rel=1e-6)


@pytest.mark.parametrize("mode", ["translation", "rotation"])
def test_fixed_designs_reproduce_the_cycle_model(mode):
    """With every design variable fixed the NLP only finds omega_max and the cycle: over
    random designs it is optimal and reproduces the cycle model wherever the design has a
    range, in whatever pattern, and reports the space infeasible where it has none."""
    import numpy as np

    base = DesignSpace.default()
    rng = np.random.default_rng(5 if mode == "translation" else 6)
    lenient = {"motor_length": 1e-3, "motor_diameter": 1e-3, "base_clearance": 0.0}
    seen = {"optimal": 0, "no range": 0}
    for _ in range(10):
        vals = {k: lo + rng.uniform() * (hi - lo) for k, (lo, hi) in base.bounds.items()}
        vals.update(l=min(vals["l"], 0.05), h_o=max(vals["h_o"], vals["r"]))
        vals.update(a=min(max(vals["a"], 0.03), 0.15), mu=rng.uniform(0.08, 0.9))
        # a fixed space: one variable "free" in a degenerate box, the NLP decides omega only
        space = DesignSpace(
            bounds={"m": (0.001, 0.001)}, fixed={**base.fixed, **vals}, constraints=lenient
        )
        p = performance(space.design({"m": 0.001}), mode)
        if not p.range.feasible:
            with pytest.raises(InfeasibleError):
                optimise(space, mode=mode, multistart=1)
            seen["no range"] += 1
            continue
        r = optimise(space, mode=mode, multistart=1)
        assert r.optimal, r.message
        assert r.omega == pytest.approx(p.range.omega_max, rel=1e-6)
        seen["optimal"] += 1
    assert seen["optimal"] >= 3 and seen["no range"] >= 1, seen


def test_rotation_optimum_through_the_simulator(default_space):
    """The rotation optimum simulated in the time domain (yaw steps, rad)."""
    r = optimise(default_space, "speed", mode="rotation", multistart=2)
    _simulated(r, n=4, skip=1, mode="rotation")


def test_rounded_optimum_is_the_best_grid_design_next_to_it(speed_opt, default_space):
    """The rounded speed optimum against a brute-force search of the manufacturing grid.

    Every grid design within two steps of the exact optimum in each free variable
    (5^6 = 15625 designs) is judged by an independent route: the geometric rules by DE's
    projection (tests/de_baseline.py: a design is feasible when the projection leaves it
    where it is), the speed by the cycle model. The rounded design must be the fastest of
    those within one step in every variable (the floor and ceiling the rounding enumerates),
    and no design of the whole box may beat the exact optimum (beyond the 1e-6 the optimum is
    confirmed to): a check of the NLP's local optimality on the grid, too."""
    import itertools

    import numpy as np
    from de_baseline import objective_function, project

    from vibro_design.optimise.rounding import PRECISION

    st = Settings()
    exact, rd = speed_opt.design, speed_opt.rounded_design
    assert rd is not None
    free = default_space.free
    axes = []
    for k in free:
        q, lo, hi = PRECISION[k], *default_space.bounds[k]
        k0 = math.floor(getattr(exact, k) / q)
        axes.append([j * q for j in range(k0 - 1, k0 + 3) if lo - 1e-15 <= j * q <= hi + 1e-15])
        # the rounded value is a grid point next to the exact one
        v = getattr(rd, k)
        assert abs(v / q - round(v / q)) < 1e-6, (k, v)
        assert abs(v - getattr(exact, k)) < q * (1 + 1e-9), (k, v, getattr(exact, k))
    X = np.array(list(itertools.product(*axes))).T  # (free, n)
    vals, ok = project(default_space, X, st.size_rule)
    for i, k in enumerate(free):  # moved by the projection: outside a geometric rule
        ok &= np.abs(vals[k] - X[i]) <= 1e-12 * np.abs(X[i])
    f = objective_function(default_space, st, [0])
    f(X)
    speed = np.where(ok, f.strict, np.nan)
    assert np.isfinite(speed).sum() > 100  # the box holds feasible grid designs
    # no grid design next to the optimum is faster than it
    assert np.nanmax(speed) <= speed_opt.speed * (1 + 1e-6)
    # the rounding's choice: the fastest of the floors and ceilings
    near = np.ones(X.shape[1], bool)
    for i, k in enumerate(free):
        near &= np.abs(X[i] - getattr(exact, k)) < PRECISION[k]
    best = int(np.nanargmax(np.where(near, speed, np.nan)))
    assert speed_opt.rounded_performance.speed == pytest.approx(speed[best], rel=1e-9)
    for i, k in enumerate(free):
        assert getattr(rd, k) == pytest.approx(X[i, best], rel=1e-9), k


def test_rounding_picks_the_fastest_feasible_corner(speed_opt, default_space):
    """The rounding's enumeration and choice against brute force, from a start between grid
    points in every free variable (the speed optimum moved half a grid step into the box, so
    that each variable has a floor and a ceiling: 2^6 corners). Each corner is judged by the
    independent route of the test above (DE's projection for the geometric rules, the cycle
    model for the speed); the rounding must return the fastest feasible one."""
    import itertools

    import numpy as np
    from de_baseline import objective_function, project

    from vibro_design.optimise.rounding import PRECISION, rounded

    st = Settings()
    free = default_space.free
    start = {}
    for k in free:
        v, (lo, hi), q = getattr(speed_opt.design, k), default_space.bounds[k], PRECISION[k]
        start[k] = v + 0.5 * q if v - lo < hi - v else v - 0.5 * q
    exact = speed_opt.design.replace(**start)
    axes = [[math.floor(start[k] / PRECISION[k]) * PRECISION[k],
             math.ceil(start[k] / PRECISION[k]) * PRECISION[k]] for k in free]  # fmt: skip
    X = np.array(list(itertools.product(*axes))).T
    vals, ok = project(default_space, X, st.size_rule)
    for i, k in enumerate(free):
        ok &= np.abs(vals[k] - X[i]) <= 1e-12 * np.abs(X[i])
    f = objective_function(default_space, st, [0])
    f(X)
    speed = np.where(ok, f.strict, np.nan)
    assert np.isfinite(speed).sum() >= 4  # a choice to make
    best = int(np.nanargmax(speed))
    out = rounded(default_space, st, exact, {"size_area", "min_speed", "min_step",
                                              "max_resolution"}, "rounded")  # fmt: skip
    assert out["design"] is not None, out["reason"]
    assert float(out["performance"].speed) == pytest.approx(speed[best], rel=1e-9)
    for i, k in enumerate(free):
        assert getattr(out["design"], k) == pytest.approx(X[i, best], rel=1e-9), k
