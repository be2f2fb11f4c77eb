"""`vibro-design optimise` as a user runs it, and design-space files."""

import json
import math
from pathlib import Path

import pytest
from cli_util import assert_one_line_error, run, run_json

from vibro_design.errors import InputError
from vibro_design.optimise import DesignSpace
from vibro_design.optimise.space import default_space_path

ROOT = Path(__file__).resolve().parent.parent


# ------------------------------------------------------------------------------ the space
def test_package_copy_equals_studies_copy():
    assert default_space_path().read_text() == (ROOT / "studies" / "design_space.toml").read_text()


def test_default_space_contents():
    s = DesignSpace.default()
    assert s.bounds["r"] == (0.002, 0.004)  # Table 2
    assert set(s.free) == {"r", "M", "l", "h_o", "a", "mu"}
    assert s.fixed["m"] == pytest.approx(0.001)
    assert s.constraints["size_rule"] == "side"
    assert s.constraints["max_side"] == pytest.approx(0.05)
    assert s.constraints["motor_length"] == pytest.approx(0.0144)


def test_replace_frees_and_fixes():
    s = DesignSpace.default()
    t = s.replace(fixed={"mu": 0.5}, bounds={"m": (0.0005, 0.002)})
    assert "mu" not in t.bounds and t.fixed["mu"] == 0.5
    assert t.bounds["m"] == (0.0005, 0.002) and "m" not in t.fixed
    assert s.bounds["mu"] == (0.3, 0.8)  # the original is unchanged


@pytest.mark.parametrize(
    "text, words",
    [
        ("[bounds]\nr = ['4mm', '2mm']\n", ["bounds.r", "exceeds"]),
        ("[bounds]\nq = [1, 2]\n", ["bounds.q", "not a design variable"]),
        ("[bounds]\na = [0, 0.5]\n", ["bounds.a", "[0, 1/3]"]),
        ("[bounds]\nr = ['2mm']\n", ["bounds.r", "[lo, hi]"]),
        ("[bounds]\nr = ['2kg', '4mm']\n", ["bounds.r"]),
        ("[fixed]\nmu = -1\n", ["mu"]),
        ("[constraints]\nsize_rule = 'round'\n", ["size_rule"]),
        ("[constraints]\nmax_side = '-5cm'\n", ["max_side"]),
        ("[weird]\n", ["weird"]),
        ("[bounds]\nr = [0.002, 0.004]\n[fixed]\nr = 0.003\n", ["both free"]),
        ("not toml = = \n", ["not valid TOML"]),
    ],
)
def test_bad_space_files(tmp_path, text, words):
    p = tmp_path / "space.toml"
    p.write_text(text)
    with pytest.raises(InputError) as exc:
        DesignSpace.from_toml(p)
    for w in words:
        assert w in str(exc.value)


# ------------------------------------------------------------------------------------ CLI
def test_cli_json_and_out_roundtrip(tmp_path):
    """--json has the documented keys; --out writes a design that `range --design` accepts
    and for which the numeric model gives the same speed (1e-6)."""
    out = tmp_path / "best.toml"
    proc = run(
        "optimise",
        "--objective",
        "speed",
        "--multistart",
        "2",
        "--out",
        str(out),
        "--json",
        check=0,
    )
    assert proc.stderr == ""  # IPOPT and CasADi stay quiet
    j = json.loads(proc.stdout)
    for k in (
        "status",
        "objective",
        "design",
        "omega_rad_s",
        "step_m",
        "velocity_m_s",
        "resolution_m",
        "bounds",
        "active",
        "solve_time_s",
    ):
        assert k in j
    assert j["status"] == "Solve_Succeeded"
    assert set(j["design"]) == {"r", "m", "M", "l", "h_o", "a", "mu"}
    assert j["bounds"]["r"] == [0.002, 0.004]
    assert {a["name"] for a in j["active"]} >= {"tipping", "r"}
    rng = run_json("range", "--design", str(out))
    assert rng["velocity_max_m_s"] == pytest.approx(j["velocity_m_s"], rel=1e-6)
    assert rng["omega_max_rad_s"] == pytest.approx(j["omega_rad_s"], rel=1e-6)


