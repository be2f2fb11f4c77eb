"""The physics kernel: one formula, three back ends, and the sympy derivation as oracle.

Every public function of :mod:`vibro_design.kernel` is evaluated at random points on numpy
arrays, on plain Python numbers (the math back end) and on CasADi symbols (an ``SX`` graph
turned into a ``casadi.Function``), and they must agree to 1e-12 relative to the size of
their terms; the formulas themselves are checked against the functions generated from the
sympy derivation (``symbolic/_generated.py``) and against the statics they summarise.
"""

import inspect
import math

import numpy as np
import pytest

from vibro_design import kernel
from vibro_design.design import paper_design
from vibro_design.geometry import AXES, CONTACTS_INVERSE, FORCES, Command
from vibro_design.reduced import reduce
from vibro_design.symbolic import _generated as gen

ca = pytest.importorskip("casadi")
RNG = np.random.default_rng(20261215)
N = 200

#: positive design-like values, angles, signs
_POS = {"r": (1e-3, 5e-3), "m": (5e-4, 2e-3), "M": (0.01, 0.08), "l": (0.02, 0.08),
        "h_o": (2e-3, 1e-2), "g": (9.0, 10.0), "mu": (0.05, 1.5), "I": (1e-6, 1e-4),
        "W": (0.1, 1.0), "mr": (1e-7, 1e-5), "mass": (0.01, 0.1), "omega": (50.0, 600.0),
        "nB": (1.0, 3.0), "kA": (0.1, 3.0), "kA0": (0.0, 2.0), "kA1": (0.0, 9.0),
        "A": (-3.0, 3.0), "muB": (0.0, 3.0), "muW": (0.0, 3.0), "c0": (0.05, 0.5),
        "as_": (-0.02, 0.02), "bs": (-1e-5, 1e-5), "bc": (-1e-5, 1e-5), "w2": (1e3, 1e5),
        "cs": (-0.3, 0.3), "cc": (-0.3, 0.3), "rigid": (0.0, 1.0)}  # fmt: skip


def _sample(name, n):
    if name == "a":
        return RNG.uniform(0.0, 1 / 3, n)
    if name == "s":
        return RNG.choice([-1.0, 1.0], n)
    if name in ("th", "th0"):
        return RNG.uniform(-7.0, 7.0, n)
    if name == "alpha_":
        return RNG.uniform(0.01, 1.5, n)
    if name == "beta":
        return RNG.uniform(0.02, 1.55, n)
    lo, hi = _POS[name]
    return RNG.uniform(lo, hi, n)


#: the scalar-argument kernel functions checked generically
SCALAR_FUNCTIONS = [
    kernel.height, kernel.area, kernel.contact_radius, kernel.tip_radius, kernel.static_load,
    kernel.plate_inertia, kernel.accelerated_mass, kernel.accelerated_inertia,
    kernel.drive_coefficient, kernel.alpha, kernel.drive_amplitude, kernel.sin_beta,
    kernel.omega_sl_min, kernel.theta_sl_min, kernel.omega_hop, kernel.theta1,
    kernel.step_scale, kernel.excess, kernel.G, kernel.X, kernel.normalised,
    kernel.reverse_window_start, kernel.reverse_window_end, kernel.onset_gap,
    kernel.onset_gap_slope, kernel.min_reaction, kernel.tip_angle,
]  # fmt: skip


def _as_list(v):
    return list(v) if isinstance(v, list | tuple) else [v]


def _compare(f, args_names, values):
    sym = [ca.SX.sym(n) for n in args_names]
    out = _as_list(f(*sym))
    fun = ca.Function("f", sym, [ca.vertcat(*out)])
    want = np.array([np.broadcast_to(np.asarray(o, float), values[0].shape) for o in
                     _as_list(f(*values))])  # fmt: skip
    got = np.array([np.array(fun(*(v[i] for v in values))).ravel() for i in range(N)]).T
    assert got.shape == want.shape
    scale = 1.0 + np.abs(want)
    assert np.all(np.abs(got - want) <= 1e-12 * scale), f.__name__
    # the third back end: plain Python numbers (math), at the first 20 points
    for i in range(20):
        plain = np.array([float(o) for o in _as_list(f(*(float(v[i]) for v in values)))])
        assert np.all(np.abs(plain - want[:, i]) <= 1e-12 * scale[:, i]), f.__name__


@pytest.mark.parametrize("f", SCALAR_FUNCTIONS, ids=lambda f: f.__name__)
def test_numpy_and_casadi_agree(f):
    names = list(inspect.signature(f).parameters)
    values = [_sample(n, N) for n in names]
    _compare(f, names, values)


