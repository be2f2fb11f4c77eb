"""The paper's equations (2)-(22) derived with sympy from :mod:`vibro_design.symbolic.model`.

Each ``eqN()`` function derives one equation from the geometry and the Newton-Euler
equations and returns a dict of sympy expressions (cached: the derivations run once per
process). Nothing is copied from the print; :mod:`vibro_design.symbolic.printed` holds the
transcriptions and :mod:`vibro_design.symbolic.errata` compares the two.
"""

from __future__ import annotations

from functools import cache

import sympy as sp

from .model import (
    COMMANDS,
    H,
    I,
    M,
    W,
    a,
    contact,
    drive,
    g,
    gyroscopic,
    h_o,
    m,
    mu,
    normal_total,
    omega,
    point_mass,
    r,
    reactions,
    th1,
    th2,
    th3,
    theta,
)

SIN, COS = sp.sin(theta), sp.cos(theta)
FORWARD = COMMANDS["translation 0"]
ROTATION = COMMANDS["rotation"]
#: distance of each support from the centre (the friction lever in rotation) [m]
L_SUPPORT = 2 * H / 3


def harmonic(expr):
    """Split expr = c0 + cs sin(theta) + cc cos(theta) into (c0, cs, cc) (checked exact)."""
    e = sp.expand(expr)
    cs = e.coeff(SIN)
    cc = e.coeff(COS)
    c0 = sp.expand(e - cs * SIN - cc * COS)
    if c0.has(theta) or cs.has(theta) or cc.has(theta):
        raise ValueError(f"not of the form c0 + cs sin + cc cos: {expr}")
    return c0, cs, cc


def extremum(cs, cc, kind="max"):
    """Angle where cs sin(theta) + cc cos(theta) is largest (or smallest), by calculus.

    The derivative cs cos - cc sin vanishes where tan(theta) = cs/cc, on two branches
    atan(cs/cc) and atan(cs/cc) + pi; the sign of the second derivative picks the branch
    (decided for a in (0, 1/3) when it depends on the offset ratio a).
    """
    T = sp.Symbol("T", real=True)
    f = cs * SIN + cc * COS
    (t,) = sp.solve(sp.expand(sp.diff(f, theta).subs(SIN, T * COS) / COS), T)
    z = sp.Symbol("z", positive=True)
    for branch in (sp.atan(t), sp.atan(t) + sp.pi):
        second = sp.simplify(sp.diff(f, theta, 2).subs(theta, branch))
        for expr in (second, sp.simplify(second.subs(a, z / (3 * (1 + z))))):
            sign = expr.is_negative if kind == "max" else expr.is_positive
            if sign is not None:
                break
        if sign:
            return sp.simplify(branch)
    raise ValueError("could not decide the branch")


# ----------------------------------------------------------------------------- eq. (3)
@cache
def eq3():
    """Actuation force and moment of a motor with axis angle phi (point mass on a circle)."""
    phi = sp.Symbol("phi_i", real=True)
    e = sp.Matrix([sp.cos(phi), sp.sin(phi), 0])
    f, n = point_mass(e, theta, omega)
    return {
        "f_x": sp.simplify(f[0]),
        "f_y": sp.simplify(f[1]),
        "f_z": sp.simplify(f[2]),
        "n_x": sp.simplify(n[0]),
        "n_y": sp.simplify(n[1]),
        "n_z": sp.simplify(n[2]),
        "phi": phi,
    }


# ----------------------------------------------------------------------------- eq. (4)
@cache
def eq2():
    """Section II's 1-DOF platform (Fig. 1): the mass m turns at omega in a vertical plane on a
    platform of mass M on two supports, constrained to y; eq. (1) gives its push on the
    platform, f_oy = m r omega^2 sin(theta), f_oz = -m g - m r omega^2 cos(theta). The
    vertical balance f_az + f_bz - M g + f_oz = 0 gives the normal load; with Coulomb
    friction the platform slides with (M + m) y'' = f_oy - sign(y') mu (f_az + f_bz) (the
    mass m rides along, as in (4)) and sticks while |f_oy| <= mu (f_az + f_bz)."""
    ydd = sp.Symbol("yddot", real=True)
    sv = sp.Symbol("sign_ydot", real=True)  # sign of y' while sliding: +1 or -1
    foy = m * r * omega**2 * sp.sin(theta)
    foz = -m * g - m * r * omega**2 * sp.cos(theta)
    normal = M * g - foz
    return {"lhs": (M + m) * ydd, "rhs": foy - sv * mu * normal, "normal": normal, "ydd": ydd,
            "sign": sv, "foy": foy}  # fmt: skip


