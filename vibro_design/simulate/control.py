"""Closed-loop speed and phase control of the three DC motors.

The paper calls for closed-loop speed control: a DC motor at a steady voltage ripples by
about +-8 % within each turn (the eccentric's gravity torque m g r sin theta), wider than the
whole operating window of the paper's design. :class:`SpeedControl` describes a per-motor
sampled PI speed loop with a shared phase reference; :class:`Law` is its control law,
applied by :func:`.servo.run_loop` at every sample k / f_s and held (zero-order hold):

    omega_c = omega_ref + k_phase (theta_ref - theta_hat)         phase-synchronising loop
    e       = omega_c - omega_hat
    V_ff    = k <omega_ref> + (R / k) (J <alpha_ref> + T_f sign<omega_ref>
                                       + [m g r <sin theta>])
    V       = clip(V_ff + kp e + I, -V_max, V_max)
    I      += ki T_s e        unless V is saturated and e drives it further (anti-windup)

where <.> is the mean over the coming hold [t_k, t_k + T_s]: the reference is a plan, known
ahead, so the feed-forward of a ramp that ends within the hold stops with it.
``theta_ref = s_i Theta(t) + phi_i`` is the motors' shared phase reference: every motor
follows the same Theta (the ideal motors' kinematics of the schedule, ramps included) with
its sense s_i and the phase offset phi_i the cycle model assumes (zero, or designed ones),
so the phases between the motors are held, not only their speeds. The feed-forward V_ff is
the inverse of the motor's torque law (:meth:`DCMotor.voltage_for_torque`) for the
reference's speed and acceleration, friction and (optional, ``feedforward``) the gravity
torque: its mean over the hold at the angle expected then (the per-turn feed-forward). The
estimates theta_hat, omega_hat come from the sensor (:mod:`.sensor`).

The feedback needs a valid estimate (:mod:`.sensor`: an encoder's edges coming often
enough, and timed finely enough: a clock period or jitter not well below the edge interval
at the commanded speed never gives one, and :meth:`SpeedControl.check_sensor` refuses such
a sensor; :mod:`.loopfigures` records how much of the steady hold the feedback ran on, and
a run on the feed-forward alone is no closed loop that held the speed); until then, at low
speed, the drive runs on its feed-forward, the integrator held,
and the phase term acts only on a lag beyond one count (the angle estimate is bounded by the
count the shaft is in: a shaft that does not follow, e.g. one that does not start, raises
the voltage).

Start-up from rest: while the sensor sees the shaft at rest and the reference moves, the
voltage is at least the starting voltage ``V_start`` (0.8 V, Table 1) in the reference's
sense; below it a shaft swings up and sticks against its friction and the eccentric's
weight. A reference at rest (speed and acceleration zero) switches the motor off (V = 0,
integrator cleared): the shaft's friction (T_f > m g r) then holds it at any angle.

Default gains (:meth:`SpeedControl.resolved`, :mod:`.gains`) shape the loop on the motor's
high-frequency model omega / V = b / s, b = k / (R J): crossover omega_c, kp =
omega_c / b, ki = kp omega_c / 4, k_phase = omega_c / 6, with

    omega_c = min(2 pi f_s / 40,  LAG_PHASE / tau(omega_ref)),   LAG_PHASE = pi / 4

where tau is the lag of the sensor's speed estimate at the commanded speed
(:meth:`.sensor.Encoder.lag`: one edge interval 2 pi / (N |omega_ref|); zero for the ideal
and back-EMF sensors). The rule, from the phase margin: the loop gain is

    L(s) = (omega_c / s) (1 + omega_c / (4 s)) (1 + omega_c / (6 s)) exp(-s (T_s / 2 + tau))

(the phase term acts as a second integrator on the speed error; T_s / 2 the hold's delay; the
back-EMF pole k^2 / (R J) ~ 13 rad/s lies far below omega_c and is left out), |L(j omega_c)|
~ 1.05, so its phase margin is

    PM = pi / 2 - atan(1 / 4) - atan(1 / 6) - omega_c T_s / 2 - omega_c tau
       = 62.0 deg - omega_c tau                 at omega_c = 2 pi f_s / 40 (pi / 40 = 4.5 deg).

The T-method estimate is the mean speed over the last edge interval, held until the next
edge: it lags by about that interval (half of it from the mean, half from the hold). With a
12-count encoder at 2 kHz and the sample-rate crossover alone (50 Hz) the margin is gone
where omega_c tau > 62 deg, tau > 3.44 ms, below 1450 rpm (the estimate is fed back from
1000 rpm, edges within ``VALID_SAMPLES`` = 10 samples): there the loop oscillated (93 % at
1000 rpm, 19 % at 1390 rpm). The limit omega_c tau <= LAG_PHASE gives the sensor's lag at
most 45 deg of the 62: a margin of 62 - 45 = 17 deg where it binds (15.9 deg at the true
crossover, where |L| = 1, slightly above omega_c; up to 19 deg at the lower crossovers, whose
hold delay is smaller), near what the rule f_s / 40 left at the paper's speeds, 2184-2300
rpm (lag 40-42 deg: 20-22 deg), where it holds the speed to 0.05 %. As the lag and the
limit both scale with 1 / omega, the loop has the same shape at every speed below the limit
(its crossover 1.5 times the turn rate with 12 counts: the feedback holds the speed and the
phase, the feed-forward the in-turn ripple). With 12 counts at 2 kHz it binds below 2000
rpm (:meth:`SpeedControl.lag_limited_below`), the gains falling in proportion to the
commanded speed (kp, k_phase as omega_c; ki as omega_c^2); above, the rule is the sample
rate's alone, unchanged. The gains follow the reference's speed sample by sample (ramps
included); the estimate is fed back once edges come within ``VALID_SAMPLES`` samples or
``VALID_INTERVALS`` edge intervals of the commanded speed, whichever is longer
(:meth:`.sensor.EncoderEstimator.expect`, whatever the gains): the feedback whose
crossover the lag limits takes the estimate at any speed, where before it waited for edges
within 10 samples and below 1000 rpm never came (the feed-forward alone drifted: 107 % at
800 rpm). Explicit
gains (``kp``, ``ki``, ``k_phase`` given, e.g. from ``vibro-design tune``, which searches
around this rule at its slowest speed, :mod:`.tune`) are applied as given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError
from .gains import (
    LAG_PHASE,
    crossover,
    gains_text,
    integral_gain,
    model_volts,
    rate_crossover,
    rule_gains,
)
from .sensor import Encoder

TWO_PI = 2.0 * math.pi
TABLE1_STARTING_VOLTAGE = 0.8  # [V]


@dataclass(frozen=True)
class SpeedControl:
    """Settings of the closed-loop motor drive.

    Parameters
    ----------
    kp : float or None
        Proportional gain [V s/rad] (None: the default rule, see module docstring).
    ki : float or None
        Integral gain [V/rad].
    k_phase : float or None
        Phase-loop gain [1/s]: rad/s of speed command per rad of phase error.
    sample_rate : float
        Sampling rate of the controller f_s [Hz] (zero-order hold between samples).
    sensor : Encoder, BackEMF or IdealSensor
        What the controller measures (:mod:`.sensor`).
    feedforward : bool
        Per-turn feed-forward of the gravity torque m g r sin(theta).
    V_start : float
        Starting voltage applied while the shaft is at rest [V] (Table 1: 0.8 V).
    headroom : float
        Fraction of the motor's acceleration (at full voltage, against friction and the
        eccentric's weight) that the reference ramps use, in (0, 1].
    seed : int
        Seed of the sensor noise.
    model_error : float
        The simulated motor differs from the controller's model (the identified one) by
        this relative amount: friction and rotor inertia larger, torque constant smaller
        (negative: the reverse; :func:`.tune.mismatch`). 0: the model is exact.
    scheduled : bool
        The gains are the default rule's, following the commanded speed (the crossover
        limited by the sensor's lag, :func:`crossover`); ``kp``, ``ki``, ``k_phase`` are
        then the rule's at high speed (set by :meth:`resolved`; False: applied as given).
        :meth:`gains_at` gives the gains in effect at a speed.
    model_volts : float or None
        R J / k of the controller's model [V s^2/rad] (:func:`model_volts`), set by
        :meth:`resolved`: the scheduled gains' rule (:func:`rule_gains`).
    """

    kp: float | None = None
    ki: float | None = None
    k_phase: float | None = None
    sample_rate: float = 2000.0
    sensor: object = field(default_factory=Encoder)
    feedforward: bool = True
    V_start: float = TABLE1_STARTING_VOLTAGE
    headroom: float = 0.5
    seed: int = 0
    model_error: float = 0.0
    scheduled: bool = False
    model_volts: float | None = None

    def __post_init__(self):
        for name in ("kp", "ki", "k_phase"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v >= 0):
                raise InputError(f"{name} {v:g}: must be a finite gain >= 0", name)
        if not (math.isfinite(self.sample_rate) and 10.0 <= self.sample_rate <= 1e6):
            from ..units import frequency_text

            shown = frequency_text(self.sample_rate) if math.isfinite(self.sample_rate) else ""
            raise InputError(
                f"sample_rate {shown or self.sample_rate}: must lie in [10 Hz, 1 MHz]",
                "sample_rate",
            )
        if not (0.0 < self.headroom <= 1.0):
            raise InputError(f"headroom {self.headroom:g}: must lie in (0, 1]", "headroom")
        if not (math.isfinite(self.V_start) and self.V_start >= 0):
            raise InputError(f"V_start {self.V_start:g} V: must be >= 0", "V_start")
        if not (math.isfinite(self.model_error) and abs(self.model_error) < 0.5):
            raise InputError(
                f"model_error {self.model_error:g}: must lie in (-0.5, 0.5)", "model_error"
            )

    def resolved(self, motor, J: float) -> SpeedControl:
        """The settings with the default gains filled in for a motor of inertia J [kg m^2].

        All three gains by the default rule (none given): its high-speed values, and
        ``scheduled`` (the loop lowers them where the sensor's lag limits the crossover,
        :meth:`gains_at`). A gain given is kept; the others are the sample rate's rule
        (f_s / 40) and nothing is scheduled.
        """
        if self.scheduled:
            return (
                self
                if self.model_volts is not None
                else replace(self, model_volts=model_volts(motor, J))
            )
        volts = model_volts(motor, J)
        wc = rate_crossover(self.sample_rate)
        kp0, ki0, kph0 = (float(g) for g in rule_gains(volts, wc))
        scheduled = self.kp is None and self.ki is None and self.k_phase is None
        kp = kp0 if self.kp is None else self.kp
        ki = float(integral_gain(kp, wc)) if self.ki is None else self.ki
        kph = kph0 if self.k_phase is None else self.k_phase
        return replace(self, kp=kp, ki=ki, k_phase=kph, scheduled=scheduled, model_volts=volts)

    def gains_at(self, omega):
        """The gains in effect at commanded speeds omega [rad/s] (resolved settings).

        Scheduled (the default rule): :func:`rule_gains` at the crossover :func:`crossover`
        of each speed; otherwise the gains as given, at every speed.

        Returns
        -------
        kp, ki, k_phase : arrays
            [V s/rad], [V/rad], [1/s], the shape of ``omega``.
        """
        omega = np.asarray(omega, float)
        if self.scheduled:
            wc = crossover(self.sample_rate, self.sensor, omega)
            return rule_gains(self.model_volts, wc)
        if self.kp is None:
            raise InputError("speed control: gains not resolved (SpeedControl.resolved)")
        return tuple(np.full(omega.shape, float(g)) for g in (self.kp, self.ki, self.k_phase))

    def lag_limited_below(self) -> float:
        """The commanded speed [rad/s] below which the default rule's crossover is limited by
        the sensor's lag (0: never, a sensor without lag)."""
        tau1 = float(self.sensor.lag(1.0))  # the lag at 1 rad/s; it scales as 1 / omega
        return rate_crossover(self.sample_rate) * tau1 / LAG_PHASE

    def check_sensor(self, omega: float) -> None:
        """InputError (parameter ``sensor``) when the sensor cannot measure the commanded
        speed omega [rad/s]: an encoder whose clock period or jitter is not well below its
        edge interval there, a back-EMF estimate whose noise is not well below the speed
        (:meth:`.sensor.Encoder.unresolved`, :meth:`.sensor.BackEMF.unresolved`)."""
        why = self.sensor.unresolved(float(abs(omega)))
        if why is not None:
            raise InputError(f"sensor {self.sensor.name}: {why}", "sensor")

    def _speeds(self, omega) -> list:
        """The distinct commanded speeds [rad/s] (> 0), slowest first, with the gains in
        effect at each: [(omega, (kp, ki, k_phase), crossover or None)]; speeds with the
        same gains merged into the slowest of them."""
        w = np.unique(np.abs(np.asarray(omega, float)).ravel())
        w = w[w > 0]
        if w.size == 0 or self.kp is None:
            return []
        kp, ki, kph = self.gains_at(w)
        wc = crossover(self.sample_rate, self.sensor, w) if self.scheduled else None
        rows = []
        for i in range(w.size):
            g = (float(kp[i]), float(ki[i]), float(kph[i]))
            if rows and rows[-1][1] == g:
                rows[-1][0].append(float(w[i]))
                continue
            rows.append(([float(w[i])], g, None if wc is None else float(wc[i])))
        return rows

    def describe(self, omega=None) -> str:
        """One line: the gains in effect at the commanded speeds ``omega`` [rad/s] (float or
        array; None: the rule, without a speed), rate, sensor, feed-forward."""
        from ..units import frequency_text

        g = gains_text(self, omega)
        ff = "gravity feed-forward" if self.feedforward else "no gravity feed-forward"
        me = f", motor {self.model_error:+.0%} off its model" if self.model_error else ""
        return (
            f"PI speed loop with phase sync ({g}), {frequency_text(self.sample_rate, ' ')}, "
            f"{self.sensor.describe()}, {ff}{me}"
        )

    def as_dict(self, omega=None) -> dict:
        """Plain data (SI) for JSON; ``omega``: the commanded speeds [rad/s].

        ``kp_V_s_rad``, ``ki_V_rad``, ``k_phase_1_s``: the gains in effect at the commanded
        speeds when they are one set (fixed gains, or the rule's at one speed or at speeds
        above its lag limit), else null; ``gains``: the set in effect at each commanded speed
        (``crossover_rad_s``: the rule's, null for fixed gains); ``sensor``: the text
        :func:`.sensor.parse_sensor` reads back to the sensor.
        """
        rows = self._speeds(omega) if omega is not None else []
        one = None
        if not self.scheduled:
            one = (self.kp, self.ki, self.k_phase)
        elif len(rows) == 1:
            one = rows[0][1]
        return {
            "law": "pi+phase",
            "kp_V_s_rad": None if one is None else one[0],
            "ki_V_rad": None if one is None else one[1],
            "k_phase_1_s": None if one is None else one[2],
            "gains": [
                {
                    "omega_rad_s": w,
                    "kp_V_s_rad": g[0],
                    "ki_V_rad": g[1],
                    "k_phase_1_s": g[2],
                    "crossover_rad_s": wc,
                }
                for ws, g, wc in rows
                for w in ws
            ],
            "sample_rate_hz": self.sample_rate,
            "sensor": self.sensor.name,
            "sensor_description": self.sensor.describe(),
            "feedforward": self.feedforward,
            "V_start_V": self.V_start,
            "headroom": self.headroom,
            "seed": self.seed,
            "model_error": self.model_error,
            "gains_scheduled": self.scheduled,
            "lag_limited_below_rad_s": self.lag_limited_below() if self.scheduled else None,
        }

    # ------------------------------------------------------------------ reference ramps
    def ramp_accel(self, motor, J: float, mgr: float, omega: float) -> tuple[float, float]:
        """Spin-up and braking accelerations of the reference at a speed [rad/s^2].

        ``headroom`` times what full voltage gives against friction and the eccentric's
        weight at its worst: spin-up (k (V_max - k omega) / R - T_f - m g r) / J at the top
        speed; braking (k V_max / R + T_f - m g r) / J at rest (the back-EMF only helps).
        """
        up = (motor.k * (motor.V_max - motor.k * abs(omega)) / motor.R - motor.T_f - mgr) / J
        down = (motor.k * motor.V_max / motor.R + motor.T_f - mgr) / J
        if up <= 0:
            raise InputError(
                f"omega {abs(omega):.4g} rad/s: beyond what the motor reaches at "
                f"{motor.V_max:g} V against its friction and the eccentric's weight",
                "omega",
            )
        return self.headroom * up, self.headroom * down


