"""The default gains of the closed-loop speed drive, and their words.

The rule (derived in :mod:`.control`'s docstring): a crossover omega_c set by the sample rate,
f_s / :data:`CROSSOVER_SAMPLES`, and lowered where the sensor's lag would take more than
:data:`LAG_PHASE` of phase there (:func:`crossover`); kp = omega_c R J / k, ki = kp omega_c / 4,
k_phase = omega_c / 6 (:func:`rule_gains`). :func:`gains_text` says the gains a
:class:`.control.SpeedControl` applies at its commanded speeds.
"""

from __future__ import annotations

import math

import numpy as np

from .. import fmt

TWO_PI = 2.0 * math.pi
#: the default crossover is the sample rate over this (f_s / 40: the hold's delay costs
#: pi / 40 = 4.5 deg of phase there)
CROSSOVER_SAMPLES = 40.0
#: the phase [rad] the sensor's lag may take at the default crossover: omega_c tau <= pi / 4
#: leaves the default loop a phase margin of about 16 deg at least (module docstring)
LAG_PHASE = math.pi / 4


def rate_crossover(sample_rate: float) -> float:
    """The sample rate's crossover 2 pi f_s / :data:`CROSSOVER_SAMPLES` [rad/s]."""
    return TWO_PI * sample_rate / CROSSOVER_SAMPLES


def crossover(sample_rate: float, sensor, omega) -> np.ndarray:
    """The default rule's crossover at commanded speeds (module docstring) [rad/s].

    Parameters
    ----------
    sample_rate : float
        The controller's rate f_s [Hz].
    sensor : Encoder, BackEMF or IdealSensor
        Its estimate's lag (:meth:`lag`) limits the crossover.
    omega : float or array
        Commanded speeds [rad/s] (their magnitude counts; 0: no feedback, crossover 0 with
        an encoder).

    Returns
    -------
    array
        min(2 pi f_s / 40, LAG_PHASE / tau(omega)) [rad/s], the shape of ``omega``.
    """
    tau = np.asarray(sensor.lag(np.abs(np.asarray(omega, float))), float)
    with np.errstate(divide="ignore"):  # no lag: LAG_PHASE / 0 = inf, the rate's alone
        return np.minimum(rate_crossover(sample_rate), LAG_PHASE / tau)


def model_volts(motor, J: float) -> float:
    """R J / k of the controller's model [V s^2/rad]: the voltage per unit acceleration of
    its high-frequency model omega / V = b / s (b = k / (R J), module docstring)."""
    return motor.R * J / motor.k


def rule_gains(volts: float, wc):
    """The default rule's gains at the crossover wc (module docstring): kp = omega_c / b,
    ki = kp omega_c / 4, k_phase = omega_c / 6.

    Parameters
    ----------
    volts : float
        R J / k of the model [V s^2/rad] (:func:`model_volts`; 1 / b).
    wc : float or array
        Crossovers omega_c [rad/s] (:func:`crossover`).

    Returns
    -------
    kp, ki, k_phase : arrays
        [V s/rad], [V/rad], [1/s], the shape of ``wc``.
    """
    wc = np.asarray(wc, float)
    kp = wc * volts
    return kp, integral_gain(kp, wc), wc / 6.0


def integral_gain(kp, wc):
    """The rule's integral gain of a proportional gain kp [V s/rad] at the crossover wc
    [rad/s]: kp omega_c / 4 [V/rad] (its zero a quarter of the crossover)."""
    return kp * wc / 4.0


def default_gains(motor, J: float, sample_rate: float, sensor, omega=math.inf):
    """The default rule's gains at commanded speeds (module docstring).

    Parameters
    ----------
    motor : DCMotor
        The controller's model (k [V s/rad], R [ohm]).
    J : float
        Its inertia with the eccentric [kg m^2].
    sample_rate : float
        [Hz]
    sensor : Encoder, BackEMF or IdealSensor
    omega : float or array
        Commanded speeds [rad/s] (default: infinite, the sample rate's rule alone).

    Returns
    -------
    kp, ki, k_phase : arrays
        [V s/rad], [V/rad], [1/s].
    """
    return rule_gains(model_volts(motor, J), crossover(sample_rate, sensor, omega))


def gains_text(ctrl, omega) -> str:
    """The gains of :meth:`.control.SpeedControl.describe` in words: those ``ctrl`` applies
    at the commanded speeds ``omega`` [rad/s] (None: the rule's, said as following the
    speed)."""

    def gains(g):
        return f"kp {g[0]:.4g} V s/rad, ki {g[1]:.4g} V/rad, k_phase {g[2]:.4g} 1/s"

    below = ctrl.lag_limited_below()
    rate = rate_crossover(ctrl.sample_rate)
    f_rate = f"f_s / {CROSSOVER_SAMPLES:g} = {rate / TWO_PI:.4g} Hz"
    if ctrl.kp is None:  # not resolved for a motor: the rule alone
        text = f"default gains: crossover {f_rate}"
        if below > 0:
            text += f", lowered below {fmt.rpm(below, 0)} for the sensor's lag"
        return text
    if not ctrl.scheduled:
        return gains((ctrl.kp, ctrl.ki, ctrl.k_phase))
    rows = ctrl._speeds(omega) if omega is not None else []
    if not rows:
        text = f"default gains {gains((ctrl.kp, ctrl.ki, ctrl.k_phase))}, crossover {f_rate}"
        if below > 0:
            text += f", above {fmt.rpm(below, 0)}; lowered below it for the sensor's lag"
        return text
    parts = []
    for ws, g, wc in rows:
        at = (
            " and ".join(fmt.rpm(w) for w in ws)
            if len(ws) <= 2
            else (f"{fmt.rpm(ws[0])} to {fmt.rpm(ws[-1])}")
        )
        if wc < rate:
            how = (
                f"crossover {wc / TWO_PI:.4g} Hz, lowered from {f_rate} for the sensor's "
                f"lag below {fmt.rpm(below, 0)}"
            )
        elif below > 0:
            how = f"crossover {f_rate}: the sensor's lag lowers it only below {fmt.rpm(below, 0)}"
        else:
            how = f"crossover {f_rate}"
        parts.append(f"at {at}: {gains(g)}, {how}")
    return "default gains " + "; ".join(parts)
