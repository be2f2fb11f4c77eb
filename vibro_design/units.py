"""Quantities with units at the edges, SI floats inside.

A small parser, so that start-up stays fast (no pint). A bare number is taken as SI.

Examples
--------
>>> parse("2mm", "length")
0.002
>>> round(parse("2250rpm", "angular_speed"), 4)
235.6194
"""

from __future__ import annotations

import math
import re

from .errors import InputError

#: unit -> (dimension, factor to SI)
UNITS: dict[str, tuple[str, float]] = {
    # length [m]
    "m": ("length", 1.0),
    "cm": ("length", 1e-2),
    "mm": ("length", 1e-3),
    "um": ("length", 1e-6),
    "µm": ("length", 1e-6),
    "nm": ("length", 1e-9),
    # mass [kg]
    "kg": ("mass", 1.0),
    "g": ("mass", 1e-3),
    "mg": ("mass", 1e-6),
    # angle [rad]
    "rad": ("angle", 1.0),
    "mrad": ("angle", 1e-3),
    "urad": ("angle", 1e-6),
    "µrad": ("angle", 1e-6),
    "nrad": ("angle", 1e-9),  # fmt.angle prints angles below 1 µrad in nrad
    "deg": ("angle", math.pi / 180.0),
    # angular speed [rad/s]
    "rad/s": ("angular_speed", 1.0),
    "rpm": ("angular_speed", 2.0 * math.pi / 60.0),
    "Hz": ("angular_speed", 2.0 * math.pi),
    "mrad/s": ("angular_speed", 1e-3),  # the platform's rotation speed
    "urad/s": ("angular_speed", 1e-6),
    "µrad/s": ("angular_speed", 1e-6),
    "nrad/s": ("angular_speed", 1e-9),
    # time [s]
    "s": ("time", 1.0),
    "ms": ("time", 1e-3),
    "us": ("time", 1e-6),
    "µs": ("time", 1e-6),
    "ns": ("time", 1e-9),
    # velocity [m/s]
    "m/s": ("velocity", 1.0),
    "mm/s": ("velocity", 1e-3),
    "um/s": ("velocity", 1e-6),
    "µm/s": ("velocity", 1e-6),
    "nm/s": ("velocity", 1e-9),
    # voltage [V]
    "V": ("voltage", 1.0),
    "mV": ("voltage", 1e-3),
    # moment of inertia [kg m^2]
    "kg*m^2": ("inertia", 1.0),
    "g*cm^2": ("inertia", 1e-7),
    "g*mm^2": ("inertia", 1e-9),
    # acceleration [m/s^2]
    "m/s^2": ("acceleration", 1.0),
    # area [m^2]
    "m^2": ("area", 1.0),
    "cm^2": ("area", 1e-4),
    "mm^2": ("area", 1e-6),
}

#: frequency unit -> factor to Hz, for a frequency [Hz] (a timer's clock, a sampling rate): the
#: dimension ``frequency`` reads these, as :data:`UNITS`' ``Hz`` is a speed (2 pi rad/s)
FREQUENCY_UNITS: dict[str, float] = {"Hz": 1.0, "kHz": 1e3, "MHz": 1e6, "GHz": 1e9}

#: dimension -> SI unit name (for messages and tables)
SI_UNIT = {
    "length": "m",
    "mass": "kg",
    "angle": "rad",
    "angular_speed": "rad/s",
    "time": "s",
    "velocity": "m/s",
    "voltage": "V",
    "inertia": "kg*m^2",
    "acceleration": "m/s^2",
    "area": "m^2",
    "frequency": "Hz",
    "dimensionless": "1",
}

_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


_FRACTION = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*/\s*(.+?)\s*$")


