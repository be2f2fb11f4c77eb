"""Settings shared by every stage: the safety margin and the speed-control precision.

Defined and validated here once; the limits, metrics, optimiser, control and report all take
them from here, and the command line's ``--margin`` / ``--delta-omega`` options call the same
checks.
"""

from __future__ import annotations

import math

from .errors import InputError

#: omega_max = (1 - MARGIN) x the first limit (README, "Definitions") [-]
MARGIN = 0.05
#: default speed-control precision delta_omega, 5 rpm [rad/s]
DELTA_OMEGA = 5.0 * 2.0 * math.pi / 60.0
#: version of the model's numbers: bump it whenever a change moves any computed value, so
#: that stored results keyed on it (study points) are recomputed
MODEL_VERSION = "2"


def check_margin(margin) -> float:
    """The margin as a float in [0, 1); :class:`InputError` naming ``margin`` otherwise."""
    try:
        v = float(margin)
    except (TypeError, ValueError):
        raise InputError(f"margin {margin!r}: must be a number in [0, 1)", "margin") from None
    if not (math.isfinite(v) and 0.0 <= v < 1.0):
        raise InputError(f"margin {v:g}: must lie in [0, 1)", "margin")
    return v


def check_delta_omega(delta_omega) -> float:
    """The speed-control precision as a positive float [rad/s]."""
    try:
        v = float(delta_omega)
    except (TypeError, ValueError):
        raise InputError(
            f"delta_omega {delta_omega!r}: must be a speed > 0 [rad/s]", "delta_omega"
        ) from None
    if not (math.isfinite(v) and v > 0):
        rpm = f" ({v * 30 / math.pi:.6g} rpm)" if math.isfinite(v) else ""
        raise InputError(f"delta_omega {v:.6g} rad/s{rpm}: must be > 0", "delta_omega")
    return v
