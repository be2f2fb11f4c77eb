"""The NLP's pieces against the cycle model: its constraint rows and outputs evaluated at the
cycle model's own solutions (random designs, both branches, both modes), the limits'
boundaries, the onset, the branch edge, and the rounding grid."""

import dataclasses
import math

import numpy as np
import pytest

from vibro_design import kernel, phases
from vibro_design.design import paper_design
from vibro_design.limits import omega_hop, omega_onset, omega_tip, operating_range
from vibro_design.optimise import DesignSpace
from vibro_design.optimise import formulation as fm
from vibro_design.optimise.guess import initial_values, switch_values
from vibro_design.optimise.rounding import PRECISION, candidates
from vibro_design.optimise.solve import Settings, bounds, parameters, x_from_values
from vibro_design.reduced import reduce

FREE = ("r", "M", "l", "h_o", "a", "mu")
#: every design variable free in a box around the designs drawn below
BOX = DesignSpace(
    bounds={
        "r": (1e-3, 6e-3),
        "M": (0.01, 0.1),
        "l": (0.02, 0.08),
        "h_o": (1e-3, 2e-2),
        "a": (0.0, 1 / 3),
        "mu": (0.03, 1.5),
    },  # fmt: skip
    constraints={"motor_length": 1e-3, "motor_diameter": 1e-3, "base_clearance": 0.0},
)


def _designs(n, seed, mu=(0.05, 0.9)):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        out.append(
            paper_design().replace(
                r=rng.uniform(2e-3, 4e-3),
                M=rng.uniform(0.02, 0.06),
                l=rng.uniform(0.035, 0.05),
                h_o=rng.uniform(4e-3, 8e-3),
                a=rng.uniform(0.05, 0.12),
                mu=rng.uniform(*mu),
            )
        )
    return out


def _evaluate(designs, mode, res=False, near_onset=True):
    """The NLP's rows and outputs at each design's numeric cycles, and the variables' values
    (``near_onset=False``: the resolution objective's cycles in absolute angles)."""
    st = Settings(objective="resolution" if res else "speed", mode=mode)
    base = st.spec(FREE)
    if not near_onset:
        base = dataclasses.replace(base, near_onset=False)
    out = []
    for d, got in zip(designs, initial_values(designs, base, st.margin, st.delta_omega)):
        assert got is not None
        vals, branches = got
        spec = base
        for tag, br in branches.items():
            spec = spec.with_branch(tag, br)
        b = fm.build(spec)
        p = parameters(b, BOX.replace(), st)
        x = x_from_values(b, vals)
        g = np.array(b.constraints(x, p)).ravel()
        o = b.outputs.call({"x": x, "p": p})
        out.append((d, branches, b, g, {k: float(o[k]) for k in b.outputs.name_out()}, vals))
    return out


@pytest.mark.parametrize("mode", ["translation", "rotation"])
def test_rows_hold_at_the_cycle_models_solutions(mode):
    """At the cycle model's steady cycle (phases.solve: safeguarded Newton on each slip end,
    Newton on the continuous fixed point) every equality row of the NLP vanishes (1e-9: the
    angles are exact to ~1e-15, the rows O(1)), every pattern and first-crossing row holds,
    and the NLP's step and speed equal the cycle model's (1e-10 relative). Both branches
    occur among the designs (mu down to 0.05)."""
    designs = _designs(12, 1 if mode == "translation" else 2)
    # low friction near the tipping limit: continuous sliding at omega_max
    low = paper_design().replace(r=0.004, M=0.02, h_o=0.004, a=0.0533)
    designs += [low.replace(mu=mu) for mu in (0.1, 0.13, 0.16)]
    seen = set()
    for d, branches, b, g, out, _ in _evaluate(designs, mode):
        seen.add(branches[""])
        for name, rows in b.rows.items():
            if b.kind[name] == "eq":
                assert np.all(np.abs(g[rows]) < 1e-9), (name, g[rows])
            elif name.startswith(("pattern", "first_crossing")):
                assert np.all(g[rows] >= -1e-9), (name, g[rows])
        c = phases.solve(reduce(d, mode), [out["omega"]])
        assert str(c.pattern[0]) == branches[""]
        assert out["step"] == pytest.approx(float(c.step[0]), rel=1e-10)
        assert out["velocity"] == pytest.approx(float(c.velocity[0]), rel=1e-10)
    if mode == "translation":
        assert seen == {"forward-reverse", "continuous"}