def test_tip_speed_squared_numpy_and_casadi_agree_where_a_support_unloads():
    # a standing platform (as_^2 < c0^2) whose support unloads (bs, bc not both 0)
    c0, as_, bs, bc = (_sample(n, N) for n in ("c0", "as_", "bs", "bc"))
    _compare(kernel.tip_speed_squared, ["c0", "as_", "bs", "bc"], [c0, as_, bs, bc])
    w = kernel.tip_speed_squared(c0, as_, bs, bc)
    # the root: the minimum of the reaction over the cycle is zero there
    assert np.allclose(kernel.min_reaction(c0, as_ + bs * w, bc * w), 0.0, atol=1e-12)


def test_loads_reactions_and_harmonics_agree_on_both_back_ends():
    names = ["m", "M", "r", "l", "h_o", "a", "g"]
    values = [_sample(n, N) for n in names]
    for cmd in (Command("translation", 0), Command("translation", 120, True),
                Command("rotation")):  # fmt: skip

        def harm(*p, cmd=cmd):
            c0, as_, bs, bc = kernel.reaction_harmonics(
                cmd.senses, *p, AXES, FORCES, CONTACTS_INVERSE
            )
            return [*c0, *as_, *bs, *bc]

        _compare(harm, names, values)

    th = _sample("th", N)

    def load(m, M, r, l, h_o, a, g, th):
        S, C = [kernel.ns(th).sin(th)] * 3, [kernel.ns(th).cos(th)] * 3
        F = kernel.loads(S, C, [1e4, 2e4, 3e4], [1.0, 1.0, 0.0], m, M, r, l, h_o, a, g, AXES,
                         FORCES)  # fmt: skip
        return [*F, *kernel.reactions(*F, l, CONTACTS_INVERSE)]

    _compare(load, [*names, "th"], [*values, th])


def test_harmonics_reproduce_the_reactions_over_a_cycle():
    """N_k(theta) from the harmonics equals the statics at 50 angles and two speeds."""
    from vibro_design.statics import reactions

    d = paper_design().replace(a=0.12, h_o=0.006)
    for cmd in (Command("translation", 240), Command("rotation", reverse=True)):
        red = reduce(d, cmd)
        th = np.linspace(0, 2 * math.pi, 50)
        for w in (150.0, 260.0):
            N = reactions(d, th[:, None] * cmd.senses, w, np.abs(cmd.senses))
            for k in range(3):
                want = N[:, k]
                cs = red.as_[k] + red.bs[k] * w * w
                got = red.c0[k] + cs * np.sin(th) + red.bc[k] * w * w * np.cos(th)
                assert np.allclose(got, want, rtol=0, atol=1e-12 * d.W)


def test_kernel_limits_match_the_sympy_derivation():
    """Slip onset, lift-off and tipping of every support against the generated oracle
    (the tipping speed squared to 2e-12: 1e-12 in omega, the level the NLP's tipping speed
    was held to against sympy before the kernel)."""
    for _ in range(20):
        d = paper_design().replace(
            r=RNG.uniform(1e-3, 5e-3), M=RNG.uniform(0.01, 0.08), l=RNG.uniform(0.03, 0.07),
            h_o=RNG.uniform(3e-3, 9e-3), a=RNG.uniform(0, 1 / 6), mu=RNG.uniform(0.1, 1.0),
        )  # fmt: skip
        args = (d.r, d.m, d.M, d.l, d.h_o, d.a, d.mu, d.g)
        for mode in ("translation", "rotation"):
            red = reduce(d, mode)
            w_sl = kernel.omega_sl_min(abs(red.kA), red.nB, red.mu, red.W, red.mr)
            w_hop = kernel.omega_hop(red.W, red.nB, red.mr)
            assert w_sl == pytest.approx(getattr(gen, f"omega_sl_min_{mode}")(*args), rel=1e-13)
            assert w_hop == pytest.approx(getattr(gen, f"omega_hop_{mode}")(*args), rel=1e-13)
        for cmd in (Command("translation", 0), Command("translation", 120), Command("rotation")):
            red = reduce(d, cmd)
            w2 = kernel.tip_speed_squared(*(np.array(v) for v in (red.c0, red.as_, red.bs,
                                                                  red.bc)))  # fmt: skip
            want = np.array(gen.omega_tip_supports(*args, *cmd.senses), float) ** 2
            finite = np.isfinite(want)
            assert np.allclose(w2[finite], want[finite], rtol=2e-12)


def test_rotation_drive_comes_from_the_geometry():
    """kA = 9 a for rotation (three motors, each with the tip radius 2aH over the support
    radius 2H/3) and sqrt(3) for translation (two motors at 60 degrees to the axis)."""
    d = paper_design()
    assert reduce(d, "rotation").kA == pytest.approx(9 * d.a, rel=1e-15)
    assert reduce(d, "translation", 240).kA == pytest.approx(math.sqrt(3), rel=1e-15)
    assert reduce(d, "rotation", reverse=True).kA == pytest.approx(-9 * d.a, rel=1e-15)
