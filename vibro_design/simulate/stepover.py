"""Step-overs of the general slip: its start from rest and a reversal, with the friction
direction frozen (exact where the sliding twist keeps its direction), CVODES restarted past.

At both places every contact velocity passes through (or starts from) zero while the drive
exceeds friction, so the regularised friction direction c / sqrt(|c|^2 + V_REG^2) turns
over ~V_REG / accel ~ 1e-12 s and BDF shrinks its steps to that scale and ramps back up
(~60-90 of the ~350 CVODES steps of a steady translation cycle each). Where the body's
twist keeps one direction u through the interval (a pure translation, by symmetry) the
friction of every support is -mu N_k times a fixed unit vector on each side of the zero, and
the motion is a quadrature of the accelerations a(t) evaluated with that direction: the
kernel's right-hand side (in CasADi) at a probe state of twist u (|c_k| ~ 1 m/s, so its
regularisation is 1e-22 relative) at the Gauss-Legendre nodes of the interval.

Error bound. Six Gauss-Legendre nodes integrate polynomials of degree 11 exactly; a(t) is
a sum of the motor angles' first harmonics, so for an interval h with omega h <= 0.1 the
quadrature's relative error is below (omega h)^12 / 12! < 1e-20. The crossing of a reversal
and the dense output inside a span use the interpolant through the six nodes and the far
end (degree 6): its error is below (omega h)^7 / 7! < 2e-11 relative to the acceleration's
amplitude, ~1e-16 m/s over such a span. The frozen direction is
checked, not assumed: the step is declined (None; the caller goes on with plain CVODES)
unless the frozen direction holds to a velocity error E_V = 1e-14 m/s: the largest node
acceleration across u, relative to the mean along it, bounds the angle the motion turns
by, and the friction per mass times that angle times h is at most E_V (CVODES's velocity
tolerance is 1e-12 m/s; it also admits the ~1e-14 rad/s yaw-rate noise CVODES leaves in a
translation); the twist at the far end has a positive component along the frozen direction
on that side (its angle to it is already bounded by E_V) with every contact faster than
SPEED_MIN_FACTOR V_REG = 1e-8 m/s (where CVODES restarts, the regularisation is inactive;
past a reversal the step lasts long enough for that, twice the time the acceleration at the
crossing needs); at a start, the speed along the slip twist is positive at every node (a
start found early would dip below rest); and, for a reversal, the twist at the crossing is
below V_REG / 100 (all three supports at rest together; a twist passing *beside* zero turns there
instead, which the regularised CVODES integration must resolve). The sharp friction
differs from the regularised one it replaces only where |c| < ~V_REG: at a crossing by ~
mu g V_REG / |a| in velocity (the regularised body lingers near zero with less friction;
8e-12 m/s in a steady translation of the paper preset against a tight integration of the
regularised equations, 6e-14 m of position per cycle); at a start from rest the
regularised model slides with less than full friction: its friction deficit mu g V_REG^2 /
(2 c^2) drives c^3 ~ 1.5 mu g V_REG^2 t until the sharp speed j t^2 / 2 (j the excess
drive's rate) overtakes it at t* ~ (2 / j)^(3/5) (1.5 mu g V_REG^2)^(1/5), an excess speed
~ (1.5 mu g V_REG^2 t*)^(1/3) ~ 1e-9 m/s for the paper preset (1.6e-6 s, j ~ 700 m/s^3).
The sharp step-over is the Coulomb limit without it: the general path's mean steady step
against the cycle model goes from +8.4e-7 (plain CVODES) to -3.4e-8 (``benchmarks/simulate.py``,
a 4 s run at 2300 rpm).
"""

from __future__ import annotations

import numpy as np

E_V = 1e-14  # [m/s] bound of the velocity error of the frozen friction direction
SPEED_MIN_FACTOR = 1e3  # every contact faster than this many V_REG where CVODES restarts
CROSS_FACTOR = 1e-2  # a reversal's twist at the crossing below this many V_REG
_S, _W = np.polynomial.legendre.leggauss(6)
NODES = np.r_[0.5 * (_S + 1.0), 1.0]  # Gauss-Legendre nodes on [0, 1] and the far end
WEIGHTS = 0.5 * _W
# the interpolating polynomial through the nodes: its monomial coefficients in s from the
# node values (degree 6 on [0, 1]: a condition number ~1e4, far from any rounding concern
# at these sizes)
_MONO = np.linalg.inv(np.vander(NODES, NODES.size, increasing=True))
_J = np.arange(NODES.size)


def _rows(s: float):
    """Rows (3, len(NODES)) giving, from the node values, the interpolant at s, its
    integral from 0 to s and its double integral (per unit span)."""
    p = s ** (_J + 0.0)
    return (
        p @ _MONO,
        (p * s / (_J + 1.0)) @ _MONO,
        (p * s * s / ((_J + 1.0) * (_J + 2.0))) @ _MONO,
    )