def test_onset_and_resolution_rows():
    """The resolution point: the onset row vanishes at limits.omega_onset's beta and the
    NLP's omega_onset (1e-9) and resolution step (1e-10) equal the cycle model's (the onset
    row to 1e-12, as before the kernel)."""
    for d, _, b, g, out, _ in _evaluate(_designs(6, 3, mu=(0.2, 0.8)), "translation", res=True):
        assert abs(g[b.rows["onset_res"]][0]) < 1e-12
        assert out["omega_onset_res"] == pytest.approx(omega_onset(d), rel=1e-9)
        w = omega_onset(d) + Settings().delta_omega
        assert out["omega_res"] == pytest.approx(w, rel=1e-12)
        c = phases.solve(reduce(d), [w])
        assert out["step_res"] == pytest.approx(float(c.step[0]), rel=1e-10)


@pytest.mark.parametrize("mode", ["translation", "rotation"])
def test_limit_rows_change_sign_at_the_cycle_models_limits(mode):
    """Just below omega_max (1 - 1e-9) every limit row holds; just above (1 + 1e-9), the
    row of the limit that sets omega_max fails (limits.omega_tip: the closed-form quadratic
    root; here: the reactions' minima over a cycle, in the NLP). 1e-9 as the NLP's tipping
    speed was held to limits.omega_tip before the kernel."""
    st = Settings(mode=mode)
    for d in _designs(5, 4 if mode == "translation" else 5, mu=(0.3, 0.8)):
        rng = operating_range(d, mode)
        vals, branches = initial_values([d], st.spec(FREE), st.margin, st.delta_omega)[0]
        spec = st.spec(FREE).with_branch("", branches[""])
        b = fm.build(spec)
        p = parameters(b, BOX, st)
        fam = {"tipping": "tipping", "lift-off": "lift-off", "motor": "motor"}[rng.limited_by]
        for factor, holds in ((1 - 1e-9, True), (1 + 1e-9, False)):
            v = dict(vals, log_omega=math.log(rng.omega_max * factor))
            g = np.array(b.constraints(x_from_values(b, v), p)).ravel()
            for name in ("tipping", "lift-off", "motor"):
                if name in b.rows:
                    ok = bool(np.all(g[b.rows[name]] >= 0))
                    assert ok is (holds or name != fam), (name, factor, g[b.rows[name]])


def test_rotation_tips_on_all_supports_at_lift_off():
    """Why the rotation NLP has no tipping family of its own: by the threefold symmetry the
    three reactions are equal in rotation, so they vanish together at lift-off
    (limits.omega_tip against omega_hop, 1e-9, random designs)."""
    for d in _designs(20, 6):
        t = omega_tip(d, "rotation")
        assert t.omega == pytest.approx(omega_hop(d, "rotation"), rel=1e-9)
        assert np.all(t.lifts)


