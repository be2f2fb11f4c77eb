"""The errata table: each printed equation against its derivation, verdicts computed.

A verdict is never typed: for every comparable equation a residual (derived minus printed,
after substituting the adopted geometry) is built from the expressions of
:mod:`.derive` and :mod:`.printed` and simplified; zero gives ``reproduced``, anything else
``differs``. ``undetermined`` is given only where the print leaves the form open (its note
says what was assumed); the checks attached to each row are computed the same way.
Speeds are compared squared (both sides are positive square roots where defined).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache

import sympy as sp

from . import derive as D
from .model import H, M, a, d2, g, h_o, m, mu, omega, r, th1, th2, th3, theta
from .printed import GEOMETRY, GEOMETRY_D2, printed

VERDICTS = ("reproduced", "differs", "undetermined")


def sample_point(e, seed: int = 0) -> dict:
    """Random values for the free symbols of e: positive symbols in (0.5, 2), a in (0, 1/3),
    real ones (angles) in (-3, 3)."""
    import random

    rng = random.Random(seed)
    pt = {}
    for x in sorted(e.free_symbols, key=str):
        if x == a:
            pt[x] = sp.Rational(rng.randint(1, 999), 3000)
        elif x.is_positive:
            pt[x] = sp.Rational(rng.randint(500, 2000), 1000)
        else:
            pt[x] = sp.Rational(rng.randint(-3000, 3000), 1000)
    return pt


def nonzero_at_a_point(e, tries: int = 3) -> bool:
    """True when e evaluates (30 digits) clearly away from 0 at a random point: a proof that
    e is not identically zero."""
    for seed in range(tries):
        v = sp.sympify(e).evalf(30, subs=sample_point(e, seed))
        if v.is_number and v.is_finite is not False and abs(complex(v)) > 1e-20:
            return True
    return False


def simplifies_to_zero(e) -> bool:
    """True when e simplifies to 0 (expand, trig expansion, then simplify).

    An expression that is clearly non-zero at a random point is not simplified at all (that
    is the slow path of sympy.simplify and it would not reach 0 anyway).
    """
    if isinstance(e, sp.MatrixBase | tuple | list):
        return all(simplifies_to_zero(x) for x in e)
    e = sp.sympify(e)
    if e == 0:
        return True
    for step in (sp.expand, lambda x: sp.expand(sp.expand_trig(x))):
        if step(e) == 0:
            return True
    if nonzero_at_a_point(e):
        return False
    return sp.simplify(e) == 0 or sp.simplify(sp.expand_trig(e)) == 0


def _tidy(e):
    """A readable form of a residual: 0 when it vanishes, else factored."""
    if simplifies_to_zero(e):
        return sp.Integer(0)
    e = sp.sympify(e)
    if sp.count_ops(e) > 150:
        return sp.factor(sp.together(e))
    return sp.simplify(e)


def _geom(e):
    """Printed form in the adopted geometry: d1 = sqrt(3) d2, d2 = a H."""
    return sp.sympify(e).subs(GEOMETRY).subs(GEOMETRY_D2)


@dataclass
class Row:
    """One line of the errata table."""

    equation: str
    part: str
    title: str
    derived: object
    printed: object
    residual: object | None  #: derived - printed; None when the print leaves it open
    note: str
    checks: list[tuple[str, bool]] = field(default_factory=list)
    printed_latex: str = ""
    assumption: str = ""
    ratio: bool = False  #: show the difference as printed/derived (a missing factor)

    @property
    def verdict(self) -> str:
        if self.residual is None:
            return "undetermined"
        return "reproduced" if simplifies_to_zero(self.residual) else "differs"

    @property
    def difference(self):
        """The simplified residual (0 when reproduced)."""
        if self.residual is None:
            return None
        if self.ratio and self.verdict == "differs":
            return sp.Eq(sp.Symbol("printed/derived"), sp.cancel(self.printed / self.derived))
        if isinstance(self.residual, sp.MatrixBase | tuple | list):
            return [_tidy(x) for x in self.residual]
        return _tidy(self.residual)

    def as_dict(self) -> dict:
        def s(x):
            if x is None:
                return None
            if isinstance(x, dict):
                return "; ".join(f"{k} = {sp.sstr(v)}" for k, v in x.items())
            return sp.sstr(x)

        def tex(x):
            if x is None:
                return None
            if isinstance(x, dict):
                return r",\ ".join(f"{k} = {sp.latex(v)}" for k, v in x.items())
            if isinstance(x, str):
                return x
            return sp.latex(x)

        diff = self.difference
        return {
            "equation": self.equation,
            "part": self.part,
            "title": self.title,
            "verdict": self.verdict,
            "derived": s(self.derived),
            "printed": s(self.printed),
            "difference": None
            if diff is None
            else s(diff if not isinstance(diff, list) else sp.Matrix(diff)),
            "note": self.note,
            "assumption": self.assumption,
            "checks": [{"check": c, "holds": bool(v)} for c, v in self.checks],
            "derived_latex": tex(self.derived),
            "printed_latex": self.printed_latex or tex(self.printed),
        }


def _sq(e):
    return sp.expand_power_base(sp.sympify(e) ** 2, force=True) if e is not None else None


# ------------------------------------------------------------------------------- rows
def _rows():
    P = printed()
    rows = []

    # (3) actuation forces and moments of a point mass on a circle
    e3 = D.eq3()
    keys = ("f_x", "f_y", "f_z", "n_x", "n_y")
    rows.append(
        Row(
            "3",
            "",
            "actuation forces and moments",
            {k: e3[k] for k in keys},
            P["3"]["expr"],
            tuple(e3[k] - P["3"]["expr"][k] for k in keys),
            "Derived from a point mass m at r (sin theta u_i - cos theta z) circling the axis"
            " e_i at constant omega: the push on the platform is m omega^2 rho - m g z, its moment"
            " about the axis rho x f. The axial component n_z vanishes.",
            [("n_z (the moment along the motor axis) is zero", e3["n_z"] == 0)],
            P["3"]["latex"],
        )
    )

    # (4) which mass accelerates
    e4 = D.eq4()
    rows.append(
        Row(
            "4",
            "",
            "translational Newton equation (mass)",
            sp.Eq(e4["lhs"], e4["rhs"]),
            sp.Eq(P["4"]["expr"]["lhs"], P["4"]["expr"]["rhs"]),
            None,
            "Eq. (3) is the push of the masses on a platform at rest; a rigid balance of base plus"
            " imbalance masses accelerates M + 3m. The print has M while the normal load of (7) is"
            " (M + 3m) g, so the masses are not part of M.",
            [
                (
                    "the two differ by 3 m x''",
                    simplifies_to_zero(e4["lhs"] - P["4"]["expr"]["lhs"] - 3 * m * e4["xdd"]),
                )
            ],
            P["4"]["latex"],
            assumption="mass_model option: 'paper' (M, as printed, default) or 'rigid' (M + 3m)",
        )
    )

    # (5) the gyroscopic term vanishes
    e5 = D.eq5()
    rows.append(
        Row(
            "5",
            "",
            "rotational Euler equation (planar)",
            e5["symmetric"],
            P["5"]["expr"],
            e5["symmetric"] - P["5"]["expr"],
            "For omega = (0, 0, psi') the term omega x I omega is (-I_yz, I_xz, 0) psi'^2: it"
            " vanishes when the products of inertia with z do, as for the symmetric base.",
            [("zero for a general inertia matrix", simplifies_to_zero(e5["general"]))],
            P["5"]["latex"],
        )
    )

    # (6) impending slip
    e6, e7 = D.eq6(), D.eq7()
    rows.append(
        Row(
            "6",
            "",
            "impending slip in translation",
            sp.Eq(e6["drive"], mu * e6["normal"]),
            "f_ax + f_bx + f_cx = mu (f_az + f_bz + f_cz)",
            None,
            "At rest the friction forces balance the drive, sum f_kx = -sqrt(3) m r omega^2"
            " sin(theta): the print equates magnitudes. Read so, the derived condition gives the"
            " printed (7) (check). The lateral force and the yaw torque of the +x command vanish.",
            [
                (
                    "solving it for omega^2 gives the printed (7) squared",
                    simplifies_to_zero(e7["omega_sl2"] - _sq(P["7"]["expr"])),
                ),
                ("no lateral force, no yaw torque", e6["lateral"] == 0 and e6["torque"] == 0),
            ],
            P["6"]["latex"],
            assumption="signs: friction magnitudes (the print gives none)",
        )
    )

    rows.append(
        Row(
            "7",
            "",
            "slip speed, squared: omega_sl(theta)^2",
            e7["omega_sl2"],
            _sq(P["7"]["expr"]),
            e7["omega_sl2"] - _sq(P["7"]["expr"]),
            "omega_sl^2 from drive = mu times the normal load (M + 3m) g + 2 m r omega^2"
            " cos theta.",
            [],
            P["7"]["latex"],
        )
    )

    e8 = D.eq8()
    th8p = P["8"]["expr"]
    den = e8["denominator"]
    rows.append(
        Row(
            "8",
            "",
            "angle of the lowest slip speed",
            e8["theta_sl_min"],
            th8p,
            e8["theta_sl_min"] - th8p,
            "Branch erratum: the print's atan(-sqrt(3)/(2 mu)) is in the fourth quadrant, where the"
            " drive sqrt(3) sin - 2 mu cos is most negative; the lowest omega_sl is on the other"
            " branch, pi - atan(sqrt(3)/(2 mu)) (second quadrant).",
            [
                (
                    "same tangent (the two are pi apart)",
                    simplifies_to_zero(sp.tan(e8["theta_sl_min"]) - sp.tan(th8p)),
                ),
                (
                    "the printed angle gives the most negative drive, -sqrt(3 + 4 mu^2)",
                    simplifies_to_zero(den.subs(theta, th8p) + sp.sqrt(3 + 4 * mu**2)),
                ),
                (
                    "the derived angle gives the largest drive, +sqrt(3 + 4 mu^2)",
                    simplifies_to_zero(
                        den.subs(theta, e8["theta_sl_min"]) - sp.sqrt(3 + 4 * mu**2)
                    ),
                ),
            ],
            P["8"]["latex"],
        )
    )

    e9 = D.eq9()
    rows.append(
        Row(
            "9",
            "",
            "lowest slip speed, squared: omega_sl_min^2, translation",
            e9["omega_sl_min2"],
            _sq(P["9"]["expr"]),
            e9["omega_sl_min2"] - _sq(P["9"]["expr"]),
            "Follows from (7) at the correct branch of (8); at the printed branch (7) has a"
            " negative radicand.",
            [
                (
                    "(7) at the printed (8) is negative (no real speed)",
                    sp.simplify(e7["omega_sl2"].subs(theta, th8p)).is_negative,
                )
            ],
            P["9"]["latex"],
        )
    )

    # (10)-(12) tipping
    e10, e11, e12 = D.eq10(), D.eq11(), D.eq12()
    p10 = _geom(_sq(P["10"]["expr"]))
    per = e10["per_support"]
    rows.append(
        Row(
            "10",
            "",
            "tipping speed, squared: omega_tip(theta)^2, translation +x",
            e10["omega_tip2"],
            p10,
            e10["omega_tip2"] - p10,
            "Derived from the reactions of the three supports (eqs. 4-5 without tilt) for the +x"
            " command, motor moments n_i left out as in the print. The critical support is B"
            " (pivot edge AC at x = H/3): weight arm H/3, motor arm H/3 + d2, as printed; but the"
            " drive sqrt(3) m r omega^2 sin(theta) at height h_o unloads B, so the h_o term has the"
            " opposite sign: the print is the derived form with theta -> -theta (the reverse"
            " command). The text's 'f_az and f_cz reduced to zero, moments about B' describes the"
            " vertex-B tipping (A and C lift together; arms 2H/3 and 2H/3 - d2), which is less"
            " critical (see (12)). The minimum over theta, (12), is the same for both signs.",
            [
                (
                    "derived with theta -> -theta equals the print",
                    simplifies_to_zero(e10["omega_tip2"].subs(theta, -theta) - p10),
                ),
                (
                    "N_A = N_C for the +x command (A and C lift together: vertex B)",
                    e10["vertex_B_symmetric"] == 0,
                ),
                (
                    "the vertex-B form (A, C lifting) is not the print",
                    not simplifies_to_zero(per["no_moments"]["A"] - p10),
                ),
                (
                    "with the motor moments n_i the form differs (an m g r sin term)",
                    not simplifies_to_zero(per["moments"]["B"] - e10["omega_tip2"]),
                ),
            ],
            P["10"]["latex"],
            assumption="motor moments n_i neglected (the print has no m g r term)",
        )
    )

    p11 = _geom(P["11"]["expr"])
    # where the printed (10) is lowest: the most negative denominator
    pden = 2 * sp.cos(theta) * (H + 3 * a * H) + 3 * sp.sqrt(3) * sp.sin(theta) * h_o
    cs, cc = pden.expand().coeff(sp.sin(theta)), pden.expand().coeff(sp.cos(theta))
    pmin = D.extremum(cs, cc, "min")
    rows.append(
        Row(
            "11",
            "",
            "angle of the lowest tipping speed",
            e11["theta_tip_min"],
            p11,
            e11["theta_tip_min"] - p11,
            "Branch erratum: the printed atan(...) is in the first quadrant, where the printed (10)"
            " has a positive denominator (no tipping at all); the printed (10) is lowest at pi +"
            " atan(...) (third quadrant), the derived one at pi - atan(...) (second quadrant: the"
            " drive forward, the masses up). The numeric core, with the n_i, finds 2.942 rad for"
            " the paper's design.",
            [
                (
                    "the printed (10) is lowest at pi + printed (11)",
                    simplifies_to_zero(pmin - (p11 + sp.pi))
                    or simplifies_to_zero(pmin - (p11 - sp.pi)),
                ),
                (
                    "the printed (10)'s denominator is positive at the printed (11)",
                    sp.simplify(pden.subs(theta, p11)).is_positive,
                ),
                (
                    "tan(derived) = -tan(printed)",
                    simplifies_to_zero(sp.tan(e11["theta_tip_min"]) + sp.tan(p11)),
                ),
            ],
            P["11"]["latex"],
        )
    )

    p12 = _sq(P["12"]["expr"])
    rows.append(
        Row(
            "12",
            "",
            "lowest tipping speed, squared: omega_tip_min^2, translation",
            e12["omega_tip_min2"],
            p12,
            e12["omega_tip_min2"] - p12,
            "Reproduced (support B lifts, pivot edge AC). The print carries a redundant factor"
            " (1+3a)^-1 (1+3a). The vertex-B mode (A and C lift) has omega^2 twice as large at"
            " a = 1/6 and is never lower. Including the motor moments n_i gives a quadratic in"
            " omega^2 (see vibro_design.symbolic.codegen: omega_tip_supports).",
            [
                (
                    "substituting the derived (11) into the derived (10) gives it",
                    simplifies_to_zero(e12["by_substitution2"] - e12["omega_tip_min2"]),
                ),
                (
                    "vertex-B mode (A, C lift) is higher for a in [0, 1/3]",
                    _vertex_higher(e12["vertex_B2"], e12["omega_tip_min2"]),
                ),
                (
                    "with the motor moments n_i the closed form differs",
                    not simplifies_to_zero(e12["with_moments2"] - e12["omega_tip_min2"]),
                ),
            ],
            P["12"]["latex"],
            assumption="motor moments n_i neglected, as printed",
        )
    )

    e13 = D.eq13()
    lhs, rhs = P["13"]["expr"]["lhs"], P["13"]["expr"]["rhs"]
    rows.append(
        Row(
            "13",
            "",
            "design condition omega_sl_min <= omega_tip_min",
            sp.Ge(e13["ratio4"], 1),
            sp.Ge(lhs, rhs),
            e13["ratio4"] - lhs / rhs,
            "Compared in the normal form 'lhs/rhs >= 1': (omega_tip_min/omega_sl_min)^4 from (9)"
            " and (12) equals the print's lhs/rhs.",
            [],
            P["13"]["latex"],
        )
    )

    e14 = D.eq14()
    p14 = P["14"]["expr"]
    rho = sp.Symbol("rho", positive=True)
    L = D.L_SUPPORT
    generic = mu * L * g * (M + 3 * m) / (m * r * sp.sqrt(9 * rho**2 + 9 * mu**2 * L**2))
    rho_print = sp.solve(sp.Eq(generic, sp.expand(_sq(p14["omega_sl"]))), rho)
    rows.append(
        Row(
            "14",
            "omega_sl",
            "lowest slip speed, squared: omega_sl_min^2, rotation",
            e14["omega_sl_min2"],
            _sq(p14["omega_sl"]),
            e14["omega_sl_min2"] - _sq(p14["omega_sl"]),
            "The motor tips sit at 2aH from the centre and push tangentially: torque 3 (2aH) m r"
            " omega^2 sin(theta) against the friction mu (2H/3) (W + 3 m r omega^2 cos theta) at"
            " the vertices (each support slides tangentially, whatever its load). Derived:"
            " 2 g (3 + M/m) / (3 r (4 + 36 a^2 mu^-2)^(1/2)); the print has a^2 for 36 a^2, i.e. a"
            " tip radius aH/3 (check), inconsistent with its own (21), whose drive arm"
            " (sqrt(3) d1 + 3 d2)/3 = 2 d2 = 2aH is the derived one.",
            [
                ("the print corresponds to a tip radius rho = aH/3", rho_print == [a * H / 3]),
                (
                    "the derived torque is 6 a H m r omega^2 sin(theta)",
                    simplifies_to_zero(
                        e14["drive"][2] - 6 * a * H * m * r * omega**2 * sp.sin(theta)
                    ),
                ),
            ],
            P["14"]["latex"],
        )
    )
    rows.append(
        Row(
            "14",
            "omega_tip",
            "speed at which the supports unload, squared, rotation",
            e14["omega_tip2"],
            _sq(p14["omega_tip"]),
            e14["omega_tip2"] - _sq(p14["omega_tip"]),
            "Reproduced, but it is a lift-off, not a tipping: in pure rotation the three reactions"
            " are equal, N/3 each, so they reach zero together when 3 m r omega^2 = (M + 3m) g. It"
            " does not depend on a, H or h_o.",
            [("N_A = N_B = N_C in pure rotation", all(x == 0 for x in e14["reactions_equal"]))],
            P["14"]["latex"],
        )
    )

    # (15) theta_1
    e15 = D.eq15()
    res15 = _sq(P["7"]["expr"]).subs(theta, e15["theta_1"]) - omega**2
    rows.append(
        Row(
            "15",
            "",
            "slip angle theta_1 = f^-1(omega)",
            e15["theta_1"],
            "theta_1 solves omega_sl(theta_1) = omega (eq. 7)",
            res15,
            "The printed (7) at the derived explicit theta_1 = atan(2 mu/sqrt(3)) + asin(mu (M+3m)"
            " g / (m r omega^2 sqrt(3 + 4 mu^2))) gives omega (residual shown). Of the two roots"
            " per cycle this is the rising one, where the forward slip starts.",
            [],
            P["15"]["latex"],
        )
    )

    # (16)-(19) phase integrals
    e16 = D.eq16_19()
    tp = sp.Symbol("theta'", real=True)
    u = sp.Symbol("u", real=True)
    Fd, N = D.reduced_forces(D.FORWARD)
    Ff = Fd - mu * N  # forward phase force
    Fr = Fd + mu * N  # reverse phase force (friction forward)
    Gf, Xf = e16["G_forward"], e16["X_forward"]
    Gr, Xr = e16["G_reverse"], e16["X_reverse"]
    for eq, name, F_, t0, G_, X_ in (
        ("16", "forward", Ff, th1, Gf, Xf),
        ("18", "reverse", Fr, th2, -Gr, -Xr),
    ):
        integral = sp.integrate(F_.subs(theta, u) / M, (u, t0, tp))  # x'' = F/M, as printed
        pr = integral / (M * omega)
        der = (G_ / (M * omega)).subs(theta, tp)
        rows.append(
            Row(
                eq,
                "",
                f"velocity of the {name} phase",
                der,
                pr,
                der - pr,
                "Dimensionally inconsistent as printed: (1/(M omega)) times the integral of the"
                " acceleration is not a velocity. With the integrand read as the force M x'', it"
                " is the derived v (check); the cycle model uses that.",
                [
                    (
                        "with the integrand M x'' it is the derived form",
                        simplifies_to_zero(der - M * pr),
                    )
                ],
                P["16-19"]["latex"],
                ratio=True,
            )
        )
        v = sp.Symbol("v", real=True)
        vel = der.subs(tp, v)
        t_end = th2 if name == "forward" else th3
        prx = sp.integrate(vel, (v, t0, t_end)) / (M * omega**2)
        derx = (X_ / (M * omega**2)).subs(theta, t_end)
        rows.append(
            Row(
                str(int(eq) + 1),
                "",
                f"displacement of the {name} phase",
                derx,
                prx,
                derx - prx,
                "Dimensionally inconsistent as printed: (1/(M omega^2)) times the integral of the"
                " velocity over theta is not a length. With the integrand read as M omega v (the"
                " momentum integral G of vibro_design.cycle) it is the derived x (check).",
                [
                    (
                        "with the integrand M omega v it is the derived form",
                        simplifies_to_zero(derx - M * omega * prx),
                    )
                ],
                P["16-19"]["latex"],
                ratio=True,
            )
        )
    rows.sort(key=lambda r_: _order(r_.equation))

    e20 = D.eq20()
    rows.append(
        Row(
            "20",
            "",
            "net displacement per cycle",
            e20["x_total"],
            P["20"]["expr"],
            e20["x_total"] - P["20"]["expr"],
            "Forward slip theta1 -> theta2 with friction backwards, then reverse slip theta2 ->"
            " theta3 from rest with friction forwards, base mass M (mass_model 'paper').",
            [],
            P["20"]["latex"],
        )
    )

    e21 = D.eq21()
    p21 = _geom(P["21"]["expr"])
    rows.append(
        Row(
            "21",
            "",
            "net rotation per cycle",
            e21["psi_total"],
            p21,
            e21["psi_total"] - p21,
            "Torque 6 d2 m r omega^2 sin(theta) with d1 = sqrt(3) d2, d2 = aH (drive arm"
            " (sqrt(3) d1 + 3 d2)/3 = 2 d2 per motor), friction at the vertices at lever 2H/3,"
            " yaw inertia I (mass_model 'paper').",
            [
                (
                    "the print is not general in d1, d2 (holds with d1 = sqrt(3) d2)",
                    not simplifies_to_zero(e21["psi_total"] - P["21"]["expr"].subs(d2, a * H)),
                )
            ],
            P["21"]["latex"],
            assumption="adopted geometry d1 = sqrt(3) d2",
        )
    )

    e22 = D.eq22()
    f = e22["f"]
    want = [set(v) for v in P["22"]["expr"].values()]
    got = [f_.free_symbols & {th1, th2, th3, omega} for f_ in f]
    rows.append(
        Row(
            "22",
            "",
            "inverse system for open-loop control",
            sp.Matrix(f),
            "f1(theta1, omega), f2(theta1, theta2, omega), f3(theta2, theta3, omega),"
            " f4(theta1, theta2, theta3, omega)",
            None,
            "The print gives only the arguments. Derived: f1 = (6) at theta1, f2 = M omega"
            " v_forward(theta2), f3 = M omega v_reverse(theta3), f4 = (20) - x_total. It holds only"
            " in the forward-reverse pattern: below the net-motion onset the forward slip stops"
            " before the reverse window opens and the step is zero (vibro_design.cycle).",
            [("the derived f_i have the printed arguments", got == want)],
            P["22"]["latex"],
            assumption="the forward-reverse pattern of Fig. 5",
        )
    )
    return rows


def _vertex_higher(wv, wb) -> bool:
    """omega^2 of the vertex-B mode above that of the edge-AC mode for a in [0, 1/3]."""
    ratio = sp.simplify((wv / wb) ** 2)  # = 4 (27 h^2 + 4 H^2 (1+3a)^2) / (27 h^2 + 4 H^2 (2-3a)^2)
    num, den = sp.fraction(sp.together(ratio))
    gap = sp.expand(num - den)
    z = sp.Symbol("z", positive=True)
    # a = z/(3(1+z)) maps z > 0 onto a in (0, 1/3); the endpoints are checked too
    inside = sp.factor(sp.together(gap.subs(a, z / (3 * (1 + z)))))
    ends = [gap.subs(a, 0), gap.subs(a, sp.Rational(1, 3))]
    return bool(inside.is_positive) and all(sp.simplify(e).is_positive for e in ends)


def _order(eq: str) -> float:
    return float(eq.split("-")[0])


@cache
def table() -> tuple[Row, ...]:
    """All rows, in equation order (cached)."""
    rows = _rows()
    rows.sort(key=lambda r_: _order(r_.equation))
    return tuple(rows)


def rows_for(equation: str) -> list[Row]:
    """Rows of one equation id ('10', '14', '16', ...)."""
    return [r_ for r_ in table() if r_.equation == equation]


__all__ = ["Row", "VERDICTS", "table", "rows_for", "simplifies_to_zero"]
