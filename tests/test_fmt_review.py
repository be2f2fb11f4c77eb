"""Display strings found wrong by an independent review: a reversed command's idle motor
printed "-0.0 rpm (-0.00 rad/s)" (the README: a zero is never signed), and `tune --target
0.0001%` echoed "target 0.000%"."""

import math
from fractions import Fraction

import numpy as np
import pytest

from vibro_design import fmt
from vibro_design.cli.common import rpm_str


def test_a_speed_that_rounds_to_zero_is_unsigned():
    assert rpm_str(-0.0) == "0.0 rpm (0.00 rad/s)"
    assert rpm_str(-1e-4) == "0.0 rpm (0.00 rad/s)"
    assert fmt.rpm(-1e-4) == "0.0 rpm"
    assert rpm_str(-235.619449) == "-2250.0 rpm (-235.62 rad/s)"


def test_a_small_target_keeps_its_digits():
    # tune's target lines: up to four decimals of a percent, trailing zeros dropped
    assert fmt.percent(1e-6, 4) == "0.0001%"
    assert fmt.percent(0.01, 4) == "1%"


def test_a_half_percent_margin_is_written_as_such(tmp_path):
    """`range`'s warning wrote a 0.005 margin as "0%" and omega_max as "100% of lift-off"."""
    from cli_util import run

    p = run("range", "--set", "a=0.03", "--margin", "0.005", check=0)
    assert "with a 0.5% margin" in p.stderr and ", 99.5% of lift-off" in p.stderr, p.stderr


def test_a_relative_error_that_rounds_to_zero_is_unsigned():
    """`plan` printed "achieved 1.0000 mrad of 1.0000 mrad (-0.00%)" (a second review)."""
    assert fmt.signed_percent(-1e-7) == "0.00%"
    assert fmt.signed_percent(0.0123) == "+1.23%"
    assert fmt.signed_percent(-0.0123) == "-1.23%"


@pytest.mark.parametrize(
    "x, shown",
    [
        (np.float32(1.5), "1.5"),
        (np.float16(2.5), "2.5"),
        (np.int32(3), "3"),
        (np.uint8(7), "7"),
        (np.int64(-4), "-4"),
        (np.float64(0.25), "0.25"),
        (Fraction(1, 4), "0.25"),
        (0, "0"),
    ],
)
def test_a_numpy_scalar_is_a_number(x, shown):
    """np.float32 and np.int32 are not float or int subclasses: fmt printed them as "—"."""
    assert not fmt.missing(x)
    assert fmt.num(x) == shown
    assert fmt.fixed(x, 2, "mm") == f"{float(x):.2f} mm"


def test_a_numpy_length_prints_in_its_unit():
    assert fmt.length(np.float32(2.5e-6)) == "2.5 µm"
    assert fmt.param("r", np.float32(2e-3)) == "2 mm"


@pytest.mark.parametrize(
    "x",
    [None, math.nan, math.inf, -math.inf, np.float32("nan"), np.float32("inf"), 10**400,
     "1.5", 1j, np.complex64(1), True, False, np.bool_(True), [1.0]],
    ids=lambda x: f"{type(x).__name__}-{str(x)[:8]}",
)  # fmt: skip
def test_what_is_not_a_finite_real_number_is_missing(x):
    """None, NaN, ±inf, an int beyond a float's range, a non-number, and a bool (a flag,
    not a quantity) print as "—"."""
    assert fmt.missing(x)
    assert fmt.num(x) == "—"


def test_a_zero_length_angle_or_speed_is_never_signed():
    """-0.0 (a mean of steps that cancel, a reversed zero) printed "-0 nm", "-0 mm/s"."""
    assert fmt.length(-0.0) == "0 nm" and fmt.length(-0.0, 6) == "0 nm"
    assert fmt.angle(-0.0) == "0 nrad"
    assert fmt.speed(-0.0, "translation") == "0 mm/s"
    assert fmt.speed(-0.0, "rotation") == "0 mrad/s"
    assert fmt.length(-2.5e-8) == "-25 nm"  # a negative value keeps its sign