def eq4():
    """Mass that accelerates: base M plus the three imbalance masses riding along.

    Eq. (3) is the push of each mass on a platform at rest; when the platform accelerates
    with x'', each mass needs m x'' more, so a rigid balance is (M + 3m) x'' = sum f.
    """
    xdd = sp.Symbol("xddot", real=True)
    F = sp.Symbol("F_sum", real=True)
    return {"lhs": (M + 3 * m) * xdd, "rhs": F, "xdd": xdd, "F": F}


# ----------------------------------------------------------------------------- eq. (5)
@cache
def eq5():
    """Gyroscopic term of eq. (5) for planar motion and a platform with the symmetric inertia
    of the equilateral base (products of inertia with z vanish)."""
    names = "I_xx I_yy I_zz I_xy I_xz I_yz psidot"
    Ixx, Iyy, Izz, Ixy, Ixz, Iyz, psid = sp.symbols(names, real=True)
    full = gyroscopic(Ixx, Iyy, Izz, Ixy, Ixz, Iyz, psid)
    sym = full.subs({Ixz: 0, Iyz: 0})
    return {"general": full, "symmetric": sym}


# ------------------------------------------------------------------------ eqs. (6)-(9)
@cache
def eq6():
    """Impending slip in pure translation along +x: the drive equals mu times the normal load."""
    fx, fy, tz = drive(FORWARD)
    N = normal_total(FORWARD)
    return {"drive": fx, "lateral": fy, "torque": tz, "normal": N, "slip": sp.expand(fx - mu * N)}


@cache
def eq7():
    """omega_sl(theta): the speed at which the drive reaches the friction limit."""
    w2 = sp.Symbol("w2", positive=True)
    (sol,) = sp.solve(eq6()["slip"].subs(omega**2, w2), w2)
    return {"omega_sl2": sp.factor(sol), "omega_sl": sp.sqrt(sp.factor(sol))}


@cache
def eq8():
    """Angle of the lowest omega_sl: the maximum of the drive per m r omega^2 minus mu times
    the normal-load modulation (the denominator of eq. 7)."""
    c0, cs, cc = harmonic(sp.expand(eq6()["slip"] / (m * r * omega**2)).subs(g, 0))
    th = extremum(cs, cc, "max")
    return {"theta_sl_min": th, "denominator": (cs * SIN + cc * COS)}


@cache
def eq9():
    """omega_sl_min = omega_sl(theta_sl_min)."""
    w2 = eq7()["omega_sl2"].subs(theta, eq8()["theta_sl_min"])
    w2 = sp.simplify(w2)
    return {"omega_sl_min2": w2, "omega_sl_min": sp.sqrt(w2)}


# ---------------------------------------------------------------------- eqs. (10)-(13)
def support_harmonics(senses, moments=True):
    """Per support: N_k = c0 + (bs + omega^2 as) sin + omega^2 ac cos -> (c0, as, ac, bs)."""
    act = tuple(abs(s) for s in senses)
    out = []
    for N in reactions(tuple(senses), act, moments):
        c0, cs, cc = harmonic(N)
        as_ = sp.expand(cs).coeff(omega, 2)
        bs = sp.expand(cs - as_ * omega**2)
        ac = sp.expand(cc).coeff(omega, 2)
        if sp.expand(cc - ac * omega**2) != 0 or bs.has(omega) or c0.has(omega):
            raise ValueError("reaction not affine in omega^2")
        out.append((c0, as_, ac, bs))
    return out


def tip_speed2(c0, as_, ac, bs):
    """Lowest omega^2 at which c0 + (bs + X as) sin + X ac cos reaches zero for some theta.

    min over theta = c0 - sqrt((bs + X as)^2 + (X ac)^2); zero where the quadratic
    (as^2 + ac^2) X^2 + 2 as bs X + bs^2 - c0^2 = 0; its positive root (|bs| < c0).
    """
    X = sp.Symbol("X", positive=True)
    A2 = as_**2 + ac**2
    root = (-as_ * bs + sp.sqrt(c0**2 * A2 - ac**2 * bs**2)) / A2
    check = sp.expand((A2 * X**2 + 2 * as_ * bs * X + bs**2 - c0**2).subs(X, root))
    return root, check


