"""General slip of ideal motors by CVODES (SUNDIALS, through CasADi): the compiled path.

The general slip (phase offsets, unequal speeds, yaw) integrates the full 3-DOF equations
with the friction direction regularised below ``V_REG`` (:meth:`PlatformModel.slip_rates`,
the same formula as the LSODA path of :mod:`.integrator`). With ideal motors the motor
angles are closed-form functions of time (:func:`.motor.ideal_angles`), so the whole
right-hand side is one CasADi expression: CVODES (variable-order BDF, Newton with the exact
Jacobian from algorithmic differentiation) then runs in compiled code, no Python per step.

Formulation: the state is scaled by the absolute tolerances (one scalar ``abstol`` = 1 is
then the per-component ``atol`` of :class:`.integrator.Integrator`, ``reltol`` its
``rtol_slip``) and time by the window, t = t_a + sigma D, sigma in [0, 1], so that one
integrator with a fixed output grid serves every window (the window, the motor angles and
speeds are parameters).

The phase ends where every support is slower than ``V_LOW`` (the LSODA path's event): found
on the output grid (256 points per window, a window at most one revolution), the crossing
refined on a 256-point grid over its interval and placed by linear interpolation of the
largest contact speed there (it falls linearly into the stop; error far below 1e-12 s).
A stop-and-go shorter than a grid interval is carried through by the regularised equations
(as the partial sticks of the general slip are; the held supports creep below ~V_REG, less
than 1e-15 m over such an interval). Dense output (:class:`GridSolution`) re-integrates from
the nearest stored grid state to each time asked for, at the same tolerances.
"""

from __future__ import annotations

import math

import numpy as np

from ..interrupts import through
from .repeat import Motion
from .stepover import StepOver

# a window predicted to end at a stop ends this many revolutions short of it (1e-8 s at
# 2300 rpm): the Taylor step across closes the phase (its cubic term, jerk h^3 / 6, is
# below 1e-20 m; its velocity misses rest by jerk h^2 / 2, below V_LOW)
HOLD = 4e-7

# a window predicted to end at a reversal ends this many revolutions short of it, and the
# step-over across restarts CVODES at least as far past it (1e-8 s at 2300 rpm; longer where
# the contacts need longer to pass SPEED_MIN_FACTOR V_REG = 1e-8 m/s, :mod:`.stepover`)
OVER = 4e-7

# a start from rest is stepped over for this many revolutions (1e-5 s at 2300 rpm: CVODES
# starts where every contact slides at ~7e-8 m/s, far above V_REG)
START = 4e-4

# output times of a window, in units of its length: 160 over the first 95 %, 256 over the
# last 5 % (where a stop is expected: a window ends just past the last slip's length)
SIGMA = np.r_[np.linspace(0.0, 0.95, 161), np.linspace(0.95, 1.0, 257)[1:]]


