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
    assert "with a 0.5% margin" in p.stderr and "(99.5% of lift-off)" in p.stderr, p.stderr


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