class Law:
    """The sampled control law of a batch of motors (see module docstring).

    Parameters
    ----------
    motor : DCMotor
        The controller's model of the motor (its feed-forward).
    J, mgr : float
        The model's inertia [kg m^2] and gravity torque amplitude m g r [N m].
    ctrl : SpeedControl
        Resolved settings (gains filled in).
    gains : (kp, ki, k_phase) arrays, optional
        Per-motor gains instead of the settings' (a batch of candidates: the tuning).
        Without them, settings with ``scheduled`` gains follow the default rule at the
        reference's speed (:func:`.gains.default_gains`) sample by sample.
    """

    def __init__(self, motor, J: float, mgr: float, ctrl: SpeedControl, gains=None):
        self.m, self.J, self.mgr, self.c = motor, J, mgr, ctrl
        self.Ts = 1.0 / ctrl.sample_rate
        self.kp, self.ki, self.k_phase = (
            gains if gains is not None else (ctrl.kp, ctrl.ki, ctrl.k_phase)
        )
        self.scheduled = gains is None and ctrl.scheduled
        if self.scheduled and ctrl.model_volts is None:  # scheduled by hand: the model's rule
            self.c = ctrl = replace(ctrl, model_volts=model_volts(motor, J))
        counts = getattr(ctrl.sensor, "counts", None)
        self.dead = TWO_PI / counts if counts else 0.0  # the angle resolution [rad]

    def __call__(self, t, th_h, om_h, moving, valid, reference, state):
        m, c, Ts = self.m, self.c, self.Ts
        th_r, om_r = reference.scalar(t)
        th_n, om_n = reference.scalar(t + Ts)
        th_m = reference.scalar(t + 0.5 * Ts)[0]
        w_mean = (th_n - th_r) / Ts  # the reference over the coming hold
        a_mean = (om_n - om_r) / Ts
        active = (np.abs(th_n - th_r) > 0.0) | (om_r != 0.0)
        sgn = np.sign(w_mean)
        kp, ki, k_phase = self.kp, self.ki, self.k_phase
        if self.scheduled:
            kp, ki, k_phase = c.gains_at(om_r)
        lag = th_r - th_h
        # without a valid speed estimate (slow start) only a lag beyond the sensor's angle
        # resolution (a shaft that does not follow) acts, and the integrator holds
        lag = np.where(valid, lag, np.sign(lag) * np.maximum(np.abs(lag) - self.dead, 0.0))
        e = k_phase * lag + np.where(valid, om_r - om_h, 0.0)
        torque = self.J * a_mean + m.T_f * sgn
        if c.feedforward:
            # the mean gravity torque over the hold: at the angle expected in its middle
            # (estimated, or, while the estimate is not valid yet, the reference's), times
            # the mean of a sine over the hold's sweep
            mid = np.where(valid, th_h + (th_m - th_r), th_m)
            sweep = np.sinc((th_n - th_r) / TWO_PI)
            torque = torque + self.mgr * np.sin(mid) * sweep
        Vu = m.voltage_for_torque(torque, w_mean) + kp * e + state.integral
        V = np.clip(Vu, -m.V_max, m.V_max)
        hold = ((Vu > m.V_max) & (e > 0)) | ((Vu < -m.V_max) & (e < 0)) | ~valid
        state.integral = np.where(active, state.integral + np.where(hold, 0.0, ki * Ts * e), 0.0)
        rest = active & ~moving & (V * sgn < c.V_start)
        V = np.where(rest, sgn * c.V_start, V)
        return np.where(active, V, 0.0)