def node_function(model, v_reg: float):
    """The accelerations at the nodes with a frozen friction direction, as one CasADi
    Function: (p (12): t_a, h, the motor parameters as :meth:`.slipode.CvodesSlip.params`;
    y_a (6); u (3), a twist) -> acc (3, len(NODES)) [SI], sum N (1, len(NODES)) [N]: the
    kernel's formulas (:meth:`PlatformModel.drive_terms`, :meth:`~PlatformModel.slip_rates`)
    at t_a + NODES h, psi advanced at its rate, the friction of twist u (scaled to 1 m/s,
    its regularisation 1e-22 relative)."""
    import casadi as ca

    from ..kernel import ns
    from .motor import ideal_angles

    p, y, u = ca.SX.sym("p", 12), ca.SX.sym("y", 6), ca.SX.sym("u", 3)
    ops = ns(p)
    n = ops.sqrt(u[0] * u[0] + u[1] * u[1] + (model.L * u[2]) ** 2)
    acc, nsum = [], []
    for s in NODES.tolist():
        th, om = ideal_angles(p[0] + s * p[1] - p[11], p[2:5], p[5:8], p[8:11])
        sn, cs = ops.sin(th), ops.cos(th)
        Fx, Fy, Mz, N = model.drive_terms(
            [sn[i] for i in range(3)], [cs[i] for i in range(3)], [om[i] for i in range(3)]
        )
        yy = [y[0], y[1], y[2] + y[5] * s * p[1], u[0] / n, u[1] / n, u[2] / n]
        r = model.slip_rates(yy, Fx, Fy, Mz, N, ops, v_reg)
        acc.append(ca.vertcat(r[3], r[4], r[5]))
        nsum.append(ops.fmax(N[0], 0.0) + ops.fmax(N[1], 0.0) + ops.fmax(N[2], 0.0))
    return ca.Function("vd_nodes", [p, y, u], [ca.horzcat(*acc), ca.horzcat(*nsum)])