@cache
def eq10():
    """omega_tip(theta) of every support for the forward translation (+x).

    Without the motor moments n_i (the printed forms have no m g r term) and with them.
    The critical support is the one with the lowest minimum over theta: B (pivot edge AC).
    """
    res = {}
    for moments in (False, True):
        per = {}
        act = tuple(abs(s) for s in FORWARD)
        for k, N in zip("ABC", reactions(FORWARD, act, moments)):
            # N = N0 + omega^2 N2 (affine in omega^2): zero at omega^2 = -N0 / N2
            N2 = sp.expand(N).coeff(omega, 2)
            N0 = sp.expand(N - N2 * omega**2)
            per[k] = sp.factor(-N0 / N2)
        res["moments" if moments else "no_moments"] = per
    # the two lifting modes: B alone (edge AC) and A with C (vertex B: N_A = N_C by symmetry)
    NA, NB, NC = reactions(FORWARD, tuple(abs(s) for s in FORWARD), False)
    res["vertex_B_symmetric"] = sp.simplify(NA - NC)
    return {
        "omega_tip2": res["no_moments"]["B"],
        "omega_tip": sp.sqrt(res["no_moments"]["B"]),
        "per_support": res,
        "vertex_B_symmetric": res["vertex_B_symmetric"],
    }


@cache
def eq11():
    """Angle of the lowest omega_tip: where the omega^2 part of N_B is most negative."""
    harm = support_harmonics(FORWARD, moments=False)
    out = {}
    for k, (_c0, as_, ac, _bs) in zip("ABC", harm):
        out[k] = extremum(as_, ac, "min")
    return {"theta_tip_min": out["B"], "per_support": out}


@cache
def eq12():
    """omega_tip_min of the forward translation: support B (edge AC) and A, C (vertex B),
    without the motor moments (as printed) and with them (a quadratic in omega^2)."""
    res = {}
    for moments in (False, True):
        for k, h in zip("ABC", support_harmonics(FORWARD, moments)):
            root, _ = tip_speed2(*h)
            res[(moments, k)] = sp.simplify(root) if not moments else root
    wB = res[(False, "B")]
    # substituting the minimiser of eq. (11) into eq. (10) gives the same
    subst = sp.simplify(eq10()["omega_tip2"].subs(theta, eq11()["theta_tip_min"]))
    return {
        "omega_tip_min2": wB,
        "omega_tip_min": sp.sqrt(wB),
        "by_substitution2": subst,
        "vertex_B2": res[(False, "A")],  # A (and C) lifting: pivot about vertex B
        "with_moments2": res[(True, "B")],
        "per_support": res,
    }


@cache
def tip_general(moments: bool = True):
    """omega_tip^2 of each support A, B, C for any command: senses s_i, activities q_i.

    Returns the three closed forms in the symbols of :mod:`.model` (s_D.., q_D..); a support
    whose reaction does not vary over the cycle gives a zero denominator (never unloads).
    """
    from .model import qD, qE, qF, sD, sE, sF

    out = []
    for N in reactions((sD, sE, sF), (qD, qE, qF), moments):
        c0, cs, cc = harmonic(N)
        as_ = sp.expand(cs).coeff(omega, 2)
        bs = sp.expand(cs - as_ * omega**2)
        ac = sp.expand(cc).coeff(omega, 2)
        out.append(tip_speed2(c0, as_, ac, bs)[0])
    return tuple(out)


@cache
def eq13():
    """Design condition omega_sl_min <= omega_tip_min, as (omega_tip/omega_sl)^4 >= 1."""
    ratio4 = sp.simplify((eq12()["omega_tip_min2"] / eq9()["omega_sl_min2"]) ** 2)
    return {"ratio4": ratio4}


# ------------------------------------------------------------------------------ eq. (14)
@cache
def eq14():
    """Pure rotation: slip threshold (torque against friction at the vertices) and the speed
    at which the supports unload."""
    fx, fy, tz = drive(ROTATION)
    N = normal_total(ROTATION)
    # each support slides tangentially: friction mu N_k at lever L, whatever the N_k
    slip = sp.expand(tz - mu * L_SUPPORT * N)
    w2 = sp.Symbol("w2", positive=True)
    (sol,) = sp.solve(slip.subs(omega**2, w2), w2)
    c0, cs, cc = harmonic(sp.expand(slip / (m * r * omega**2)).subs(g, 0))
    th = extremum(cs, cc, "max")
    sl_min2 = sp.simplify(sol.subs(theta, th))
    Ns = reactions(ROTATION, (1, 1, 1), True)
    equal = [sp.simplify(Ns[0] - Ns[1]), sp.simplify(Ns[1] - Ns[2])]
    c0, as_, ac, bs = support_harmonics(ROTATION)[0]
    tip2, _ = tip_speed2(c0, as_, ac, bs)
    return {
        "drive": (fx, fy, tz),
        "omega_sl2": sp.factor(sol),
        "theta_sl_min": th,
        "omega_sl_min2": sl_min2,
        "omega_sl_min": sp.sqrt(sl_min2),
        "omega_tip2": sp.simplify(tip2),
        "omega_tip": sp.sqrt(sp.simplify(tip2)),
        "reactions_equal": equal,
        "lever": L_SUPPORT,
    }