def test_branch_edge_is_one_cycle():
    """On the edge of the forward-reverse branch (the stick shrinks to nothing) the mapped
    continuous variables satisfy the continuous branch's equations: the two branches meet.
    The edge is found on the cycle model: the speed where theta3 reaches theta1 + 2 pi."""
    d = paper_design().replace(r=0.004, M=0.02, a=0.0533, mu=0.15)
    red = reduce(d)
    w = np.linspace(omega_onset(d) * 1.001, omega_hop(d) * 0.999, 4000)
    c = phases.solve(red, w)
    k = int(np.argmax(c.pattern == "continuous"))  # first continuous speed
    lo, hi = w[k - 1], w[k]
    for _ in range(60):  # bisection on the pattern, to the edge
        mid = 0.5 * (lo + hi)
        cont = str(phases.solve(red, [mid]).pattern[0]) == "continuous"
        lo, hi = (lo, mid) if cont else (mid, hi)
    st = Settings()
    spec = st.spec(FREE)
    vals, branches = initial_values([d], spec, st.margin, st.delta_omega)[0]
    edge = phases.solve(red, [lo])
    beta = math.asin(float(kernel.sin_beta(red.kA, red.nB, red.mu, red.W, red.mr, lo)))
    vals.update(log_omega=math.log(lo), beta=beta, t2=float(edge.theta2[0]))
    vals["t3"] = float(edge.theta3[0])
    vals.pop("ta", None), vals.pop("tb", None)
    sw = switch_values(vals, "", "continuous", float(red.alpha))
    b = fm.build(spec.with_branch("", "continuous"))
    g = np.array(b.constraints(x_from_values(b, sw), parameters(b, BOX, st))).ravel()
    assert np.all(np.abs(g[b.rows["slip_ends"]]) < 1e-9)
    assert abs(g[b.rows["pattern_edge"]][0]) < 1e-9


def test_pattern_rows_fail_below_the_onset():
    """Below the net-motion onset (2100 rpm on the paper's design: back and forth, no net
    step) the forward slip ends before the reverse window opens: at the cycle model's own
    slip end the forward-reverse branch's first pattern row (theta2 - the window's start) is
    negative, so the NLP cannot take that cycle for the paper's pattern. Above the onset
    (2300 rpm) the same row holds."""
    d = paper_design()
    red = reduce(d)
    st = Settings()
    spec = st.spec(FREE)
    vals, branches = initial_values([d], spec, st.margin, st.delta_omega)[0]
    b = fm.build(spec.with_branch("", "forward-reverse"))
    p = parameters(b, BOX, st)
    for rpm, holds in ((2100.0, False), (2300.0, True)):
        w = rpm * math.pi / 30
        c = phases.solve(red, [w])
        assert str(c.pattern[0]) == ("forward-reverse" if holds else "symmetric")
        beta = math.asin(float(kernel.sin_beta(red.kA, red.nB, red.mu, red.W, red.mr, w)))
        t2 = float(c.theta2[0])
        v = dict(vals, log_omega=math.log(w), beta=beta, t2=t2, t3=t2 + 1.0)
        g = np.array(b.constraints(x_from_values(b, v), p)).ravel()
        row = float(g[b.rows["pattern"]][0])
        assert (row >= 0) is holds, (rpm, row)
        assert abs(row) > 1e-3  # decided with room: not a rounding of the window's edge


def test_rounding_grid_inside_the_bounds():
    """Rounded candidates lie on the grid and inside the bounds, next to the value."""
    for q in PRECISION.values():
        for v, lo, hi in ((0.0123456, 0.01, 0.02), (0.3000000001, 0.3, 0.8), (0.29999999, 0.3, 1)):
            v, lo, hi = v * q * 1e3, lo * q * 1e3, hi * q * 1e3
            cs = candidates(min(max(v, lo), hi), lo, hi, q)
            assert cs and all(lo <= c <= hi for c in cs)
            assert all(abs(c / q - round(c / q)) < 1e-9 for c in cs)
            assert all(abs(c - v) <= q * (1 + 1e-9) for c in cs) or v < lo or v > hi
    assert candidates(0.30000000001, 0.3, 0.8, 1e-3) == [0.3]


def test_registry_refuses_a_name_twice():
    import casadi

    from vibro_design.optimise.variables import Registry

    reg = Registry(casadi)
    reg.var("a")
    with pytest.raises(ValueError, match="twice"):
        reg.var("a")


def test_bounds_of_the_space_reach_the_nlp():
    """The space's box becomes the bounds of the scaled variables (log, a / A_SCALE)."""
    st = Settings()
    b = fm.build(st.spec(FREE))
    lbx, ubx, _, _ = bounds(b, BOX, st)
    for k in FREE:
        lo, hi = BOX.bounds[k]
        i = b.x_index[k]
        if k == "a":
            assert (lbx[i], ubx[i]) == pytest.approx((lo * 6, hi * 6))
        else:
            assert (lbx[i], ubx[i]) == pytest.approx((math.log(lo), math.log(hi)))


