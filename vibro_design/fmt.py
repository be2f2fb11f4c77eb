"""Display strings of numbers for people: units (rpm, nm, µm, mm/s, g, mm), used by the
report, the command tables and the messages alike.

SI numbers in, text out; a missing or non-finite number prints as "—". Lengths below 1 µm
print in nm, so that a resolution reads 7.22 nm and not 0.00722 µm. One spelling of the
micro sign everywhere: µ.
"""

from __future__ import annotations

import math
from numbers import Real

RPM = 60.0 / (2.0 * math.pi)  #: rad/s -> rpm

#: display unit and factor per design parameter
DISPLAY = {
    "r": ("mm", 1e3),
    "m": ("g", 1e3),
    "M": ("g", 1e3),
    "l": ("mm", 1e3),
    "h_o": ("mm", 1e3),
    "a": ("", 1.0),
    "mu": ("", 1.0),
    "I": ("g mm²", 1e9),  # as `range` prints it (6250 g mm², not 6.25e-06 kg m²)
    "omega_motor_max": ("rpm", RPM),
    "g": ("m/s²", 1.0),
}
#: how the report writes a parameter's symbol
SYMBOL = {"h_o": "h_o", "mu": "μ", "omega_motor_max": "ω_motor,max"}


def missing(x) -> bool:
    """Whether ``x`` prints as "—": anything but a finite real number.

    A real number is any :class:`numbers.Real`: int, float, Fraction and NumPy's integer
    and floating scalars (``np.float32``, ``np.int32``, ...), which numpy registers there
    without importing it here. Missing: None, NaN, ±inf, a number too large for a float,
    and anything that is not a real number (a string, a complex number, a bool or
    ``np.bool_``: a flag is not a quantity, and True would print as "1").
    """
    if isinstance(x, bool) or not isinstance(x, Real):
        return True
    try:
        return not math.isfinite(x)
    except OverflowError:  # an int beyond a float's range cannot be formatted as one
        return True


def num(x, digits: int = 4) -> str:
    """A plain number with ``digits`` significant digits (any real number: a Fraction too,
    which Python 3.11's format does not take as "g")."""
    return "—" if missing(x) else f"{float(x) + 0.0:.{digits}g}"  # + 0.0: never "-0"


def sig(x, digits: int = 4) -> str:
    """``x`` with ``digits`` significant digits, trailing zeros kept and never an exponent
    (4.8 -> "4.800", 148 -> "148.0", 12345 -> "12340"; zero "0", unsigned): numbers that
    stand side by side in a row or a column show the same precision; "—" when missing."""
    if missing(x):
        return "—"
    v = float(f"{float(x):.{digits}g}") + 0.0  # rounded first: 9.9996 -> 10.00, not 9.9996
    if v == 0.0:
        return "0"
    decimals = max(digits - 1 - math.floor(math.log10(abs(v))), 0)
    return f"{v:.{decimals}f}"


def _digits(v: float, digits: int, zeros: bool) -> str:
    """``v`` to ``digits`` significant digits: trailing zeros kept (:func:`sig`) or not."""
    return sig(v, digits) if zeros else f"{v:.{digits}g}"


def fixed(x, digits: int, unit: str = "", scale: float = 1.0) -> str:
    """``x * scale`` with ``digits`` decimals and its unit; a value that rounds to zero
    prints unsigned ("0.00000 mrad", not "-0.00000 mrad"); "—" when missing."""
    if missing(x):
        return "—"
    s = f"{x * scale:.{digits}f}"
    if s.startswith("-") and float(s) == 0.0:
        s = s[1:]
    return f"{s} {unit}".strip()


