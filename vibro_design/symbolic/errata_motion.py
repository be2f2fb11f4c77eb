"""Errata builders, eqs. (14)-(22): rotation, the phase angle theta_1, the phase integrals,
the net step and rotation, and the inverse system.

One builder per equation (see :mod:`.errata_translation`).
"""

from __future__ import annotations

import sympy as sp

from . import derive as D
from .model import H, M, a, d2, g, m, mu, omega, r, th1, th2, th3, theta
from .verdict import Row, geom, simplifies_to_zero, sq


def eq14(P: dict) -> list[Row]:
    """(14) rotation: slip and lift-off: the row(s) of the errata table."""
    rows = []
    e14 = D.eq14()
    p14 = P["14"]["expr"]
    rho = sp.Symbol("rho", positive=True)
    L = D.L_SUPPORT
    generic = mu * L * g * (M + 3 * m) / (m * r * sp.sqrt(9 * rho**2 + 9 * mu**2 * L**2))
    rho_print = sp.solve(sp.Eq(generic, sp.expand(sq(p14["omega_sl"]))), rho)
    rows.append(
        Row(
            "14",
            "omega_sl",
            "lowest slip speed, squared: omega_sl_min^2, rotation",
            e14["omega_sl_min2"],
            sq(p14["omega_sl"]),
            e14["omega_sl_min2"] - sq(p14["omega_sl"]),
            "The motor tips sit at 2aH from the centre and push tangentially: torque 3 (2aH) m r"
            " omega^2 sin(theta) against the friction mu (2H/3) (W + 3 m r omega^2 cos theta) at"
            " the vertices (each support slides tangentially, whatever its load). Derived:"
            f" omega_sl_min^2 = {sp.sstr(e14['omega_sl_min2'])}; the print corresponds to a tip"
            f" radius {sp.sstr(rho_print[0]) if len(rho_print) == 1 else rho_print} (check),"
            f" {sp.sstr(sp.simplify(2 * a * H / rho_print[0])) if len(rho_print) == 1 else '?'}"
            " times too small: inconsistent with its own (21), whose drive arm"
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
            sq(p14["omega_tip"]),
            e14["omega_tip2"] - sq(p14["omega_tip"]),
            "Reproduced, but it is a lift-off, not a tipping: in pure rotation the three reactions"
            " are equal, N/3 each, so they reach zero together when 3 m r omega^2 = (M + 3m) g. It"
            " does not depend on a, H or h_o.",
            [("N_A = N_B = N_C in pure rotation", all(x == 0 for x in e14["reactions_equal"]))],
            P["14"]["latex"],
        )
    )
    return rows


def eq15(P: dict) -> list[Row]:
    """(15) the slip angle theta_1: the row(s) of the errata table."""
    rows = []
    e15 = D.eq15()
    res15 = sq(P["7"]["expr"]).subs(theta, e15["theta_1"]) - omega**2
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
    return rows


def eq16_19(P: dict) -> list[Row]:
    """(16)-(19) the phase integrals: the row(s) of the errata table."""
    rows = []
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
    return rows


def eq20(P: dict) -> list[Row]:
    """(20) the net displacement: the row(s) of the errata table."""
    rows = []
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
    return rows


def eq21(P: dict) -> list[Row]:
    """(21) the net rotation: the row(s) of the errata table."""
    rows = []
    e21 = D.eq21()
    p21 = geom(P["21"]["expr"])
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
    return rows


def eq22(P: dict) -> list[Row]:
    """(22) the inverse system: the row(s) of the errata table."""
    rows = []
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