# ------------------------------------------------------------ several points, one design
def test_translation_and_rotation_points_share_one_design():
    """The builder takes several operating points on one set of design variables (the
    multi-mode design's building block): a translation point and a rotation point, each with its own
    speed and angles. Solved for the translation speed with the rotation point required to
    lie inside its range with a moving cycle, the optimum is a design whose translation
    speed the cycle model confirms (1e-6) and whose rotation point lies inside the cycle
    model's rotation range, [omega_onset, omega_max] (the default space's translation
    optimum has no rotation range: the requirement costs speed)."""
    from vibro_design.metrics import performance
    from vibro_design.optimise.guess import start_designs
    from vibro_design.optimise.solve import rank, run

    space = DesignSpace.default()
    st = Settings()
    spec = fm.Spec(space.free, (fm.Point(""), fm.Point("_rot", mode="rotation")))
    runs = []
    designs = start_designs(space, 4, 0)
    for got in initial_values(designs, spec, st.margin, st.delta_omega):
        if got is None:
            continue
        vals, branches = got
        s = spec
        for tag, br in branches.items():
            s = s.with_branch(tag, br)
        b = fm.build(s)
        runs.append(run(b, x_from_values(b, vals), parameters(b, space, st), bounds(b, space, st)))
    best = min(runs, key=rank)
    assert best.converged and best.feasible
    d = space.design(best.design_values())
    out = best.built.outputs.call({"x": best.x, "p": parameters(best.built, space, st)})
    rot = operating_range(d, "rotation")
    w_rot = float(out["omega_rot"])
    assert rot.omega_onset <= w_rot * (1 + 1e-7) and w_rot <= rot.omega_max * (1 + 1e-7)
    speed = performance(d).speed
    assert float(out["velocity"]) == pytest.approx(speed, rel=1e-6)
    from vibro_design.optimise import optimise

    assert speed < optimise(space, "speed", multistart=1).speed


def test_scenario_point_sees_the_scaled_design():
    """A scenario point (robust design) at the nominal point's speed sees
    the design with mu x 1.2: its rows vanish at the cycle model's cycle of that design and
    its step is that design's (1e-9)."""
    d = paper_design().replace(r=0.003, M=0.03, mu=0.4)
    st = Settings()
    spec = fm.Spec(FREE, (fm.Point(""), fm.Point("_hi", speed_of="", scenario="hi")))
    hi = operating_range(d.replace(mu=0.48))
    w = 0.5 * (hi.omega_onset + hi.omega_max)
    vals = {}
    for tag, dd in (("", d), ("_hi", d.replace(mu=0.48))):
        red = reduce(dd)
        c = phases.solve(red, [w])
        assert str(c.pattern[0]) == "forward-reverse"
        beta = math.asin(float(kernel.sin_beta(red.kA, red.nB, red.mu, red.W, red.mr, w)))
        vals.update({f"beta{tag}": beta, f"t2{tag}": float(c.theta2[0])})
        vals[f"t3{tag}"] = float(c.theta3[0])
    vals.update({k: math.log(getattr(d, k)) for k in FREE if k != "a"}, a=d.a * 6)
    vals["log_omega"] = math.log(w)
    b = fm.build(spec)
    p = parameters(b, BOX, st)
    p[b.p_index["factor_hi_mu"]] = 1.2
    g = np.array(b.constraints(x_from_values(b, vals), p)).ravel()
    for name in ("speed_hi", "slip_ends_hi", "speed", "slip_ends"):
        assert np.all(np.abs(g[b.rows[name]]) < 1e-9), name
    out = b.outputs.call({"x": x_from_values(b, vals), "p": p})
    step_hi = float(phases.solve(reduce(d.replace(mu=0.48)), [w]).step[0])
    assert float(out["step_hi"]) == pytest.approx(step_hi, rel=1e-9)
    assert float(out["omega_hi"]) == pytest.approx(w, rel=1e-12)
