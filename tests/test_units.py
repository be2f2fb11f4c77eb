import math

import pytest

from vibro_design import fmt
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
        ("3 nrad", "angle", 3e-9),
        ("3µrad", "angle", 3e-6),
        ("3 urad", "angle", 3e-6),
        ("2 µrad/s", "angular_speed", 2e-6),
        ("2 µm/s", "velocity", 2e-6),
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


def test_display_units_follow_the_size_of_the_number():
    """What a person reads: nm below 1 µm, µm/s below 10 µm/s, and no exponent for a
    length or angle below a picometre / picoradian (an ideal run's zero error)."""
    from vibro_design import fmt

    assert fmt.length(2.749e-8) == "27.49 nm" and fmt.length(4.4e-20) == "< 1 pm"
    assert fmt.angle(-2e-17) == "< 1 prad" and fmt.angle(2.35e-7) == "235 nrad"
    assert fmt.speed(3.652e-7, "translation") == "0.3652 µm/s"
    assert fmt.speed(9.245e-3, "translation") == "9.245 mm/s"
    assert fmt.speed(2e-6, "rotation") == "2 µrad/s" and fmt.speed(0.0, "translation") == "0 mm/s"


@pytest.mark.parametrize("text", ["6250 g mm^2", "6250 g mm²", "6250 g·mm²", "6250g*mm^2",
                                  "6.25e-6 kg m^2"])  # fmt: skip
def test_an_inertia_as_the_tool_prints_it_is_read_back(text):
    """`range` prints I as "6250 g mm²": that text (and its spaced or dotted forms) is a
    valid input, 6.25e-6 kg m^2 (the paper preset's M l^2 / 12)."""
    from vibro_design.units import parse

    assert parse(text, "inertia", "I") == pytest.approx(6.25e-6, rel=1e-12)


_PRINTED = [10.0**k * c for k in range(-11, 1) for c in (1.0, 2.345678, -7.654321)]


@pytest.mark.parametrize(
    "printer, dim, rel",
    [
        (lambda x: fmt.angle(x, 6), "angle", 5e-6),  # 6 significant digits
        (fmt.angle, "angle", 5e-4),  # 4 significant digits
        (fmt.length, "length", 5e-4),
        (lambda x: fmt.speed(x, "rotation"), "angular_speed", 5e-4),
        (lambda x: fmt.speed(x, "translation"), "velocity", 5e-4),
    ],
    ids=["angle-6", "angle", "length", "angular-speed", "velocity"],
)
def test_every_unit_the_tool_prints_is_read_back(printer, dim, rel):
    """What fmt prints (nrad below 1 µrad, µrad/s, µm/s, ...) is a valid input with the
    printed value, from 1e-11 to 1 SI unit: "3 nrad" was refused as an unknown unit. The
    tolerance is half a unit of the last printed digit."""
    for x in _PRINTED:
        text = printer(x)
        assert parse(text, dim, "x") == pytest.approx(x, rel=rel), text


@pytest.mark.parametrize("hz", [1.0, 10.0, 2.5e3, 1e6, 4.2e7, 1e9, 3e10])
def test_a_frequency_as_printed_is_read_back(hz):
    """A frequency [Hz] (a timer's clock, a sampling rate) prints in its largest unit and reads
    back to the same value; its Hz is 1/s, not the motor speed's 2 pi rad/s."""
    from vibro_design.units import frequency_text

    text = frequency_text(hz)
    assert parse(text, "frequency", "clock") == pytest.approx(hz, rel=1e-12), text
    assert parse("1Hz", "frequency", "f") == 1.0 and parse("1Hz", "angular_speed", "w") > 6


def test_a_frequency_refuses_other_units_and_times_read_us_and_ns():
    with pytest.raises(InputError, match=r"clock: unknown unit 'parsec'.*\(use one of: Hz, kHz"):
        parse("10parsec", "frequency", "clock")
    assert parse("1us", "time", "jitter") == pytest.approx(1e-6, rel=1e-15)
    assert parse("5 ns", "time", "jitter") == pytest.approx(5e-9, rel=1e-15)


def test_a_unit_of_another_dimension_is_named_as_such_for_a_frequency():
    """`--sample-rate 2mm` was an "unknown unit" (the frequency table has no mm): it is a
    length, and the message says so, as for any other dimension."""
    with pytest.raises(InputError, match=r"^rate: unit 'mm' is a length, but rate is a frequency"):
        parse("2mm", "frequency", "rate")
    with pytest.raises(InputError, match=r"^rate: unit 'rpm' is an angular speed, but rate is"):
        parse("2rpm", "frequency", "rate")
