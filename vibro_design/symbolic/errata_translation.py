"""Errata builders, eqs. (2)-(13): Section II's 1-DOF motion; the actuation, slip and tipping
of a translation.

One builder per equation: each returns its row(s) of the errata table, with the derived and
printed forms, the residual whose simplification gives the verdict, the computed checks and a
note whose numbers and formulas are interpolated from the expressions and the numeric core.
"""

from __future__ import annotations

import sympy as sp

from . import derive as D
from .model import H, M, a, g, h_o, m, mu, omega, r, theta
from .verdict import Row, geom, simplifies_to_zero, sq


def eq3(P: dict) -> list[Row]:
    """(3) actuation forces and moments: the row(s) of the errata table."""
    rows = []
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
    return rows


def eq2(P: dict) -> list[Row]:
    """(2) Section II's 1-DOF motion: the row(s) of the errata table."""
    e2 = D.eq2()
    p2 = P["2"]["expr"]
    fa, fb = p2["normal_symbols"]
    printed_rhs = p2["rhs"].subs(fa + fb, p2["normal"]).subs(fa, p2["normal"] - fb)
    derived = sp.Eq(e2["lhs"], e2["rhs"])
    return [
        Row(
            "2",
            "",
            "1-DOF motion of Section II (platform on two supports, along y)",
            derived,
            sp.Eq(p2["lhs"], p2["rhs"]),
            None,
            "The print's friction -mu (f_az + f_bz) has no sign of the velocity and no stick:"
            " it holds only while the platform slides forward (y' > 0). A reverse slip has"
            " +mu (f_az + f_bz), and at rest the platform sticks while |f_oy| <= mu (f_az +"
            " f_bz) (vibro_design.simulate.onedof has both). Its M accelerates while the"
            " vertical balance loads the supports with (M + m) g: the mass question of (4).",
            [
                (
                    "the right-hand side is the print's while sliding forward (y' > 0)",
                    simplifies_to_zero(e2["rhs"].subs(e2["sign"], 1) - printed_rhs),
                ),
                (
                    "not the print while sliding backward (the friction's sign)",
                    not simplifies_to_zero(e2["rhs"].subs(e2["sign"], -1) - printed_rhs),
                ),
                (
                    "the masses differ by m y'' (as in (4))",
                    simplifies_to_zero(e2["lhs"] - p2["lhs"] - m * e2["ydd"]),
                ),
                (
                    "the normal load is (M + m) g + m r omega^2 cos(theta), the print's too",
                    simplifies_to_zero(
                        e2["normal"] - ((M + m) * g + m * r * omega**2 * sp.cos(theta))
                    )
                    and simplifies_to_zero(e2["normal"] - p2["normal"]),
                ),
            ],
            P["2"]["latex"],
            assumption="signs: sliding forward (the print gives none); mass: M, as printed",
        )
    ]


def eq4(P: dict) -> list[Row]:
    """(4) which mass accelerates: the row(s) of the errata table."""
    rows = []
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
    return rows


def eq5(P: dict) -> list[Row]:
    """(5) the gyroscopic term: the row(s) of the errata table."""
    rows = []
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
    return rows


def eq6(P: dict) -> list[Row]:
    """(6) impending slip: the row(s) of the errata table."""
    rows = []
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
                    simplifies_to_zero(e7["omega_sl2"] - sq(P["7"]["expr"])),
                ),
                ("no lateral force, no yaw torque", e6["lateral"] == 0 and e6["torque"] == 0),
            ],
            P["6"]["latex"],
            assumption="signs: friction magnitudes (the print gives none)",
        )
    )
    return rows


def eq7(P: dict) -> list[Row]:
    """(7) the slip speed: the row(s) of the errata table."""
    rows = []
    e7 = D.eq7()
    rows.append(
        Row(
            "7",
            "",
            "slip speed, squared: omega_sl(theta)^2",
            e7["omega_sl2"],
            sq(P["7"]["expr"]),
            e7["omega_sl2"] - sq(P["7"]["expr"]),
            "omega_sl^2 from drive = mu times the normal load (M + 3m) g + 2 m r omega^2"
            " cos theta.",
            [],
            P["7"]["latex"],
        )
    )
    return rows