# ---------------------------------------------------------------------- eqs. (15)-(21)
def reduced_forces(senses):
    """(drive along the axis, normal load) of a pure translation (x) or rotation (torque,
    friction lever included)."""
    fx, fy, tz = drive(senses)
    N = normal_total(senses)
    if senses == ROTATION:
        return tz, L_SUPPORT * N
    return fx, N


def phase(senses, s, t0, t, mass=None):
    """Slip in direction s from rest at t0: (mass omega s v(t), mass omega^2 s q(t)).

    mass q'' = drive - s mu N, theta = omega t, so mass omega dq'/dtheta = drive - s mu N.
    """
    u = sp.Symbol("u", real=True)
    Fd, N = reduced_forces(senses)
    force = s * (Fd - s * mu * N)  # s times the net force while slipping in direction s
    G = sp.integrate(force.subs(theta, u), (u, t0, t))
    v = sp.Symbol("v", real=True)
    X = sp.integrate(G.subs(t, v), (v, t0, t))
    return sp.expand(G), sp.expand(X)


@cache
def eq15():
    """theta_1: the angle at which the forward drive first reaches the friction limit."""
    c0, cs, cc = harmonic(eq6()["slip"])
    R = sp.sqrt(cs**2 + cc**2)
    # cs sin + cc cos = R sin(theta - alpha), alpha = atan2(-cc, cs); rising crossing
    alpha = sp.atan(sp.simplify(-cc / cs))
    t1 = alpha + sp.asin(sp.simplify(-c0 / R))
    return {"theta_1": t1, "alpha": alpha, "R": sp.simplify(R), "slip_at_theta1": eq6()["slip"]}


@cache
def eq16_19():
    """Velocity and displacement integrals of the forward and reverse phases."""
    Gf, Xf = phase(FORWARD, 1, th1, theta)
    Gr, Xr = phase(FORWARD, -1, th2, theta)
    return {"G_forward": Gf, "X_forward": Xf, "G_reverse": Gr, "X_reverse": Xr}


@cache
def eq20():
    """Net displacement per cycle, forward slip theta1 -> theta2 then reverse theta2 ->
    theta3, with the base mass M (mass_model 'paper')."""
    _, Xf = phase(FORWARD, 1, th1, th2)
    _, Xr = phase(FORWARD, -1, th2, th3)
    x_f = Xf / (M * omega**2)
    x_r = -Xr / (M * omega**2)  # s q = X with s = -1
    return {"x_forward": x_f, "x_reverse": x_r, "x_total": sp.expand(x_f + x_r)}


@cache
def eq21():
    """Net rotation per cycle with the yaw inertia I (mass_model 'paper')."""
    _, Xf = phase(ROTATION, 1, th1, th2)
    _, Xr = phase(ROTATION, -1, th2, th3)
    return {"psi_total": sp.expand((Xf - Xr) / (I * omega**2))}


@cache
def eq22():
    """The inverse system: (7) at theta1, v_forward(theta2) = 0, v_reverse(theta3) = 0, (20)."""
    x = sp.Symbol("x_total", real=True)
    Gf, _ = phase(FORWARD, 1, th1, th2)
    Gr, _ = phase(FORWARD, -1, th2, th3)
    f1 = eq6()["slip"].subs(theta, th1)
    return {"f": (sp.expand(f1), Gf, Gr, eq20()["x_total"] - x), "x": x}


ALL = {
    "2": eq2, "3": eq3, "4": eq4, "5": eq5, "6": eq6, "7": eq7, "8": eq8, "9": eq9, "10": eq10,
    "11": eq11, "12": eq12, "13": eq13, "14": eq14, "15": eq15, "16-19": eq16_19,
    "20": eq20, "21": eq21, "22": eq22,
}  # fmt: skip

__all__ = ["ALL", "W", "contact", "h_o", "a"]
