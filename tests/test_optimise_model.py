"""The optimiser's CasADi expressions against the numeric core (independent implementations)."""

import math

import numpy as np
import pytest

from vibro_design import cycle as core_cycle
from vibro_design import kernel
from vibro_design.design import paper_design
from vibro_design.limits import omega_onset, omega_tip
from vibro_design.optimise import model
from vibro_design.reduced import reduce

DESIGNS = [
    {},
    {"a": 0.0},
    {"a": 0.15, "h_o": 0.008},
    {"r": 0.004, "l": 0.03},
    {"h_o": 0.001, "a": 0.0},
    {"r": 0.004, "M": 0.02, "h_o": 0.004, "a": 0.0533, "mu": 0.3},
    {"m": 0.002, "l": 0.04, "a": 1 / 3},
]


@pytest.mark.parametrize("kw", DESIGNS)
def test_closed_form_tipping_matches_core(kw):
    """min_k c0 - |(cs, cc)| = 0 (closed form + Brent) against limits.omega_tip (grid +
    golden section over theta): two independent ways to the same speed. Both resolve the
    root to ~1e-13, so 1e-9 relative is a loose bound."""
    d = paper_design().replace(**kw)
    w_closed = model.omega_tip_closed_form(d)
    w_core = omega_tip(d).omega
    assert w_closed == pytest.approx(w_core, rel=1e-9)


def test_reactions_match_statics_over_the_cycle():
    """The affine reaction coefficients reproduce statics.reactions at every angle."""
    from vibro_design.geometry import senses
    from vibro_design.statics import reactions

    d = paper_design().replace(a=0.1, h_o=0.005)
    w = 250.0
    th = np.linspace(0, 2 * math.pi, 37)
    s = senses("translation", 0)
    core = reactions(d, th[:, None] * s[None, :], w, np.abs(s))
    c0, cs, cc = model.reaction_coefficients(w * w, d.m, d.M, d.r, d.l, d.h_o, d.a, d.g)
    mine = np.array(
        [[c0[k] + cs[k] * math.sin(t) + cc[k] * math.cos(t) for k in range(3)] for t in th]
    )
    assert np.allclose(mine, core, rtol=1e-12, atol=1e-12 * d.W)


def _numeric_cycle(d, omega):
    c = core_cycle.cycle(d, omega, check_limits=False)
    assert c.pattern[0] == "forward-reverse"
    return c


@pytest.mark.parametrize("omega_rpm", [2200.0, 2250.0, 2300.0, 2400.0])
def test_cycle_constraints_hold_at_the_numeric_cycle(omega_rpm):
    """f1-f3 vanish and every pattern constraint holds at the event-driven model's angles; the
    closed-form step equals the numeric step."""
    d = paper_design()
    w = omega_rpm * math.pi / 30
    c = _numeric_cycle(d, w)
    q = d.W / (d.m * d.r * w * w)
    th1, th2, th3 = float(c.theta1[0]), float(c.theta2[0]), float(c.theta3[0])
    cons = model.cycle_constraints(d.mu, q, th1, th2, th3, n_path=32)
    for name in ("f1", "f2", "f3"):
        # the core brackets the event angles to ~1e-15 rad; residuals are O(1) * that
        assert abs(float(cons[name][0])) < 1e-9, name
    for name, (expr, lo, hi) in cons.items():
        v = np.atleast_1d(np.array(expr, dtype=float)).ravel()
        assert np.all(v >= lo - 1e-9) and np.all(v <= hi + 1e-9), name
    step = float(model.net_step_normalised(d.mu, q, th1, th2, th3)) * d.m * d.r / d.mass_eff
    assert step == pytest.approx(float(c.step[0]), rel=1e-10)


def test_pattern_constraints_fail_outside_the_pattern():
    """Below the onset the forward slip ends before the reverse window: reverse_start < 0."""
    d = paper_design()
    w = 2100 * math.pi / 30
    c = core_cycle.cycle(d, w, check_limits=False)
    assert c.pattern[0] == "symmetric"
    q = d.W / (d.m * d.r * w * w)
    red = reduce(d)
    A = red.kA * red.mr * w * w
    B = red.nB * red.mr * w * w
    th1 = float(c.theta1[0])
    th2 = float(c.theta2[0])  # end of the forward slip, before the reverse window
    assert float(model.G(1.0, d.mu, q, th1, th2)) == pytest.approx(0.0, abs=1e-9)
    assert kernel.G(1.0, th1, th2, A, d.mu * B, d.mu * d.W) == pytest.approx(0.0, abs=1e-12)
    cons = model.cycle_constraints(d.mu, q, th1, th2, th2 + 1.0, n_path=0)
    assert float(cons["reverse_start"][0]) < 0


