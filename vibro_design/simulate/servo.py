"""The sampled speed loop in time: DC shafts under a zero-order-hold voltage.

:func:`run_loop` integrates a batch of DC motor shafts (:meth:`DCMotor.accel`, the one shaft
equation) under the controller of :mod:`.control`: at every sample instant k / f_s the sensor
(:mod:`.sensor`) gives its estimate, the control law a voltage, held until the next sample.
Between samples the shafts are integrated by the classical Runge-Kutta method (fixed steps
of at most ``dtheta_max`` of rotation, default 0.05 rad); a shaft whose speed changes sign
within a step has stopped (Coulomb friction; :meth:`DCMotor.accel` then holds it while the
net torque is within T_f). The result is a :class:`ServoKinematics`: the angles and speeds
at every step with the accelerations at both ends, interpolated by quintic Hermite
polynomials (error ~ (omega h)^6), the interface the platform integrator reads
(``kin(t)``, ``kin.scalar(t)``), and a log of the samples (time, voltage, estimates, and
whether the estimate was valid: fed back, :attr:`LoopState.log`).

The motors do not feel the platform (the base accelerations are ~1e-3 g, as in
:mod:`.motor`), so the loop runs before the platform's phases and is exact input to them.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numpy as np

TWO_PI = 2.0 * math.pi


@dataclass
class LoopState:
    """What carries over from one segment to the next (a batch of n shafts)."""

    theta: np.ndarray  # mass angles [rad]
    omega: np.ndarray  # speeds [rad/s]
    integral: np.ndarray  # PI integrator [V]
    voltage: np.ndarray  # the voltage held since the last sample [V]
    estimator: object  # the sensor's estimator (edges, anchors)
    k_next: int  # index of the next sample (t_k = k / f_s)
    #: per sample: (t, V, theta_hat, omega_hat, valid), valid: the speed estimate fed the
    #: loop (:mod:`.sensor`; False: the drive ran on its feed-forward alone)
    log: list = field(default_factory=list)


class ServoKinematics:
    """Shaft angles and speeds of a closed-loop segment (dense output, see module doc).

    Parameters
    ----------
    t : array (m + 1,)
        Step boundaries [s].
    theta, omega : arrays (m + 1, n)
        Angles [rad] and speeds [rad/s] at the boundaries.
    alpha0, alpha1 : arrays (m, n)
        Accelerations [rad/s^2] at the start and end of each step (the voltage of the step).
    reference : IdealKinematics
        The reference the loop followed over this segment.
    """

    def __init__(self, t, theta, omega, alpha0, alpha1, reference):
        self.t = np.asarray(t, float)
        self.t_list = self.t.tolist()
        self.t0, self.t_end = float(self.t[0]), float(self.t[-1])
        self.T = self.t_end - self.t0
        self.reference = reference
        h = np.diff(self.t)[:, None]
        th0, th1 = theta[:-1], theta[1:]
        w0, w1 = omega[:-1] * h, omega[1:] * h
        a0, a1 = alpha0 * h * h, alpha1 * h * h
        r0 = th1 - (th0 + w0 + 0.5 * a0)
        r1 = w1 - (w0 + a0)
        r2 = a1 - a0
        c = np.stack(
            [
                th0,
                w0,
                0.5 * a0,
                10 * r0 - 4 * r1 + 0.5 * r2,
                -15 * r0 + 7 * r1 - r2,
                6 * r0 - 3 * r1 + 0.5 * r2,
            ],
            axis=1,
        )  # (m, 6, n), in s = tau / h
        self.c = c
        self.h = h[:, 0]
        self.h_list = self.h.tolist()
        self.theta_end = theta[-1].copy()
        self.omega_end = omega[-1].copy()

    def _eval(self, i, s, hh):
        c = self.c[i]
        th = c[..., 5, :]
        dth = 5.0 * c[..., 5, :]
        for j in (4, 3, 2, 1):
            th = th * s + c[..., j, :]
            dth = dth * s + j * c[..., j, :]
        th = th * s + c[..., 0, :]
        return th, dth / hh

    def __call__(self, t):
        t = np.asarray(t, float)
        tt = np.clip(t, self.t0, self.t_end).ravel()
        i = np.clip(np.searchsorted(self.t, tt, side="right") - 1, 0, self.h.size - 1)
        hh = self.h[i][:, None]
        s = ((tt - self.t[i]) / self.h[i])[:, None]
        th, om = self._eval(i, s, hh)
        shape = t.shape + (th.shape[-1],)
        return th.reshape(shape), om.reshape(shape)

    def scalar(self, t: float):
        t = min(max(t, self.t0), self.t_end)
        i = min(max(bisect.bisect_right(self.t_list, t) - 1, 0), self.h.size - 1)
        hh = self.h_list[i]
        s = (t - self.t_list[i]) / hh
        s2 = s * s
        s3 = s2 * s
        P = np.array(
            [
                [1.0, s, s2, s3, s3 * s, s3 * s2],
                [0.0, 1.0 / hh, 2 * s / hh, 3 * s2 / hh, 4 * s3 / hh, 5 * s3 * s / hh],
            ]
        )
        th, om = P @ self.c[i]
        return th, om


class Reference:
    """The shared reference of a whole run: the ideal motors' kinematics of its segments,
    continuous from one to the next (extrapolated past the last).

    Parameters
    ----------
    segments : list of Segment
        Speeds and linear ramps (``omega``, ``omega_end``) [rad/s].
    theta0 : 3 floats
        Reference angles at ``t0`` [rad].
    t0 : float
        [s]
    """

    def __init__(self, segments, theta0, t0: float = 0.0):
        from .motor import IdealKinematics

        th, t = np.asarray(theta0, float), float(t0)
        self.pieces = []
        for seg in segments:
            k = IdealKinematics(t, seg.duration, th, seg.omega, seg.omega_end)
            self.pieces.append(k)
            th, t = k.scalar(t + seg.duration)[0], t + seg.duration
        self.starts = [k.t0 for k in self.pieces]

    def piece(self, t: float):
        """The segment's kinematics at time t."""
        return self.pieces[max(bisect.bisect_right(self.starts, t) - 1, 0)]

    def peak_speed(self, t0: float, t1: float) -> np.ndarray:
        """Each motor's fastest reference speed |omega| over [t0, t1] [rad/s] (the pieces
        are linear in speed: their ends)."""
        i0 = max(bisect.bisect_right(self.starts, t0) - 1, 0)
        i1 = max(bisect.bisect_left(self.starts, t1), i0 + 1)
        ends = [np.abs(np.asarray(w, float)) for k in self.pieces[i0:i1] for w in (k.w0, k.w1)]
        return np.max(ends, axis=0)

    def scalar(self, t: float):
        return self.piece(t).scalar(t)

    def accel(self, t: float):
        return self.piece(t).accel(t)

    def __call__(self, t):
        t = np.asarray(t, float)
        tt = t.ravel()
        i = np.clip(np.searchsorted(self.starts, tt, side="right") - 1, 0, len(self.pieces) - 1)
        n = np.size(self.pieces[0].w0)
        th = np.empty((tt.size, n))
        om = np.empty((tt.size, n))
        for j in np.unique(i):
            sel = i == j
            th[sel], om[sel] = self.pieces[j](tt[sel])
        return th.reshape(t.shape + (n,)), om.reshape(t.shape + (n,))


