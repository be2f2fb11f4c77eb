"""Generated closed forms against the numeric core at random valid designs, the hand-written
phase integrals against the generated ones, and the CasADi functions against numpy."""

import math

import numpy as np
import pytest

from vibro_design import kernel, limits
from vibro_design.cycle import cycle
from vibro_design.design import Design
from vibro_design.geometry import senses
from vibro_design.reduced import reduce
from vibro_design.statics import reactions
from vibro_design.symbolic import _generated as G
from vibro_design.symbolic import omega_tip_closed_form

N_DESIGNS = 100
COMMANDS = [("translation", 0, False), ("translation", 0, True), ("translation", 120, False),
            ("translation", 240, True), ("rotation", 0, False), ("rotation", 0, True)]  # fmt: skip


def random_designs(n=N_DESIGNS, seed=1):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        out.append(Design(
            r=rng.uniform(1e-3, 4e-3), m=rng.uniform(0.5e-3, 2e-3), M=rng.uniform(0.01, 0.06),
            l=rng.uniform(0.03, 0.06), h_o=rng.uniform(2e-3, 6e-3), a=rng.uniform(0, 1 / 3),
            mu=rng.uniform(0.2, 0.8),
        ))  # fmt: skip
    return out


DESIGNS = random_designs()


def args(d):
    return (d.r, d.m, d.M, d.l, d.h_o, d.a, d.mu, d.g)


def test_slip_and_lift_off_speeds_match_the_numeric_core():
    for d in DESIGNS:
        # closed forms vs the reduced model's amplitude form: both exact, rounding only
        assert G.omega_sl_min_translation(*args(d)) == pytest.approx(
            limits.omega_sl_min(d), rel=1e-12
        )
        assert G.omega_sl_min_rotation(*args(d)) == pytest.approx(
            limits.omega_sl_min(d, "rotation"), rel=1e-12
        )
        assert G.theta_sl_min_translation(*args(d)) == pytest.approx(
            limits.theta_sl_min(d), rel=1e-12
        )
        assert G.omega_hop_translation(*args(d)) == pytest.approx(limits.omega_hop(d), rel=1e-12)
        assert G.omega_hop_rotation(*args(d)) == pytest.approx(
            limits.omega_hop(d, "rotation"), rel=1e-12
        )


def test_closed_form_tipping_matches_limits_for_every_command():
    for j, d in enumerate(DESIGNS):
        for mode, direction, rev in COMMANDS if j < 30 else COMMANDS[:1] + COMMANDS[4:5]:
            w, lifting = omega_tip_closed_form(d, mode, direction, rev)
            tip = limits.omega_tip(d, mode, direction, rev)
            # two routes to the same root (symbolic coefficients vs numeric harmonics of the
            # statics): agreement to rounding; 1e-9 leaves room for the root's conditioning
            assert w == pytest.approx(tip.omega, rel=1e-9)
            assert lifting == tip.lifting


def test_closed_form_tipping_against_a_brute_force_scan():
    # independent of both: the reactions of the numeric statics on a dense grid of angles
    d = DESIGNS[3]
    s = senses("translation", 0)
    w, _ = omega_tip_closed_form(d)
    th = np.linspace(0, 2 * math.pi, 200001)[:, None] * s[None, :]
    assert reactions(d, th, w * 0.999, np.abs(s)).min() > 0
    assert reactions(d, th, w * 1.001, np.abs(s)).min() < 0


def test_printed_tipping_approximation_is_close_to_the_full_one():
    # the print neglects the motor moments n_i: the two closed forms differ by O(r/H)
    for d in DESIGNS[:20]:
        full = min(G.omega_tip_supports(*args(d), -1, 0, 1))
        approx = G.omega_tip_min_translation(*args(d))
        assert min(G.omega_tip_supports_no_moments(*args(d), -1, 0, 1)) == pytest.approx(
            approx, rel=1e-12
        )
        assert abs(full / approx - 1) < 5 * d.r / d.H


def test_reactions_match_the_statics():
    sp = pytest.importorskip("sympy")
    from vibro_design.symbolic import model

    lam = {}
    for mode, direction, rev in COMMANDS:
        s = tuple(int(x) for x in senses(mode, direction, rev))
        N = model.reactions(s, tuple(abs(x) for x in s), True)
        syms = [model.r, model.m, model.M, model.H, model.h_o, model.a, model.g, model.omega,
                model.theta]  # fmt: skip
        lam[(mode, direction, rev)] = sp.lambdify(syms, N, "numpy")
    rng = np.random.default_rng(5)
    for d in DESIGNS:
        th, w = rng.uniform(-7, 7), rng.uniform(0, 400)
        for key, f in lam.items():
            s = senses(*key)
            got = np.array(f(d.r, d.m, d.M, d.H, d.h_o, d.a, d.g, w, th))
            want = reactions(d, th * s, w, np.abs(s))
            assert got == pytest.approx(want, rel=1e-12, abs=1e-12 * d.W)


