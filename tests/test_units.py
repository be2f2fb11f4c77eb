import math

import pytest

from vibro_design.errors import InputError
from vibro_design.units import parse


@pytest.mark.parametrize(
    "text, dim, si",
    [
        ("2mm", "length", 2e-3),
        ("5 um", "length", 5e-6),
        ("5cm", "length", 0.05),
        ("30g", "mass", 0.03),
        ("1.1e-3kg", "mass", 1.1e-3),
        ("0.2mrad", "angle", 2e-4),
        ("15deg", "angle", math.radians(15)),
        ("2250rpm", "angular_speed", 2250 * 2 * math.pi / 60),
        ("235.6rad/s", "angular_speed", 235.6),
        ("37.5Hz", "angular_speed", 37.5 * 2 * math.pi),
        ("0.5s", "time", 0.5),
        ("1mm/s", "velocity", 1e-3),
        ("1.3V", "voltage", 1.3),
        ("0.004", "length", 0.004),  # bare number: SI
        (0.004, "length", 0.004),
    ],
)
def test_parse_to_si(text, dim, si):
    assert parse(text, dim) == pytest.approx(si, rel=1e-15)


@pytest.mark.parametrize(
    "text, dim, words",
    [
        ("2parsecs", "length", "unknown unit 'parsecs'"),
        ("2kg", "length", "is a mass"),
        ("2250rpm", "length", "is an angular speed"),
        ("abc", "length", "not a number"),
        ("nan", "length", "not a number"),
        ("1e999", "length", "not finite"),
    ],
)
def test_parse_rejects(text, dim, words):
    with pytest.raises(InputError) as exc:
        parse(text, dim, "r")
    assert words in str(exc.value)
    assert str(exc.value).startswith("r:")
