"""Display strings found wrong by an independent review: a reversed command's idle motor
printed "-0.0 rpm (-0.00 rad/s)" (the README: a zero is never signed), and `tune --target
0.0001%` echoed "target 0.000%"."""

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