class StepOver:
    """Frozen-direction steps for one :class:`.slipode.CvodesSlip` (its compiled rates)."""

    def __init__(self, solver, v_reg: float):
        from .buffered import Buffered

        self.S, self.v_reg = solver, v_reg
        self._nodes = Buffered(node_function(solver.P, v_reg))
        self.w = np.array([1.0, 1.0, solver.P.L])  # the twist (vx, vy, omega L) in m/s
        self.taken = self.declined = 0
        # the spans of the last step taken, for dense output: (t_o, H, y_o, acc, t_lo, t_hi),
        # the state at t in [t_lo, t_hi] is :func:`span_state` at s = (t - t_o) / H
        self.spans: list = []

    def _acc(self, kin, t_a: float, y_a: np.ndarray, u: np.ndarray, h: float):
        """Accelerations (len(NODES), 3) at t_a + NODES h with the friction of twist u (psi
        advanced at its rate), and the largest friction per mass there [m/s^2]
        (:func:`node_function`, one buffered call)."""
        P = self.S.P
        acc, nsum = self._nodes(self.S.params(kin, t_a, h), y_a, u)
        return acc.reshape(NODES.size, 3), P.mu * float(nsum.max()) / P.mass

    def _advance(self, y_a: np.ndarray, acc: np.ndarray, h: float) -> np.ndarray:
        """The state after h by the quadrature of the node accelerations."""
        g = acc[:-1]
        y = np.empty(6)
        y[3:] = y_a[3:] + h * (WEIGHTS @ g)
        y[:3] = y_a[:3] + h * y_a[3:] + h * h * ((WEIGHTS * (1.0 - NODES[:-1])) @ g)
        return y

    def _unit(self, v: np.ndarray) -> np.ndarray:
        """v (a twist (vx, vy, omega) [m/s, m/s, rad/s]) scaled to |(vx, vy, omega L)| = 1."""
        n = float(np.linalg.norm(v * self.w))
        return v / n if n > 0.0 else v

    def _leaves(self, y: np.ndarray, u: np.ndarray) -> bool:
        """The twist of y has a positive component along +u, and every contact is faster than
        SPEED_MIN_FACTOR V_REG."""
        if float((y[3:] * self.w) @ (self._unit(u) * self.w)) <= 0.0:
            return False
        return bool(self.S.P.contact_speeds(y[None])[0].min() >= SPEED_MIN_FACTOR * self.v_reg)

    def _frozen(self, kin, t_a, y_a, u, h):
        """Node accelerations over (t_a, t_a + h) with the friction of twist u, or None
        unless the frozen direction holds to E_V: the friction per mass times the largest
        node acceleration across u relative to the mean along it (the angle the motion
        turns by, at most) times h bounds the velocity error, and is at most E_V."""
        acc, fric = self._acc(kin, t_a, y_a, u, h)
        uh = self._unit(u) * self.w
        aw = acc[:-1] * self.w
        along = aw @ uh
        perp = float(np.linalg.norm(aw - np.outer(along, uh), axis=1).max())
        mean = abs(float(WEIGHTS @ along))
        if not mean > 0.0 or fric * perp / mean * h > E_V:
            return None
        return acc

    def start(self, kin, t0: float, y0: np.ndarray, h: float):
        """From a start at rest (the twist of y0 ~ V_START along the slip twist) to t0 + h:
        (t, y), or None (declined)."""
        u = np.asarray(y0[3:], float)  # the slip twist
        if not np.any(u):
            return self._no()
        acc = self._frozen(kin, t0, y0, u, h)
        if acc is None:
            return self._no()
        # the speed along u stays positive at every node (a start found early would dip
        # below rest, where the body sticks, and could still leave by the far end)
        uh = self._unit(u) * self.w
        g = float((y0[3:] * self.w) @ uh)
        au = (acc * self.w) @ uh
        if not all(g + h * float(_rows(s)[1] @ au) > 0.0 for s in NODES.tolist()):
            return self._no()
        y = self._advance(y0, acc, h)
        if not self._leaves(y, u):
            return self._no()
        self.taken += 1
        self.spans = [(t0, h, np.array(y0, float), acc, t0, t0 + h)]
        return t0 + h, y

    def reversal(self, kin, t_a: float, y_a: np.ndarray, h_after: float, h_max: float, h_cap=None):
        """Across the zero of the twist ahead of (t_a, y_a) (within h_max; omega h_max
        <= 0.1), to at least h_after past it: ((t_c, y_c), (t_b, y_b)) at the crossing and
        past it, or None (declined).

        The step past the crossing lasts h_after, or longer where every contact needs longer
        to reach SPEED_MIN_FACTOR V_REG: twice the time the acceleration along the twist at
        the crossing takes to bring the slowest contact there, up to ``h_cap`` (default
        h_max; omega h_cap <= 0.1) and never past t_a + h_max + h_cap."""
        if not np.any(y_a[3:]):
            return self._no()
        u = self._unit(np.asarray(y_a[3:], float))  # the direction of motion
        uh = u * self.w
        g = float((y_a[3:] * self.w) @ uh)  # the speed along u, to fall to zero
        # the crossing: the accelerations over the span interpolated (degree 6 through the
        # nodes, the quadrature's polynomial), Newton on the speed along u
        H = h_max
        acc = self._frozen(kin, t_a, y_a, u, H)
        if acc is None:
            return self._no()
        au = (acc * self.w) @ uh  # along u at the nodes
        a_end = -float(au[-1])
        s_c = min(g / a_end / H, 1.0) if a_end > 0.0 else 0.5
        for _ in range(12):
            r0, r1, _ = _rows(s_c)
            slope = H * float(r0 @ au)
            if not slope < 0.0:
                return self._no()  # the speed along u does not fall here
            ds = (g + H * float(r1 @ au)) / slope
            s_c -= ds
            if not 0.0 < s_c < 1.0:
                return self._no()  # no crossing within the span
            if abs(ds) <= 1e-15:
                break
        h = s_c * H
        _, r1, r2 = _rows(s_c)
        y_c = np.r_[y_a[:3] + h * y_a[3:] + H * H * (r2 @ acc), y_a[3:] + H * (r1 @ acc)]
        if np.linalg.norm(y_c[3:] * self.w) > CROSS_FACTOR * self.v_reg:
            return self._no()  # the twist passes beside zero
        t_c = t_a + h
        acc2 = self._frozen(kin, t_c, y_c, -u, h_after)
        if acc2 is None:
            return self._no()
        # past the crossing the twist grows as a (t - t_c) along -u (a: the acceleration
        # with the friction turned, the drive's excess over it: small near the onset), the
        # slowest contact at kappa times that (kappa: its speed for a unit twist); the step
        # lasts twice the time it needs to reach SPEED_MIN_FACTOR V_REG, within h_cap
        a = -float((acc2[0] * self.w) @ uh)
        kappa = float(self.S.P.contact_speeds(np.r_[y_c[:3], u][None])[0].min())
        if a > 0.0 and kappa > 0.0:
            need = 2.0 * SPEED_MIN_FACTOR * self.v_reg / (kappa * a)
            if need > h_after:
                h_after = min(need, H if h_cap is None else h_cap)
                acc2 = self._frozen(kin, t_c, y_c, -u, h_after)
                if acc2 is None:
                    return self._no()
        y_b = self._advance(y_c, acc2, h_after)
        if not self._leaves(y_b, -u):
            return self._no()
        self.taken += 1
        self.spans = [
            (t_a, H, np.array(y_a, float), acc, t_a, t_c),
            (t_c, h_after, y_c, acc2, t_c, t_c + h_after),
        ]
        return (t_c, y_c), (t_c + h_after, y_b)

    def _no(self):
        self.declined += 1
        return None


def span_state(span, t: float) -> np.ndarray:
    """The state (6,) at t within a stepped-over span (t_o, H, y_o, acc, t_lo, t_hi): the
    node accelerations' interpolant (degree 6 through the nodes) integrated once and twice
    from (t_o, y_o) (at the span's end it differs from the quadrature of
    :meth:`StepOver._advance` by the interpolant's error, ~1e-16 of the velocity change)."""
    t_o, H, y_o, acc = span[:4]
    s = (t - t_o) / H
    _, r1, r2 = _rows(s)
    return np.r_[y_o[:3] + s * H * y_o[3:] + H * H * (r2 @ acc), y_o[3:] + H * (r1 @ acc)]
