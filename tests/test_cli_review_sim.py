"""`simulate`, `cycle` and `tune` after a new user's review of their command line: the
encoder's clock in any frequency unit and its real default in the help, one --direction
rule (and message) for `cycle` and `simulate` with its unit in the help, each command's own
--speed-control help, no reST markup in the help, --omega's requirement said, and --phase
offsets refused past one turn."""

from __future__ import annotations

import json
import math

import pytest

from tests.cli_util import call, one_line

SIM = ["simulate", "--omega", "2250rpm", "--duration", "0.05s"]
LOOP = ["simulate", "--omega", "2250rpm", "--speed-control", "pi", "--duration", "0.2s"]


def _help(capsys, *cmd) -> str:
    """The help of a command, its whitespace made single spaces (no wrapping)."""
    code, out, _ = call(capsys, *cmd, "--help")
    assert code == 0
    return " ".join(out.split())


def _refused(capsys, *args) -> str:
    """The one error line of a refused command line (exit 2, nothing on stdout)."""
    code, out, err = call(capsys, *args)
    assert code == 2, (code, out, err)
    assert out == ""
    return one_line(err)


# ---------------------------------------------------------- 1. the encoder's clock, units
@pytest.mark.parametrize(
    "clock, hz",
    [("10Hz", 10.0), ("500kHz", 5e5), ("10MHz", 1e7), ("1GHz", 1e9), ("2e6", 2e6),
     ("10 MHz", 1e7)],
)  # fmt: skip
def test_the_encoder_clock_takes_any_frequency_unit(clock, hz):
    """clock=10Hz was a raw 'could not convert string to float' (only MHz and kHz were
    replaced by exponents); every frequency unit is read now, a bare number in Hz."""
    from vibro_design.cli.servo_options import build_speed_control

    ctrl = build_speed_control(None, None, None, "2kHz", f"encoder:12:clock={clock}", True, 0)
    assert ctrl.sensor.clock_hz == pytest.approx(hz)


def test_a_clock_in_hz_runs_the_loop_on_that_timer(capsys):
    code, out, err = call(capsys, *LOOP, "--sensor", "encoder:12:clock=500000Hz", "--json")
    assert code == 0, err
    assert "timer 500 kHz" in json.loads(out)["speed_control"]["description"]


@pytest.mark.parametrize("clock", ["fast", "10parsec", "10kHzz", "nan", "1e999Hz", "MHz"])
def test_a_clock_that_is_no_frequency_is_one_line(capsys, clock):
    """One line naming --sensor as typed and what is wrong with the clock (the unit parser's
    words, a frequency's units where the unit is unknown), never Python's float() message."""
    text = f"encoder:12:clock={clock}"
    line = _refused(capsys, *LOOP, "--sensor", text)
    assert f"--sensor {text}: clock: " in line, line
    assert "float" not in line
    if clock in ("10parsec", "10kHzz"):  # a number with a unit that is no frequency's
        assert "(use one of: Hz, kHz, MHz, GHz)" in line, line


@pytest.mark.parametrize("clock", ["0Hz", "-1MHz"])
def test_a_clock_not_above_zero_is_refused_as_typed(capsys, clock):
    text = f"encoder:12:clock={clock}"
    line = _refused(capsys, "tune", "--sensor", text)
    assert line.endswith(f"--sensor {text}: timer clock must be > 0 Hz"), line


# ------------------------------------------------------- 2. the help's default of clock=
@pytest.mark.parametrize("cmd", ["simulate", "tune", "plan"])
def test_the_sensor_help_states_the_real_defaults(capsys, cmd):
    """The help gave clock=10MHz in the form, read as the default; the default is the
    library's (1 MHz), and the help now says that one."""
    from vibro_design.simulate.sensor import Encoder

    helps = _help(capsys, cmd)
    assert f"(default {Encoder().clock_hz / 1e6:g}MHz)" in helps
    assert "[:clock=F]" in helps and "clock=10MHz" not in helps


# ------------------------------------------------ 3. one --direction rule for both commands
@pytest.mark.parametrize("direction", ["60", "180", "45", "abc", "360", "nan", "120.5"])
def test_cycle_and_simulate_refuse_a_direction_alike(capsys, direction):
    """`simulate --direction 60` said "must be 0, 120 or 240" (quoted '60'), `cycle` that it
    is --direction 240 --reverse: one check now, one message."""
    a = _refused(capsys, "cycle", "--omega", "2250rpm", "--direction", direction)
    b = _refused(capsys, *SIM, "--direction", direction)
    assert a == b
    assert f"--direction {direction}: must be 0, 120 or 240 [deg]" in a
    if direction in ("60", "180"):
        assert f"is --direction {(int(direction) + 180) % 360} --reverse" in a


def test_a_direction_outside_translation_is_refused_alike(capsys):
    args = ["--omega", "2250rpm", "--mode", "rotation", "--direction", "120"]
    a = _refused(capsys, "cycle", *args)
    b = _refused(capsys, "simulate", *args, "--duration", "0.05s")
    assert a == b and "--direction: applies to --mode translation only" in a