def initial_state(ctrl: SpeedControl, theta0, t0: float = 0.0):
    """Loop state of shafts at rest at the angles theta0 [rad] at time t0 [s]."""
    from .servo import LoopState

    th0 = np.array(theta0, float)
    rng = np.random.default_rng(ctrl.seed)
    z = np.zeros_like(th0)
    k0 = int(math.ceil(t0 * ctrl.sample_rate - 1e-9))
    est = ctrl.sensor.estimator(th0, t0, rng, 1.0 / ctrl.sample_rate)
    return LoopState(th0.copy(), z.copy(), z.copy(), z.copy(), est, k0)


def spin_up_reference(design, motor, ctrl: SpeedControl, segment):
    """The reference of a run from rest: a linear ramp to the segment's speeds, then a hold.

    The ramp uses at most ``ctrl.headroom`` of the motor's acceleration (:meth:`ramp_accel`)
    and ends at a sample instant; the hold lasts to the end of the segment's duration, which
    includes the ramp.

    Parameters
    ----------
    design : Design
    motor : DCMotor
    ctrl : SpeedControl
    segment : Segment
        The commanded speeds, phases and duration.

    Returns
    -------
    list of Segment
        [ramp, hold].

    Raises
    ------
    InputError
        A speed of zero, beyond the motor's reach, a duration shorter than the ramp, or a
        sensor that cannot measure the commanded speed (:meth:`SpeedControl.check_sensor`).
    """
    J = motor.inertia(design)
    mgr = design.m * design.g * design.r
    w = float(np.abs(segment.omega).max())
    if w <= 0:
        raise InputError("omega: a closed-loop run needs a speed > 0", "omega")
    ctrl.check_sensor(w)  # a sensor that cannot time its edges there: no closed loop
    up, _ = ctrl.ramp_accel(motor, J, mgr, w)
    ts = 1.0 / ctrl.sample_rate
    t_up = math.ceil(w / up / ts - 1e-9) * ts  # full speed at a sample instant
    if segment.duration <= t_up:
        raise InputError(
            f"duration {segment.duration:g} s: shorter than the spin-up from rest "
            f"({t_up * 1e3:.1f} ms at {ctrl.headroom:.0%} of the motor's acceleration)",
            "duration",
        )
    zero = (0.0, 0.0, 0.0)
    ramp = replace(segment, duration=t_up, omega=zero, omega_end=segment.omega, continuous=False)
    hold = replace(segment, duration=segment.duration - t_up, omega_end=None, continuous=True)
    return [ramp, hold]