@pytest.mark.parametrize("kw", [{}, {"mu": 0.3, "r": 0.004}, {"mu": 0.7, "M": 0.05}])
def test_onset_condition_matches_core(kw):
    d = paper_design().replace(**kw)
    w = omega_onset(d)
    q = d.W / (d.m * d.r * w * w)
    al = math.atan2(d.mu * model.NB, model.KA)
    R = math.hypot(model.KA, d.mu * model.NB)
    th1 = al + math.asin(d.mu * q / R)
    cons = model.onset_constraints(d.mu, q, th1)
    assert abs(float(cons["f1o"][0])) < 1e-12
    assert abs(float(cons["onset"][0])) < 1e-9


def test_casadi_expressions_match_core_at_random_points():
    """G, X and the excess force against cycle.py's numpy versions (1e-12 relative)."""
    rng = np.random.default_rng(1)
    for _ in range(50):
        mu, q = rng.uniform(0.1, 1.0), rng.uniform(0.2, 3.0)
        th0, th = rng.uniform(0, 7, 2)
        for s in (1.0, -1.0):
            # core in unnormalised form: A = kA, B = nB, muW = mu q (m r omega^2 = 1)
            refs = (
                kernel.G(s, th0, th, model.KA, mu * model.NB, mu * q),
                kernel.X(s, th0, th, model.KA, mu * model.NB, mu * q),
                kernel.excess(s, th, model.KA, mu * model.NB, mu * q),
            )
            mine = (
                model.G(s, mu, q, th0, th),
                model.X(s, mu, q, th0, th),
                model.excess(s, mu, q, th),
            )
            for a, b in zip(mine, refs):
                assert float(a) == pytest.approx(float(b), rel=1e-12, abs=1e-12)


def test_matches_symbolic_casadi_functions_at_random_points():
    """These hand-written expressions against the ones generated from the sympy derivation
    (vibro_design.symbolic.casadi_functions): phase integrals and tipping speed to 1e-12
    relative (floating-point agreement of two algebraically equal forms), net step to 1e-10."""
    from vibro_design import symbolic

    fns = symbolic.casadi_functions()
    rng = np.random.default_rng(7)
    for _ in range(30):
        mu, q = rng.uniform(0.1, 1.0), rng.uniform(0.2, 3.0)
        th0, th = rng.uniform(0, 7, 2)
        s = float(rng.choice([-1.0, 1.0]))
        args = (model.KA, model.NB, mu * q, mu)
        assert float(model.G(s, mu, q, th0, th)) == pytest.approx(
            float(fns["G"](s, th0, th, *args)), rel=1e-12, abs=1e-12
        )
        assert float(model.X(s, mu, q, th0, th)) == pytest.approx(
            float(fns["X"](s, th0, th, *args)), rel=1e-12, abs=1e-12
        )
        assert float(model.excess(s, mu, q, th)) == pytest.approx(
            float(fns["excess"](s, th, *args)), rel=1e-12, abs=1e-12
        )
        d = paper_design().replace(
            r=rng.uniform(0.002, 0.004),
            M=rng.uniform(0.02, 0.06),
            l=rng.uniform(0.03, 0.05),
            h_o=rng.uniform(0.003, 0.008),
            a=rng.uniform(0.0, 1 / 6),
            mu=mu,
        )
        tips = fns["omega_tip_supports"](d.r, d.m, d.M, d.l, d.h_o, d.a, d.mu, d.g, -1, 0, 1)
        w_sym = min(float(t) for t in tips)
        assert model.omega_tip_closed_form(d) == pytest.approx(w_sym, rel=1e-12)
        w = rng.uniform(150, 300)
        t1, t2, t3 = np.sort(rng.uniform(0.5, 7.0, 3))
        qd = d.W / (d.m * d.r * w * w)
        mine = float(model.net_step_normalised(d.mu, qd, t1, t2, t3)) * d.m * d.r / d.M
        ref = float(fns["x_total"](d.r, d.m, d.M, d.mu, d.g, w, t1, t2, t3))
        # the net step is a difference of terms ~100x larger than itself (forward minus
        # reverse), so two algebraically equal forms agree to ~1e-13 * 100: 1e-10 relative
        assert mine == pytest.approx(ref, rel=1e-10, abs=1e-18)


def test_paper_eq13_on_table2():
    """The printed (13) at Table 2 (mu 0.5, h_o 4 mm, l 5 cm, a 0.078): 3 + 1 >= 0.0576 +
    1.52 -> holds."""
    lhs_minus_rhs = model.paper_eq13(0.5, 0.004, 0.05, 0.078)
    H = math.sqrt(3) / 2 * 0.05
    expected = 3.0 + 1.0 - ((3 * math.sqrt(3) * 0.004 / (2 * H)) ** 2 + (1 + 3 * 0.078) ** 2)
    assert lhs_minus_rhs == pytest.approx(expected, rel=1e-14)
    assert lhs_minus_rhs > 0