@pytest.mark.parametrize("direction", ["120deg", "120 deg", "120°"])
def test_a_direction_may_carry_its_unit(capsys, direction):
    code, out, err = call(capsys, "cycle", "--omega", "2250rpm", "--direction", direction, "--json")
    assert code == 0, err
    assert json.loads(out)["direction_deg"] == 120
    code, out, err = call(capsys, *SIM, "--direction", direction, "--json")
    assert code == 0, err
    assert json.loads(out)["axis"]["direction_deg"] == 120


# ------------------------------------------------- 4. --direction's unit in help and metavar
@pytest.mark.parametrize("cmd", ["cycle", "simulate"])
def test_the_direction_help_names_its_unit(capsys, cmd):
    helps = _help(capsys, cmd)
    assert "--direction [0|120|240]deg Translation direction [deg]" in helps


# ---------------------------------------------- 5. --speed-control's help, per command
def _option_help(command, name: str) -> str:
    (opt,) = [p for p in command.params if p.name == name]
    return opt.help


def test_each_command_s_speed_control_help_is_its_own():
    """simulate's help spoke of the plan's [simulation] speed_control and said pi needs
    --motor dc (simulate implies it); plan's says where its default comes from."""
    from vibro_design.cli.plan_cmd import plan
    from vibro_design.cli.simulate_cmd import simulate_

    sim, pln = _option_help(simulate_, "speed_control"), _option_help(plan, "speed_control")
    assert "plan" not in sim and "needs --motor dc" not in sim
    assert "none (default)" in sim and "--motor defaults to dc" in sim
    assert "the plan file's [simulation] speed_control" in pln and "needs --motor dc" in pln


# -------------------------------------------------------------- 6. no reST in the help
@pytest.mark.parametrize("cmd", ["tune", "simulate", "cycle", "plan"])
def test_the_help_has_no_rest_markup(capsys, cmd):
    """tune's help showed ``meets_target`` with its reST backticks."""
    helps = _help(capsys, cmd)
    assert "``" not in helps
    if cmd == "tune":
        assert "meets_target false" in helps


# ------------------------------------------------------ 7. --omega required unless --voltage
def test_the_omega_help_says_it_is_required_unless_voltage(capsys):
    assert "Required unless --voltage is given." in _help(capsys, "simulate")
    assert _refused(capsys, "simulate", "--duration", "0.05s").endswith(
        "--omega: required (or --voltage)"
    )


# ------------------------------------------------------------------ 8. --phase's range
@pytest.mark.parametrize(
    "phase, bad",
    [("400", "400 is 40 deg"), ("360", "360 is 0 deg"), ("-360", "-360 is 0 deg"),
     ("0,0,-400", "-400 is 320 deg"), ("7rad", "7rad is 41.07 deg"), ("nan", None),
     ("inf", None)],
)  # fmt: skip
def test_a_phase_past_one_turn_is_refused(capsys, tmp_path, phase, bad):
    """--phase 400 ran silently as 40 deg: a typo for 40 (or 4) is not taken as another
    offset modulo one turn; one line with the rule, exit 2, no --out written."""
    out = tmp_path / "trace.csv"
    line = _refused(capsys, *SIM, "--phase", phase, "--out", str(out))
    assert f"--phase {phase}: each offset must lie in (-360, 360) deg" in line, line
    if bad:
        assert f"({bad} modulo one turn)" in line
    assert not out.exists()


@pytest.mark.parametrize(
    "phase, rad",
    [("-30", [0.0, 0.0, -math.pi / 6]), ("359", [0.0, 0.0, math.radians(359)]),
     ("10,0.5rad,-30", [math.radians(10), 0.5, math.radians(-30)]),
     ("0.5rad", [0.0, 0.0, 0.5])],
)  # fmt: skip
def test_a_phase_within_one_turn_runs_each_value_in_its_unit(capsys, phase, rad):
    """A bare number is degrees even beside a value with a unit: "10,0.5rad,-30" ran D at
    10 rad (573 deg), every value then read as SI. One value: the second active motor's
    (F, of a translation along 0 deg)."""
    code, out, err = call(capsys, *SIM, "--phase", phase, "--json")
    assert code == 0, err
    assert json.loads(out)["phase_rad"] == pytest.approx(rad)


# ------------------------------------------- the in-turn ripple: none without a whole turn
def test_no_whole_steady_revolution_gives_no_ripple_not_zero(capsys):
    """A hold shorter than one revolution (0.1 s: about 23 ms steady after the spin-up, one
    turn at 2250 rpm is 26.7 ms) has a speed error but no in-turn ripple: null and "—", not
    the "±0.000%" it printed; a longer run measures one (> 0)."""
    base = ("simulate", "--motor", "dc", "--speed-control", "pi", "--omega", "2250rpm")
    code, out, err = call(capsys, *base, "--duration", "0.1s", "--json")
    sc = json.loads(out)["speed_control"]
    assert sc["speed_error_max"] is not None and 0 < sc["steady_time_s"] < 60 / 2250
    assert sc["speed_ripple"] is None
    code, out, err = call(capsys, *base, "--duration", "0.1s")
    assert "in-turn speed ripple" in out and "— (no whole steady revolution)" in out
    code, out, err = call(capsys, *base, "--duration", "0.3s", "--json")
    assert json.loads(out)["speed_control"]["speed_ripple"] > 0