def _rk4(acc, V, th, om, h):
    k1t, k1w = om, acc(V, th, om)
    k2t = om + 0.5 * h * k1w
    k2w = acc(V, th + 0.5 * h * k1t, k2t)
    k3t = om + 0.5 * h * k2w
    k3w = acc(V, th + 0.5 * h * k2t, k3t)
    k4t = om + h * k3w
    k4w = acc(V, th + h * k3t, k4t)
    th1 = th + h / 6.0 * (k1t + 2 * k2t + 2 * k3t + k4t)
    om1 = om + h / 6.0 * (k1w + 2 * k2w + 2 * k3w + k4w)
    return th1, om1


def run_loop(
    plant,
    law,
    reference,
    t0: float,
    t1: float,
    state: LoopState,
    dtheta_max: float = 0.05,
    monitor=None,
):
    """Integrate the batch of shafts from t0 to t1 under the sampled control law.

    Parameters
    ----------
    plant : callable (V, theta, omega) -> alpha
        The shaft equation (:meth:`DCMotor.accel` with the inertia and gravity torque bound).
    law : callable (t, theta_hat, omega_hat, moving, valid, reference, state) -> V
        The control law (:class:`.control.Law`); it updates ``state.integral``.
    reference : Reference
        The shared reference of the whole run (the law looks one sample ahead).
    t0, t1 : float
        The segment [s].
    state : LoopState
        Updated in place and returned.
    dtheta_max : float
        Largest rotation per integration step [rad].
    monitor : callable (t, theta, omega) or None
        Called after every step instead of keeping the dense output (batches of many
        motors: the tuning search).

    Returns
    -------
    ServoKinematics (None with a monitor), LoopState
    """
    Ts = law.Ts
    est = state.estimator
    th, om, V = state.theta.copy(), state.omega.copy(), state.voltage.copy()
    ts, ths, oms, a0s, a1s = [t0], [th.copy()], [om.copy()], [], []
    seg_ref = reference.piece(t0)
    w_ref = np.abs(np.asarray(seg_ref.w0)).max(initial=0.0)
    w_ref = max(w_ref, np.abs(np.asarray(seg_ref.w1)).max(initial=0.0))
    # the encoder's estimate is fed back at each motor's commanded edge rate (its fastest
    # reference speed over [t0, t1]: a segment's, or a whole staggered run's in tune)
    expect = getattr(est, "expect", None)
    if expect is not None:
        expect(reference.peak_speed(t0, t1))
    t = t0
    eps = 1e-12 * max(Ts, t1 - t0)
    while t < t1 - eps:
        t_k = state.k_next * Ts
        if t_k <= t + eps:
            th_r, om_r = reference.scalar(t)
            th_h, om_h, moving, valid = est.measure(t, th, om, th_r, om_r)
            V = law(t, th_h, om_h, moving, valid, reference, state)
            state.log.append((t, V.copy(), th_h, om_h, np.array(valid, bool)))
            state.k_next += 1
            t_k = state.k_next * Ts
        t_stop = min(t_k, t1)
        if t_stop - t <= eps:
            t = t_stop
            continue
        w_max = max(w_ref, float(np.abs(om).max()), 1.0)
        n = max(1, int(math.ceil((t_stop - t) * w_max / dtheta_max)))
        h = (t_stop - t) / n
        for j in range(n):
            a_start = plant(V, th, om) if monitor is None else None
            th1, om1 = _rk4(plant, V, th, om, h)
            stopped = om * om1 < 0.0
            if stopped.any():
                om1 = np.where(stopped, 0.0, om1)
            tj = t + j * h
            est.edges(tj, h, th, om, th1, om1, reference)
            t_next = t + (j + 1) * h if j < n - 1 else t_stop
            if monitor is not None:
                monitor(t_next, th1, om1)
            else:
                a0s.append(a_start)
                a1s.append(plant(V, th1, om1))
                ts.append(t_next)
                ths.append(th1.copy())
                oms.append(om1.copy())
            th, om = th1, om1
        t = t_stop
    state.theta, state.omega, state.voltage = th, om, V
    if monitor is not None:
        return None, state
    kin = ServoKinematics(
        np.array(ts), np.array(ths), np.array(oms), np.array(a0s), np.array(a1s), seg_ref
    )
    return kin, state