def test_net_step_closed_forms_match_the_cycle_model():
    checked = 0
    for d in DESIGNS:
        for mode in ("translation", "rotation"):
            lo = limits.omega_onset(d, mode)
            hi = min(limits.omega_tip(d, mode).omega, limits.omega_hop(d, mode))
            if not lo < hi:
                continue
            w = lo + 0.5 * (hi - lo)
            c = cycle(d, w, mode)
            if c.pattern[0] != "forward-reverse":
                continue
            t1, t2, t3 = c.theta1[0], c.theta2[0], c.theta3[0]
            if mode == "translation":
                x = G.x_total(d.r, d.m, d.M, d.mu, d.g, w, t1, t2, t3)
                res = G.inverse_residuals(d.r, d.m, d.M, d.mu, d.g, w, t1, t2, t3, c.step[0])
                scale = d.mu * d.W * 2 * math.pi  # force x angle scale of f1..f3
                assert abs(res[0]) < 1e-9 * d.mu * d.W
                assert abs(res[1]) < 1e-9 * scale and abs(res[2]) < 1e-9 * scale
                assert abs(res[3]) < 1e-9 * abs(c.step[0])
            else:
                x = G.psi_total(d.r, d.m, d.M, d.l, d.a, d.mu, d.g, d.inertia, w, t1, t2, t3)
            # the closed form (20)/(21) at the cycle's event angles: the same integrals, the
            # event angles found to ~1e-15 rad by bisection
            assert x == pytest.approx(c.step[0], rel=1e-9)
            checked += 1
    assert checked >= 100


def test_onset_condition_matches_limits():
    rng = np.random.default_rng(2)
    for d in DESIGNS:
        red = reduce(d)
        w0 = limits.omega_sl_min(d)
        for w in w0 * rng.uniform(1.001, 1.5, 3):
            got = G.onset_gap(abs(red.kA), red.nB, red.W, red.mu, red.mr, w)
            kA = abs(red.kA)
            al = kernel.alpha(kA, red.nB, red.mu)
            beta = math.asin(kernel.sin_beta(kA, red.nB, red.mu, red.W, red.mr, w))
            # the kernel's gap is normalised by R = m r omega^2 |(kA, mu nB)|
            want = kernel.onset_gap(al, beta) * math.hypot(kA, red.mu * red.nB)
            scale = (abs(red.kA) + red.mu * red.nB) * 2 * math.pi + red.mu * red.W / (red.mr * w**2)
            assert abs(got - want) <= 1e-12 * scale


@pytest.mark.parametrize("name", ["excess", "G", "X"])
def test_kernel_phase_integrals_match_the_generated(name):
    rng = np.random.default_rng(3)
    n = 20000
    s = rng.choice([-1.0, 1.0], n)
    th0, th = rng.uniform(-10, 10, n), rng.uniform(-10, 10, n)
    A, B = rng.uniform(-5, 5, n), rng.uniform(0, 5, n)
    muW, mu = rng.uniform(0, 3, n), rng.uniform(0.05, 1, n)
    if name == "excess":
        got, want = G.excess(s, th, A, B, muW, mu), kernel.excess(s, th, A, mu * B, muW)
        scale = np.abs(A) + mu * B + muW
    else:
        got = getattr(G, name)(s, th0, th, A, B, muW, mu)
        want = getattr(kernel, name)(s, th0, th, A, mu * B, muW)
        dt = np.abs(th - th0)
        k = 1 if name == "G" else 2
        scale = (np.abs(A) + mu * B) * (1 + dt) ** k + muW * dt**k
    # relative to the size of the terms (the sums cancel): 1e-12
    assert np.all(np.abs(got - want) <= 1e-12 * scale)


def test_casadi_functions_match_numpy_and_the_tree_walker():
    ca = pytest.importorskip("casadi")
    sp = pytest.importorskip("sympy")
    from vibro_design.symbolic import casadi_functions, codegen

    fns = casadi_functions()
    assert set(fns) == set(G.ARGS)
    d = DESIGNS[0]
    exprs = codegen.expressions()
    rng = np.random.default_rng(4)
    for name, argnames in G.ARGS.items():
        f = fns[name]
        assert [f.name_in(i) for i in range(f.n_in())] == list(argnames)
        vals = {"s": 1.0, "s_D": -1.0, "s_E": 0.0, "s_F": 1.0, "r": d.r, "m": d.m, "M": d.M,
                "l": d.l, "h_o": d.h_o, "a": d.a, "mu": d.mu, "g": d.g, "I": d.inertia,
                "kA": math.sqrt(3), "nB": 2.0, "W": d.W, "mr": d.m * d.r,
                "omega": 1.2 * limits.omega_sl_min(d)}  # fmt: skip
        x = [vals.get(a, rng.uniform(0.1, 3.0)) for a in argnames]
        want = np.atleast_1d(np.array(getattr(G, name)(*x), float))
        got = np.array([float(o) for o in f(*x)]) if f.n_out() > 1 else np.array([float(f(*x))])
        assert got == pytest.approx(want, rel=1e-12)
        syms, outs, _ = exprs[name]
        walker = codegen.to_casadi(outs, syms)
        got2 = (
            np.array([float(o) for o in walker(*x)])
            if len(outs) > 1
            else np.array([float(walker(*x))])
        )
        assert got2 == pytest.approx(want, rel=1e-12)
    assert isinstance(fns["G"], ca.Function) and sp is not None