def test_a_duration_reads_in_ms_below_a_second_and_in_s_from_there():
    """`plan` printed a 1 rad rotation plan's command as "for 90648.85 ms"."""
    assert fmt.duration(0.1329775) == "132.98 ms"
    assert fmt.duration(90.6488485) == "90.65 s"
    assert fmt.duration(0.999996) == "1.00 s"  # not "1000.00 ms"
    assert fmt.duration(0.999994) == "999.99 ms"
    assert fmt.duration(None) == "—" and fmt.duration(math.nan) == "—"


def test_digits_apart_tells_a_value_from_the_limit_it_passes():
    """`inverse --step 11.9512um`: "11.95 µm is above ... 11.95 µm"."""
    assert fmt.digits_apart(fmt.length, 11.9512e-6, 11.95117e-6) == 7
    assert fmt.length(11.9512e-6, 7) == "11.9512 µm" and fmt.length(11.95117e-6, 7) == "11.95117 µm"
    assert fmt.digits_apart(fmt.length, 50e-6, 11.95e-6) == 4  # apart already: the default
    assert fmt.digits_apart(fmt.length, 1e-6, 1e-6, most=9) == 9  # never apart: the most
    assert fmt.step(27.49e-9, "translation", 6) == "27.49 nm"


def test_a_value_just_below_a_unit_s_threshold_prints_in_the_unit_it_rounds_to():
    """A simulated 1 mrad rotation (0.99999999999999 mrad) printed "1000 µrad" beside its
    target's "1 mrad"."""
    assert fmt.angle(0.9999999999999896e-3, 6) == "1 mrad"
    assert fmt.angle(-0.9999999999999896e-3, 6) == "-1 mrad"
    assert fmt.length(0.99999999e-6) == "1 µm"
    assert fmt.length(999.94e-9, 4) == "999.9 nm"
    assert fmt.angle(2.0e-4) == "200 µrad"


def test_no_number_prints_a_signed_zero_and_a_speed_prints_without_an_exponent():
    """fmt.num(-0.0) "-0", fmt.percent(-1e-6) "-0%", fmt.param("r", -0.0) "-0 mm";
    fmt.percent(None) raised; near the onset a velocity printed "3.086e-05 µm/s" beside a
    step of "< 1 pm", and 9.99996e-6 m/s "10 µm/s" (it rounds to 0.01 mm/s)."""
    assert fmt.num(-0.0) == "0" and fmt.percent(-1e-6) == "0%" and fmt.param("r", -0.0) == "0 mm"
    assert fmt.percent(None) == "—"
    assert fmt.speed(3.086e-11, "translation") == "0.03086 nm/s"
    assert fmt.speed(1.243e-13, "translation") == "< 1 pm/s"
    assert fmt.speed(9.99996e-6, "translation") == "0.01 mm/s"
    assert fmt.speed(-2e-9, "rotation") == "-2 nrad/s"
    for x in (3.086e-11, 1.243e-13, 4.582e-4, 2.5e-7):
        assert "e" not in fmt.speed(x, "translation").split()[0]


def test_a_speed_precision_prints_without_an_exponent_and_apart_from_a_neighbour():
    """`--delta-omega 1000rpm` printed "the 1e+03 rpm speed precision" (a .3g format)."""
    r = math.pi / 30
    assert fmt.precision_rpm(1000 * r) == "1000 rpm" and fmt.precision_rpm(5 * r) == "5 rpm"
    assert (
        fmt.precision_rpm(18.75 * r) == "18.75 rpm"
        and fmt.precision_rpm(1e9 * r) == "1000000000 rpm"
    )
    assert fmt.rpm_apart(2300.24 * r, 2300.21 * r) == ("2300.24 rpm", "2300.21 rpm")
    assert fmt.rpm_apart(2300.0 * r, 2400.0 * r) == ("2300.0 rpm", "2400.0 rpm")