def count(n: int, noun: str) -> str:
    """'1 cycle', '3 cycles' (``noun`` singular; an English plural by "s")."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def rpm(omega, decimals: int = 1) -> str:
    """'2250.0 rpm' [rad/s in], with ``decimals`` decimals."""
    return fixed(omega, decimals, "rpm", RPM)


def rpm_apart(a, b) -> tuple[str, str]:
    """Two speeds [rad/s] as rpm with the fewest decimals (from 1, at most 6) at which they
    read differently: a speed and the limit it passes never print the same ("needs 2300.2
    rpm" beside "omega_max = 2300.2 rpm")."""
    n = digits_apart(lambda x, k: rpm(x, k), a, b, 1, 6)
    return rpm(a, n), rpm(b, n)


def precision_rpm(omega) -> str:
    """A speed precision or a width of speeds [rad/s] as rpm, four significant digits and
    never an exponent ('5 rpm', '18.75 rpm', '1000 rpm')."""
    if missing(omega):
        return "—"
    v = float(omega) * RPM + 0.0
    s = f"{v:.4g}"
    return f"{v:.0f} rpm" if "e" in s else f"{s} rpm"


def speed_rpm(omega) -> str:
    """'2250.0 rpm (235.62 rad/s)' [rad/s in], the command line's speeds; "—" when missing."""
    w = math.nan if omega is None else float(omega)
    if not math.isfinite(w):
        return "—"
    return f"{fixed(w, 1, 'rpm', RPM)} ({fixed(w, 2, 'rad/s')})"


def length(x, digits: int = 4, zeros: bool = False) -> str:
    """A length [m]: nm below 1 µm, µm below 1 mm, else mm; "< 1 pm" below a picometre
    (far below anything the model resolves, e.g. an ideal run's pose error). ``zeros``:
    keep trailing zeros (:func:`sig`: "4.800 µm"), for values printed side by side."""
    if missing(x):
        return "—"
    # the value as printed picks the unit ("1 µm", not "1000 nm"); + 0.0: never "-0 nm"
    x = float(f"{float(x):.{digits}g}") + 0.0
    a = abs(x)
    if 0 < a < 1e-12:
        return "< 1 pm"
    if a < 1e-6:
        return f"{_digits(x * 1e9, digits, zeros)} nm"
    if a < 1e-3:
        return f"{_digits(x * 1e6, digits, zeros)} µm"
    return f"{_digits(x * 1e3, digits, zeros)} mm"


def angle(x, digits: int = 4, zeros: bool = False) -> str:
    """A small angle [rad]: mrad, µrad below 1 mrad, nrad below 1 µrad; "< 1 prad" below a
    picoradian. ``zeros``: keep trailing zeros (:func:`sig`)."""
    if missing(x):
        return "—"
    # the value as printed picks the unit ("1 mrad", not "1000 µrad"); + 0.0: never "-0"
    x = float(f"{float(x):.{digits}g}") + 0.0
    if 0 < abs(x) < 1e-12:
        return "< 1 prad"
    if abs(x) < 1e-6:
        return f"{_digits(x * 1e9, digits, zeros)} nrad"
    if abs(x) < 1e-3:
        return f"{_digits(x * 1e6, digits, zeros)} µrad"
    return f"{_digits(x * 1e3, digits, zeros)} mrad"


def step(x, mode: str, digits: int = 4, zeros: bool = False) -> str:
    """A step: a length (translation) or an angle (rotation); ``zeros``: keep trailing
    zeros (:func:`sig`)."""
    return length(x, digits, zeros) if mode == "translation" else angle(x, digits, zeros)


def digits_apart(show, a, b, digits: int = 4, most: int = 17) -> int:
    """The fewest significant digits, from ``digits`` up to ``most``, at which
    ``show(a, n)`` and ``show(b, n)`` differ (``most`` when they never do): a value and the
    limit it passes, printed side by side, never read the same ("11.95 µm is above ... 11.95
    µm")."""
    n = digits
    while n < most and show(a, n) == show(b, n):
        n += 1
    return n


def duration(t, digits: int = 2) -> str:
    """A duration [s] with ``digits`` decimals: in ms below 1 s ("132.98 ms"), in s from
    there ("90.65 s"); "—" when missing."""
    if missing(t):
        return "—"
    if round(abs(t) * 1e3, digits) < 1000.0:
        return fixed(t, digits, "ms", 1e3)
    return fixed(t, digits, "s")


def speed(x, mode: str, zeros: bool = False) -> str:
    """A velocity in mm/s (translation) or mrad/s (rotation), µm/s or µrad/s below 0.01 of
    those, nm/s or nrad/s below 0.01 µm/s (µrad/s), "< 1 pm/s" ("< 1 prad/s") below a
    picometre per second; in the unit the value rounds to, never signed at zero [SI in].
    Four significant digits; ``zeros``: trailing zeros kept (:func:`sig`: "4.800 mm/s"
    beside "11.75 mm/s"), for values printed side by side."""
    if missing(x):
        return "—"
    unit = "m/s" if mode == "translation" else "rad/s"
    x = float(f"{float(x):.4g}") + 0.0  # the value as printed picks the unit; never "-0"
    a = abs(x)
    if 0 < a < 1e-12:
        return f"< 1 p{unit}"
    if 0 < a < 1e-8:
        return f"{_digits(x * 1e9, 4, zeros)} n{unit}"
    if 0 < a < 1e-5:
        return f"{_digits(x * 1e6, 4, zeros)} µ{unit}"
    return f"{_digits(x * 1e3, 4, zeros)} m{unit}"


def param(key: str, value) -> str:
    """A design parameter in its display unit."""
    if isinstance(value, str):
        return value
    if missing(value):
        return "—"
    unit, f = DISPLAY.get(key, ("", 1.0))
    return f"{value * f + 0.0:.4g} {unit}".strip()  # + 0.0: never "-0 mm"


def percent(x, digits: int = 2) -> str:
    """0.05 -> '5%' (up to ``digits`` decimals, trailing zeros dropped; a value that rounds
    to zero unsigned); "—" when missing."""
    if missing(x):
        return "—"
    return f"{round(x * 100, digits) + 0.0:g}%"


def signed_percent(x, digits: int = 2) -> str:
    """0.0123 -> '+1.23%' with ``digits`` decimals; a value that rounds to zero prints
    unsigned ('0.00%'); "—" when missing."""
    if missing(x):
        return "—"
    s = fixed(100.0 * x, digits)
    return f"{'+' if float(s) > 0 else ''}{s}%"