class CvodesSlip:
    """The compiled general slip of one model and its tolerances (built once per run)."""

    step_over = True  # False: plain CVODES throughout (the reference of the step-overs)

    def __init__(
        self,
        model,
        rtol: float,
        atol: np.ndarray,
        v_reg: float,
        v_low: float,
    ):
        import casadi as ca

        from ..kernel import ns
        from .buffered import Buffered
        from .motor import ideal_angles

        self.P, self.v_low = model, v_low
        self.scale = np.asarray(atol, float)
        sig = ca.SX.sym("sigma")
        x = ca.SX.sym("x", 6)
        p = ca.SX.sym("p", 12)  # t_a, D, theta0 (3), omega0 (3), alpha (3), t_kin
        t = p[0] + sig * p[1]
        th, om = ideal_angles(t - p[11], p[2:5], p[5:8], p[8:11])
        ops = ns(x)
        sn, cs = ops.sin(th), ops.cos(th)
        Fx, Fy, Mz, N = model.drive_terms(
            [sn[i] for i in range(3)], [cs[i] for i in range(3)], [om[i] for i in range(3)]
        )
        y = [x[i] * float(self.scale[i]) for i in range(6)]
        rates = model.slip_rates(y, Fx, Fy, Mz, N, ops, v_reg)
        ode = ca.vertcat(*[p[1] * rates[i] / float(self.scale[i]) for i in range(6)])
        self._rates = ca.Function("slip_rates", [sig, x, p], [ode])
        dae = {"x": x, "p": p, "t": sig, "ode": ode}
        # nonlin_conv_coeff: a stricter Newton test than SUNDIALS' 0.1 (with 0.1 the
        # stuck state past a stop can stall the steps at the regularisation's time scale)
        opts = {"reltol": rtol, "abstol": 1.0, "max_num_steps": 200000, "nonlin_conv_coeff": 0.03}
        self._sig = SIGMA
        self._grid = ca.integrator("slip_grid", "cvodes", dae, 0.0, list(SIGMA[1:]), opts)
        self._one = ca.integrator("slip_one", "cvodes", dae, 0.0, [1.0], opts)
        self._dae, self._opts = dae, opts
        self._rates_buf = Buffered(self._rates)
        # the integrations called through their buffers (no conversion of the 416 x 6
        # outputs per call)
        self._grid_buf, self._one_buf = Buffered(self._grid), Buffered(self._one)
        self.calls = 0
        self.last = None  # duration of the last slip phase that stopped [s]
        self._seen = {}  # motor angles (mod 2 pi, rounded) at a slip's start -> its duration
        # ... -> the offsets of its reversal, earliest and latest (None: the step-over
        # declined there)
        self._rev, self._crossed = {}, None
        self.v_reg = v_reg
        self._over = StepOver(self, v_reg)

    # ------------------------------------------------------------------------ integration
    @staticmethod
    def params(kin, t_a: float, D: float) -> np.ndarray:
        return np.r_[t_a, D, kin.theta0, kin.w0, kin.alpha, kin.t0]

    def grid(self, kin, t_a: float, y_a: np.ndarray, D: float):
        """Times t_a + D SIGMA and the states there (len(SIGMA), 6)."""
        self.calls += 1
        out = self._grid_buf(y_a / self.scale, (), self.params(kin, t_a, D))[0]
        Y = out.reshape(-1, 6) * self.scale
        return t_a + D * self._sig, np.vstack([y_a, Y])

    def rates(self, kin, t: float, y: np.ndarray) -> np.ndarray:
        """dy/dt (6,) at (t, y): the compiled right-hand side."""
        out = self._rates_buf(0.0, y / self.scale, self.params(kin, t, 1.0))[0]
        return out * self.scale

    def one(self, kin, t_a: float, y_a: np.ndarray, t_b: float) -> np.ndarray:
        """The state at t_b from y_a at t_a."""
        if t_b == t_a:
            return np.array(y_a, float)
        self.calls += 1
        return self._one_buf(y_a / self.scale, (), self.params(kin, t_a, t_b - t_a))[0] * self.scale

    def many(self, kin, t_a: float, y_a: np.ndarray, ts: np.ndarray) -> np.ndarray:
        """States (n, 6) at the sorted times ts > t_a, in one integration."""
        import casadi as ca

        D = float(ts[-1] - t_a)
        sig = list((ts - t_a) / D)
        sig[-1] = 1.0
        integ = ca.integrator("slip_many", "cvodes", self._dae, 0.0, sig, self._opts)
        self.calls += 1
        out = through(integ, x0=y_a / self.scale, p=self.params(kin, t_a, D))["xf"]
        return np.asarray(out).T * self.scale

    # ------------------------------------------------------------------------- the phase
    def run(self, kin, t0: float, t1: float, y0: np.ndarray, period: float):
        """Integrate a slip phase from (t0, y0) until every support stops or t1.

        The phase is integrated from the origin at zero yaw (the velocities turned by the
        yaw into that frame), then moved to the pose (:class:`.repeat.Motion`): the
        equations do not see the pose, and CVODES's error control, relative to the state,
        then bounds the error of the phase's own displacement rather than of the position
        (rtol 1e-9 of a position 0.3 m from the origin would be 3e-10 m a phase).

        Returns
        -------
        t_end [s], y_end (6,), stopped (bool), GridSolution over [t0, t_end]
        """
        y0 = np.asarray(y0, float)
        home = Motion(y0, np.zeros(6), 0.0).rows(y0, velocities=True)  # at the origin
        mv = Motion(np.zeros(6), y0, 0.0)
        t_end, y_end, stopped, sol = self._run(kin, t0, t1, home, period)
        sol.motion = mv
        return t_end, mv.rows(y_end, velocities=True), stopped, sol

    def _run(self, kin, t0: float, t1: float, y0: np.ndarray, period: float):
        """:meth:`run` in the phase's own frame (y0 at the origin, zero yaw)."""
        ts_all, ys_all = [np.array([t0])], [np.asarray(y0, float)[None]]
        spans = []  # the stepped-over spans (:func:`.stepover.span_state`)
        t_a, y_a = t0, np.asarray(y0, float)
        hold, gap = HOLD * period, OVER * period
        key = self._key(kin, t0)
        over = self._over if self.step_over else None
        if over is not None and self._speed(y_a[None])[0] < self.v_reg and t1 - t0 > 4.0 * gap:
            # a start from rest: stepped over (:mod:`.stepover`) where the twist keeps its
            # direction, CVODES started past the regularisation's scale
            out = over.start(kin, t0, y_a, min(START * period, 0.5 * (t1 - t0)))
            if out is not None:
                t_a, y_a = out
                spans += over.spans
                ts_all.append(np.array([t_a]))
                ys_all.append(y_a[None])
        above = bool(self._speed(y_a[None])[0] > self.v_low)
        # where a slip from the same motor angles stopped before, a window ends just short
        # of that stop (HOLD before; the solver never meets the stop's kink nor the stiff
        # stuck state past it) and the stop follows by a Taylor step; where it reversed
        # (every support through zero, :mod:`.stepover`), a window ends HOLD short of the
        # reversal; otherwise a window reaches a little past where the last slip ended;
        # later windows 1/8 revolution
        seen = self._seen.get(key)
        t_stop = t0 + seen - hold if seen is not None and seen > 2.0 * hold else None
        if t_stop is not None and t_stop <= t_a + hold:
            t_stop = None
        rev = self._rev.get(key) if over is not None else None
        t_rev = t0 + rev[0] - gap if rev is not None else None
        if t_rev is not None and (
            t_rev <= t_a + gap or (t_stop is not None and t_rev + 3.0 * gap >= t_stop)
        ):
            t_rev = None
        self._crossed = None
        if t_rev is not None:
            end, kind = t_rev, "rev"
        elif t_stop is not None:
            end, kind = t_stop, "stop"
        else:
            D = 0.5 * period if self.last is None else 1.01 * self.last + period / 256
            end, kind = t0 + D, None
        while True:
            D = min(t1 - t_a, end - t_a, period)
            reached = D == end - t_a
            ts, Y = self.grid(kin, t_a, y_a, D)
            sp = self._speed(Y)
            j = _first_stop(sp, self.v_low, above)
            if j is None:
                ts_all.append(ts[1:])
                ys_all.append(Y[1:])
                t_a, y_a = float(ts[-1]), Y[-1]
                above = above or bool(np.any(sp > self.v_low))
                if t_a >= t1 or D <= 0.0:
                    sol = GridSolution(self, kin, np.concatenate(ts_all), np.vstack(ys_all), spans)
                    return t_a, y_a, False, sol
                if kind == "rev" and reached:
                    # the crossing searched within the stored reversal's interval (one gap
                    # to spare) and the step past it, each within 1/64 revolution and the
                    # phase's end
                    room = t1 - t_a
                    h_max = min(t0 + rev[1] + gap - t_a, period / 64, 0.5 * room)
                    out = over.reversal(kin, t_a, y_a, gap, h_max, min(period / 64, 0.5 * room))
                    if out is not None:
                        (t_c, y_c), (t_a, y_a) = out
                        spans += over.spans
                        self._crossed = (t_c - t0, t_c - t0)
                        ts_all.append(np.array([t_c, t_a]))
                        ys_all.append(np.vstack([y_c, y_a]))
                    elif room > period / 16:
                        self._rev[key] = None  # declined: not tried again from these angles
                    if t_stop is not None and t_stop > t_a + hold:
                        end, kind = t_stop, "stop"
                    else:
                        end, kind = t_a + period / 8, None
                    continue
                if kind == "stop" and reached:
                    stop = self._stop(kin, t_a, y_a, min(t1, t_a + 2.0 * hold), sure=False)
                    if stop is not None:
                        ts_all.append(np.array([stop[0]]))
                        ys_all.append(stop[1][None])
                        return self._stopped(kin, t0, key, stop, ts_all, ys_all, spans)
                end, kind = t_a + period / 8, None
                continue
            # the stop lies in (ts[j-1], ts[j]]; where that interval is coarse, integrate it
            # again on the grid (its last 5 % fine)
            tf, Yf, i = ts, Y, j
            if ts[j] - ts[j - 1] > 2e-4 * D:
                tf, Yf = self.grid(kin, float(ts[j - 1]), Y[j - 1], float(ts[j] - ts[j - 1]))
                i = _first_stop(self._speed(Yf), self.v_low, True)
            if i is None:  # below V_LOW at ts[j] but not on the finer grid: take ts[j]
                t_end, y_end = float(ts[j]), Y[j]
            else:
                t_end, y_end = self._stop(kin, float(tf[i - 1]), Yf[i - 1], float(tf[i]))
            keep = ts[1:j] if j > 1 else ts[:0]
            ts_all.append(keep)
            ys_all.append(Y[1:j])
            ts_all.append(np.array([t_end]))
            ys_all.append(y_end[None])
            return self._stopped(kin, t0, key, (t_end, y_end), ts_all, ys_all, spans)

    def _stopped(self, kin, t0, key, stop, ts_all, ys_all, spans):
        """The end of a slip phase that stopped at ``stop`` = (t_end, y_end)."""
        t_end, y_end = stop
        sol = GridSolution(self, kin, np.concatenate(ts_all), np.vstack(ys_all), spans)
        self.last = t_end - t0
        if len(self._seen) >= 64:
            self._seen.clear()
            self._rev.clear()
        self._seen[key] = self.last
        if self.step_over and self._rev.get(key, 0.0) is not None:
            rev = self._crossed if self._crossed is not None else _reversal(sol, self.P.L)
            if rev is not None:
                self._rev[key] = rev
        return t_end, y_end, True, sol

    @staticmethod
    def _key(kin, t: float):
        """The motor angles at t, mod 2 pi, to 1e-6 rad: slips from the same angles (a
        steady periodic motion) stop after the same time."""
        th = np.asarray(kin.scalar(t)[0], float)
        return tuple(np.round(np.mod(th, 2.0 * np.pi), 6)) + tuple(np.round(kin.w0, 9))

    def _stop(self, kin, ta, ya, tb, sure: bool = True):
        """The stop in (ta, tb], a short interval whose far end is already stuck: the state
        by a second-order Taylor step from (ta, ya) (on the sliding side; its cubic term is
        below 1e-14 m over such an interval), the instant where its largest contact speed
        falls to V_LOW (secant steps; the speed falls linearly into a stop).

        ``sure=False``: the far end is not known to be stuck; returns None unless the Taylor
        step's speed falls to V_LOW within the interval.

        The contact velocities are those of the Taylor velocity at the yaw psi(ta) (the yaw
        turns by psi_dot h < 1e-12 rad over such a step, which moves them by < 1e-20 m/s)."""
        a = self.rates(kin, ta, ya)
        acc = np.r_[a[3:], 0.0, 0.0, 0.0]

        def state(h):
            return ya + h * a + 0.5 * h * h * acc

        c, s = np.cos(ya[2]), np.sin(ya[2])
        rc = self.P.rc
        rx, ry = c * rc[:, 0] - s * rc[:, 1], s * rc[:, 0] + c * rc[:, 1]
        c0 = np.column_stack([ya[3] - ya[5] * ry, ya[4] + ya[5] * rx])  # (3, 2) [m/s]
        c1 = np.column_stack([a[3] - a[5] * ry, a[4] + a[5] * rx])  # their rates [m/s^2]
        q0, q1, q2 = (c0 * c0).sum(1).tolist(), (2 * c0 * c1).sum(1).tolist(), (c1 * c1).sum(1)
        q2 = q2.tolist()

        def f(h):
            sq = max(q0[k] + h * (q1[k] + h * q2[k]) for k in range(3))
            return math.sqrt(max(sq, 0.0)) - self.v_low

        if not sure:
            # the linear speed's zero (the Taylor velocity's closest approach to rest)
            w = np.array([1.0, 1.0, self.P.L])  # the twist in m/s
            v, dv = ya[3:] * w, a[3:] * w
            h_min = -float(v @ dv) / float(dv @ dv) if float(dv @ dv) > 0 else -1.0
            if not 0.0 < h_min <= tb - ta or f(h_min) > 0.0:
                return None
            tb = ta + h_min
        h0, f0 = 0.0, f(0.0)
        h1 = 1e-3 * (tb - ta)
        f1 = f(h1)
        for _ in range(8):
            if f1 == f0:
                break
            h2 = min(max(h1 - f1 * (h1 - h0) / (f1 - f0), 0.0), tb - ta)
            h0, f0, h1 = h1, f1, h2
            f1 = f(h1)
            if abs(h1 - h0) <= 1e-15 * (tb - ta) + 1e-300:
                break
        return float(ta + h1), state(h1)

    def _speed(self, Y: np.ndarray) -> np.ndarray:
        return self.P.contact_speeds(Y).max(axis=1)


