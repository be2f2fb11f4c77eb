"""`vibro-design range` and `cycle` through the command line."""

import math
import re
import subprocess
import sys

import pytest
from cli_util import assert_one_line_error, run, run_json

from vibro_design.cycle import cycle
from vibro_design.limits import operating_range
from vibro_design.metrics import performance

RANGE_KEYS = [
    "omega_sl_min_rad_s",
    "omega_onset_rad_s",
    "omega_tip_min_rad_s",
    "omega_hop_rad_s",
    "omega_max_rad_s",
]


def test_range_json_matches_the_library(paper):
    out = run_json("range")
    for prefix, mode in (("", "translation"), ("rotation_", "rotation")):
        for key in RANGE_KEYS:
            assert prefix + key in out
        rng = operating_range(paper, mode)
        assert out[prefix + "omega_sl_min_rad_s"] == pytest.approx(rng.omega_sl_min, rel=1e-12)
        assert out[prefix + "omega_onset_rad_s"] == pytest.approx(rng.omega_onset, rel=1e-12)
        assert out[prefix + "omega_tip_min_rad_s"] == pytest.approx(rng.omega_tip, rel=1e-12)
        assert out[prefix + "omega_hop_rad_s"] == pytest.approx(rng.omega_hop, rel=1e-12)
    assert out["omega_max_rad_s"] == pytest.approx(operating_range(paper).omega_max, rel=1e-12)
    assert out["velocity_max_m_s"] == pytest.approx(performance(paper).speed, rel=1e-12)
    assert out["limited_by"] == "tipping" and out["tip_lifting"] == ["B"]
    # the paper's rotation has no range with a 5 % margin: reported, not a number
    assert out["rotation_feasible"] is False and out["rotation_omega_max_rad_s"] is None


def test_range_with_set_and_design_file(tmp_path, paper):
    p = tmp_path / "d.toml"
    p.write_text('[design]\nr = "4mm"\n')
    a = run_json("range", "--design", str(p))
    b = run_json("range", "--set", "r=4mm")
    assert a == b
    assert a["omega_tip_min_rad_s"] == pytest.approx(
        operating_range(paper.replace(r=0.004)).omega_tip, rel=1e-12
    )


def test_cycle_json_keys_and_values(paper):
    out = run_json("cycle", "--omega", "2250rpm")
    for key in [
        "omega_rad_s",
        "theta1_rad",
        "theta2_rad",
        "theta3_rad",
        "forward_m",
        "reverse_m",
        "step_m",
        "velocity_m_s",
        "pattern",
    ]:
        assert key in out
    c = cycle(paper, 2250 * 2 * math.pi / 60)
    assert out["step_m"] == pytest.approx(c.step[0], rel=1e-12)
    assert out["pattern"] == "forward-reverse"
    assert out["forward_m"] + out["reverse_m"] == pytest.approx(out["step_m"], rel=1e-12)
    rot = run_json("cycle", "--omega", "2210rpm", "--mode", "rotation")
    for key in ["step_rad", "angular_velocity_rad_s", "forward_rad", "reverse_rad"]:
        assert key in rot
    d120 = run_json("cycle", "--omega", "235.62rad/s", "--direction", "120")
    assert d120["step_x_m"] == pytest.approx(-0.5 * d120["step_m"], rel=1e-12)
    assert d120["step_y_m"] == pytest.approx(math.sqrt(3) / 2 * d120["step_m"], rel=1e-12)


def test_cycle_table_prints_lengths_and_speeds_by_the_fmt_rule():
    """Near the onset the net step is nm and the velocity µm/s (README, Layout: "nm below
    1 µm"); the table printed "0.0272 µm" and "0.0010 mm/s", one or two significant digits,
    and a reversed command "-0.0048 µm". Each printed value agrees with --json to the digits
    it shows (six for the slips, whose difference is the step; four for the velocity)."""
    for args in (("--omega", "2188.9rpm"), ("--omega", "2186rpm", "--reverse")):
        text = run("cycle", *args, check=0).stdout
        rows = dict(re.split(r"\s{2,}", ln.strip())[:2] for ln in text.splitlines()[1:])
        js = run_json("cycle", *args)
        for key, row, unit, scale, digits in (
            ("forward_m", "forward", "µm", 1e6, 6),
            ("reverse_m", "reverse", "µm", 1e6, 6),
            ("step_m", "net step per cycle", "nm", 1e9, 6),
            ("velocity_m_s", "average velocity", "µm/s", 1e6, 4),
        ):
            value, shown_unit = rows[row].split()
            assert shown_unit == unit, (row, rows[row])
            assert float(value) == pytest.approx(js[key] * scale, rel=0.5 * 10 ** (1 - digits))
            assert len(value.lstrip("-").replace(".", "").lstrip("0")) <= digits