def eq8(P: dict) -> list[Row]:
    """(8) the angle of the lowest slip speed: the row(s) of the errata table."""
    rows = []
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
            f"Branch erratum: the print's {sp.sstr(th8p)} is in the fourth quadrant, where the"
            " drive sqrt(3) sin - 2 mu cos is most negative; the lowest omega_sl is on the other"
            f" branch, {sp.sstr(e8['theta_sl_min'])} (second quadrant).",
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
    return rows


def eq9(P: dict) -> list[Row]:
    """(9) the lowest slip speed: the row(s) of the errata table."""
    rows = []
    e7 = D.eq7()
    th8p = P["8"]["expr"]
    e9 = D.eq9()
    rows.append(
        Row(
            "9",
            "",
            "lowest slip speed, squared: omega_sl_min^2, translation",
            e9["omega_sl_min2"],
            sq(P["9"]["expr"]),
            e9["omega_sl_min2"] - sq(P["9"]["expr"]),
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
    return rows


def eq10(P: dict) -> list[Row]:
    """(10) the tipping speed: the row(s) of the errata table."""
    rows = []
    e10 = D.eq10()
    p10 = geom(sq(P["10"]["expr"]))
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
            " command). Which sense pair the paper calls +x it does not say, but (7) fixes theta:"
            " (7) as printed is the +x command's (the drive along the motion for sin(theta) > 0)"
            " and not the reverse command's, so (7) and (10) as printed cannot both hold for one"
            " command, whichever pair is called +x."
            " The text's 'f_az and f_cz reduced to zero, moments about B' describes the"
            " vertex-B tipping (A and C lift together; arms 2H/3 and 2H/3 - d2), which is less"
            " critical (see (12)). The minimum over theta, (12), is the same for both signs.",
            [
                (
                    "derived with theta -> -theta equals the print",
                    simplifies_to_zero(e10["omega_tip2"].subs(theta, -theta) - p10),
                ),
                (
                    "(7) as printed is the derived (7) of the same command, not of the reverse one",
                    simplifies_to_zero(D.eq7()["omega_sl2"] - sq(P["7"]["expr"]))
                    and not simplifies_to_zero(
                        D.eq7()["omega_sl2"].subs(theta, -theta) - sq(P["7"]["expr"])
                    ),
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
    return rows


def eq11(P: dict) -> list[Row]:
    """(11) the angle of the lowest tipping speed: the row(s) of the errata table."""
    rows = []
    e11 = D.eq11()
    p11 = geom(P["11"]["expr"])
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
            " drive forward, the masses up). The numeric core, with the n_i, finds"
            f" {_paper_tip_angle():.4g} rad for the paper's design.",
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
    return rows


def eq12(P: dict) -> list[Row]:
    """(12) the lowest tipping speed: the row(s) of the errata table."""
    rows = []
    e12 = D.eq12()
    p12 = sq(P["12"]["expr"])
    rows.append(
        Row(
            "12",
            "",
            "lowest tipping speed, squared: omega_tip_min^2, translation",
            e12["omega_tip_min2"],
            p12,
            e12["omega_tip_min2"] - p12,
            "Reproduced (support B lifts, pivot edge AC). The print carries a redundant factor"
            " (1+3a)^-1 (1+3a). The vertex-B mode (A and C lift) has omega^2"
            f" {_vertex_ratio(e12, sp.Rational(1, 6))} times as large at a = 1/6 and is never"
            " lower. Including the motor moments n_i gives a quadratic in"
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
    return rows


def eq13(P: dict) -> list[Row]:
    """(13) the design condition: the row(s) of the errata table."""
    rows = []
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
            " and (12) equals the print's lhs/rhs. (13) ensures slip before tipping, as the text"
            " says, not motion before tipping: the net step starts only at omega_onset, above"
            " omega_sl_min, which (13) does not compare with the tipping speed (claim C15 gives"
            " the offset ratio a up to which a design with the given r, m, M, h_o, mu moves"
            " before it tips, and the one up to which (13) holds).",
            [],
            P["13"]["latex"],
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


def _paper_tip_angle() -> float:
    """The mass angle [rad] at which the paper's design tips, from the numeric core (with the
    motor moments n_i)."""
    from ..design import paper_design
    from ..limits import omega_tip

    return float(omega_tip(paper_design()).theta)


def _vertex_ratio(e12: dict, a_value):
    """omega^2 of the vertex-B mode over that of the edge-AC mode at a = a_value."""
    return sp.nsimplify(sp.simplify((e12["vertex_B2"] / e12["omega_tip_min2"]).subs(a, a_value)))
