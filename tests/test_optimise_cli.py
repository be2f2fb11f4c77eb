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
    """--json is OptResult.to_dict() plus the provenance; --out writes the rounded design
    (its values on the manufacturing grid, inside the bounds, with its name and the command
    line), and `range --design` on it gives the rounded design's numbers that --json reports
    (the same cycle model: 1e-9)."""
    out = tmp_path / "best.toml"
    args = ("optimise", "--objective", "speed", "--multistart", "2", "--out", str(out))
    proc = run(*args, "--json", check=0)
    assert proc.stderr == ""  # IPOPT and CasADi stay quiet
    j = json.loads(proc.stdout)
    assert j["optimal"] and j["outcome"] == "optimal" and j["status"] == "Solve_Succeeded"
    assert set(j["design"]) == {"r", "m", "M", "l", "h_o", "a", "mu"}
    assert j["bounds"]["r"] == [0.002, 0.004]
    assert {a["name"] for a in j["active"]} >= {"tipping", "r"}
    prov = j["provenance"]
    assert prov["command"].startswith("vibro-design optimise --objective speed --multistart 2")
    assert prov["design"] == j["name"] and j["name"]
    text = out.read_text()
    assert "vibro-design optimise --objective speed --multistart 2 --out" in text
    assert f'name = "{j["name"]}, rounded"' in text
    rd = j["rounded"]["design"]
    for k, (lo, hi) in j["bounds"].items():
        q = {"r": 1e-5, "M": 1e-5, "l": 1e-5, "h_o": 1e-5, "a": 1e-4, "mu": 1e-3}[k]
        assert lo <= rd[k] <= hi
        assert abs(rd[k] / q - round(rd[k] / q)) < 1e-6, (k, rd[k])
    rng = run_json("range", "--design", str(out))
    ref = j["rounded"]["performance"]
    assert rng["velocity_max_m_s"] == pytest.approx(ref["velocity_max_m_s"], rel=1e-9)
    assert rng["resolution_m"] == pytest.approx(ref["resolution_m"], rel=1e-9)
    assert rng["velocity_max_m_s"] == pytest.approx(j["speed_m_s"], rel=1e-2)  # rounding


def test_cli_set_fixes_and_bound_frees():
    j = run_json("optimise", "--set", "mu=0.5", "--bound", "m=0.5g:1.5g", "--multistart", "2")
    assert j["design"]["mu"] == pytest.approx(0.5)
    assert "mu" not in j["bounds"]
    assert j["bounds"]["m"] == pytest.approx([0.0005, 0.0015])
    assert j["design"]["m"] == pytest.approx(0.0015, rel=1e-6)  # more imbalance, more speed
    assert j["optimal"]


def test_cli_min_speed_units():
    j = run_json(
        "optimise", "--objective", "resolution", "--min-speed", "1mm/s", "--multistart", "2"
    )
    assert j["optimal"] and j["speed_m_s"] >= 1e-3 * (1 - 1e-6)


def test_cli_table_output():
    proc = run("optimise", "--multistart", "1", check=0)
    assert "optimal design" in proc.stdout and "Solve_Succeeded" in proc.stdout
    assert "tipping" in proc.stdout and "rounded" in proc.stdout


def test_cli_rotation_mode():
    """--mode rotation: speed in rad/s, limits in rotation units."""
    j = run_json("optimise", "--mode", "rotation", "--multistart", "2", "--min-step", "0.1mrad")
    assert j["optimal"] and j["mode"] == "rotation" and j["objective_unit"] == "rad/s"
    assert j["step_rad"] >= 1e-4 * (1 - 1e-6)
    assert j["limited_by"] == "lift-off"


def test_cli_verbose_logs_each_start_on_stderr():
    """--verbose: IPOPT's log per start on stderr; --json on stdout stays one object."""
    proc = run("optimise", "--multistart", "2", "--verbose", "--json", check=0)
    json.loads(proc.stdout)
    assert proc.stderr.count("This is Ipopt") >= 2
    assert "start 1:" in proc.stderr and "start 2:" in proc.stderr


def test_cli_tiny_radius_resolution_is_a_number_or_refused():
    """The issue's case: r down to 1 um, one start. Exit 0 only with a finite resolution
    that the cycle model gives for the design (never "nan")."""
    import re

    args = ("optimise", "--objective", "resolution", "--bound", "r=1um:4mm", "--multistart", "1")
    table = run(*args)
    assert not re.search(r"\bnan\b", table.stdout.lower()), table.stdout
    proc = run(*args, "--json")
    assert proc.returncode == table.returncode
    if proc.returncode == 0:
        j = json.loads(proc.stdout)
        assert j["optimal"] and math.isfinite(j["resolution_m"]) and j["resolution_m"] > 0
    else:
        assert proc.returncode in (3, 4)


@pytest.mark.parametrize("outcome, status", [("not_confirmed", 3), ("solver_failed", 4)])
def test_cli_exit_status_and_no_file_when_not_optimal(tmp_path, capsys, monkeypatch, outcome,
                                                      status):  # fmt: skip
    """A result that is not optimal: one line on stderr saying what happened, the status of
    README (3 not confirmed, 4 solver failed), no --out file, and --json still says why."""
    from vibro_design.cli import main
    from vibro_design.optimise import confirm as conf
    from vibro_design.optimise import pipeline

    real = pipeline.make_result

    def fake(*a, **kw):
        res = real(*a, **kw)
        res.outcome, res.confirmed = outcome, False
        res.message = "injected by the test"
        return res

    monkeypatch.setattr(pipeline, "make_result", fake)
    assert conf.OUTCOMES == ("optimal", "not_confirmed", "solver_failed")
    out = tmp_path / "never.toml"
    with pytest.raises(SystemExit) as exc:
        main(["optimise", "--multistart", "1", "--out", str(out), "--json"])
    captured = capsys.readouterr()
    assert exc.value.code == status
    assert not out.exists()
    lines = [ln for ln in captured.err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "injected by the test" in lines[0]
    j = json.loads(captured.out)
    assert j["outcome"] == outcome and not j["optimal"]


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


@pytest.mark.parametrize("bound, words", [
    ("r=2kg:3kg", ["--bound r=2kg:3kg:", "a mass, but r is a length"]),
    ("mu=-1:2", ["--bound mu=-1:2:", "must be > 0"]),
])  # fmt: skip
def test_a_bad_bound_is_named_as_the_bound(bound, words):
    """A bound's value error names --bound (the option the user typed), never --set."""
    line = assert_one_line_error(run("optimise", "--bound", bound), *words)
    assert "--set" not in line


def test_a_bound_at_the_edge_of_the_parameter_domain_solves():
    """M's domain starts at 1e-6 kg: a bound there is accepted (IPOPT's relaxed bounds do
    not push the optimum out of the domain) and the optimum lies within the bound."""
    out = run_json("optimise", "--bound", "M=1e-6:1")
    assert out["optimal"] and 1e-6 <= out["design"]["M"] <= 1.0