def test_cycle_beyond_tipping_is_reported_not_returned():
    proc = run("cycle", "--omega", "3000rpm", "--json")
    assert proc.returncode == 3
    import json

    out = json.loads(proc.stdout)
    assert out["pattern"] == "tipping" and out["valid"] is False and out["step_m"] is None
    assert "tipping" in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.parametrize(
    "args, words",
    [
        (["range", "--set", "q=1"], ["unknown parameter 'q'"]),
        (["range", "--set", "M=-30g"], ["M: must be a positive number"]),
        (["range", "--set", "mu=0"], ["mu: the friction coefficient must be > 0"]),
        (["range", "--set", "a=0.5"], ["a: must lie in [0, 1/3]"]),
        (["range", "--set", "r=2parsecs"], ["unknown unit 'parsecs'"]),
        (["range", "--design", "missing.toml"], ["design file missing.toml: no such file"]),
        (["cycle", "--omega", "2parsecs"], ["--omega", "unknown unit 'parsecs'"]),
        (["cycle", "--omega", "2250mm"], ["--omega", "is a length"]),
        (["cycle"], ["--omega"]),
        (["cycle", "--omega", "2250rpm", "--direction", "45"], ["--direction"]),
        (["nosuchcommand"], ["nosuchcommand"]),
    ],
)
def test_bad_input_one_line_exit_2(args, words):
    assert_one_line_error(run(*args), *words)


def test_help_imports_no_heavy_library():
    code = (
        "import sys, vibro_design.cli as c\n"
        "heavy = [m for m in ('numpy', 'scipy', 'sympy', 'casadi', 'pandas', 'matplotlib', 'rich')"
        " if m in sys.modules]\n"
        "print(','.join(heavy))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
    proc = run("--help", check=0)
    for name in ("range", "cycle"):
        assert name in proc.stdout


def test_out_of_validity_speeds_are_not_printed_as_numbers():
    # a = 0.3: the platform tips (1962 rpm) before net motion could start (2184 rpm)
    proc = run("range", "--set", "a=0.3", "--json", check=0)
    import json

    out = json.loads(proc.stdout)
    assert out["omega_onset_rad_s"] is None and out["feasible"] is False
    assert out["slips_before_limit"] is True
    # mu = 5: it tips before it even slips (eq. 13 fails)
    proc = run("range", "--set", "mu=5", "--json", check=0)
    out = json.loads(proc.stdout)
    assert out["omega_sl_min_rad_s"] is None and out["slips_before_limit"] is False
    assert "slip-before-tip" in proc.stderr


def test_motor_limit_and_absurd_designs_are_reported():
    proc = run("cycle", "--omega", "2250rpm", "--set", "omega_motor_max=1000rpm")
    assert proc.returncode == 3 and "motor's limit" in proc.stderr
    # r = 1 m: the motor moments m g r tip the base at any speed; reported, no traceback
    proc = run("range", "--set", "r=1", "--json", check=0)
    import json

    out = json.loads(proc.stdout)
    assert out["omega_tip_min_rad_s"] == 0.0 and out["feasible"] is False
    assert "imbalance mass would hit the ground" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_no_arguments_prints_the_help():
    proc = run()
    assert proc.returncode == 0 and "Commands:" in proc.stdout
    assert_one_line_error(run("range", "--set", "r=3mm", "--set", "r=2mm"), "given twice")
    assert_one_line_error(
        run("cycle", "--omega", "2250rpm", "--mode", "rotation", "--direction", "120"),
        "translation only",
    )


def test_margin_takes_a_percentage_like_the_other_fractions():
    """`--margin 5%` is `--margin 0.05` (as `--tolerance` and `--speed-error` take 5%)."""
    assert run_json("range", "--margin", "5%") == run_json("range", "--margin", "0.05")
    assert run_json("range", "--margin", "12%") != run_json("range", "--margin", "0.05")


@pytest.mark.parametrize("args, words", [
    (["inverse", "--step", "-5um"], ["--step -5 µm: must be a positive number"]),
    (["range", "--delta-omega", "-5rpm"], ["--delta-omega -0.523599 rad/s (-5 rpm)"]),
    (["optimise", "--min-speed", "1mm/s", "--min-translation-speed", "5mm/s"],
     ["--min-speed 1 mm/s and --min-translation-speed 5 mm/s"]),
])  # fmt: skip
def test_errors_show_values_in_the_units_a_person_typed(args, words):
    """A refused value is shown as a person reads it (µm, rpm, mm/s), not as raw SI floats
    like -4.9999999999999996e-06."""
    line = assert_one_line_error(run(*args), *words)
    assert "e-0" not in line


@pytest.mark.parametrize(
    "args",
    [("optimise",), ("derive",), ("cycle", "--omega", "2250rpm", "--json"), ("--help",),
     ("--version",), ("range", "--help")],
)  # fmt: skip
def test_a_reader_that_goes_away_ends_the_command_quietly(args):
    """`vibro-design ... | head`: stdout's reader closes before the command writes. The
    command ends with 141 (128 + SIGPIPE, as a shell reports it), prints nothing on stderr,
    and is not reported as an internal error (status 1; rich's own handler exits 1)."""
    import subprocess
    import sys

    p = subprocess.Popen(
        [sys.executable, "-m", "vibro_design", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    p.stdout.close()  # long before the command's first write (its imports take ~0.1 s)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 141, err
    assert err == b""