def parse(value: str | float | int, dimension: str, name: str = "value") -> float:
    """Convert a quantity to SI.

    Parameters
    ----------
    value : str or float
        ``"2mm"``, ``"2250 rpm"``, ``"0.2mrad"`` or a bare number (taken as SI); a
        dimensionless value may be a fraction, ``"1/6"``.
    dimension : str
        Expected dimension, one of the keys of :data:`SI_UNIT`.
    name : str
        Name of the input: messages start with it (and carry it as the parameter).

    Returns
    -------
    float
        The value in SI units (finite).

    Raises
    ------
    InputError
        Unknown unit, a unit of another dimension, text that is not a number, a division by
        zero, a value that is not finite.
    """
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        shown = str(value).lower() if isinstance(value, bool) else repr(value)  # TOML's spelling
        raise InputError(f"{name}: expected a number, got {shown}", name)
    if isinstance(value, int | float):
        x = float(value)
    elif dimension == "dimensionless":
        x = _dimensionless(value, name)
    else:
        match = _NUMBER.match(value)
        if not match:
            raise InputError(f"{name}: {value!r} is not a number with an optional unit", name)
        number, unit = match.groups()
        x = float(number)
        units = _units(dimension)
        if unit not in units:  # the tool's own way of printing it: "g mm²", "kg·m^2"
            unit = re.sub(r"\s*[·*\s]\s*", "*", unit.replace("²", "^2"))
        if unit:
            if unit not in units and unit in UNITS:  # a unit of another dimension: say which
                units = UNITS
            if unit not in units:
                known = ", ".join(u for u, (d, _) in units.items() if d == dimension)
                raise InputError(
                    f"{name}: unknown unit {unit!r} in {value!r}"
                    + (f" (use one of: {known})" if known else ""),
                    name,
                )
            unit_dim, factor = units[unit]
            if unit_dim != dimension:
                raise InputError(
                    f"{name}: unit {unit!r} is {_article(unit_dim)}, "
                    f"but {name} is {_article(dimension)} [{SI_UNIT[dimension]}]",
                    name,
                )
            x *= factor
    if not math.isfinite(x):
        raise InputError(f"{name}: {value!r} is not finite", name)
    return x


def _units(dimension: str) -> dict[str, tuple[str, float]]:
    """The units ``parse`` reads for ``dimension``: unit -> (dimension, factor to SI)."""
    if dimension == "frequency":
        return {u: ("frequency", f) for u, f in FREQUENCY_UNITS.items()}
    return UNITS


def frequency_text(x: float, sep: str = "") -> str:
    """A frequency [Hz] in its largest unit of at least 1, as typed (1e6 -> ``"1MHz"``), or
    with ``sep`` between number and unit (``"1 MHz"``)."""
    big = [u for u, f in FREQUENCY_UNITS.items() if abs(x) >= f]
    unit = max(big, key=FREQUENCY_UNITS.get) if big else "Hz"
    return f"{x / FREQUENCY_UNITS[unit]:g}{sep}{unit}"


#: time unit -> factor to s, for a time's text (:func:`time_text`; :func:`parse` reads it
#: back as typed, ``us`` for µs)
TIME_UNITS = {u: f for u, (d, f) in UNITS.items() if d == "time" and u != "µs"}


def time_text(x: float, sep: str = "", micro: str = "µ", digits: int = 6) -> str:
    """A time [s] in its largest unit of at least 1 (as :func:`frequency_text` a frequency):
    1e-9 -> ``"1ns"``, 1e-3 -> ``"1ms"``, 1.0 -> ``"1s"``; ``sep`` between number and unit,
    ``micro`` the spelling of µ (``"u"``: as typed), ``digits`` significant digits at most."""
    big = [u for u, f in TIME_UNITS.items() if abs(x) >= f]
    unit = max(big, key=TIME_UNITS.get) if big else "ns"
    return f"{x / TIME_UNITS[unit]:.{digits}g}{sep}{unit.replace('u', micro)}"


def _dimensionless(text: str, name: str) -> float:
    """A bare number or a fraction ``p/q`` (``"1/6"``)."""
    frac = _FRACTION.match(text)
    match = _NUMBER.match(text)
    if frac:
        num = float(frac.group(1))
        den = _NUMBER.match(frac.group(2))
        if den and not den.group(2):
            if float(den.group(1)) == 0.0:
                raise InputError(f"{name}: {text!r} divides by zero", name)
            return num / float(den.group(1))
    elif match and not match.group(2):
        return float(match.group(1))
    raise InputError(f"{name}: {text!r} is not a number", name)


def _article(dimension: str) -> str:
    """'a length', 'an angular speed'."""
    words = dimension.replace("_", " ")
    return ("an " if words[0] in "aeiou" else "a ") + words


def fmt(x: float, unit: str, digits: int = 4) -> str:
    """Format an SI value in a display unit, e.g. ``fmt(0.002, "mm") == "2 mm"``."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    _, factor = UNITS[unit]
    return f"{x / factor:.{digits}g} {unit}"


def rpm(omega: float) -> float:
    """Angular speed [rad/s] -> [rpm]."""
    return omega * 60.0 / (2.0 * math.pi)


def from_rpm(n: float) -> float:
    """Angular speed [rpm] -> [rad/s]."""
    return n * 2.0 * math.pi / 60.0