def _reversal(sol, L: float):
    """The offsets [s] from the phase's start of the stored points before and after its
    first reversal (the twist (vx, vy, omega L) turning by more than 90 degrees between
    two points), or None."""
    tw = sol.ys[:, 3:] * np.array([1.0, 1.0, L])
    dots = np.einsum("ij,ij->i", tw[:-1], tw[1:])
    k = np.nonzero(dots < 0.0)[0]
    if not k.size:
        return None
    return float(sol.ts[k[0]] - sol.ts[0]), float(sol.ts[k[0] + 1] - sol.ts[0])


def _first_stop(sp: np.ndarray, v_low: float, above: bool):
    """Index j >= 1 of the first grid point at or below v_low after one above it (the
    downward crossing of the LSODA path's event), or None."""
    hi = sp > v_low
    if above:
        hi = hi.copy()
        hi[0] = True
    k = np.nonzero(hi[:-1] & ~hi[1:])[0]
    return int(k[0]) + 1 if k.size else None


class GridSolution:
    """Dense output of a CVODES slip phase: the stored grid states; inside a stepped-over
    span the step-over's own polynomial (:func:`.stepover.span_state`); at any other time
    the state integrated again at the same tolerances, from the stored state before it (a
    few times) or (a trace: more than MANY times) through each stretch between the spans
    from the stored state where the stretch begins. Integrated again, the regularised slip
    meets the stored states to ~1e-7 of the velocity (CVODES's error through a reversal
    that is not stepped over; the stored states are the ones the phase goes on from)."""

    MANY = 8

    def __init__(self, solver: CvodesSlip, kin, ts: np.ndarray, ys: np.ndarray, spans=()):
        self.solver, self.kin, self.ts, self.ys = solver, kin, ts, ys
        self.spans = list(spans)
        # the stored states are in the phase's own frame; this moves them to the pose
        self.motion = None

    def nearest(self, t):
        """The states at the times t, each from the stored state before it (never one
        integration through many times): consistent with the stored states the phase went
        on from, to CVODES's tolerance, however many times are asked for. A run's cycle
        boundaries are taken so (:func:`.result.build_cycles`): one integration through
        tens of revolutions drifts from the stored states by ~1e-8 m, which the last cycle,
        ending on a stored state, would carry (1e-5 of a step, found by a review)."""
        return self(t, many=False)

    def __call__(self, t, many: bool = True):
        from .stepover import span_state

        scalar = np.ndim(t) == 0
        t = np.atleast_1d(np.asarray(t, float))
        out = np.empty((t.size, 6))
        j = np.clip(np.searchsorted(self.ts, t, side="right") - 1, 0, self.ts.size - 1)
        done = self.ts[j] == t
        out[done] = self.ys[j[done]]
        for span in self.spans:
            inside = np.nonzero(~done & (t >= span[4]) & (t <= span[5]))[0]
            for i in inside:
                out[i] = span_state(span, float(t[i]))
            done[inside] = True
        rest = np.nonzero(~done)[0]
        if many and rest.size > self.MANY:
            cuts = np.array(sorted(sp[5] for sp in self.spans))
            stretch = np.searchsorted(cuts, t[rest], side="right")
            for g in np.unique(stretch):
                sel = rest[stretch == g]
                order = sel[np.argsort(t[sel])]
                k0 = int(j[order[0]])
                uniq, inv = np.unique(t[order], return_inverse=True)
                Y = self.solver.many(self.kin, float(self.ts[k0]), self.ys[k0], uniq)
                out[order] = Y[inv]
        else:
            for i in rest:
                k = int(j[i])
                out[i] = self.solver.one(self.kin, float(self.ts[k]), self.ys[k], float(t[i]))
        out = out.T if self.motion is None else self.motion.rows(out.T, velocities=True)
        return out[:, 0] if scalar else out
