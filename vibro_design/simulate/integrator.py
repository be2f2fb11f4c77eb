"""Event-driven stick-slip integration of the planar platform (x, y, psi).

The motion is a sequence of phases, each smooth, integrated by
:func:`scipy.integrate.solve_ivp`:

``stick``
    The body is at rest; it stays while the friction utilisation lambda*(t) <= 1
    (:meth:`PlatformModel.utilisation`, the exact three-support test: some friction
    distribution within the three cones |f_k| <= mu N_k balances the drive). lambda* is
    sampled ``samples_per_rev`` (96) times per revolution, local maxima between samples are
    refined, and the re-slip instant is the root of lambda* - 1 (Brent, 1e-15 s). No motion
    at all is integrated while stuck: no creep.
``glide``
    The body leaves the stick in the maximising twist xi* (maximum-power principle) and, as
    long as the net wrench stays parallel to M xi (to 1e-9 of mu sum N), keeps that body-frame
    twist: a 1-DOF motion sigma(t) along xi, all supports sliding with fixed directions and
    stopping at the same instant (the event sigma = 0). This is every pure translation and
    pure rotation command, where it is exactly the reduced model of
    :mod:`vibro_design.reduced`; DOP853, rtol 1e-10.
``slip``
    Any other sliding (unequal speeds, phase offsets, yaw): the full 3-DOF Newton-Euler
    equations (eqs. 4-5) with Coulomb friction whose direction is regularised only below
    V_REG = 1e-11 m/s, c / sqrt(|c|^2 + V_REG^2), integrated by CVODES on the compiled
    equations for ideal motors (:mod:`.slipode`), else LSODA (the sliding direction of a slow
    support is stiff: its time constant is ~ m |c| / (mu N)). The phase ends when every
    support is slower than V_LOW = 1e-10 m/s (a steady slip's stop predicted from the last
    one from the same motor angles and closed by a Taylor step), and the stick test decides
    between stick and a new slip.

Partial stick (one support held while the others slide, the body pivoting about it) is
carried by the regularised slip: the held support creeps at speeds below ~V_REG, i.e. less
than 1e-13 m over a 10 ms pivot. Checked on symmetric commands forced through the general
slip (``Integrator.general = True``): steps within 3e-6 of the exact glide. Its friction,
though, depends on a contact speed of ~V_REG that is a difference of body velocities a
million times larger, which the tolerances do not control: where a support stays held
(a slip that starts pivoting about it, as unequal speeds can give) the steps depend on
the integration by a few per cent (in a case checked). The time with a support held is
counted (``held_s``, ``SimResult.stats["held_support_s"]``) and the command line warns of
it.

Reactions reaching zero (tipping; all three: lift-off) are looked for in every phase: the
reactions are sampled 96 times per revolution, each local minimum near zero is refined, so
a brief dip just past the tipping speed is not missed, and the phase is cut at the crossing
(:mod:`.unload`).
The base's inertial force is taken in the ground plane, as in :mod:`vibro_design.statics`.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ..geometry import CONTACTS
from ..roots import brent
from .dynamics import PlatformModel
from .glide import GlideMixin
from .repeat import Repeats, at_rest, repeatable
from .scalar import fminbound
from .states import HELD, V_LOW, V_REG, Phase, RawEvent, State
from .unload import first_unload, with_dips


class Integrator(GlideMixin):
    """Runs the phases of one simulation (see the module docstring)."""

    def __init__(
        self,
        model: PlatformModel,
        on_event: str = "stop",
        rtol: float = 1e-10,
        atol_pos: float = 1e-15,
        samples_per_rev: int = 96,
    ):
        self.P = model
        self.on_event = on_event
        self.rtol = rtol
        L = model.L
        self.atol = np.array(
            [atol_pos, atol_pos, atol_pos / L, 1e3 * atol_pos, 1e3 * atol_pos, 1e3 * atol_pos / L]
        )
        self.samples_per_rev = samples_per_rev
        # the general slip is stiff at low speeds (see docstring): CVODES (compiled, ideal
        # motors) or LSODA (any kinematics)
        self.slip_method = "cvodes"
        self._cvodes = None
        self.rtol_slip = max(rtol, 1e-9)
        self.general = False  # True: never glide (tests the general slip on symmetric cases)
        self.phases: list[Phase] = []
        self.events: list[RawEvent] = []
        self.stopped = False
        self.n_rhs = 0
        self.held_s = 0.0  # general slip with a support held, the others sliding [s]
        self.fallbacks = 0  # general slips CVODES gave up on, integrated by LSODA
        self.progress = None  # callable(t [s]) or None
        self.closed_form = True  # False: the event-driven phases even where closed forms hold
        self._memo, self._memo_kin = {}, None  # t -> (lambda*, xi*) under one kin
        # stretches from rest that repeat, re-used (:mod:`.repeat`); None: integrate all
        self.repeats: Repeats | None = Repeats()

    # ----------------------------------------------------------------- kinematics helpers
    def _contact_vel(self, y):
        c, s = math.cos(y[2]), math.sin(y[2])
        rc = self.P.rc
        rx = c * rc[:, 0] - s * rc[:, 1]
        ry = s * rc[:, 0] + c * rc[:, 1]
        cv = np.column_stack([y[3] - y[5] * ry, y[4] + y[5] * rx])
        return cv, rx, ry

    def _util_at(self, kin, t: float):
        """lambda* and xi* (3,) at one instant; the latest instants are remembered (a stop,
        the stick after it and a re-slip's start share them, the onset its samples')."""
        memo = self._remember(kin)
        hit = memo.get(t)
        if hit is not None:
            return hit
        th, om = kin.scalar(t)
        F, Mz, N = self.P.drive(th, om)
        lam, xi = self.P.utilisation(F[None], np.array([Mz]), N[None])
        memo[t] = (float(lam[0]), xi[0])
        return memo[t]

    def _remember(self, kin) -> dict:
        """The instants' (lambda*, xi*) known under ``kin`` (a few, the latest)."""
        if self._memo_kin is not kin or len(self._memo) > 64:
            self._memo_kin, self._memo = kin, {}
        return self._memo

    def _lam_samples(self, kin, ts: np.ndarray) -> np.ndarray:
        """lambda* at the times ts, exact wherever it can exceed 0.97: elsewhere the cheaper
        upper bound max_k |f_k| / (mu N_k) of the least-squares friction distribution that
        balances the drive (:meth:`PlatformModel.stick_friction`; for any twist the drive's
        power is minus that friction's, at most the bound times the capacity), which is
        below 0.97 there and so decides nothing in :meth:`_stick`."""
        Pm = self.P
        F, Mz, N = Pm.drive(*kin(ts))
        f = Pm.stick_friction(F, Mz, N)
        cap = Pm.mu * N
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = np.where(cap > 0, np.linalg.norm(f, axis=2) / cap, np.inf).max(axis=1)
        lam = np.where(np.isfinite(bound), bound, 1e300)
        need = np.nonzero(~(bound <= 0.97))[0]
        if need.size:
            lam[need], xi = Pm.utilisation(F[need], Mz[need], N[need])
            memo = self._remember(kin)
            for i, k in enumerate(need):
                memo[float(ts[k])] = (float(lam[k]), xi[i])
        return lam

    # ----------------------------------------------------------------------- right sides
    def _slip_rhs(self, kin):
        """The 3-DOF equations with regularised Coulomb friction in plain floats (the
        LSODA path; :meth:`PlatformModel.slip_rates` on :data:`kernel.MATH`)."""
        from ..kernel import MATH

        Pm = self.P

        def rhs(t, y):
            self.n_rhs += 1
            th, om = kin.scalar(t)
            F0, F1, Mz, N = Pm.drive_scalar(th, om)
            return np.array(Pm.slip_rates(y.tolist(), F0, F1, Mz, N, MATH, V_REG))

        return rhs

    # ---------------------------------------------------------------------------- events
    def _on_normal_event(self, t, kin, state, j):
        """Record a support unloading (or reloading); return True when the run stops."""
        if state.lifted[j]:
            state.lifted[j] = False  # reloaded
            return False
        th, om = kin.scalar(t)
        N = self.P.normals(th, om)
        tol = 1e-9 * self.P.design.W
        low = tuple(CONTACTS[i] for i in range(3) if N[i] <= tol or i == j or state.lifted[i])
        kind = "lift-off" if len(low) == 3 else "tipping"
        self.events.append(RawEvent(t, kind, low, tuple(float(x) for x in th)))
        state.lifted[j] = True
        if self.on_event == "stop":
            self.stopped = True
            return True
        return False

    # ------------------------------------------------------------------------ run phases
    def run_segment(self, kin, t0: float, t1: float, state: State, period: float) -> State:
        """Advance the state from t0 to t1 under the motor kinematics ``kin``.

        A pure command at one constant speed of ideal motors runs in closed form
        (:mod:`.closedform`); anything else through the event-driven phases below, where a
        stretch from rest that repeats one integrated before is re-used (:mod:`.repeat`)."""
        if not self.general and self.closed_form:
            from .closedform import pure_segment

            fast = pure_segment(self, kin, state)
            out = fast.run(t0, t1, state) if fast is not None else None
            if out is not None:
                return out
        t = t0
        zero_len = 0
        reps = self.repeats if self.repeats is not None and repeatable(kin) else None
        while t < t1 and not self.stopped:
            t_prev = t
            if reps is not None and at_rest(state):
                hit = reps.at(self, kin, t, t1, state)
                if hit is not None:  # a stretch that repeats: re-used (:mod:`.repeat`)
                    t, state = hit
                    if self.progress is not None:
                        self.progress(t)
                    continue
            if state.mode == "stick":
                t, state = self._stick(kin, t, t1, state, period)
            elif state.mode == "slip":
                t, state = self._slip(kin, t, t1, state, period)
            elif state.mode == "glide":
                t, state = self._glide(kin, t, t1, state, period)
            else:
                raise RuntimeError(f"unknown phase {state.mode!r}")
            if self.progress is not None:
                self.progress(t)
            if t - t_prev <= 1e-12 * period:
                zero_len += 1
                if zero_len > 200:
                    raise RuntimeError(f"stick-slip integration stalled at t = {t:.9g} s")
            else:
                zero_len = 0
        if reps is not None:
            reps.drop()
        return state

    def _start_from_rest(self, kin, t, state, xi=None) -> State:
        """Leave a stick: glide along the maximising twist xi*."""
        y = state.y.copy()
        y[3:] = 0.0
        if xi is None:
            xi = self._util_at(kin, t)[1]
        L = self.P.L
        xi = np.array([xi[0], xi[1], xi[2] / L]) / np.linalg.norm(xi)
        return State("glide", y, state.lifted, xi)

    def _first_unload(self, kin, a: float, b: float, lifted, period: float):
        """First instant in (a, b] at which a support unloads or a lifted one reloads, as
        (t, j), or None (:func:`.unload.first_unload`)."""
        return first_unload(self.P, kin, a, b, lifted, period, self.samples_per_rev)

    def _onset(self, kin, a: float, b: float) -> float:
        """Re-slip instant in (a, b] where lambda*(a) <= 1 < lambda*(b) [s].

        Brent's method on the power ratio of a fixed twist (the maximiser at the upper end),
        a lower bound of lambda* that is exact at its maximiser; repeated with the maximiser
        at the root until lambda* - 1 <= 1e-13 there (one round for a fixed slip twist).
        """
        Pm = self.P

        util = functools.partial(self._util_at, kin)

        lam_b, xi = util(b)
        for _ in range(8):
            ratio = Pm.ratio_along(xi)

            def g(t, ratio=ratio):
                return ratio(*Pm.drive_scalar(*kin.scalar(t))) - 1.0

            if g(a) >= 0.0:
                return a
            t_r = brent(g, a, b, xtol=1e-15, rtol=1e-15)
            lam_r, xi_r = util(t_r)
            if lam_r - 1.0 <= 1e-13:
                return t_r
            b, xi = t_r, xi_r
        return b

    def _stick(self, kin, t0, t1, state, period):
        y = state.y.copy()
        y[3:] = 0.0

        h = period / self.samples_per_rev
        if self._util_at(kin, t0)[0] > 1.0:
            self.phases.append(Phase(t0, t0, "stick", kin, y))
            return t0, self._start_from_rest(kin, t0, State("stick", y, lifted=state.lifted))
        ta = t0
        while ta < t1:
            tb = min(t1, ta + 32 * h)
            ts = np.linspace(ta, tb, max(2, int(round((tb - ta) / h)) + 1))
            ts = with_dips(self.P, kin, ts, h)
            lam = self._lam_samples(kin, ts)
            lam = np.where(np.isfinite(lam), lam, 1e300)
            t_hit, why = None, None
            # reactions reaching zero
            hit = self._first_unload(kin, ta, tb, state.lifted, period)
            if hit is not None:
                t_hit, why = hit[0], ("N", hit[1])
            # slip: first sample above 1, or a local maximum between samples above 1
            above = np.nonzero(lam > 1.0)[0]
            i_slip = above[0] if above.size else None
            cand = (
                np.nonzero((lam[1:-1] >= lam[:-2]) & (lam[1:-1] >= lam[2:]) & (lam[1:-1] > 0.97))[0]
                + 1
            )
            for i in cand:
                if i_slip is not None and i >= i_slip:
                    break
                ts_peak, fx = fminbound(
                    lambda tt: -self._util_at(kin, tt)[0], ts[i - 1], ts[i + 1], 1e-14 * period
                )
                if -fx > 1.0:
                    # crossing between ts[i-1] and the peak
                    tc = self._onset(kin, ts[i - 1], ts_peak)
                    if t_hit is None or tc < t_hit:
                        t_hit, why = tc, ("slip", None)
                    break
            if i_slip is not None and i_slip > 0:
                tc = self._onset(kin, ts[i_slip - 1], ts[i_slip])
                if t_hit is None or tc < t_hit:
                    t_hit, why = tc, ("slip", None)
            if t_hit is not None:
                self.phases.append(Phase(t0, t_hit, "stick", kin, y))
                if why[0] == "N":
                    if self._on_normal_event(t_hit, kin, state, why[1]):
                        return t_hit, State("stick", y, lifted=state.lifted)
                    return t_hit, State("stick", y, lifted=state.lifted)
                return t_hit, self._start_from_rest(
                    kin, t_hit, State("stick", y, lifted=state.lifted)
                )
            ta = tb
        self.phases.append(Phase(t0, t1, "stick", kin, y))
        return t1, State("stick", y, lifted=state.lifted)

    def _slip(self, kin, t0, t1, state, period):
        """General slip (all supports sliding, no common twist), the friction direction
        regularised: CVODES on the compiled equations for ideal motors (:mod:`.slipode`),
        else (or with ``slip_method = "LSODA"``) LSODA on the same equations in floats."""
        from .motor import IdealKinematics

        if self.slip_method == "cvodes" and isinstance(kin, IdealKinematics):
            return self._slip_cvodes(kin, t0, t1, state, period)
        return self._slip_lsoda(kin, t0, t1, state, period)

    def _slip_cvodes(self, kin, t0, t1, state, period):
        if self._cvodes is None:
            from ..interrupts import through
            from .slipode import CvodesSlip

            self._cvodes = through(CvodesSlip, self.P, self.rtol_slip, self.atol, V_REG, V_LOW)
        try:
            t_end, y, stopped, sol = self._cvodes.run(kin, t0, t1, state.y, period)
        except RuntimeError as exc:
            if "CVode returned" not in str(exc):
                raise
            # CVODES gave up (its Newton iteration or error test, at a stiff instant of
            # the regularised friction): the phase again by LSODA, the same equations
            self.fallbacks += 1
            return self._slip_lsoda(kin, t0, t1, state, period)
        self._count_held(sol.ts, sol.ys)
        return self._end_slip(kin, t0, t_end, y, stopped, sol, state, period)

    def _count_held(self, ts: np.ndarray, Y: np.ndarray) -> None:
        """Add the time a support is held in a general slip (:meth:`PlatformModel.held_time`;
        the regularised slip does not control its error there) to ``held_s``."""
        self.held_s += self.P.held_time(ts, Y, HELD)

    def _end_slip(self, kin, t0, t_end, y, stopped, sol, state, period):
        """Close a slip phase: cut it where a support unloads, else hand over to the stick
        test (every support stopped) or go on sliding."""
        hit = self._first_unload(kin, t0, t_end, state.lifted, period)
        if hit is not None and hit[0] < t_end:
            t_end = hit[0]
            self.phases.append(Phase(t0, t_end, "slip", kin, state.y.copy(), sol))
            self._on_normal_event(t_end, kin, state, hit[1])
            return t_end, State("slip", sol(t_end), lifted=state.lifted)
        self.phases.append(Phase(t0, t_end, "slip", kin, state.y.copy(), sol))
        if not stopped:
            return t_end, State("slip", np.array(y, float), lifted=state.lifted)
        return t_end, self._contact_stopped_all(kin, t_end, y, state)

    def _slip_lsoda(self, kin, t0, t1, state, period):
        from scipy.integrate import solve_ivp

        rhs = self._slip_rhs(kin)

        def stop(t, y):
            cv, _, _ = self._contact_vel(y)
            return math.sqrt((cv * cv).sum(1).max()) - V_LOW

        stop.terminal = True
        stop.direction = -1.0
        evs = [stop]
        sol = solve_ivp(
            rhs,
            (t0, t1),
            state.y,
            method="LSODA",
            rtol=self.rtol_slip,
            atol=self.atol,
            events=evs,
            dense_output=True,
        )
        if sol.status < 0:
            raise RuntimeError(f"slip phase failed at t = {t0:.9g} s: {sol.message}")
        t_end = float(sol.t[-1])
        y = sol.y[:, -1].copy()
        self._count_held(sol.t, sol.y.T)
        return self._end_slip(kin, t0, t_end, y, sol.status == 1, sol.sol, state, period)

    def _contact_stopped_all(self, kin, t, y, state):
        y = y.copy()
        y[3:] = 0.0
        lam, xi = self._util_at(kin, t)
        if lam <= 1.0:
            return State("stick", y, lifted=state.lifted)
        return self._start_from_rest(kin, t, State("stick", y, lifted=state.lifted), xi)

    # -------------------------------------------------------------------- dense sampling
    def sample(self, ph: Phase, t: np.ndarray, nearest: bool = False) -> np.ndarray:
        """States (n, 6) of a phase at the times t. ``nearest``: a CVODES slip's states each
        from its stored state just before (:class:`.slipode.GridSolution`), as the phase
        went on from them; else many times by one integration (a trace's)."""
        if ph.kind == "stick" or ph.sol is None:
            y = np.repeat(ph.y0[None], t.size, 0)
            y[:, 3:] = 0.0
            return y
        if ph.kind == "slip":
            if nearest and getattr(ph.sol, "nearest", None) is not None:
                return ph.sol.nearest(t).T
            return ph.sol(t).T
        if ph.kind == "glide":
            z = ph.sol(t)
            return np.array([self._glide_state(z[:, i], ph.xi) for i in range(t.size)])
        raise RuntimeError(f"unknown phase {ph.kind!r}")
