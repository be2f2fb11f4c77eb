"""The glide phase: the body slides along one body-frame twist xi, every support stopping at
the same instant (see :mod:`.integrator`); a mixin of :class:`.integrator.Integrator`."""

from __future__ import annotations

import math

import numpy as np

from .states import V_START, Phase, State


class GlideMixin:
    """The glide phase of :class:`.integrator.Integrator` (which supplies ``P``, ``rtol``,
    ``atol``, ``general``, ``phases``, ``n_rhs``, ``_contact_vel``, ``_first_unload``,
    ``_on_normal_event`` and ``_contact_stopped_all``)."""

    def _body_contact(self, xi):
        rc = self.P.rc
        return np.column_stack([xi[0] - xi[2] * rc[:, 1], xi[1] + xi[2] * rc[:, 0]])

    def _glide(self, kin, t0, t1, state, period):
        """Slide along a fixed body twist direction xi (all supports stop together)."""
        if self.general:
            return self._to_slip(t0, state)
        Pm = self.P
        xi = state.xi
        cb = self._body_contact(xi)
        sp = np.linalg.norm(cb, axis=1)  # contact speed per unit sigma
        if not sp.min() > 1e-12 * sp.max():
            # a pivot about a support (its speed is zero, its friction's direction free):
            # not a glide of every support; the general slip carries the held support
            return self._to_slip(t0, state)
        ch = cb / sp[:, None]
        g = np.column_stack([ch, -ch[:, 0] * Pm.rc[:, 1] + ch[:, 1] * Pm.rc[:, 0]])  # (3, 3)
        Mx = np.array([Pm.mass, Pm.mass, Pm.inertia]) * xi
        m_xi = float(Mx @ xi)
        L = Pm.L
        scl = np.array([1.0, 1.0, 1.0 / L])
        mu = Pm.mu

        def parts(t):
            th, om = kin.scalar(t)
            F, Mz, N = Pm.drive(th, om)
            N = np.maximum(N, 0.0)
            w = np.array([F[0], F[1], Mz]) - mu * (N @ g)
            return w, N

        # w . xi is affine in the motor features while no support is lifted (no clipping):
        # w . xi = c0 + A . (w^2 sin) + B . (w^2 cos) + C . sin
        gx = g @ xi
        A = Pm.mr * (Pm.u @ xi[:2] + Pm.yaw_arm * xi[2]) - mu * (Pm.Ks.T @ gx)
        B = -mu * (Pm.Kc.T @ gx)
        C = -mu * (Pm.Kg.T @ gx)
        c0 = -mu * float(Pm.N0 @ gx)
        fast = not np.any(state.lifted)

        def accel(t):
            if not fast:
                return float(parts(t)[0] @ xi) / m_xi
            th, om = kin.scalar(t)
            sn = np.sin(th)
            w2 = om * om
            return (c0 + A @ (w2 * sn) + B @ (w2 * np.cos(th)) + C @ sn) / m_xi

        def rhs(t, z):
            self.n_rhs += 1
            c, s = math.cos(z[2]), math.sin(z[2])
            sg = z[3]
            return np.array(
                [
                    sg * (c * xi[0] - s * xi[1]),
                    sg * (s * xi[0] + c * xi[1]),
                    sg * xi[2],
                    accel(t),
                ]
            )

        def stop(t, z):
            # from rest sigma is 0 at t0 itself: not a stop (a glide shorter than the
            # integrator's first step would otherwise end there, found at t0, at once)
            return z[3] if t > t0 else 1.0

        def drift(t, z):
            w, N = parts(t)
            e = (w - Mx * (w @ xi) / m_xi) * scl
            return math.sqrt(e @ e) - 1e-9 * mu * N.sum()

        stop.terminal = True
        stop.direction = -1.0
        drift.terminal = True
        drift.direction = 1.0
        evs = [stop, drift]
        y = state.y
        z0 = np.r_[y[:3], self._sigma(y, xi)]
        if not (drift(t0, z0) <= 0.0 and drift(t0 + 1e-6 * period, z0) <= 0.0):
            # not a consistent glide (the body does not keep this twist, or keeps it less
            # than 1e-6 revolution: the general slip integrates that stretch as well)
            return self._to_slip(t0, state)
        from scipy.integrate import solve_ivp

        sol = solve_ivp(
            rhs,
            (t0, t1),
            z0,
            method="DOP853",
            rtol=self.rtol,
            atol=self.atol[[0, 1, 2, 3]] * np.array([1.0, 1.0, 1.0, 1e3]),
            events=evs,
            dense_output=True,
        )
        if sol.status < 0:
            raise RuntimeError(f"glide phase failed at t = {t0:.9g} s: {sol.message}")
        t_end = float(sol.t[-1])
        hit = self._first_unload(kin, t0, t_end, state.lifted, period)
        if hit is not None and hit[0] < t_end:
            # a support unloads (or reloads) within the phase: cut it there
            t_end = hit[0]
            yn = self._glide_state(sol.sol(t_end), xi)
            self.phases.append(Phase(t0, t_end, "glide", kin, y.copy(), sol.sol, xi=xi))
            self._on_normal_event(t_end, kin, state, hit[1])
            return t_end, State("glide", yn, state.lifted, xi)
        z = sol.y[:, -1]
        self.phases.append(Phase(t0, t_end, "glide", kin, y.copy(), sol.sol, xi=xi))
        yn = self._glide_state(z, xi)
        if sol.status == 0:
            return t_end, State("glide", yn, state.lifted, xi)
        fired = [i for i, te in enumerate(sol.t_events) if te.size and te[-1] >= t_end - 1e-18]
        if fired[0] == 0:
            return t_end, self._contact_stopped_all(kin, t_end, yn, state)
        return t_end, State("slip", yn, lifted=state.lifted)

    def _to_slip(self, t0, state):
        """Hand over to the general slip: a body at rest starts at V_START along xi."""
        y, xi = state.y, state.xi
        cv, _, _ = self._contact_vel(y)
        if np.linalg.norm(cv, axis=1).min() <= 0.0:
            L = self.P.L
            y = y.copy()
            c, s = math.cos(y[2]), math.sin(y[2])
            vb = V_START * xi[:2] / np.linalg.norm(xi * np.array([1, 1, L]))
            y[3:5] = [c * vb[0] - s * vb[1], s * vb[0] + c * vb[1]]
            y[5] = V_START * xi[2] / np.linalg.norm(xi * np.array([1, 1, L]))
        return t0, State("slip", y, lifted=state.lifted)

    def _sigma(self, y, xi):
        c, s = math.cos(y[2]), math.sin(y[2])
        vb = np.array([c * y[3] + s * y[4], -s * y[3] + c * y[4], y[5]])
        L = self.P.L
        return float((vb * np.array([1, 1, L * L])) @ xi / (xi @ (xi * np.array([1, 1, L * L]))))

    def _glide_state(self, z, xi):
        c, s = math.cos(z[2]), math.sin(z[2])
        sg = z[3]
        return np.array(
            [
                z[0],
                z[1],
                z[2],
                sg * (c * xi[0] - s * xi[1]),
                sg * (s * xi[0] + c * xi[1]),
                sg * xi[2],
            ]
        )
