"""Motor command schedules: segments run one after the other."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class Segment:
    """One piece of a motor schedule.

    Parameters
    ----------
    duration : float
        Length of the segment [s] (> 0).
    omega : tuple of 3 floats
        Signed speeds of motors D, E, F [rad/s] (sense * |omega|); 0 = motor off. Ignored when
        ``voltage`` is given. With ideal motors theta_i = omega_i t' + phase_i, t' the time
        since the segment start (the masses start the segment at their phase offsets).
    phase : tuple of 3 floats
        Phase offsets of the three masses [rad].
    voltage : tuple of 3 floats or None
        Signed motor voltages [V] (needs ``motor=DCMotor(...)``).
    omega_end : tuple of 3 floats or None
        Ideal motors only: speeds at the end of the segment [rad/s]; the speed then ramps
        linearly from ``omega`` (a speed profile is a list of such segments with
        ``continuous=True``).
    continuous : bool
        Ideal motors only: keep the mass angles of the previous segment instead of starting
        at ``phase`` (for speed profiles).
    mode, direction : str or None, float
        The motion command the segment stands for ("translation" / "rotation"), used to
        project each cycle's step on the command's axis; None infers it from the senses.
    """

    duration: float
    omega: tuple[float, float, float] = (0.0, 0.0, 0.0)
    phase: tuple[float, float, float] = (0.0, 0.0, 0.0)
    voltage: tuple[float, float, float] | None = None
    omega_end: tuple[float, float, float] | None = None
    continuous: bool = False
    mode: str | None = None
    direction: float = 0.0

    def __post_init__(self):
        if not (
            isinstance(self.duration, int | float)
            and math.isfinite(self.duration)
            and self.duration > 0
        ):
            raise InputError(f"duration: must be a positive time [s] (got {self.duration!r})")
        for name in ("omega", "phase", "voltage", "omega_end"):
            v = getattr(self, name)
            if v is None:
                continue
            a = np.asarray(v, dtype=float)
            if a.shape != (3,) or not np.all(np.isfinite(a)):
                raise InputError(f"{name}: needs three finite numbers for D, E, F (got {v!r})")
            object.__setattr__(self, name, tuple(float(x) for x in a))

    def axis(self):
        """("translation", direction [deg]) or ("rotation", None) or (None, None)."""
        from ..geometry import _TRANSLATION_SENSES

        if self.mode == "rotation":
            return "rotation", None
        if self.mode == "translation":
            return "translation", float(self.direction)
        src = self.voltage if self.voltage is not None else self.omega
        s = tuple(int(np.sign(x)) for x in src)
        if len(set(s)) == 1 and s[0] != 0:
            return "rotation", None
        for key, pattern in _TRANSLATION_SENSES.items():
            if s == pattern:
                return "translation", float(key)
            if s == tuple(-x for x in pattern):
                return "translation", float((key + 180) % 360)
        return None, None


def segment(
    design,
    mode: str,
    omega: float,
    duration: float,
    direction: float = 0,
    reverse: bool = False,
    phase=(0.0, 0.0, 0.0),
    voltage: float | None = None,
) -> Segment:
    """A segment from a motion command (:func:`vibro_design.geometry.senses`).

    Parameters
    ----------
    design : Design or None
        Unused (kept for a uniform signature with other builders).
    mode : {"translation", "rotation"}
    omega : float
        Speed of the active motors [rad/s] (>= 0).
    duration : float
        [s]
    direction : {0, 120, 240}
        Translation direction [deg].
    reverse : bool
        Backwards (translation) or clockwise (rotation).
    phase : 3 floats
        Phase offsets [rad].
    voltage : float or None
        Voltage magnitude [V] for a DC motor model (applied with the senses).
    """
    from ..geometry import senses

    if not math.isfinite(omega) or omega < 0:
        raise InputError(f"omega: must be finite and >= 0 [rad/s] (got {omega!r})")
    s = senses(mode, direction, reverse)
    volt = None if voltage is None else tuple(float(voltage) * s)
    ax_dir = float(direction) if mode == "translation" else 0.0
    if mode == "translation" and reverse:
        ax_dir = (ax_dir + 180.0) % 360.0
    return Segment(
        duration=duration,
        omega=tuple(float(omega) * s),
        phase=tuple(phase),
        voltage=volt,
        mode=mode,
        direction=ax_dir,
    )


def speed_profile(times, omegas, phase=(0.0, 0.0, 0.0)) -> list[Segment]:
    """Piecewise-linear speed profile for ideal motors.

    Parameters
    ----------
    times : sequence of floats, increasing, starting at 0 [s]
    omegas : sequence of 3-tuples [rad/s], one per time
    phase : the phase offsets at t = 0 [rad]

    Returns
    -------
    list of Segment
        Ramps between consecutive knots, the mass angles continuous from one to the next.
    """
    times = list(times)
    omegas = [tuple(o) for o in omegas]
    if len(times) != len(omegas) or len(times) < 2:
        raise InputError("speed profile: needs at least two (time, omega) knots of equal count")
    segs = []
    for j in range(len(times) - 1):
        segs.append(
            Segment(
                duration=times[j + 1] - times[j],
                omega=omegas[j],
                omega_end=omegas[j + 1],
                phase=tuple(phase),
                continuous=j > 0,
            )
        )
    return segs