def test_cli_set_fixes_and_bound_frees():
    j = run_json("optimise", "--set", "mu=0.5", "--bound", "m=0.5g:1.5g", "--multistart", "2")
    assert j["design"]["mu"] == pytest.approx(0.5)
    assert "mu" not in j["bounds"]
    assert j["bounds"]["m"] == pytest.approx([0.0005, 0.0015])
    assert j["design"]["m"] == pytest.approx(0.0015, rel=1e-6)  # more imbalance, more speed


def test_cli_min_speed_units():
    j = run_json(
        "optimise", "--objective", "resolution", "--min-speed", "1mm/s", "--multistart", "2"
    )
    assert j["speed_m_s"] >= 1e-3 * (1 - 1e-6)


def test_cli_table_output():
    proc = run("optimise", "--multistart", "1", check=0)
    assert "optimal design" in proc.stdout and "Solve_Succeeded" in proc.stdout
    assert "tipping" in proc.stdout


def test_cli_infeasible_exits_2_naming_the_constraint(tmp_path):
    out = tmp_path / "never.toml"
    proc = run("optimise", "--set", "mu=3", "--multistart", "2", "--out", str(out))
    assert_one_line_error(proc, "infeasible", "slip before tipping", status=2)
    assert not out.exists()


@pytest.mark.parametrize(
    "args, words",
    [
        (["--objective", "fast"], ["objective"]),
        (["--min-speed", "1mm"], ["--min-speed"]),
        (["--margin", "2"], ["margin"]),
        (["--bound", "mu=0.2"], ["--bound"]),
        (["--bound", "q=1:2"], ["--bound q"]),
        (["--set", "q=1"], ["q"]),
        (["--space", "/nonexistent.toml"], ["no such file"]),
        (["--multistart", "0"], ["multistart"]),
    ],
)
def test_cli_bad_inputs(args, words, capsys):
    """In-process (vibro_design.cli.main, as the console script runs it): exit 2, one line."""
    from vibro_design.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["optimise", *args])
    err = capsys.readouterr().err
    assert exc.value.code == 2
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in lines[0], lines[0]


def test_cli_space_file(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text("[bounds]\nmu = [0.4, 0.6]\nr = ['2mm', '3mm']\n")
    j = run_json("optimise", "--space", str(p), "--multistart", "2")
    assert set(j["bounds"]) == {"mu", "r"}
    assert j["design"]["mu"] == pytest.approx(0.4, rel=1e-6)
    assert j["design"]["r"] == pytest.approx(0.003, rel=1e-6)
    assert math.isfinite(j["velocity_m_s"])
    json.dumps(j)


def test_cli_design_file_supplies_fixed_parameters(tmp_path, capsys):
    """--design FILE: its omega_motor_max (a fixed parameter) makes the motor limit bind."""
    from vibro_design.cli import main

    f = tmp_path / "slow_motor.toml"
    f.write_text('[design]\nomega_motor_max = "1300rpm"\nm = "1.2g"\n')
    with pytest.raises(SystemExit) as exc:
        main(["optimise", "--design", str(f), "--multistart", "2", "--json"])
    assert exc.value.code == 0
    j = json.loads(capsys.readouterr().out)
    assert j["omega_rpm"] == pytest.approx(0.95 * 1300, rel=1e-8)
    assert j["design"]["m"] == pytest.approx(0.0012)
    assert j["limited_by"] == "motor"
    assert "motor" in {a["name"] for a in j["active"]}


def test_cli_infeasible_metric_limit_is_named(capsys):
    """A speed nobody can reach with the best resolution: exit 2 naming the limit."""
    from vibro_design.cli import main

    with pytest.raises(SystemExit) as exc:
        main(
            ["optimise", "--objective", "resolution", "--min-speed", "30mm/s", "--multistart", "2"]
        )
    err = capsys.readouterr().err
    assert exc.value.code == 2
    assert len(err.strip().splitlines()) == 1
    assert "infeasible" in err and "speed >= min_speed" in err
