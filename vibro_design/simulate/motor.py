"""Motor models: ideal speed sources and a DC motor identified from Table 1 of the paper.

Table 1 (SHICOH SE-S4E): rated 1.3 V, operating 0.9-1.6 V, rated speed 9000 min^-1,
starting voltage 0.8 V, starting current 120 mA, armature resistance 12 ohm, weight 1.1 g,
unbalanced-mass radius 2 mm, diameter 4 mm, length 14.4 mm.

DC motor model (armature inductance neglected: L/R is microseconds for a coreless motor)::

    i = (V - k omega) / R_a
    J theta'' = k i - T_f sign(omega) - m g r sin(theta)

with J = J_rotor + m r^2 (the eccentric mass of the design rides on the shaft), the gravity
torque of the eccentric as load and true stiction (a stopped shaft stays put while
|k V / R - m g r sin(theta)| <= T_f; see :class:`_Shaft`). The motor does not feel the
platform's motion (the base accelerations are ~1e-3 g). Identification (:func:`identify_table1`):

1. R_a = 12 ohm (Table 1).
2. 9000 min^-1 is the no-load speed at the rated 1.3 V (a vibration motor's only load is its
   eccentric): k (1.3 V - k omega_0) / R_a = T_f (mean gravity torque over a turn is zero).
3. The starting voltage 0.8 V is the lowest voltage that turns the shaft from rest against
   friction plus the largest gravity torque of the eccentric (m g r with Table 1's 2 mm and the
   design's m = 1 g): k 0.8 V / R_a = T_f + m g r.
   Eliminating T_f: k^2 omega_0 - 0.5 V k - R_a m g r = 0, one positive root.
4. The starting current 120 mA is read as the locked-rotor current at the rated voltage; the
   model gives 1.3 V / 12 ohm = 108 mA, 10 % below: consistent with the 12 ohm (brush
   resistance varies); it is a check, not a fit.
5. Rotor inertia: a coreless (bell) winding of 3.2 mm diameter, 0.2 g, J_rotor = m R^2 =
   0.2 g (1.5 mm)^2 = 4.5e-10 kg m^2, a tenth of the eccentric's m r^2 = 4e-9 kg m^2.

Result: k = 8.31e-4 V s/rad (= N m/A), T_f = 3.58e-5 N m, mechanical time constant
J R_a / k^2 ~ 80 ms. A consequence worth knowing: the paper's operating speeds (~2200 rpm,
230 rad/s) need only ~0.71 V in steady state, below the starting voltage and the 0.9 V
operating minimum; at 0.9 V the motor runs at ~4400 rpm, past the platform's tipping speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

TABLE1 = {
    "rated_voltage_V": 1.3,
    "operating_voltage_V": (0.9, 1.6),
    "rated_speed_rpm": 9000.0,
    "starting_voltage_V": 0.8,
    "starting_current_A": 0.120,
    "armature_resistance_ohm": 12.0,
    "motor_weight_kg": 1.1e-3,
    "unbalanced_radius_m": 2e-3,
    "diameter_m": 4e-3,
    "length_m": 14.4e-3,
}


@dataclass(frozen=True)
class DCMotor:
    """A permanent-magnet DC motor driving one eccentric mass.

    Parameters
    ----------
    R : float
        Armature resistance [ohm].
    k : float
        Torque constant = back-EMF constant [N m / A] = [V s / rad].
    T_f : float
        Coulomb friction torque [N m].
    J_rotor : float
        Rotor inertia without the eccentric [kg m^2] (the design's m r^2 is added).
    V_max : float
        Largest admissible |voltage| [V] (Table 1: 1.6 V, the top of the operating range).
    """

    R: float = 12.0
    k: float = 8.31e-4
    T_f: float = 3.58e-5
    J_rotor: float = 4.5e-10
    V_max: float = 1.6

    def inertia(self, d) -> float:
        """Rotor plus eccentric inertia J [kg m^2] for a design."""
        return self.J_rotor + d.m * d.r**2

    def check(self, voltage) -> None:
        """Raise InputError for a voltage beyond the motor's range."""
        for v in voltage:
            if not math.isfinite(v) or abs(v) > self.V_max + 1e-12:
                raise InputError(
                    f"voltage {abs(v):g} V: beyond the motor's range, |V| <= {self.V_max:g} V"
                    " (Table 1 operating range 0.9-1.6 V)",
                    "voltage",
                )

    def steady_speed(self, V: float) -> float:
        """No-load steady speed at voltage V, gravity averaged out [rad/s] (0 if stalled)."""
        w = (abs(V) - self.R * self.T_f / self.k) / self.k
        return math.copysign(max(w, 0.0), V)

    def starting_voltage(self, d) -> float:
        """The lowest voltage that turns the shaft from rest with the eccentric at its worst
        angle, k V / R = T_f + m g r (assumption 3) [V]."""
        return self.R * (self.T_f + d.m * d.g * d.r) / self.k

    def voltage_for(self, omega: float) -> float:
        """Steady voltage that gives the speed omega (gravity averaged out) [V]."""
        return math.copysign(self.k * abs(omega) + self.R * self.T_f / self.k, omega)

    def rhs(self, d, V: np.ndarray, theta: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """Angular accelerations of the shafts [rad/s^2] (vectorised; at omega = 0 the
        friction holds up to T_f). The simulator integrates the same equation with the
        stick phases as events (:class:`_Shaft`)."""
        return self.accel(V, theta, omega, self.inertia(d), d.m * d.g * d.r)

    def accel(self, V, theta, omega, J: float, mgr: float):
        """The shaft equation J theta'' = k (V - k omega) / R - T_f sign(omega) - m g r sin
        theta [rad/s^2], vectorised; a shaft at rest (|omega| <= 1e-9 rad/s) is held while
        the net torque is within +-T_f.

        Parameters
        ----------
        V, theta, omega : arrays  voltage [V], mass angle [rad], speed [rad/s]
        J : float  rotor plus eccentric inertia [kg m^2]
        mgr : float  the eccentric's gravity torque amplitude m g r [N m]
        """
        drive = self.k * (V - self.k * omega) / self.R - mgr * np.sin(theta)
        fric = np.where(
            np.abs(omega) > 1e-9, self.T_f * np.sign(omega), np.clip(drive, -self.T_f, self.T_f)
        )
        return (drive - fric) / J

    def voltage_for_torque(self, torque, omega):
        """The voltage that gives the motor torque k i = ``torque`` [N m] at the speed
        ``omega`` [rad/s]: V = R torque / k + k omega (the inverse of the torque law)."""
        return self.R * torque / self.k + self.k * omega


def identify_table1(m: float = 1e-3, g: float = 9.81, J_rotor: float = 4.5e-10) -> DCMotor:
    """Identify the DC motor parameters from Table 1 (see the module docstring).

    Parameters
    ----------
    m : float
        Eccentric mass [kg] (Table 2: 1 g) used for the starting condition.
    g : float
        [m/s^2]
    J_rotor : float
        Estimated rotor inertia [kg m^2].
    """
    t = TABLE1
    R = t["armature_resistance_ohm"]
    w0 = t["rated_speed_rpm"] * 2.0 * math.pi / 60.0
    Vr, Vs = t["rated_voltage_V"], t["starting_voltage_V"]
    Tg = m * g * t["unbalanced_radius_m"]
    # k (Vr - k w0)/R = T_f ; k Vs / R = T_f + Tg  ->  k^2 w0 - (Vr - Vs) k - R Tg = 0
    b = Vr - Vs
    k = (b + math.sqrt(b * b + 4.0 * w0 * R * Tg)) / (2.0 * w0)
    T_f = k * Vs / R - Tg
    return DCMotor(R=R, k=k, T_f=T_f, J_rotor=J_rotor, V_max=t["operating_voltage_V"][1])


# ------------------------------------------------------------------------ kinematics
def ideal_angles(tp, theta0, omega0, alpha):
    """Mass angles and speeds of ideal speed sources: theta = theta0 + omega0 t' +
    alpha t'^2 / 2, omega = omega0 + alpha t' [rad, rad/s], t' the time since the
    segment's start [s]; on numpy arrays (broadcasting) or CasADi vectors alike."""
    return theta0 + omega0 * tp + 0.5 * alpha * tp * tp, omega0 + alpha * tp


class IdealKinematics:
    """Ideal speed sources: theta_i(t) = theta0_i + omega_i t' + (omega1_i - omega_i) t'^2/(2T)."""

    def __init__(self, t0: float, T: float, theta0, omega0, omega1=None):
        self.t0, self.T = float(t0), float(T)
        self.theta0 = np.asarray(theta0, float)
        self.w0 = np.asarray(omega0, float)
        self.w1 = self.w0 if omega1 is None else np.asarray(omega1, float)
        self.ramp = not np.array_equal(self.w0, self.w1)
        self.alpha = (self.w1 - self.w0) / self.T if self.ramp else np.zeros_like(self.w0)

    def __call__(self, t):
        tp = (np.asarray(t, float) - self.t0)[..., None]
        th, w = ideal_angles(tp, self.theta0, self.w0, self.alpha)
        return th, np.broadcast_to(w, th.shape)

    def scalar(self, t: float):
        return ideal_angles(t - self.t0, self.theta0, self.w0, self.alpha)

    def accel(self, t: float):
        """Angular accelerations [rad/s^2] (constant over the segment)."""
        return self.alpha


class _Shaft:
    """One shaft over a segment: slide pieces (dense ODE) and stuck pieces (constant angle).

    Coulomb friction with true stiction: a piece turns in a fixed sense s (friction s T_f)
    until the speed reaches zero (event); the shaft then stays put while the net torque
    k V / R - m g r sin(theta) is within +-T_f (the voltage is constant over a segment, so it
    stays put to the segment's end) or starts the other way.
    """

    def __init__(self, motor, d, t0, T, theta0, omega0, V, rtol):
        from scipy.integrate import solve_ivp

        J = motor.inertia(d)
        mgr = d.m * d.g * d.r
        self.pieces = []  # (t_start, t_end, sol or None, theta, omega)
        t, th, w = t0, float(theta0), float(omega0)
        t1 = t0 + T
        span = max(abs(w), motor.steady_speed(abs(V)), 1.0)
        for _ in range(1000):
            if t >= t1:
                break
            net = motor.k * (V - motor.k * w) / motor.R - mgr * math.sin(th)
            if w == 0.0 and abs(net) <= motor.T_f:
                self.pieces.append((t, t1, None, th, 0.0))
                break
            sense = math.copysign(1.0, w) if w != 0.0 else math.copysign(1.0, net)

            def rhs(tt, y, sense=sense):
                tq = motor.k * (V - motor.k * y[1]) / motor.R
                return [y[1], (tq - mgr * math.sin(y[0]) - sense * motor.T_f) / J]

            def stop(tt, y, sense=sense):
                return sense * y[1]

            stop.terminal = True
            stop.direction = -1.0
            sol = solve_ivp(
                rhs,
                (t, t1),
                [th, w],
                method="DOP853",
                rtol=rtol,
                atol=[1e-12, 1e-10 * span],
                events=stop,
                dense_output=True,
                max_step=T / 8,
            )
            self.pieces.append((t, float(sol.t[-1]), sol.sol, th, w))
            t, th, w = float(sol.t[-1]), float(sol.y[0, -1]), float(sol.y[1, -1])
            if sol.status == 1:
                w = 0.0
        self.starts = np.array([p[0] for p in self.pieces])

    def __call__(self, t: np.ndarray):
        t = np.atleast_1d(t)
        th = np.empty(t.size)
        w = np.empty(t.size)
        idx = np.clip(np.searchsorted(self.starts, t, side="right") - 1, 0, len(self.pieces) - 1)
        for j in np.unique(idx):
            sel = idx == j
            t0, t1, sol, th0, w0 = self.pieces[j]
            if sol is None:
                th[sel], w[sel] = th0, 0.0
            else:
                y = sol(np.clip(t[sel], t0, t1))
                th[sel], w[sel] = y[0], y[1]
        return th, w


class DCKinematics:
    """Shaft angles and speeds of three DC motors over a segment (constant voltages)."""

    def __init__(
        self, motor: DCMotor, d, t0: float, T: float, theta0, omega0, voltage, rtol: float = 1e-11
    ):
        V = np.asarray(voltage, float)
        self.V = V
        self.t0, self.T = t0, T
        th0 = np.asarray(theta0, float)
        w0 = np.asarray(omega0, float)
        self.shafts = [_Shaft(motor, d, t0, T, th0[i], w0[i], V[i], rtol) for i in range(3)]

    def __call__(self, t):
        t = np.asarray(t, float)
        tt = np.clip(t, self.t0, self.t0 + self.T).ravel()
        out = [sh(tt) for sh in self.shafts]
        th = np.stack([o[0] for o in out], axis=-1).reshape(t.shape + (3,))
        w = np.stack([o[1] for o in out], axis=-1).reshape(t.shape + (3,))
        return th, w

    def scalar(self, t: float):
        th, w = self(np.array([t]))
        return th[0], w[0]
